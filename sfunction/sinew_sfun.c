/* sinew_sfun: a Level-2 C S-function that runs an OpenSim model (.osim) through Sinew's C ABI
 * (include/sinew/sinew.h). The model's states are the block's continuous states; the host's
 * solver integrates them (any Simulink solver: ode45, ode15s, ode4, ...).
 *
 * Dialog parameters (six strings, in this order; '' means "not given"), named as in
 * OpenSim's Forward tool where it has the setting:
 *   1 model_file           the .osim file
 *   2 controls_file        '' : excitations come from input port 1 (width = controlled
 *                               actuators, in the model's order);
 *                          a ControlSet .xml (or a .sto table): the block has no input port
 *   3 initial_states_file  '' : the model's defaults; else a .sto whose columns (state names,
 *                               3.x or 4.x style) override the defaults at the start time
 *   4 external_loads_file  must be '' (no loads file yet; loads from input signals come
 *                          through model_options: external_force=BODY@x,y,z@ground adds
 *                          inputs BODY.force_x/y/z after the excitations on port 1)
 *   5 outputs              '' : all states; else a comma-separated selection: states,
 *                               activations, fiber_lengths, muscle_forces, coordinates,
 *                               speeds, or any output name of the model
 *   6 model_options        '' or "key=value;..." as sinew_model_load_ex takes them
 *                          (e.g. 'thelen=deprecated', 'muscles=off'), and the block's own
 *                          'controls=strict' (an input without a control in controls_file
 *                          is an error rather than 0 with a warning) and 'equilibrate=on'
 *                          (the fibers at equilibrium at the start, with the controls file's
 *                          excitations at t0, or 0 with an input port; default off)
 *
 * Controls follow the policy of every host (docs/controls.md; read and matched by the C ABI's
 * sinew_controls_*, reported as in sinew_host_controls.h): inputs without a control get 0 with
 * one warning naming them; excitations outside [0, 1] are clamped with one warning naming the
 * inputs. The initial_states_file is read by sinew_storage_load.
 *
 * Ports: input 1 = excitations (when controls_file is ''), output 1 = the selection. Direct
 * feedthrough only when the library says a selected output depends on the excitations.
 * Errors end the simulation through ssSetErrorStatus with the library's message.
 *
 * Evaluation failures: when the library answers DISCARD ("this state cannot be evaluated,
 * retry with a smaller step"), mdlDerivatives fills the derivatives with NaN, which the
 * Sinew stub host treats as a rejected stage (CVODE: recoverable right-hand-side failure).
 *
 * Constraints: a model with position constraints is projected onto its constraint manifold
 * in mdlOutputs at major time steps; when that moves the states, the solver is reset
 * (ssSetSolverNeedsReset).
 *
 * Build in MATLAB: make_sinew_sfun.m. The same file builds in the Sinew stub host against its
 * own simstruc.h emulation. */
#define S_FUNCTION_NAME sinew_sfun
#define S_FUNCTION_LEVEL 2

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "simstruc.h"
#include "sinew/sinew.h"
#include "sinew_host_controls.h"

enum {
    P_MODEL_FILE = 0,
    P_CONTROLS_FILE,
    P_INITIAL_STATES_FILE,
    P_EXTERNAL_LOADS_FILE,
    P_OUTPUTS,
    P_MODEL_OPTIONS,
    P_COUNT
};

static const char *const sfun_param_names[P_COUNT] = {
    "model_file",          "controls_file", "initial_states_file",
    "external_loads_file", "outputs",       "model_options"};

#define SFUN_TEXT_MAX 4096
#define SFUN_MSG_MAX 4096
/* Constraints: a state farther from the manifold than the trigger tolerances (positions in m
 * or rad, speeds in m/s or rad/s) is projected back to within the target tolerances, and the
 * solver restarts. Every step of a solver at reltol 1e-3 leaves speed errors of 1e-6 m/s and
 * more; projecting (and restarting) at every such excess restarted CVODE at nearly every step.
 * The trigger keeps the positions within 1e-7 m of the manifold, far inside the 1e-6 m the
 * design allows; the gap to the targets spaces the restarts out. */
