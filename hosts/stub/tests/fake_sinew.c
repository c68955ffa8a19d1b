/* A stand-in for libsinew, for the stub host's own tests: implements include/sinew/sinew.h for
 * one built-in test ODE, a driven damped oscillator, so the S-function and the stub host can be
 * exercised without the real library.
 *
 * "Model file": a text file of "key value" lines (all optional):
 *   k 4            stiffness      c 0.5   damping      g 1   input gain
 *   q0 1           initial q      u0 0    initial speed
 *   discard_above 10   |q| above this makes derivatives/outputs answer DISCARD
 * States: q, q_u. Input: tau. xdot = (q_u, -k q - c q_u + g tau).
 * Outputs (option outputs=...): "states" (default: q, q_u), "q", "q_u", "tau_force" (= g tau,
 * direct feedthrough), comma separated. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef SINEW_BUILDING_LIBRARY
#define SINEW_BUILDING_LIBRARY
#endif
#include "sinew/sinew.h"

#define FAKE_MAX_OUTPUTS 8

struct sinew_model {
    double k, c, g, q0, u0, discard_above;
    int num_outputs;
    int outputs[FAKE_MAX_OUTPUTS]; /* 0 = q, 1 = q_u, 2 = tau_force */
};

struct sinew_instance {
    const sinew_model *model;
    char error[512];
    long derivative_calls;
};

static const char *const fake_output_names[3] = {"q", "q_u", "tau_force"};

const char *sinew_version(void) {
    return "0.0.0-fake";
}

const char *sinew_status_name(sinew_status s) {
    switch (s) {
        case SINEW_OK:
            return "OK";
        case SINEW_WARNING:
            return "WARNING";
        case SINEW_DISCARD:
            return "DISCARD";
        case SINEW_ERROR:
            return "ERROR";
        case SINEW_FATAL:
            return "FATAL";
    }
    return "UNKNOWN";
}

static int add_output(sinew_model *m, const char *name, char *err, size_t n) {
    int i;
    if (strcmp(name, "states") == 0) {
        return add_output(m, "q", err, n) || add_output(m, "q_u", err, n);
    }
    for (i = 0; i < 3; ++i) {
        if (strcmp(name, fake_output_names[i]) == 0) {
            if (m->num_outputs >= FAKE_MAX_OUTPUTS) return 1;
            m->outputs[m->num_outputs++] = i;
            return 0;
        }
    }
    if (err && n)
        snprintf(err, n, "outputs: unknown output '%s' (fake model has q, q_u, tau_force)", name);
    return 1;
}

