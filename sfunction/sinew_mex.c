/* sinew_mex: Sinew's C ABI (include/sinew/sinew.h) as one MEX function for GNU Octave and
 * MATLAB, so their own ODE solvers (ode45, ode15s, ...) integrate an OpenSim model.
 *
 *   h    = sinew_mex('load', model_file [, options])  options: 'key=value;...' as
 *                                                       sinew_model_load_ex takes them
 *          sinew_mex('free', h)
 *   n    = sinew_mex('names', h)          struct: states, inputs, outputs (cell columns)
 *   s    = sinew_mex('sizes', h)          struct: states, inputs, outputs, constraints,
 *                                         feedthrough
 *   x0   = sinew_mex('initial_states', h [, t0])
 *   xdot = sinew_mex('derivatives', h, t, x [, u])
 *   y    = sinew_mex('outputs', h, t, x [, u])
 *   x    = sinew_mex('equilibrate', h, t, x [, u])
 *   [x, moved] = sinew_mex('project', h, t, x [, tolerance])
 *   msg  = sinew_mex('last_error', h)
 *   n    = sinew_mex('num_derivative_calls', h)
 *   c    = sinew_mex('read_controls', file)   struct array: name, target, t, v, use_steps,
 *                                             extrapolate (a ControlSet .xml or a .sto/.mot)
 *   v    = sinew_mex('version')
 *
 * Vectors are columns of doubles (rows are accepted); their lengths are checked against the
 * model. u may be omitted (or []) only for a model without inputs. 'derivatives' and 'outputs'
 * take a second output, the status (0 OK, 1 WARNING, 2 DISCARD). DISCARD ("this x cannot be
 * evaluated, retry with a smaller step") is no error: the result is all NaN, which Octave's and
 * MATLAB's solvers take as a failed step and retry smaller (as the S-function does); the
 * library's reason is then in 'last_error'. For the same reason a non-finite x or u (a
 * solver's later stage of such a step) gives all NaN and status 2, not an error.
 * A WARNING (excitations clamped to [0, 1]) is reported once per handle with the warning id
 * 'sinew:warning', naming the inputs out of range; the library's text stays readable with
 * 'last_error'. Controls follow the policy of every host (docs/controls.md):
 * sinew_mex_controls gives inputs without a control 0 with one warning, or an error with
 * 'strict'.
 *
 * Errors are raised with mexErrMsgIdAndTxt and the ABI's message, under these ids:
 *   sinew:usage      wrong command or arguments
 *   sinew:load       the model could not be loaded (the ABI's message: file, element, value)
 *   sinew:handle     a handle that is not, or no longer, a live one (freed twice, stale)
 *   sinew:size       a vector of the wrong length
 *   sinew:discard    DISCARD from initial_states, equilibrate or project
 *   sinew:call       ERROR or FATAL from the library
 *
 * The handle table. The library itself keeps no global state; this glue must, because
 * Octave and MATLAB hand a MEX function only plain arrays, so a model has to be found again
 * from a number. The table is one static registry of slots; a handle is a double
 * slot + SLOTS_MAX * generation, and each slot's generation changes whenever the slot is
 * freed, so a handle that was freed, or belongs to a slot reused since, is recognised as stale
 * and refused instead of being dereferenced. Generations start from a value taken from the
 * clock and the module's load address each time the module is loaded, so handles kept across
 * `clear sinew_mex` are refused too (with overwhelming likelihood).
 * While any handle is live the module is locked (mexLock), so `clear all` cannot unload the
 * library under a live instance; 'free' of the last handle unlocks it. MEX functions run on
 * the interpreter's thread only, so the registry needs no lock.
 *
 * Build: Octave `mkoctfile --mex` (sfunction/make_sinew_mex.sh, or tests/script_octave.sh);
 * MATLAB `mex` (sfunction/make_sinew_mex.m). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "mex.h"
#include "sinew/sinew.h"
#include "sinew_host_controls.h"

#define MEX_SLOTS_MAX 4096 /* live handles at once */
#define MEX_MSG_MAX 4096
#define MEX_TEXT_MAX 8192
#define MEX_PROJECT_TOLERANCE 1e-9
#define MEX_GENERATION_MOD 1000000000u /* keeps handles below 2^53: exact in a double */