#define SFUN_POSITION_TRIGGER 1e-7
#define SFUN_VELOCITY_TRIGGER 1e-5
#define SFUN_POSITION_TOLERANCE 1e-10
#define SFUN_VELOCITY_TOLERANCE 1e-8

/* Simulink requires the text given to ssSetErrorStatus to outlive the method that set it,
 * and errors may happen before the block has any work memory (mdlInitializeSizes). The
 * message therefore lives in one buffer per thread: a simulation stops at its first error,
 * and blocks in different threads do not share it. */
#if defined(_MSC_VER)
#define SFUN_THREAD_LOCAL __declspec(thread)
#elif defined(__GNUC__)
#define SFUN_THREAD_LOCAL __thread
#else
#define SFUN_THREAD_LOCAL
#endif
static SFUN_THREAD_LOCAL char sfun_error_text[SFUN_MSG_MAX];

typedef struct sfun_params {
    char text[P_COUNT][SFUN_TEXT_MAX];
} sfun_params;

/* What the block keeps between mdlStart and mdlTerminate (PWork[0]). */
typedef struct sfun_block {
    sinew_model *model;
    sinew_instance *instance;
    int nx, nu, ny, num_constraints;
    double *u;     /* nu excitations, contiguous for the ABI */
    double *xproj; /* nx, for the projection at major steps */
    sinew_controls *controls;
    int *control_of_input; /* nu: control index per input, -1 = none (excitation 0) */
    int warned;
    char msg[SFUN_MSG_MAX];          /* the clamp (or other library) warning */
    char controls_msg[SFUN_MSG_MAX]; /* inputs without a control */
} sfun_block;

static void sfun_fail(SimStruct *S, const char *fmt, ...) {
    va_list args;
    int used = snprintf(sfun_error_text, sizeof sfun_error_text,
                        "sinew_sfun (%s): ", ssGetPath(S) ? ssGetPath(S) : "");
    if (used < 0 || (size_t)used >= sizeof sfun_error_text) used = 0;
    va_start(args, fmt);
    vsnprintf(sfun_error_text + used, sizeof sfun_error_text - (size_t)used, fmt, args);
    va_end(args);
    ssSetErrorStatus(S, sfun_error_text);
}

/* Reads the six string parameters; 0 on success, else the error is set. */
static int sfun_read_params(SimStruct *S, sfun_params *p) {
    int i;
    if (ssGetSFcnParamsCount(S) != P_COUNT) {
        sfun_fail(S,
                  "expected %d parameters (model_file, controls_file, initial_states_file, "
                  "external_loads_file, outputs, model_options), got %d",
                  P_COUNT, (int)ssGetSFcnParamsCount(S));
        return -1;
    }
    for (i = 0; i < P_COUNT; ++i) {
        const mxArray *a = ssGetSFcnParam(S, i);
        p->text[i][0] = '\0';
        if (a == NULL || mxIsEmpty(a)) continue; /* '' or [] */
        if (!mxIsChar(a)) {
            sfun_fail(S, "parameter %d (%s) must be a character vector, e.g. '...'", i + 1,
                      sfun_param_names[i]);
            return -1;
        }
        if (mxGetString(a, p->text[i], SFUN_TEXT_MAX) != 0) {
            sfun_fail(S, "parameter %d (%s) is longer than %d characters", i + 1,
                      sfun_param_names[i], SFUN_TEXT_MAX - 1);
            return -1;
        }
    }
    if (p->text[P_MODEL_FILE][0] == '\0') {
        sfun_fail(S,
                  "parameter 1 (model_file) is empty; give the .osim file, e.g. "
                  "'arm26.osim'");
        return -1;
    }
    if (p->text[P_EXTERNAL_LOADS_FILE][0] != '\0') {
        sfun_fail(S,
                  "parameter 4 (external_loads_file) is '%s', but libsinew %s reads no "
                  "external loads file yet; set it to '' (loads driven by input signals: "
                  "model_options 'external_force=BODY@x,y,z@ground')",
                  p->text[P_EXTERNAL_LOADS_FILE], sinew_version());
        return -1;
    }
    return 0;
}

