/* What the C hosts (the S-function, the MEX function and the Xcos block) add to the controls
 * policy of docs/controls.md, which the C ABI implements (sinew_controls_load, _map): the
 * host's own options and the clamp report. Header-only (static functions), so each host's
 * build compiles it in without another source file.
 *
 * - "controls=strict" among the host's model options makes inputs without a control an error
 *   (sinew_host_take_controls_option); "equilibrate=on" likewise.
 * - Excitations outside [0, 1] are clamped by the library; the host warns once, naming the
 *   inputs that were out of range at the first clamped call. */
#ifndef SINEW_HOST_CONTROLS_H
#define SINEW_HOST_CONTROLS_H

#include <stdio.h>
#include <string.h>

#include "sinew/sinew.h"

/* Appends ", name" (or "name" first) to the list in buf; "..." once it is full. */
static inline void sinew_host_append_name(char *buf, size_t n, const char *name) {
    size_t used = strlen(buf);
    if (used + 4 >= n) return;
    if (used + strlen(name) + 6 >= n) {
        if (strcmp(buf + (used >= 3 ? used - 3 : 0), "...") != 0) strcat(buf, "...");
        return;
    }
    if (used > 0) strcat(buf, ", ");
    strcat(buf, name);
}

/* 1 if input i is a muscle's excitation (the library clamps those to [0, 1]; other
 * actuators' controls are unbounded): the model then has an output "<input>.excitation". */
static inline int sinew_host_is_excitation(const sinew_model *m, int i) {
    const char *input = sinew_input_name(m, i);
    size_t len = input ? strlen(input) : 0;
    int k, count = sinew_num_available_outputs(m);
    for (k = 0; k < count; ++k) {
        const char *out = sinew_available_output_name(m, k);
        if (out != NULL && strncmp(out, input, len) == 0 && strcmp(out + len, ".excitation") == 0)
            return 1;
    }
    return 0;
}

/* Writes the names of the excitations in u outside [0, 1] into buf; returns their count. */
static inline int sinew_host_clamped_names(const sinew_model *m, const double *u, char *buf,
                                           size_t n) {
    int i, count = 0, nu = sinew_num_inputs(m);
    if (n > 0) buf[0] = '\0';
    for (i = 0; u != NULL && i < nu; ++i)
        if ((u[i] < 0.0 || u[i] > 1.0) && sinew_host_is_excitation(m, i)) {
            ++count;
            if (n > 0) sinew_host_append_name(buf, n, sinew_input_name(m, i));
        }
    return count;
}

/* Removes a host's own option "KEY=YES" or "KEY=NO" from a model options string
 * "key=value;...", which then goes to sinew_model_load_ex. Returns 1 for YES, 0 for NO or
 * absent, -1 for another value of KEY= (left in place, so the caller can name it). */
static inline int sinew_host_take_option(char *options, const char *key, const char *yes,
                                         const char *no) {
    const size_t key_len = strlen(key);
    char *p = options;
    while (p != NULL && *p != '\0') {
        char *end = strchr(p, ';');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char *q = p;
        while (*q == ' ') ++q;
        if (strncmp(q, key, key_len) == 0 && q[key_len] == '=') {
            int value;
            const char *v = q + key_len + 1;
            size_t value_len = len - (size_t)(v - p);
            if (value_len == strlen(yes) && strncmp(v, yes, value_len) == 0)
                value = 1;
            else if (value_len == strlen(no) && strncmp(v, no, value_len) == 0)
                value = 0;
            else
                return -1;
            memmove(p, end ? end + 1 : p + len, strlen(end ? end + 1 : p + len) + 1);
            len = strlen(options);
            if (len > 0 && options[len - 1] == ';') options[len - 1] = '\0';
            return value;
        }
        p = end ? end + 1 : NULL;
    }
    return 0;
}

/* "controls=strict" (1) or "controls=lenient" (0, the default), removed from the options. */
static inline int sinew_host_take_controls_option(char *options) {
    return sinew_host_take_option(options, "controls", "strict", "lenient");
}

/* "equilibrate=on" (1) or "equilibrate=off" (0, the default), removed from the options: the
 * muscles' fibers at equilibrium at the start, as `sinew forward --equilibrate on`. */
static inline int sinew_host_take_equilibrate_option(char *options) {
    return sinew_host_take_option(options, "equilibrate", "on", "off");
}

#endif /* SINEW_HOST_CONTROLS_H */