typedef struct mex_slot {
    uint32_t generation;
    int live;
    sinew_model *model;
    sinew_instance *instance;
    int nx, nu, ny, nc;
    int warned;
} mex_slot;

typedef struct mex_registry {
    int started;
    int live_count;
    mex_slot slots[MEX_SLOTS_MAX];
} mex_registry;

/* The module's one piece of mutable state: see "The handle table" above. */
static mex_registry registry;

static void mex_free_slot(mex_slot *slot) {
    if (slot->instance != NULL) sinew_instance_free(slot->instance);
    if (slot->model != NULL) sinew_model_free(slot->model);
    slot->instance = NULL;
    slot->model = NULL;
    slot->live = 0;
    slot->warned = 0;
    slot->generation = (slot->generation + 1u) % MEX_GENERATION_MOD;
    --registry.live_count;
    if (registry.live_count == 0) mexUnlock();
}

/* Called when the module is cleared: only possible with no live handle (the module is locked
 * meanwhile), but free whatever is left anyway. */
static void mex_at_exit(void) {
    int i;
    for (i = 0; i < MEX_SLOTS_MAX; ++i)
        if (registry.slots[i].live) {
            mex_slot *slot = &registry.slots[i];
            if (slot->instance != NULL) sinew_instance_free(slot->instance);
            if (slot->model != NULL) sinew_model_free(slot->model);
            slot->live = 0;
        }
    registry.live_count = 0;
}

static void mex_start(void) {
    int i;
    uint32_t seed;
    if (registry.started) return;
    /* Differs between loads of the module: the clock, and where the loader put it. */
    seed = (uint32_t)time(NULL) * 2654435761u ^ (uint32_t)clock() ^
           (uint32_t)((uintptr_t)&registry >> 4);
    seed %= MEX_GENERATION_MOD;
    for (i = 0; i < MEX_SLOTS_MAX; ++i)
        registry.slots[i].generation = (seed + 7919u * (uint32_t)i) % MEX_GENERATION_MOD;
    registry.started = 1;
    mexAtExit(mex_at_exit);
}

static double mex_handle_of(int index) {
    return (double)index + (double)MEX_SLOTS_MAX * (double)registry.slots[index].generation;
}

/* ---- argument helpers (each raises on misuse) -------------------------------------------- */

static void mex_get_text(const mxArray *a, const char *what, char *buf, size_t n) {
    if (a == NULL || !mxIsChar(a))
        mexErrMsgIdAndTxt("sinew:usage", "%s must be a character string", what);
    if (mxGetString(a, buf, (mwSize)n) != 0)
        mexErrMsgIdAndTxt("sinew:usage", "%s is longer than %d characters", what, (int)n - 1);
}

static double mex_get_scalar(const mxArray *a, const char *what) {
    if (a == NULL || !mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a) ||
        mxGetNumberOfElements(a) != 1)
        mexErrMsgIdAndTxt("sinew:usage", "%s must be a real double scalar", what);
    return mxGetScalar(a);
}

/* The live slot a handle names. */
static mex_slot *mex_get_slot(const mxArray *a, const char *command) {
    double h, index, generation;
    mex_slot *slot;
    if (a == NULL || !mxIsDouble(a) || mxIsComplex(a) || mxGetNumberOfElements(a) != 1)
        mexErrMsgIdAndTxt("sinew:handle",
                          "%s: the second argument must be a handle returned by "
                          "sinew_mex('load', ...)",
                          command);
    h = mxGetScalar(a);
    if (!(h >= 0.0) || h != floor(h) || h >= 9007199254740992.0)
        mexErrMsgIdAndTxt("sinew:handle", "%s: %g is not a sinew handle", command, h);
    index = fmod(h, (double)MEX_SLOTS_MAX);
    generation = floor(h / (double)MEX_SLOTS_MAX);
    slot = &registry.slots[(int)index];
    if (!registry.started || !slot->live || (double)slot->generation != generation)
        mexErrMsgIdAndTxt("sinew:handle",
                          "%s: handle %.0f is not live (freed already, or from "
                          "before the module was cleared)",
                          command, h);
    return slot;
}