/* Loads the model the parameters name; null with the error set on failure. */
static sinew_model *sfun_load_model(SimStruct *S, const sfun_params *p) {
    char options[2 * SFUN_TEXT_MAX + 16];
    char err[SFUN_MSG_MAX];
    sinew_model *model = NULL;
    sinew_status status;
    options[0] = '\0';
    if (p->text[P_MODEL_OPTIONS][0] != '\0')
        snprintf(options, sizeof options, "%s", p->text[P_MODEL_OPTIONS]);
    if (sinew_host_take_controls_option(options) < 0) {
        sfun_fail(S, "parameter 6 (model_options) '%s': controls= takes strict or lenient",
                  p->text[P_MODEL_OPTIONS]);
        return NULL;
    }
    if (sinew_host_take_equilibrate_option(options) < 0) {
        sfun_fail(S, "parameter 6 (model_options) '%s': equilibrate= takes on or off",
                  p->text[P_MODEL_OPTIONS]);
        return NULL;
    }
    if (p->text[P_OUTPUTS][0] != '\0') {
        size_t used = strlen(options);
        snprintf(options + used, sizeof options - used, "%soutputs=%s", used ? ";" : "",
                 p->text[P_OUTPUTS]);
    }
    err[0] = '\0';
    status = sinew_model_load_ex(p->text[P_MODEL_FILE], options[0] ? options : NULL, &model, err,
                                 sizeof err);
    if (status >= SINEW_ERROR || model == NULL) {
        sfun_fail(S, "%s", err[0] ? err : "sinew_model_load_ex failed without a message");
        if (model != NULL) sinew_model_free(model);
        return NULL;
    }
    return model;
}

/* The model mdlInitializeSizes loaded, kept in the block's user data until mdlStart takes it
   or mdlTerminate frees it (SS_OPTION_CALL_TERMINATE_ON_EXIT guarantees mdlTerminate once
   mdlInitializeSizes has run, which is what the option is documented for), so a simulation
   parses the model once rather than in each sizing callback. Null when there is none. */
static sinew_model *sfun_sized_model(SimStruct *S) {
    return (sinew_model *)ssGetUserData(S);
}

static void sfun_forget_sized_model(SimStruct *S) {
    sinew_model_free(sfun_sized_model(S));
    ssSetUserData(S, NULL);
}

/* Writes "name1, name2, ..." of the model's inputs into buf. */
static void sfun_input_list(const sinew_model *m, char *buf, size_t n) {
    int i, count = sinew_num_inputs(m);
    size_t used = 0;
    buf[0] = '\0';
    for (i = 0; i < count && used + 1 < n; ++i) {
        const char *name = sinew_input_name(m, i);
        int w = snprintf(buf + used, n - used, "%s%s", i ? ", " : "", name ? name : "?");
        if (w < 0) break;
        used += (size_t)w;
    }
}

/* Checks a proposed input width against the model; 0 if it fits, else the error is set. */
static int sfun_check_input_width(SimStruct *S, int_T width) {
    const sinew_model *m = sfun_sized_model(S);
    sfun_params *p;
    int nu;
    if (m == NULL) { /* the engine sizes ports only after a successful mdlInitializeSizes */
        sfun_fail(S, "input port width set before the model was sized");
        return -1;
    }
    nu = sinew_num_inputs(m);
    if (width == nu) return 0;
    p = (sfun_params *)malloc(sizeof(sfun_params));
    if (p == NULL || sfun_read_params(S, p) != 0) { /* for the model's name in the message */
        if (p == NULL) sfun_fail(S, "out of memory");
        free(p);
        return -1;
    }
    {
        char names[1024];
        sfun_input_list(m, names, sizeof names);
        sfun_fail(S,
                  "input port 1 (excitations) has width %d, but model '%s' has %d controlled "
                  "actuator%s (%s); feed a vector of %d excitations in this order",
                  (int)width, p->text[P_MODEL_FILE], nu, nu == 1 ? "" : "s", names, nu);
    }
    free(p);
    return -1;
}

#define MDL_CHECK_PARAMETERS
#if defined(MDL_CHECK_PARAMETERS) && defined(MATLAB_MEX_FILE)
static void mdlCheckParameters(SimStruct *S) {
    sfun_params *p = (sfun_params *)malloc(sizeof(sfun_params));
    if (p == NULL) {
        sfun_fail(S, "out of memory");
        return;
    }
    (void)sfun_read_params(S, p);
    free(p);
}
#endif