sinew_status sinew_model_load_ex(const char *path, const char *options, sinew_model **out,
                                 char *err, size_t n) {
    FILE *f;
    char key[64];
    double value;
    sinew_model *m;
    const char *sel = "states";
    char buf[512];
    *out = NULL;
    if (err && n) err[0] = '\0';
    f = fopen(path, "r");
    if (f == NULL) {
        if (err && n) snprintf(err, n, "%s: cannot open model file", path);
        return SINEW_ERROR;
    }
    m = (sinew_model *)calloc(1, sizeof(sinew_model));
    if (m == NULL) {
        fclose(f);
        return SINEW_FATAL;
    }
    m->k = 4;
    m->c = 0.5;
    m->g = 1;
    m->q0 = 1;
    m->u0 = 0;
    m->discard_above = HUGE_VAL;
    while (fscanf(f, "%63s %lf", key, &value) == 2) {
        if (strcmp(key, "k") == 0)
            m->k = value;
        else if (strcmp(key, "c") == 0)
            m->c = value;
        else if (strcmp(key, "g") == 0)
            m->g = value;
        else if (strcmp(key, "q0") == 0)
            m->q0 = value;
        else if (strcmp(key, "u0") == 0)
            m->u0 = value;
        else if (strcmp(key, "discard_above") == 0)
            m->discard_above = value;
        else {
            if (err && n) snprintf(err, n, "%s: unknown key '%s'", path, key);
            fclose(f);
            free(m);
            return SINEW_ERROR;
        }
    }
    fclose(f);
    if (options != NULL) {
        const char *o = strstr(options, "outputs=");
        if (o != NULL) {
            size_t len;
            o += 8;
            len = strcspn(o, ";");
            if (len >= sizeof buf) len = sizeof buf - 1;
            memcpy(buf, o, len);
            buf[len] = '\0';
            sel = buf;
        }
    }
    {
        char list[512];
        char *tok, *save = NULL;
        snprintf(list, sizeof list, "%s", sel);
        for (tok = strtok_r(list, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            if (add_output(m, tok, err, n)) {
                free(m);
                return SINEW_ERROR;
            }
        }
    }
    *out = m;
    return SINEW_OK;
}

sinew_status sinew_model_load(const char *path, sinew_model **out, char *err, size_t n) {
    return sinew_model_load_ex(path, NULL, out, err, n);
}

void sinew_model_free(sinew_model *m) {
    free(m);
}
int sinew_num_states(const sinew_model *m) {
    return m ? 2 : -1;
}
int sinew_num_inputs(const sinew_model *m) {
    return m ? 1 : -1;
}
int sinew_num_outputs(const sinew_model *m) {
    return m ? m->num_outputs : -1;
}
const char *sinew_state_name(const sinew_model *m, int i) {
    return (m && i >= 0 && i < 2) ? fake_output_names[i] : NULL;
}
const char *sinew_input_name(const sinew_model *m, int i) {
    return (m && i == 0) ? "tau" : NULL;
}
const char *sinew_output_name(const sinew_model *m, int i) {
    return (m && i >= 0 && i < m->num_outputs) ? fake_output_names[m->outputs[i]] : NULL;
}
int sinew_state_index(const sinew_model *m, const char *name) {
    if (!m || !name) return -1;
    if (strcmp(name, "q") == 0) return 0;
    if (strcmp(name, "q_u") == 0) return 1;
    return -1;
}
int sinew_input_index(const sinew_model *m, const char *name) {
    return (m && name && strcmp(name, "tau") == 0) ? 0 : -1;
}
int sinew_output_index(const sinew_model *m, const char *name) {
    int i;
    if (!m || !name) return -1;
    for (i = 0; i < m->num_outputs; ++i)
        if (strcmp(fake_output_names[m->outputs[i]], name) == 0) return i;
    return -1;
}
int sinew_output_feedthrough(const sinew_model *m) {
    int i;
    if (!m) return -1;
    for (i = 0; i < m->num_outputs; ++i)
        if (m->outputs[i] == 2) return 1;
    return 0;
}
int sinew_num_available_outputs(const sinew_model *m) {
    return m ? 3 : -1;
}
const char *sinew_available_output_name(const sinew_model *m, int i) {
    return (m && i >= 0 && i < 3) ? fake_output_names[i] : NULL;
}
int sinew_num_constraints(const sinew_model *m) {
    return m ? 0 : -1;
}

sinew_status sinew_instance_new(const sinew_model *m, sinew_instance **out) {
    sinew_instance *s = (sinew_instance *)calloc(1, sizeof(sinew_instance));
    *out = NULL;
    if (s == NULL) return SINEW_FATAL;
    s->model = m;
    *out = s;
    return SINEW_OK;
}
void sinew_instance_free(sinew_instance *s) {
    free(s);
}
const char *sinew_last_error(const sinew_instance *s) {
    return s ? s->error : "null instance";
}

sinew_status sinew_initial_states(sinew_instance *s, double t0, double *x0) {
    (void)t0;
    x0[0] = s->model->q0;
    x0[1] = s->model->u0;
    return SINEW_OK;
}

sinew_status sinew_equilibrate(sinew_instance *s, double t, double *x, const double *u) {
    (void)s;
    (void)t;
    (void)x;
    (void)u;
    return SINEW_OK;
}

static sinew_status check(sinew_instance *s, double t, const double *x, const double *u) {
    if (!isfinite(x[0]) || !isfinite(x[1]) || !isfinite(u[0])) {
        snprintf(s->error, sizeof s->error, "t = %g: NaN or Inf in x or u", t);
        return SINEW_ERROR;
    }
    if (fabs(x[0]) > s->model->discard_above) {
        snprintf(s->error, sizeof s->error, "t = %g: |q| = %g above %g", t, fabs(x[0]),
                 s->model->discard_above);
        return SINEW_DISCARD;
    }
    return SINEW_OK;
}

sinew_status sinew_derivatives(sinew_instance *s, double t, const double *x, const double *u,
                               double *xdot) {
    const sinew_model *m = s->model;
    sinew_status st = check(s, t, x, u);
    s->derivative_calls++;
    if (st != SINEW_OK) return st;
    xdot[0] = x[1];
    xdot[1] = -m->k * x[0] - m->c * x[1] + m->g * u[0];
    return SINEW_OK;
}

sinew_status sinew_outputs(sinew_instance *s, double t, const double *x, const double *u,
                           double *y) {
    int i;
    sinew_status st = check(s, t, x, u);
    if (st != SINEW_OK) return st;
    for (i = 0; i < s->model->num_outputs; ++i) {
        int which = s->model->outputs[i];
        y[i] = which == 0 ? x[0] : which == 1 ? x[1] : s->model->g * u[0];
    }
    return SINEW_OK;
}

sinew_status sinew_project(sinew_instance *s, double t, double *x, double tolerance) {
    (void)s;
    (void)t;
    (void)x;
    (void)tolerance;
    return SINEW_OK;
}

sinew_status sinew_project_ex(sinew_instance *s, double t, double *x, double position_tolerance,
                              double velocity_tolerance) {
    (void)velocity_tolerance;
    return sinew_project(s, t, x, position_tolerance);
}

long sinew_num_derivative_calls(const sinew_instance *s) {
    return s ? s->derivative_calls : -1;
}