/* A read-only view of a real double vector of length n (n == 0: [] or absent accepted). */
static const double *mex_get_vector(const mxArray *a, int n, const char *what, const char *command,
                                    const mex_slot *slot) {
    size_t got;
    if (a == NULL || (n == 0 && mxIsEmpty(a))) {
        if (n == 0) return NULL;
        mexErrMsgIdAndTxt("sinew:size", "%s: %s is missing (the model has %d)", command, what, n);
    }
    if (!mxIsDouble(a) || mxIsComplex(a) || mxIsSparse(a))
        mexErrMsgIdAndTxt("sinew:usage", "%s: %s must be a real double vector", command, what);
    got = mxGetNumberOfElements(a);
    if (got != (size_t)n || (mxGetM(a) != 1 && mxGetN(a) != 1 && n > 0))
        mexErrMsgIdAndTxt("sinew:size",
                          "%s: %s has %d elements (%dx%d), but the model has %d "
                          "(states %d, inputs %d)",
                          command, what, (int)got, (int)mxGetM(a), (int)mxGetN(a), n, slot->nx,
                          slot->nu);
    return mxGetPr(a);
}

static mxArray *mex_name_cell(const sinew_model *m, int n,
                              const char *(*name)(const sinew_model *, int)) {
    int i;
    mxArray *c = mxCreateCellMatrix((mwSize)n, 1);
    for (i = 0; i < n; ++i) {
        const char *s = name(m, i);
        mxSetCell(c, (mwIndex)i, mxCreateString(s ? s : ""));
    }
    return c;
}

/* Raises for ERROR and FATAL (and DISCARD when the caller takes no status), warns once for
 * WARNING, naming the excitations of u (nullable) outside [0, 1]. Returns the status
 * otherwise. */
static int mex_check(mex_slot *slot, sinew_status status, const char *command, int tolerate_discard,
                     const double *u) {
    char msg[MEX_MSG_MAX];
    if (status == SINEW_OK) return 0;
    snprintf(msg, sizeof msg, "%s", sinew_last_error(slot->instance));
    if (status == SINEW_WARNING) {
        if (!slot->warned) {
            char names[1024];
            slot->warned = 1;
            if (sinew_host_clamped_names(slot->model, u, names, sizeof names) > 0)
                mexWarnMsgIdAndTxt("sinew:warning", "%s: %s: %s (reported once per handle)",
                                   command, msg, names);
            else
                mexWarnMsgIdAndTxt("sinew:warning", "%s: %s (reported once per handle)", command,
                                   msg);
        }
        return 1;
    }
    if (status == SINEW_DISCARD) {
        if (tolerate_discard) return 2;
        mexErrMsgIdAndTxt("sinew:discard", "%s: DISCARD: %s", command, msg);
    }
    mexErrMsgIdAndTxt("sinew:call", "%s: %s: %s", command, sinew_status_name(status), msg);
    return 3;
}

static void mex_expect_args(int nrhs, int lo, int hi, const char *usage) {
    if (nrhs < lo || nrhs > hi) mexErrMsgIdAndTxt("sinew:usage", "usage: %s", usage);
}

/* ---- commands ------------------------------------------------------------------------- */