static void mdlInitializeSizes(SimStruct *S) {
    sfun_params *p;
    sinew_model *m;
    int i, nx, nu, ny, feedthrough;

    ssSetNumSFcnParams(S, P_COUNT);
#if defined(MATLAB_MEX_FILE)
    if (ssGetNumSFcnParams(S) != ssGetSFcnParamsCount(S)) {
        sfun_fail(S,
                  "expected %d parameters (model_file, controls_file, initial_states_file, "
                  "external_loads_file, outputs, model_options), got %d",
                  P_COUNT, (int)ssGetSFcnParamsCount(S));
        return;
    }
    mdlCheckParameters(S);
    if (ssGetErrorStatus(S) != NULL) return;
#endif
    for (i = 0; i < P_COUNT; ++i) ssSetSFcnParamTunable(S, i, SS_PRM_NOT_TUNABLE);
    sfun_forget_sized_model(S); /* from an earlier sizing of this block, if any */

    p = (sfun_params *)malloc(sizeof(sfun_params));
    if (p == NULL) {
        sfun_fail(S, "out of memory");
        return;
    }
    if (sfun_read_params(S, p) != 0 || (m = sfun_load_model(S, p)) == NULL) {
        free(p);
        return;
    }
    nx = sinew_num_states(m);
    nu = sinew_num_inputs(m);
    ny = sinew_num_outputs(m);
    feedthrough = sinew_output_feedthrough(m);

    if (ny < 1) {
        sfun_fail(S, "the output selection '%s' selects no output of '%s'",
                  p->text[P_OUTPUTS][0] ? p->text[P_OUTPUTS] : "states", p->text[P_MODEL_FILE]);
        sinew_model_free(m);
        free(p);
        return;
    }
    ssSetNumContStates(S, nx);
    ssSetNumDiscStates(S, 0);

    if (p->text[P_CONTROLS_FILE][0] == '\0' && nu > 0) {
        if (!ssSetNumInputPorts(S, 1)) {
            sinew_model_free(m);
            free(p);
            return;
        }
        /* Sized by the connected signal; mdlSetInputPortWidth checks it against the model. */
        ssSetInputPortWidth(S, 0, DYNAMICALLY_SIZED);
        ssSetInputPortDirectFeedThrough(S, 0, feedthrough > 0 ? 1 : 0);
        ssSetInputPortRequiredContiguous(S, 0, 0);
    } else {
        if (!ssSetNumInputPorts(S, 0)) {
            sinew_model_free(m);
            free(p);
            return;
        }
    }
    if (!ssSetNumOutputPorts(S, 1)) {
        sinew_model_free(m);
        free(p);
        return;
    }
    ssSetOutputPortWidth(S, 0, ny);

    ssSetNumSampleTimes(S, 1);
    ssSetNumRWork(S, 0);
    ssSetNumIWork(S, 0);
    ssSetNumPWork(S, 1);
    ssSetNumModes(S, 0);
    ssSetNumNonsampledZCs(S, 0);
    ssSetSimStateCompliance(S, USE_DEFAULT_SIM_STATE);
    ssSetOptions(S, SS_OPTION_EXCEPTION_FREE_CODE | SS_OPTION_CALL_TERMINATE_ON_EXIT);
    ssSetUserData(S, m); /* for the width callbacks and mdlStart; mdlTerminate frees it */
    free(p);
}

#define MDL_SET_INPUT_PORT_WIDTH
#if defined(MDL_SET_INPUT_PORT_WIDTH) && defined(MATLAB_MEX_FILE)
static void mdlSetInputPortWidth(SimStruct *S, int_T port, int_T width) {
    if (port != 0) {
        sfun_fail(S, "there is no input port %d", (int)port + 1);
        return;
    }
    if (sfun_check_input_width(S, width) != 0) return;
    ssSetInputPortWidth(S, port, width);
}
#endif

