/* sinew_scicos: an OpenSim model (.osim) as a Scilab/Xcos block, through Sinew's C ABI
 * (include/sinew/sinew.h). The model's states are the block's continuous states, so the
 * diagram's solver (LSodar, CVODE, Dormand-Prince, ...) integrates them.
 *
 * The computational function sinew_scicos has the scicos_block4 interface (type 4):
 *   flag 4 (Initialization)  load the model, create an instance, read the controls file;
 *                            check the block's sizes against the model
 *   flag 0 (DerivativeState) xd = f(t, x, u)
 *   flag 1 (OutputUpdate)    y = g(t, x, u)
 *   flag 5 (Ending)          free everything
 * The block's initial continuous state (model.state) is set by the interface function from
 * sinew_scicos_initial_states, so Xcos shows and may edit it.
 *
 * Parameters arrive in ipar as three strings, each as its length followed by its character
 * codes: model_file, controls_file ('' : excitations from input port 1, one per model input,
 * in the model's input order; else a ControlSet .xml or a .sto/.mot table and no input port),
 * load options ('key=value;...' as sinew_model_load_ex takes them, e.g. 'outputs=coordinates',
 * and the block's own 'controls=strict').
 * The interface function sfunction/sinew_block.sci builds ipar and the sizes.
 *
 * Controls follow the policy of every host (docs/controls.md; read and matched by the C ABI's
 * sinew_controls_*, reported as in sinew_host_controls.h): inputs without a control get 0 with
 * one warning naming them (an error with controls=strict); excitations outside [0, 1] are
 * clamped with one warning naming the inputs.
 *
 * Errors end the simulation with Coserror and the library's message. A state the library
 * cannot evaluate (DISCARD) fills the derivatives with NaN: the solvers then reject the step.
 * Models with position constraints are not projected here (Xcos gives a block no hook to
 * change its continuous state at a major step); their constraints drift with the solver's
 * tolerance.
 *
 * Two plain C functions, for Scilab's call() from the interface function (no gateway):
 *   sinew_scicos_query(path, options, info, message)    info = [status nx nu ny nc feedthrough]
 *   sinew_scicos_initial_states(path, options, x0)
 *
 * Build: sfunction/make_sinew_scicos.sh (gcc against Scilab's scicos_block4.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scicos.h"
#include "scicos_block4.h"
#include "sciprint.h"
#include "sinew/sinew.h"
#include "sinew_host_controls.h"

#define SCS_TEXT_MAX 4096
#define SCS_MSG_MAX 4096
#define SCS_QUERY_MSG 1024 /* the message buffer sinew_scicos_query fills (call() "c" out) */

typedef struct scs_work {
    sinew_model *model;
    sinew_instance *instance;
    int nx, nu, ny;
    double *u; /* nu excitations, from the port or the controls */
    sinew_controls *controls;
    int *control_of_input; /* nu: control index per input, -1 = none (excitation 0) */
    int use_controls;
    int warned;
} scs_work;

/* Coserror copies the text; format it here first. */
static void scs_fail(const char *fmt, ...) {
    char msg[SCS_MSG_MAX];
    va_list args;
    va_start(args, fmt);
    vsnprintf(msg, sizeof msg, fmt, args);
    va_end(args);
    Coserror("%s", msg);
}

/* Reads string k (0-based) of ipar into buf; 0 on success. */
static int scs_ipar_text(const scicos_block *block, int k, char *buf, size_t n) {
    int pos = 0, i, len;
    for (i = 0;; ++i) {
        if (pos >= block->nipar) return -1;
        len = block->ipar[pos];
        if (len < 0 || pos + 1 + len > block->nipar) return -1;
        if (i == k) break;
        pos += 1 + len;
    }
    if ((size_t)len >= n) return -1;
    for (i = 0; i < len; ++i) buf[i] = (char)block->ipar[pos + 1 + i];
    buf[len] = '\0';
    return 0;
}

static void scs_free(scs_work *w) {
    if (w == NULL) return;
    if (w->instance != NULL) sinew_instance_free(w->instance);
    if (w->model != NULL) sinew_model_free(w->model);
    sinew_controls_free(w->controls);
    free(w->control_of_input);
    free(w->u);
    free(w);
}

/* Loads a model with the block's options, less its own controls=strict|lenient (*strict, when
 * not null, tells which). err receives the message on failure. */