static void cmd_load(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    char path[MEX_TEXT_MAX], options[MEX_TEXT_MAX], err[MEX_MSG_MAX];
    sinew_model *model = NULL;
    sinew_instance *instance = NULL;
    sinew_status status;
    int i, index = -1;
    mex_slot *slot;
    (void)nlhs;
    mex_expect_args(nrhs, 2, 3, "h = sinew_mex('load', model_file [, options])");
    mex_get_text(prhs[1], "the model file", path, sizeof path);
    options[0] = '\0';
    if (nrhs > 2 && !mxIsEmpty(prhs[2])) mex_get_text(prhs[2], "options", options, sizeof options);
    for (i = 0; i < MEX_SLOTS_MAX; ++i)
        if (!registry.slots[i].live) {
            index = i;
            break;
        }
    if (index < 0)
        mexErrMsgIdAndTxt("sinew:load", "load: %d handles are live; free some", MEX_SLOTS_MAX);
    err[0] = '\0';
    status = sinew_model_load_ex(path, options[0] ? options : NULL, &model, err, sizeof err);
    if (status >= SINEW_ERROR || model == NULL) {
        if (model != NULL) sinew_model_free(model);
        mexErrMsgIdAndTxt("sinew:load", "%s", err[0] ? err : "sinew_model_load_ex failed");
    }
    status = sinew_instance_new(model, &instance);
    if (status >= SINEW_ERROR || instance == NULL) {
        sinew_model_free(model);
        mexErrMsgIdAndTxt("sinew:load", "load: %s: could not create an instance (%s)", path,
                          sinew_status_name(status));
    }
    slot = &registry.slots[index];
    slot->model = model;
    slot->instance = instance;
    slot->nx = sinew_num_states(model);
    slot->nu = sinew_num_inputs(model);
    slot->ny = sinew_num_outputs(model);
    slot->nc = sinew_num_constraints(model);
    slot->warned = 0;
    slot->live = 1;
    if (registry.live_count++ == 0) mexLock();
    plhs[0] = mxCreateDoubleScalar(mex_handle_of(index));
}

static void cmd_free(int nrhs, const mxArray *prhs[]) {
    mex_expect_args(nrhs, 2, 2, "sinew_mex('free', h)");
    mex_free_slot(mex_get_slot(prhs[1], "free"));
}

static void cmd_names(mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    static const char *fields[] = {"states", "inputs", "outputs"};
    mex_slot *slot;
    mxArray *s;
    mex_expect_args(nrhs, 2, 2, "names = sinew_mex('names', h)");
    slot = mex_get_slot(prhs[1], "names");
    s = mxCreateStructMatrix(1, 1, 3, fields);
    mxSetField(s, 0, "states", mex_name_cell(slot->model, slot->nx, sinew_state_name));
    mxSetField(s, 0, "inputs", mex_name_cell(slot->model, slot->nu, sinew_input_name));
    mxSetField(s, 0, "outputs", mex_name_cell(slot->model, slot->ny, sinew_output_name));
    plhs[0] = s;
}

static void cmd_sizes(mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    static const char *fields[] = {"states", "inputs", "outputs", "constraints", "feedthrough"};
    mex_slot *slot;
    mxArray *s;
    mex_expect_args(nrhs, 2, 2, "sizes = sinew_mex('sizes', h)");
    slot = mex_get_slot(prhs[1], "sizes");
    s = mxCreateStructMatrix(1, 1, 5, fields);
    mxSetField(s, 0, "states", mxCreateDoubleScalar(slot->nx));
    mxSetField(s, 0, "inputs", mxCreateDoubleScalar(slot->nu));
    mxSetField(s, 0, "outputs", mxCreateDoubleScalar(slot->ny));
    mxSetField(s, 0, "constraints", mxCreateDoubleScalar(slot->nc));
    mxSetField(s, 0, "feedthrough", mxCreateDoubleScalar(sinew_output_feedthrough(slot->model)));
    plhs[0] = s;
}

static void cmd_initial_states(mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    mex_slot *slot;
    double t0 = 0.0;
    mex_expect_args(nrhs, 2, 3, "x0 = sinew_mex('initial_states', h [, t0])");
    slot = mex_get_slot(prhs[1], "initial_states");
    if (nrhs > 2) t0 = mex_get_scalar(prhs[2], "t0");
    plhs[0] = mxCreateDoubleMatrix((mwSize)slot->nx, 1, mxREAL);
    mex_check(slot, sinew_initial_states(slot->instance, t0, mxGetPr(plhs[0])), "initial_states", 0,
              NULL);
}

static int mex_all_finite(const double *v, int n) {
    int i;
    for (i = 0; i < n; ++i)
        if (!mxIsFinite(v[i])) return 0;
    return 1;
}