#define MDL_SET_OUTPUT_PORT_WIDTH
#if defined(MDL_SET_OUTPUT_PORT_WIDTH) && defined(MATLAB_MEX_FILE)
static void mdlSetOutputPortWidth(SimStruct *S, int_T port, int_T width) {
    /* The output width is fixed by the selection; only the engine's confirmation arrives. */
    if (port != 0 || width != ssGetOutputPortWidth(S, 0))
        sfun_fail(S, "output port %d cannot have width %d (the selection has %d outputs)",
                  (int)port + 1, (int)width, (int)ssGetOutputPortWidth(S, 0));
}
#endif

#define MDL_SET_DEFAULT_PORT_DIMENSION_INFO
#if defined(MDL_SET_DEFAULT_PORT_DIMENSION_INFO) && defined(MATLAB_MEX_FILE)
static void mdlSetDefaultPortDimensionInfo(SimStruct *S) {
    /* Unconnected input: size it to the model's inputs (the model mdlInitializeSizes kept). */
    if (ssGetNumInputPorts(S) > 0 && ssGetInputPortWidth(S, 0) == DYNAMICALLY_SIZED) {
        if (sfun_sized_model(S) == NULL) {
            sfun_fail(S, "port dimensions set before the model was sized");
            return;
        }
        ssSetInputPortWidth(S, 0, sinew_num_inputs(sfun_sized_model(S)));
    }
}
#endif

static void mdlInitializeSampleTimes(SimStruct *S) {
    ssSetSampleTime(S, 0, CONTINUOUS_SAMPLE_TIME);
    ssSetOffsetTime(S, 0, 0.0);
    ssSetModelReferenceSampleTimeDefaultInheritance(S);
}

static void sfun_free_block(sfun_block *b) {
    if (b == NULL) return;
    sinew_instance_free(b->instance);
    sinew_model_free(b->model);
    sinew_controls_free(b->controls);
    free(b->control_of_input);
    free(b->u);
    free(b->xproj);
    free(b);
}

/* 1 if model_options asks for controls=strict (sfun_load_model has checked its value). */
static int sfun_controls_strict(const sfun_params *p) {
    char options[SFUN_TEXT_MAX];
    snprintf(options, sizeof options, "%s", p->text[P_MODEL_OPTIONS]);
    return sinew_host_take_controls_option(options) == 1;
}

/* 1 if model_options asks for equilibrate=on (sfun_load_model has checked its value). */
static int sfun_equilibrate(const sfun_params *p) {
    char options[SFUN_TEXT_MAX];
    snprintf(options, sizeof options, "%s", p->text[P_MODEL_OPTIONS]);
    return sinew_host_take_equilibrate_option(options) == 1;
}

/* Reads the controls file and matches it to the model's inputs (the policy of every host, in
   the C ABI: inputs without a control get 0 with one warning, or fail when strict). */
static int sfun_map_controls(SimStruct *S, sfun_block *b, const char *path, int strict) {
    char err[SFUN_MSG_MAX];
    sinew_status status;
    if (sinew_controls_load(path, b->model, &b->controls, err, sizeof err) != SINEW_OK) {
        sfun_fail(S, "controls_file: %s", err);
        return -1;
    }
    status =
        sinew_controls_map(b->controls, b->model, strict, b->control_of_input, err, sizeof err);
    if (status == SINEW_ERROR) {
        sfun_fail(S, "controls_file '%s': %s (model_options controls=strict)", path, err);
        return -1;
    }
    if (status == SINEW_WARNING) {
        snprintf(b->controls_msg, sizeof b->controls_msg,
                 "sinew_sfun: controls_file '%.1536s': %.2048s; they get 0 "
                 "(model_options 'controls=strict' makes this an error)",
                 path, err);
        ssWarning(S, b->controls_msg);
    }
    return 0;
}