static sinew_status scs_load(const char *path, const char *options, sinew_model **m, int *strict,
                             char *err, size_t n) {
    char own[SCS_TEXT_MAX];
    int controls;
    snprintf(own, sizeof own, "%s", options ? options : "");
    controls = sinew_host_take_controls_option(own);
    if (controls < 0) {
        if (err != NULL && n > 0)
            snprintf(err, n, "sinew block: options '%s': controls= takes strict or lenient",
                     options);
        *m = NULL;
        return SINEW_ERROR;
    }
    if (strict != NULL) *strict = controls;
    return sinew_model_load_ex(path, own[0] ? own : NULL, m, err, n);
}

/* Reads the controls file and matches it to the model's inputs; 0, or -1 with the error
   raised. */
static int scs_map_controls(scs_work *w, const char *controls, int strict) {
    char err[SCS_MSG_MAX];
    sinew_status status;
    if (sinew_controls_load(controls, w->model, &w->controls, err, sizeof err) != SINEW_OK) {
        scs_fail("sinew block: controls_file: %s", err);
        return -1;
    }
    status =
        sinew_controls_map(w->controls, w->model, strict, w->control_of_input, err, sizeof err);
    if (status == SINEW_ERROR) {
        scs_fail("sinew block: controls_file '%s': %s (options controls=strict)", controls, err);
        return -1;
    }
    if (status == SINEW_WARNING)
        sciprint(
            "sinew block: warning: controls_file '%s': %s; they get 0 (options "
            "'controls=strict' makes this an error)\n",
            controls, err);
    return 0;
}

static scs_work *scs_start(scicos_block *block) {
    char path[SCS_TEXT_MAX], controls[SCS_TEXT_MAX], options[SCS_TEXT_MAX], err[SCS_MSG_MAX];
    scs_work *w;
    sinew_status status;
    int strict = 0;
    if (scs_ipar_text(block, 0, path, sizeof path) != 0 ||
        scs_ipar_text(block, 1, controls, sizeof controls) != 0 ||
        scs_ipar_text(block, 2, options, sizeof options) != 0) {
        scs_fail(
            "sinew block: its integer parameters do not hold model_file, controls_file and "
            "options; rebuild the block with its interface function sinew_block");
        return NULL;
    }
    w = (scs_work *)calloc(1, sizeof *w);
    if (w == NULL) {
        scs_fail("sinew block: out of memory");
        return NULL;
    }
    err[0] = '\0';
    status = scs_load(path, options, &w->model, &strict, err, sizeof err);
    if (status >= SINEW_ERROR || w->model == NULL) {
        scs_fail("%s", err[0] ? err : "sinew_model_load_ex failed without a message");
        scs_free(w);
        return NULL;
    }
    w->nx = sinew_num_states(w->model);
    w->nu = sinew_num_inputs(w->model);
    w->ny = sinew_num_outputs(w->model);
    w->use_controls = controls[0] != '\0';
    if (block->nx != w->nx || block->nout != 1 || block->outsz[0] != w->ny) {
        scs_fail(
            "sinew block: '%s' has %d states and %d outputs, but the block has %d states "
            "and an output of %d; set the block's parameters again (sinew_block)",
            path, w->nx, w->ny, block->nx, block->nout > 0 ? block->outsz[0] : 0);
        scs_free(w);
        return NULL;
    }
    if (!w->use_controls && w->nu > 0 && (block->nin != 1 || block->insz[0] != w->nu)) {
        scs_fail("sinew block: input port 1 (excitations) has width %d, but '%s' has %d inputs",
                 block->nin > 0 ? block->insz[0] : 0, path, w->nu);
        scs_free(w);
        return NULL;
    }
    status = sinew_instance_new(w->model, &w->instance);
    if (status >= SINEW_ERROR || w->instance == NULL) {
        scs_fail("sinew block: '%s': could not create an instance (%s)", path,
                 sinew_status_name(status));
        scs_free(w);
        return NULL;
    }
    w->u = (double *)calloc((size_t)(w->nu > 0 ? w->nu : 1), sizeof(double));
    w->control_of_input = (int *)malloc(sizeof(int) * (size_t)(w->nu > 0 ? w->nu : 1));
    if (w->u == NULL || w->control_of_input == NULL) {
        scs_fail("sinew block: out of memory");
        scs_free(w);
        return NULL;
    }
    if (w->use_controls) {
        if (scs_map_controls(w, controls, strict) != 0) {
            scs_free(w);
            return NULL;
        }
    }
    /* The library wants initial_states once per instance before evaluations; the block's
     * state itself comes from model.state. */
    {
        double *x0 = (double *)malloc(sizeof(double) * (size_t)(w->nx > 0 ? w->nx : 1));
        if (x0 == NULL) {
            scs_fail("sinew block: out of memory");
            scs_free(w);
            return NULL;
        }
        status = sinew_initial_states(w->instance, get_scicos_time(), x0);
        free(x0);
        if (status >= SINEW_ERROR) {
            scs_fail("sinew block: %s", sinew_last_error(w->instance));
            scs_free(w);
            return NULL;
        }
    }
    return w;
}