/* 'derivatives' and 'outputs': f(h, t, x [, u]) -> [v, status]. */
static void cmd_evaluate(int outputs, int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    const char *command = outputs ? "outputs" : "derivatives";
    mex_slot *slot;
    double t, *out;
    const double *x, *u;
    int n, status, i;
    sinew_status s;
    if (nrhs < 4 || nrhs > 5)
        mexErrMsgIdAndTxt("sinew:usage",
                          "usage: [v, status] = sinew_mex('%s', h, t, x "
                          "[, u])",
                          command);
    slot = mex_get_slot(prhs[1], command);
    t = mex_get_scalar(prhs[2], "t");
    x = mex_get_vector(prhs[3], slot->nx, "x (states)", command, slot);
    u = mex_get_vector(nrhs > 4 ? prhs[4] : NULL, slot->nu, "u (inputs)", command, slot);
    n = outputs ? slot->ny : slot->nx;
    plhs[0] = mxCreateDoubleMatrix((mwSize)n, 1, mxREAL);
    out = mxGetPr(plhs[0]);
    if (!mex_all_finite(x, slot->nx) || !mex_all_finite(u, u ? slot->nu : 0)) {
        /* A solver's trial stage after a discarded one: NaN in, NaN out, so the solver rejects
         * the whole step (the library would call NaN input an ERROR). */
        status = 2;
    } else {
        s = outputs ? sinew_outputs(slot->instance, t, x, u, out)
                    : sinew_derivatives(slot->instance, t, x, u, out);
        status = mex_check(slot, s, command, 1, u);
    }
    if (status == 2)
        for (i = 0; i < n; ++i) out[i] = mxGetNaN();
    if (nlhs > 1) plhs[1] = mxCreateDoubleScalar(status);
}

static void cmd_equilibrate(mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    mex_slot *slot;
    double t;
    const double *x, *u;
    mex_expect_args(nrhs, 4, 5, "x = sinew_mex('equilibrate', h, t, x [, u])");
    slot = mex_get_slot(prhs[1], "equilibrate");
    t = mex_get_scalar(prhs[2], "t");
    x = mex_get_vector(prhs[3], slot->nx, "x (states)", "equilibrate", slot);
    u = nrhs > 4 && !mxIsEmpty(prhs[4])
            ? mex_get_vector(prhs[4], slot->nu, "u (inputs)", "equilibrate", slot)
            : NULL;
    plhs[0] = mxCreateDoubleMatrix((mwSize)slot->nx, 1, mxREAL);
    if (slot->nx > 0) memcpy(mxGetPr(plhs[0]), x, sizeof(double) * (size_t)slot->nx);
    mex_check(slot, sinew_equilibrate(slot->instance, t, mxGetPr(plhs[0]), u), "equilibrate", 0, u);
}

static void cmd_project(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    mex_slot *slot;
    double t, tolerance = MEX_PROJECT_TOLERANCE, *out;
    const double *x;
    int i, moved = 0;
    mex_expect_args(nrhs, 4, 5, "[x, moved] = sinew_mex('project', h, t, x [, tolerance])");
    slot = mex_get_slot(prhs[1], "project");
    t = mex_get_scalar(prhs[2], "t");
    x = mex_get_vector(prhs[3], slot->nx, "x (states)", "project", slot);
    if (nrhs > 4) tolerance = mex_get_scalar(prhs[4], "tolerance");
    plhs[0] = mxCreateDoubleMatrix((mwSize)slot->nx, 1, mxREAL);
    out = mxGetPr(plhs[0]);
    if (slot->nx > 0) memcpy(out, x, sizeof(double) * (size_t)slot->nx);
    mex_check(slot, sinew_project(slot->instance, t, out, tolerance), "project", 0, NULL);
    for (i = 0; i < slot->nx; ++i) moved |= out[i] != x[i];
    if (nlhs > 1) plhs[1] = mxCreateLogicalScalar(moved ? true : false);
}

/* The struct array of sinew_mex('read_controls', file): one element per control, with its
   nodes, flags and target (sinew_controls_target) from the C ABI's reader. */