#define MDL_START
#if defined(MDL_START)
static void mdlStart(SimStruct *S) {
    sfun_params *p;
    sfun_block *b;
    sinew_status status;

    ssGetPWork(S)[0] = NULL;
    p = (sfun_params *)malloc(sizeof(sfun_params));
    b = (sfun_block *)calloc(1, sizeof(sfun_block));
    if (p == NULL || b == NULL) {
        free(p);
        free(b);
        sfun_fail(S, "out of memory");
        return;
    }
    ssGetPWork(S)[0] = b; /* from here on mdlTerminate frees whatever was made */
    if (sfun_read_params(S, p) != 0) {
        free(p);
        return;
    }
    /* The model the sizing loaded (the block now owns it), or, when there is none (a Fast
       Restart: sizing ran once, and an earlier simulation's mdlTerminate freed it), anew. */
    b->model = sfun_sized_model(S);
    ssSetUserData(S, NULL);
    if (b->model == NULL && (b->model = sfun_load_model(S, p)) == NULL) {
        free(p);
        return;
    }
    b->nx = sinew_num_states(b->model);
    b->nu = sinew_num_inputs(b->model);
    b->ny = sinew_num_outputs(b->model);
    b->num_constraints = sinew_num_constraints(b->model);
    if (b->nx != ssGetNumContStates(S) || b->ny != ssGetOutputPortWidth(S, 0)) {
        sfun_fail(S, "model '%s' changed since the diagram was sized (%d states, %d outputs)",
                  p->text[P_MODEL_FILE], b->nx, b->ny);
        free(p);
        return;
    }
    if (ssGetNumInputPorts(S) > 0 && ssGetInputPortWidth(S, 0) != b->nu) {
        char names[1024];
        sfun_input_list(b->model, names, sizeof names);
        sfun_fail(S,
                  "input port 1 (excitations) has width %d, but model '%s' has %d controlled "
                  "actuator%s (%s)",
                  (int)ssGetInputPortWidth(S, 0), p->text[P_MODEL_FILE], b->nu,
                  b->nu == 1 ? "" : "s", names);
        free(p);
        return;
    }
    b->u = (double *)calloc((size_t)(b->nu > 0 ? b->nu : 1), sizeof(double));
    b->xproj = (double *)calloc((size_t)(b->nx > 0 ? b->nx : 1), sizeof(double));
    b->control_of_input = (int *)calloc((size_t)(b->nu > 0 ? b->nu : 1), sizeof(int));
    if (b->u == NULL || b->xproj == NULL || b->control_of_input == NULL) {
        sfun_fail(S, "out of memory");
        free(p);
        return;
    }
    if (p->text[P_CONTROLS_FILE][0] != '\0' &&
        sfun_map_controls(S, b, p->text[P_CONTROLS_FILE], sfun_controls_strict(p)) != 0) {
        free(p);
        return;
    }
    status = sinew_instance_new(b->model, &b->instance);
    if (status >= SINEW_ERROR || b->instance == NULL) {
        sfun_fail(S, "cannot create a simulation instance of '%s' (status %s)",
                  p->text[P_MODEL_FILE], sinew_status_name(status));
        free(p);
        return;
    }
    free(p);
}
#endif

/* Initial states: the model's defaults, then the initial_states_file's columns at t0. */
#define MDL_INITIALIZE_CONDITIONS
#if defined(MDL_INITIALIZE_CONDITIONS)
static void sfun_gather_inputs(SimStruct *S, sfun_block *b, double t);

/* 0 if the initial_states_file's table has rows, in time order, in radians; else -1 with the
   error set. */
static int sfun_check_states_table(SimStruct *S, const sinew_storage *table, const char *path) {
    int row, rows = sinew_storage_num_rows(table);
    if (rows == 0) {
        sfun_fail(S, "initial_states_file '%s': the table has no rows", path);
        return -1;
    }
    if (sinew_storage_in_degrees(table)) {
        sfun_fail(S, "initial_states_file '%s' is in degrees (inDegrees=yes); write it in radians",
                  path);
        return -1;
    }
    for (row = 1; row < rows; ++row) {
        if (sinew_storage_time(table, row) < sinew_storage_time(table, row - 1)) {
            sfun_fail(
                S, "initial_states_file '%s': row %d: time %g is before the previous row's %g",
                path, row + 1, sinew_storage_time(table, row), sinew_storage_time(table, row - 1));
            return -1;
        }
    }
    return 0;
}

/* Sets the states the initial_states_file names to its columns at t0; 0, or -1 with the error
   set. */