/* The excitations at time t: from the controls, or a copy of input port 1. */
static const double *scs_inputs(scicos_block *block, scs_work *w, double t) {
    int i;
    if (w->nu == 0) return NULL;
    if (w->use_controls) {
        for (i = 0; i < w->nu; ++i)
            w->u[i] = w->control_of_input[i] >= 0
                          ? sinew_controls_value(w->controls, w->control_of_input[i], t)
                          : 0.0;
    } else {
        const double *in = (const double *)block->inptr[0];
        for (i = 0; i < w->nu; ++i) w->u[i] = in[i];
    }
    return w->u;
}

/* 0 to go on, -1 when the simulation must stop (error raised). */
static int scs_status(scs_work *w, sinew_status status, double *out, int n) {
    int i;
    if (status == SINEW_OK) return 0;
    if (status == SINEW_WARNING) {
        if (!w->warned) {
            char names[1024];
            w->warned = 1;
            if (sinew_host_clamped_names(w->model, w->u, names, sizeof names) > 0)
                sciprint("sinew block: warning: %s: %s (reported once)\n",
                         sinew_last_error(w->instance), names);
            else
                sciprint("sinew block: warning: %s (reported once)\n",
                         sinew_last_error(w->instance));
        }
        return 0;
    }
    if (status == SINEW_DISCARD) {
        for (i = 0; i < n; ++i) out[i] = NAN;
        return 0;
    }
    scs_fail("sinew block: %s: %s", sinew_status_name(status), sinew_last_error(w->instance));
    return -1;
}

void sinew_scicos(scicos_block *block, scicos_flag flag) {
    scs_work *w = (scs_work *)*block->work;
    double t = get_scicos_time();
    switch (flag) {
        case Initialization:
            if (w != NULL) scs_free(w);
            *block->work = scs_start(block);
            break;
        case DerivativeState:
            if (w == NULL) return;
            scs_status(
                w, sinew_derivatives(w->instance, t, block->x, scs_inputs(block, w, t), block->xd),
                block->xd, w->nx);
            break;
        case OutputUpdate:
            if (w == NULL) return;
            scs_status(w,
                       sinew_outputs(w->instance, t, block->x, scs_inputs(block, w, t),
                                     (double *)block->outptr[0]),
                       (double *)block->outptr[0], w->ny);
            break;
        case Ending:
            scs_free(w);
            *block->work = NULL;
            break;
        default:
            break;
    }
}

/* ---- for the interface function, through call() ----------------------------------------- */

static void scs_message(char *message, const char *text) {
    size_t n = strlen(text), i;
    if (n > SCS_QUERY_MSG - 1) n = SCS_QUERY_MSG - 1;
    for (i = 0; i < SCS_QUERY_MSG; ++i) message[i] = i < n ? text[i] : ' ';
    message[SCS_QUERY_MSG - 1] = '\0';
}

/* info: [status nx nu ny nc feedthrough], status 0 ok, else message holds the ABI's text
 * (SCS_QUERY_MSG characters, blank padded). An empty options string means none. */
void sinew_scicos_query(const char *path, const char *options, double *info, char *message) {
    char err[SCS_MSG_MAX];
    sinew_model *m = NULL;
    sinew_status status;
    int i;
    for (i = 0; i < 6; ++i) info[i] = 0.0;
    err[0] = '\0';
    status = scs_load(path, options, &m, NULL, err, sizeof err);
    if (status >= SINEW_ERROR || m == NULL) {
        info[0] = 1.0;
        scs_message(message, err[0] ? err : "sinew_model_load_ex failed without a message");
        if (m != NULL) sinew_model_free(m);
        return;
    }
    info[1] = sinew_num_states(m);
    info[2] = sinew_num_inputs(m);
    info[3] = sinew_num_outputs(m);
    info[4] = sinew_num_constraints(m);
    info[5] = sinew_output_feedthrough(m);
    scs_message(message, "");
    sinew_model_free(m);
}

/* The model's default initial states into x0 (sized by sinew_scicos_query); on failure x0 is
 * left as it was. */
void sinew_scicos_initial_states(const char *path, const char *options, double *x0) {
    sinew_model *m = NULL;
    sinew_instance *s = NULL;
    if (scs_load(path, options, &m, NULL, NULL, 0) < SINEW_ERROR && m != NULL &&
        sinew_instance_new(m, &s) < SINEW_ERROR && s != NULL)
        sinew_initial_states(s, 0.0, x0);
    sinew_instance_free(s);
    sinew_model_free(m);
}