static mxArray *mex_control_struct(const sinew_controls *set) {
    static const char *fields[] = {"name", "target", "t", "v", "use_steps", "extrapolate"};
    int i, n = sinew_controls_num(set);
    mxArray *s = mxCreateStructMatrix((mwSize)n, 1, 6, fields);
    for (i = 0; i < n; ++i) {
        const char *name = sinew_controls_name(set, i);
        int nodes = sinew_controls_num_nodes(set, i);
        mxArray *t = mxCreateDoubleMatrix((mwSize)nodes, 1, mxREAL);
        mxArray *v = mxCreateDoubleMatrix((mwSize)nodes, 1, mxREAL);
        sinew_controls_nodes(set, i, mxGetPr(t), mxGetPr(v));
        mxSetField(s, (mwIndex)i, "name", mxCreateString(name));
        mxSetField(s, (mwIndex)i, "target", mxCreateString(sinew_controls_target(set, i)));
        mxSetField(s, (mwIndex)i, "t", t);
        mxSetField(s, (mwIndex)i, "v", v);
        mxSetField(s, (mwIndex)i, "use_steps",
                   mxCreateLogicalScalar(sinew_controls_use_steps(set, i) == 1 ? true : false));
        mxSetField(s, (mwIndex)i, "extrapolate",
                   mxCreateLogicalScalar(sinew_controls_extrapolate(set, i) == 1 ? true : false));
    }
    return s;
}

static void cmd_read_controls(mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    char path[MEX_TEXT_MAX], err[MEX_MSG_MAX];
    sinew_controls *set = NULL;
    mex_expect_args(nrhs, 2, 2, "c = sinew_mex('read_controls', file)");
    mex_get_text(prhs[1], "the controls file", path, sizeof path);
    err[0] = '\0';
    if (sinew_controls_load(path, NULL, &set, err, sizeof err) != SINEW_OK)
        mexErrMsgIdAndTxt("sinew:load", "%s", err[0] ? err : "cannot read controls");
    plhs[0] = mex_control_struct(set);
    sinew_controls_free(set);
}

void mexFunction(int nlhs, mxArray *plhs[], int nrhs, const mxArray *prhs[]) {
    char command[64];
    mex_start();
    if (nrhs < 1 || !mxIsChar(prhs[0]))
        mexErrMsgIdAndTxt("sinew:usage",
                          "the first argument is a command: load, free, names, sizes, "
                          "initial_states, derivatives, outputs, equilibrate, project, "
                          "last_error, num_derivative_calls, read_controls, version");
    mex_get_text(prhs[0], "the command", command, sizeof command);
    if (!strcmp(command, "load")) {
        cmd_load(nlhs, plhs, nrhs, prhs);
    } else if (!strcmp(command, "free")) {
        cmd_free(nrhs, prhs);
    } else if (!strcmp(command, "names")) {
        cmd_names(plhs, nrhs, prhs);
    } else if (!strcmp(command, "sizes")) {
        cmd_sizes(plhs, nrhs, prhs);
    } else if (!strcmp(command, "initial_states")) {
        cmd_initial_states(plhs, nrhs, prhs);
    } else if (!strcmp(command, "derivatives")) {
        cmd_evaluate(0, nlhs, plhs, nrhs, prhs);
    } else if (!strcmp(command, "outputs")) {
        cmd_evaluate(1, nlhs, plhs, nrhs, prhs);
    } else if (!strcmp(command, "equilibrate")) {
        cmd_equilibrate(plhs, nrhs, prhs);
    } else if (!strcmp(command, "project")) {
        cmd_project(nlhs, plhs, nrhs, prhs);
    } else if (!strcmp(command, "last_error")) {
        mex_expect_args(nrhs, 2, 2, "msg = sinew_mex('last_error', h)");
        plhs[0] = mxCreateString(sinew_last_error(mex_get_slot(prhs[1], "last_error")->instance));
    } else if (!strcmp(command, "num_derivative_calls")) {
        mex_expect_args(nrhs, 2, 2, "n = sinew_mex('num_derivative_calls', h)");
        plhs[0] = mxCreateDoubleScalar((double)sinew_num_derivative_calls(
            mex_get_slot(prhs[1], "num_derivative_calls")->instance));
    } else if (!strcmp(command, "read_controls")) {
        cmd_read_controls(plhs, nrhs, prhs);
    } else if (!strcmp(command, "version")) {
        plhs[0] = mxCreateString(sinew_version());
    } else {
        mexErrMsgIdAndTxt("sinew:usage",
                          "unknown command '%s' (known: load, free, names, sizes, "
                          "initial_states, derivatives, outputs, equilibrate, project, "
                          "last_error, num_derivative_calls, read_controls, version)",
                          command);
    }
}