static int sfun_initial_states_file(SimStruct *S, sfun_block *b, const sfun_params *p, double t0,
                                    real_T *x) {
    const char *path = p->text[P_INITIAL_STATES_FILE];
    sinew_storage *table = NULL;
    char err[SFUN_MSG_MAX];
    int j, matched = 0;
    if (sinew_storage_load(path, &table, err, sizeof err) != SINEW_OK) {
        sfun_fail(S, "initial_states_file: %s", err);
        return -1;
    }
    if (sfun_check_states_table(S, table, path) == 0) {
        for (j = 1; j < sinew_storage_num_columns(table); ++j) {
            int index = sinew_state_index(b->model, sinew_storage_column_name(table, j));
            if (index >= 0) {
                x[index] = sinew_storage_interpolate(table, j, t0);
                ++matched;
            }
        }
        if (matched == 0)
            sfun_fail(S, "initial_states_file '%s': no column names a state of '%s'", path,
                      p->text[P_MODEL_FILE]);
    }
    sinew_storage_free(table);
    return matched > 0 ? 0 : -1;
}

static void mdlInitializeConditions(SimStruct *S) {
    sfun_block *b = (sfun_block *)ssGetPWork(S)[0];
    real_T *x = ssGetContStates(S);
    double t0 = ssGetT(S);
    sinew_status status;
    sfun_params *p;
    if (b == NULL || b->instance == NULL) {
        sfun_fail(S, "mdlInitializeConditions before a successful mdlStart");
        return;
    }
    status = sinew_initial_states(b->instance, t0, x);
    if (status >= SINEW_ERROR) {
        sfun_fail(S, "initial states: %s", sinew_last_error(b->instance));
        return;
    }
    p = (sfun_params *)malloc(sizeof(sfun_params));
    if (p == NULL) {
        sfun_fail(S, "out of memory");
        return;
    }
    if (sfun_read_params(S, p) == 0 && p->text[P_INITIAL_STATES_FILE][0] != '\0') {
        if (sfun_initial_states_file(S, b, p, t0, x) != 0) {
            free(p);
            return;
        }
    }
    /* The fibers at equilibrium with the excitations at t0: the controls file's, or 0 with an
     * input port (its signals are not computed before the first mdlOutputs). */
    if (sfun_equilibrate(p)) {
        int i;
        if (ssGetNumInputPorts(S) > 0) {
            for (i = 0; i < b->nu; ++i) b->u[i] = 0.0;
        } else {
            sfun_gather_inputs(S, b, t0);
        }
        status = sinew_equilibrate(b->instance, t0, x, b->u);
        if (status >= SINEW_ERROR) {
            sfun_fail(S, "equilibrate=on: %s", sinew_last_error(b->instance));
            free(p);
            return;
        }
    }
    free(p);
}
#endif

/* The excitations at time t, contiguous in b->u. */
static void sfun_gather_inputs(SimStruct *S, sfun_block *b, double t) {
    int i;
    if (ssGetNumInputPorts(S) > 0) {
        InputRealPtrsType uptrs = ssGetInputPortRealSignalPtrs(S, 0);
        for (i = 0; i < b->nu; ++i) b->u[i] = *uptrs[i];
    } else {
        for (i = 0; i < b->nu; ++i) {
            int c = b->control_of_input[i];
            b->u[i] = c >= 0 ? sinew_controls_value(b->controls, c, t) : 0.0;
        }
    }
}

/* Maps a library status to the block: 0 to go on, -1 when the error was set. */
static int sfun_check(SimStruct *S, sfun_block *b, sinew_status status, const char *what) {
    if (status == SINEW_OK || status == SINEW_DISCARD) return 0;
    if (status == SINEW_WARNING) {
        if (!b->warned) { /* once per run, not at every step */
            char names[1024];
            b->warned = 1;
            if (sinew_host_clamped_names(b->model, b->u, names, sizeof names) > 0)
                snprintf(b->msg, sizeof b->msg, "sinew_sfun: %s at t = %g: %s: %s (reported once)",
                         what, ssGetT(S), sinew_last_error(b->instance), names);
            else
                snprintf(b->msg, sizeof b->msg, "sinew_sfun: %s at t = %g: %s (reported once)",
                         what, ssGetT(S), sinew_last_error(b->instance));
            ssWarning(S, b->msg);
        }
        return 0;
    }
    sfun_fail(S, "%s at t = %g: %s", what, ssGetT(S), sinew_last_error(b->instance));
    return -1;
}

