/* Small C readers for the files the S-function's dialog names: a ControlSet XML (controls_file)
 * and OpenSim storage tables (.sto/.mot, for controls_file and initial_states_file). Plain C99,
 * no MATLAB or Simulink header, so the same file builds with mex and in the stub host.
 *
 * Every file becomes a set of named curves of (t, value) nodes, evaluated by linear
 * interpolation (or steps). Readers allocate; evaluation does not. */
#ifndef SINEW_SFUN_IO_H
#define SINEW_SFUN_IO_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sinew_curve {
    char *name;      /* as written in the file, e.g. "TRIlong.excitation" or a column label */
    int n;           /* number of nodes, >= 1 */
    double *t;       /* n increasing times */
    double *v;       /* n values */
    int use_steps;   /* 1: piecewise constant (ControlLinear use_steps) */
    int extrapolate; /* 1: linear extrapolation outside [t0, tn]; 0: hold the end values */
} sinew_curve;

typedef struct sinew_curve_set {
    int n;
    sinew_curve *curves;
    int in_degrees; /* a storage file whose header says inDegrees=yes */
} sinew_curve_set;

/* Reads a storage file (.sto/.mot): header up to "endheader" (version-0 files without it are
 * accepted when the first line is the label line), a label line starting with "time", then
 * rows. Each non-time column becomes one curve (linear, ends held). Returns 0, or -1 with a
 * message "file:line: ..." in err. */
int sinew_read_storage(const char *path, sinew_curve_set *out, char *err, size_t err_size);

/* Reads controls: a ControlSet XML (ControlLinear with x_nodes of ControlLinearNode t/value,
 * use_steps, extrapolate; ControlConstant with value), or a storage table when the file name
 * ends in .sto or .mot. Returns 0, or -1 with a message in err. */
int sinew_read_controls(const char *path, sinew_curve_set *out, char *err, size_t err_size);

/* Frees what a reader allocated; the set is left empty. */
void sinew_curve_set_free(sinew_curve_set *set);

/* The curve's value at time t. */
double sinew_curve_value(const sinew_curve *curve, double t);

/* The same, starting the search for t's node interval at *segment (a previous call's, or 0),
 * which is updated: calls at nearby times (a solver's stages) skip the bisection. */
double sinew_curve_value_near(const sinew_curve *curve, double t, int *segment);

/* The actuator name a control refers to: drops a trailing ".excitation" and any leading path
 * ("/forceset/BIClong" -> "BIClong"). Writes into buf (always terminated). */
void sinew_control_target_name(const char *control_name, char *buf, size_t buf_size);

#ifdef __cplusplus
}
#endif

#endif /* SINEW_SFUN_IO_H */