static void mdlOutputs(SimStruct *S, int_T tid) {
    sfun_block *b = (sfun_block *)ssGetPWork(S)[0];
    real_T *x = ssGetContStates(S);
    real_T *y = ssGetOutputPortRealSignal(S, 0);
    double t = ssGetT(S);
    sinew_status status;
    (void)tid;
    if (b == NULL || b->instance == NULL) {
        sfun_fail(S, "mdlOutputs before a successful mdlStart");
        return;
    }
    sfun_gather_inputs(S, b, t);
    if (ssIsMajorTimeStep(S) && b->num_constraints > 0) {
        int i, moved = 0;
        memcpy(b->xproj, x, (size_t)b->nx * sizeof(double));
        status = sinew_project_ex(b->instance, t, b->xproj, SFUN_POSITION_TRIGGER,
                                  SFUN_VELOCITY_TRIGGER);
        if (sfun_check(S, b, status, "constraint projection") != 0) return;
        for (i = 0; i < b->nx; ++i)
            if (b->xproj[i] != x[i]) moved = 1;
        if (moved) { /* on from the trigger's projection to the target tolerances */
            status = sinew_project_ex(b->instance, t, b->xproj, SFUN_POSITION_TOLERANCE,
                                      SFUN_VELOCITY_TOLERANCE);
            if (sfun_check(S, b, status, "constraint projection") != 0) return;
            memcpy(x, b->xproj, (size_t)b->nx * sizeof(double));
            ssSetSolverNeedsReset(S);
        }
    }
    status = sinew_outputs(b->instance, t, x, b->u, y);
    if (status == SINEW_DISCARD && ssIsMajorTimeStep(S)) {
        sfun_fail(S, "outputs at an accepted step t = %g: %s", t, sinew_last_error(b->instance));
        return;
    }
    (void)sfun_check(S, b, status, "outputs");
}

#define MDL_DERIVATIVES
#if defined(MDL_DERIVATIVES)
static void mdlDerivatives(SimStruct *S) {
    sfun_block *b = (sfun_block *)ssGetPWork(S)[0];
    real_T *x = ssGetContStates(S);
    real_T *dx = ssGetdX(S);
    double t = ssGetT(S);
    sinew_status status;
    if (b == NULL || b->instance == NULL) {
        sfun_fail(S, "mdlDerivatives before a successful mdlStart");
        return;
    }
    sfun_gather_inputs(S, b, t);
    status = sinew_derivatives(b->instance, t, x, b->u, dx);
    if (status == SINEW_DISCARD) {
        int i;
        for (i = 0; i < b->nx; ++i) dx[i] = NAN; /* the host rejects this stage */
        return;
    }
    (void)sfun_check(S, b, status, "derivatives");
}
#endif

static void mdlTerminate(SimStruct *S) {
    sfun_forget_sized_model(S); /* when mdlStart did not take it */
    if (ssGetPWork(S) != NULL) {
        sfun_free_block((sfun_block *)ssGetPWork(S)[0]);
        ssGetPWork(S)[0] = NULL;
    }
}

/* For hosts other than Simulink (the stub host reads the block's input and output names with
   it, rather than loading the model a second time): the model the block has loaded, from a
   successful mdlInitializeSizes until mdlTerminate, or NULL. Simulink never calls it. */
#if defined(__GNUC__)
#define SFUN_HOST_EXPORT __attribute__((visibility("default")))
#else
#define SFUN_HOST_EXPORT
#endif
SFUN_HOST_EXPORT const sinew_model *sinew_sfun_model(SimStruct *S);
SFUN_HOST_EXPORT const sinew_model *sinew_sfun_model(SimStruct *S) {
    const sfun_block *b = ssGetPWork(S) != NULL ? (const sfun_block *)ssGetPWork(S)[0] : NULL;
    if (b != NULL && b->model != NULL) return b->model;
    return sfun_sized_model(S);
}

#ifdef MATLAB_MEX_FILE
#include "simulink.c"
#else
#include "cg_sfun.h"
#endif
