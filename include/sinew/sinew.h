/* Sinew: an OpenSim musculoskeletal model as a continuous system xdot = f(t, x, u), y = g(t, x, u),
 * behind a flat C ABI, for hosts that integrate the states with their own solvers
 * (Simulink S-functions, MEX, Scilab, Python ctypes, FMI).
 *
 * Conventions:
 * - Every call that can fail returns a sinew_status; no C++ exception crosses this header.
 * - A sinew_model is immutable once loaded: share it across threads. A sinew_instance is one
 *   simulation's mutable data: use it from one thread at a time. There is no global state.
 * - Errors of a load go into the caller's buffer; errors of an instance call are kept on the
 *   instance and read with sinew_last_error.
 * - Pointers are non-null unless stated "nullable". Vectors have the sizes given by the counts.
 * - Handles are checked against the library's set of live handles before use: a call on a freed
 *   (or never returned) instance returns SINEW_FATAL, on such a model -1, null or SINEW_ERROR as
 *   for a null model, and freeing twice does nothing. (A freed address that a later load or
 *   sinew_instance_new happens to reuse is that new object's handle.)
 * - SINEW_FATAL is latched: once an instance call returns it, every later call on that instance
 *   returns SINEW_FATAL and sinew_last_error keeps the first fatal message; free it.
 * - sinew_derivatives and sinew_outputs allocate nothing of Sinew's own after the instance's
 *   first call; Simbody 3.7's realize allocates small temporaries of its own in them (two
 *   vectors per evaluation, more with constraints; tests/test_hot_path.cpp counts both).
 */
#ifndef SINEW_SINEW_H
#define SINEW_SINEW_H

#include <stddef.h>

#if defined(SINEW_BUILDING_LIBRARY)
#define SINEW_API __attribute__((visibility("default")))
#else
#define SINEW_API
#endif

/* The version of this header; CMakeLists.txt checks it against the project's version. */
#define SINEW_VERSION_MAJOR 0
#define SINEW_VERSION_MINOR 1
#define SINEW_VERSION_PATCH 0

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sinew_model sinew_model;       /* immutable; share across threads */
typedef struct sinew_instance sinew_instance; /* one simulation; one thread at a time */

typedef enum {
    SINEW_OK = 0,      /* done */
    SINEW_WARNING = 1, /* done, but something was adjusted (e.g. an input clamped); see message */
    SINEW_DISCARD =
        2,           /* this x cannot be evaluated: retry with a smaller step; outputs untouched */
    SINEW_ERROR = 3, /* the call failed; the instance can still be used */
    SINEW_FATAL = 4  /* the instance is unusable (or not live): free it; latched */
} sinew_status;

/* Version of the library, e.g. "0.1.0". Never null. */
SINEW_API const char *sinew_version(void);

/* 1 if the loaded library serves a host built against version major.minor of this header (the
 * same major version, and a minor version no newer than the library's), else 0. A host checks
 * with sinew_check_version(SINEW_VERSION_MAJOR, SINEW_VERSION_MINOR). */
SINEW_API int sinew_check_version(int major, int minor);

/* Short name of a status ("OK", "WARNING", ...). Never null. */
SINEW_API const char *sinew_status_name(sinew_status status);

/* ---- Models ---------------------------------------------------------------------------- */

/* Loads a model file (.osim) with default options; on failure *out is null and err (nullable,
 * of size n) holds a message naming the file, element and value. On success err holds what
 * the load left out or repaired (ignored probes, dropped controllers), one "WARNING: " line
 * each, or is empty. */
SINEW_API sinew_status sinew_model_load(const char *path, sinew_model **out, char *err, size_t n);

/* Loads a model with options, a string of "key=value" pairs separated by ';' (nullable); an
 * unknown key or value is an ERROR naming it:
 *   muscles=on|off              on: the muscles (default); off: the skeleton only
 *   controllers=on|off|prescribed  the model file's controllers: all (types other than
 *                               PrescribedController are an error), none, or the prescribed ones
 *   thelen=modern|deprecated    Thelen2003Muscle as OpenSim 4 builds it (default) or in OpenSim's
 *                               2.x form (Thelen2003Muscle_Deprecated)
 *   gravity=gx,gy,gz            override the file's gravity (m/s^2)
 *   external_force=BODY[@x,y,z][@ground|@body][@torque]
 *                               three force inputs on BODY (with @torque three torque inputs
 *                               too), applied at the point x,y,z in BODY's frame (default its
 *                               origin), in ground (default) or body axes; inputs after the
 *                               actuators', named "BODY.force_x" ... "BODY.torque_z" (a second
 *                               load on one body "BODY_2.force_x" ...); may be given repeatedly
 *   cylinder_wrap=opensim|geodesic   OpenSim's cylinder wrapping (default) or exact geodesics
 *   ellipsoid_wrap=opensim|geodesic  OpenSim's ellipsoid wrapping (default) or exact geodesics
 *   dynamics=sinew|simbody      unconstrained trees: Sinew's own articulated-body pass (default)
 *                               or Simbody's realize(Acceleration); they agree to rounding
 *   kinematics=sinew|simbody    with dynamics=sinew, trees of pins, sliders and welds: Sinew's
 *                               own kinematics (default) or Simbody's Position/Velocity stages
 *   strict=off|on               on: an element the model file's element type does not define (a
 *                               typo) fails the load; off (default): a warning, see
 *                               sinew_model_num_warnings
 *   set=ELEMENT.PROPERTY=VALUE  replace a property before the build; may be given repeatedly:
 *                               a force's property (BIClong.max_isometric_force=600, a curve's
 *                               as BIClong.ActiveForceLengthCurve.minimum_value), a coordinate's
 *                               default_value, default_speed, range_min, range_max, clamped,
 *                               locked, a body's mass; an unknown element or property, or a
 *                               value that is not a number (true/false for flags), is an ERROR
 *   outputs=LIST                the outputs, comma separated groups and names, in that order:
 *                                 states (default)  every state
 *                                 coordinates       the generalized coordinates q
 *                                 speeds            the generalized speeds u
 *                                 activations       every "<muscle>.activation" state
 *                                 fiber_lengths     every "<muscle>.fiber_length" state
 *                                 muscle_forces     every "<muscle>.tendon_force"
 *                                 excitations       every "<muscle>.excitation" (feedthrough)
 *                                 accelerations     every "<coordinate>.acceleration"
 *                               or any name of sinew_available_output_name: a state;
 *                               "<coordinate>.acceleration"; "<muscle>." followed by excitation,
 *                               tendon_force, fiber_velocity, normalized_fiber_length,
 *                               pennation_angle, tendon_length, active_fiber_force,
 *                               passive_fiber_force, length or lengthening_speed;
 *                               "<actuator>.control"; "<path force>." (PathActuator,
 *                               PathSpring) followed by tension, length or lengthening_speed;
 *                               "<marker>.x", ".y", ".z" (ground frame). */
SINEW_API sinew_status sinew_model_load_ex(const char *path, const char *options, sinew_model **out,
                                           char *err, size_t n);

/* The load's warnings, one line each naming file:line and the element: unknown elements in the
 * model file ("<gravty>" with "did you mean gravity?"), which were ignored, and values repaired
 * as OpenSim repairs them (an inertia violating the triangle inequality), probes ignored and
 * controllers dropped. The load itself returns OK with the same lines in its err buffer, each
 * after "WARNING: "; a host should show these to its user. With the load option strict=on, unknown
 * elements fail the load instead (ERROR, the first one in err).
 * sinew_model_num_warnings: their number, -1 if m is null.
 * sinew_model_warning: warning i, null if i is out of range. */
SINEW_API int sinew_model_num_warnings(const sinew_model *m);
SINEW_API const char *sinew_model_warning(const sinew_model *m, int i);

/* Frees a model (nullable). Instances of it must be freed first. */
SINEW_API void sinew_model_free(sinew_model *m);

/* Number of continuous states, inputs and selected outputs; -1 if m is null. */
SINEW_API int sinew_num_states(const sinew_model *m);
SINEW_API int sinew_num_inputs(const sinew_model *m);
SINEW_API int sinew_num_outputs(const sinew_model *m);

/* Names, as OpenSim writes them ("r_elbow_flex", "r_elbow_flex_u", "BIClong.activation",
 * "BIClong.fiber_length"; inputs "BIClong" for its excitation). Null if i is out of range. */
SINEW_API const char *sinew_state_name(const sinew_model *m, int i);
SINEW_API const char *sinew_input_name(const sinew_model *m, int i);
SINEW_API const char *sinew_output_name(const sinew_model *m, int i);

/* Index of a state, input or output by name (4.x path names are accepted for states); -1 if
 * absent. */
SINEW_API int sinew_state_index(const sinew_model *m, const char *name);
SINEW_API int sinew_input_index(const sinew_model *m, const char *name);
SINEW_API int sinew_output_index(const sinew_model *m, const char *name);

/* 1 if some selected output depends directly on u (then the host must evaluate outputs after
 * inputs), 0 if not, -1 if m is null. */
SINEW_API int sinew_output_feedthrough(const sinew_model *m);

/* Every output the model can give, whether selected or not; null if i is out of range. */
SINEW_API int sinew_num_available_outputs(const sinew_model *m);
SINEW_API const char *sinew_available_output_name(const sinew_model *m, int i);

/* Number of position constraints (0 when sinew_project is a no-op); -1 if m is null. */
SINEW_API int sinew_num_constraints(const sinew_model *m);

/* ---- Instances ------------------------------------------------------------------------- */

/* Creates one simulation of m; *out is null on failure. */
SINEW_API sinew_status sinew_instance_new(const sinew_model *m, sinew_instance **out);

/* Frees an instance (nullable). */
SINEW_API void sinew_instance_free(sinew_instance *s);

/* The message of the instance's last failed or warning call, "" if none. Never null for a
 * non-null s; "null instance" for a null s. */
SINEW_API const char *sinew_last_error(const sinew_instance *s);

/* Writes the model's default initial state at time t0 into x0 (default pose and speeds,
 * muscle default activations and fiber lengths). */
SINEW_API sinew_status sinew_initial_states(sinew_instance *s, double t0, double *x0);

/* Solves the muscles' fiber lengths for equilibrium with the tendons at the given q, u and
 * activations in x, with excitations u (nullable: excitations equal activations); x is updated
 * in place. This is the Forward tool's solve_for_equilibrium_for_auxiliary_states. */
SINEW_API sinew_status sinew_equilibrate(sinew_instance *s, double t, double *x, const double *u);

/* Computes xdot = f(t, x, u). Returns DISCARD, leaving xdot untouched, when x cannot be
 * evaluated (the host should retry with a smaller step); ERROR for NaN/Inf in x or u.
 * Excitations outside [0, 1] are clamped and reported with WARNING. */
SINEW_API sinew_status sinew_derivatives(sinew_instance *s, double t, const double *x,
                                         const double *u, double *xdot);

/* Computes the selected outputs y = g(t, x, u); same statuses as sinew_derivatives. */
SINEW_API sinew_status sinew_outputs(sinew_instance *s, double t, const double *x, const double *u,
                                     double *y);

/* Moves x onto the constraint manifold (positions, then speeds) to the given tolerance; call it
 * at major steps and reset the solver when it changed x. A no-op without constraints. */
SINEW_API sinew_status sinew_project(sinew_instance *s, double t, double *x, double tolerance);

/* As sinew_project, with separate tolerances for the position constraints (m, rad) and the
 * velocity constraints (m/s, rad/s); each must be positive and finite. */
SINEW_API sinew_status sinew_project_ex(sinew_instance *s, double t, double *x,
                                        double position_tolerance, double velocity_tolerance);

/* Number of sinew_derivatives calls made on this instance so far; -1 if s is null. */
SINEW_API long sinew_num_derivative_calls(const sinew_instance *s);

/* ---- Controls and storage files ---------------------------------------------------------
 * The readers every host shares (docs/controls.md). A handle is immutable once loaded: share it
 * across threads. Handles are checked as models are: a call on a freed (or never returned)
 * handle returns -1, null, NaN or SINEW_ERROR as for a null one, and freeing twice does nothing.
 * Load errors name the file, the line (or row) and the value. */

typedef struct sinew_controls sinew_controls; /* the controls of one file */
typedef struct sinew_storage sinew_storage;   /* one .sto/.mot table */

/* Reads a controls file: an OpenSim ControlSet .xml (ControlLinear with x_nodes, use_steps,
 * extrapolate; ControlConstant), or, when the name ends in .sto or .mot, a storage table whose
 * columns after time are one control each (linear between rows, end values held). ERROR when
 * the file gives no control, a ControlLinear has no node, a number is not finite or times
 * decrease. With a model (nullable), also ERROR when no control names an input of it (the
 * wrong file). On failure *out is null and err (nullable, of size n) holds the message. */
SINEW_API sinew_status sinew_controls_load(const char *path, const sinew_model *m,
                                           sinew_controls **out, char *err, size_t n);

/* Frees controls (nullable). */
SINEW_API void sinew_controls_free(sinew_controls *c);

/* Number of controls, -1 if c is null; control i's name as in the file ("BIClong.excitation",
 * a column label), null if i is out of range. */
SINEW_API int sinew_controls_num(const sinew_controls *c);
SINEW_API const char *sinew_controls_name(const sinew_controls *c, int i);

/* Index of the control feeding the input named `input`: the control of that exact name, else
 * the first whose name without a leading path and a trailing ".excitation" is `input`
 * ("BIClong", "BIClong.excitation" and "/forceset/BIClong" feed input BIClong); -1 if none. */
SINEW_API int sinew_controls_find(const sinew_controls *c, const char *input);

/* The input control i feeds when no input has its own name: the name without a leading path and
 * a trailing ".excitation"; null if i is out of range. */
SINEW_API const char *sinew_controls_target(const sinew_controls *c, int i);

/* Control i's value at time t: linear between nodes (steps with use_steps: node k+1's value on
 * (t_k, t_k+1]); outside the nodes the end line continued (extrapolate, without use_steps) or
 * the end value held. NaN if i is out of range. Does not allocate. */
SINEW_API double sinew_controls_value(const sinew_controls *c, int i, double t);

/* Writes every control's value at time t into values (sinew_controls_num entries, in the file's
 * order). Does not allocate. */
SINEW_API sinew_status sinew_controls_eval(const sinew_controls *c, double t, double *values);

/* Matches the controls to m's inputs: control_of_input[i] (sinew_num_inputs entries) is
 * sinew_controls_find of input i, -1 for none (the host feeds 0). OK when every input has a
 * control; otherwise err holds "no control for inputs A, B" and the status is WARNING, or ERROR
 * when strict is nonzero (the host's controls=strict). */
SINEW_API sinew_status sinew_controls_map(const sinew_controls *c, const sinew_model *m, int strict,
                                          int *control_of_input, char *err, size_t n);

/* Control i's nodes: their number (-1 if i is out of range), the times and values (arrays of
 * that many entries), and its use_steps and extrapolate flags (1 or 0; -1 if out of range). A
 * ControlConstant has one node at t = 0. */
SINEW_API int sinew_controls_num_nodes(const sinew_controls *c, int i);
SINEW_API sinew_status sinew_controls_nodes(const sinew_controls *c, int i, double *t, double *v);
SINEW_API int sinew_controls_use_steps(const sinew_controls *c, int i);
SINEW_API int sinew_controls_extrapolate(const sinew_controls *c, int i);

/* Reads an OpenSim storage file (.sto/.mot, version 0 or 1, as OpenSim reads it; a version-0
 * .mot is in degrees). On failure *out is null and err holds the message. */
SINEW_API sinew_status sinew_storage_load(const char *path, sinew_storage **out, char *err,
                                          size_t n);

/* Frees a table (nullable). */
SINEW_API void sinew_storage_free(sinew_storage *s);

/* Rows, and columns counting time (column 0); -1 if s is null. */
SINEW_API int sinew_storage_num_rows(const sinew_storage *s);
SINEW_API int sinew_storage_num_columns(const sinew_storage *s);

/* Column col's label (column 0 is "time"), null if out of range; the index of a label, -1 if
 * absent. */
SINEW_API const char *sinew_storage_column_name(const sinew_storage *s, int col);
SINEW_API int sinew_storage_column_index(const sinew_storage *s, const char *name);

/* Row row's time and its value in column col (NaN if out of range); the whole row
 * (sinew_storage_num_columns values, time first) into values. */
SINEW_API double sinew_storage_time(const sinew_storage *s, int row);
SINEW_API double sinew_storage_value(const sinew_storage *s, int row, int col);
SINEW_API sinew_status sinew_storage_row(const sinew_storage *s, int row, double *values);

/* Column col at time t, linear between rows, end values held (at a repeated time the later row
 * wins); NaN for an empty table or a column out of range. Times must not decrease. */
SINEW_API double sinew_storage_interpolate(const sinew_storage *s, int col, double t);

/* Whether the values of rotational coordinates are in degrees (1) or radians (0); -1 if s is
 * null. The library converts nothing. */
SINEW_API int sinew_storage_in_degrees(const sinew_storage *s);

/* The header: the table's name (null if s is null), version (0 or 1), nRows as declared (-1
 * when the header has none), and its other lines, verbatim (descriptions, SIMM keys). */
SINEW_API const char *sinew_storage_name(const sinew_storage *s);
SINEW_API int sinew_storage_version(const sinew_storage *s);
SINEW_API int sinew_storage_declared_rows(const sinew_storage *s);
SINEW_API int sinew_storage_num_comments(const sinew_storage *s);
SINEW_API const char *sinew_storage_comment(const sinew_storage *s, int i);
/* ---- Linearisation (docs/linearization.md) ---------------------------------------------- */

/* The block linearised at (t, x, u): xdot ~ f0 + A dx + B du, y ~ g0 + C dx + D du, with
 * A = df/dx (nx by nx), B = df/du (nx by nu), C = dg/dx (ny by nx), D = dg/du (ny by nu),
 * row-major, nx, nu, ny = sinew_num_states, sinew_num_inputs, sinew_num_outputs. Each of A, B,
 * C, D is nullable (not computed; C and D null skip the outputs' evaluations); u is nullable
 * for a model without inputs. Exact: the rows of coordinates whose rate is their speed
 * (qdot = u: pins, sliders, custom, universal and planar joints), the rows of outputs that are
 * states. Elsewhere central differences, each column at the steps 1e-3 .. 1e-9 times
 * max(|v|, 1) for the state or input value v, keeping the estimate whose change from the next
 * larger step and whose rounding error are least; an excitation within the step of 0 or 1 is
 * differenced one-sided into [0, 1]. About 14 (nx + nu) evaluations of f (and of g unless C
 * and D are null). Changes the instance's cached evaluation, nothing else.
 * Statuses: OK; WARNING (matrices written) if the operating point's excitations were clamped;
 * DISCARD if the point or a perturbed point cannot be evaluated, ERROR for null x (or null u
 * with inputs), non-finite t, x or u: the message names the state or input perturbed, and the
 * matrices are untouched. */
SINEW_API sinew_status sinew_linearize(sinew_instance *s, double t, const double *x,
                                       const double *u, double *A, double *B, double *C, double *D);

/* Independent coordinates at (t, x) for the reduced linearisation: nz reduced states
 * z_k = x[states[k]] - x0[states[k]], with x - x0 = T z to first order on the constraint
 * manifold (T nx by nz, row-major). The reduced states are the independent coordinates, their
 * speeds, then every muscle state; a coordinate is dependent if it is a pivot column of the
 * position constraint Jacobian at x (complete pivoting, so the dependent block is well
 * conditioned); locked and prescribed coordinates are in neither. A model without constraints
 * keeps every free coordinate. u (nullable) only matters through the state it loads. On
 * success nz (not null) is written (call with states and T null to size them), and states
 * (nz ints) and T if not null. WARNING if x is off the constraint manifold by more than 1e-6
 * (sinew_project it first); ERROR for joints whose speeds are not their coordinates' rates
 * (ball, free, gimbal) in a constrained model. */
SINEW_API sinew_status sinew_reduced_basis(sinew_instance *s, double t, const double *x,
                                           const double *u, int *nz, int *states, double *T);

/* The linearisation in those reduced states: A = P (df/dx) T (nz by nz), B = P df/du (nz by
 * nu), C = (dg/dx) T (ny by nz), D = dg/du (ny by nu), P selecting the rows `states` of the
 * full rates; each nullable; differences along the columns of T, steps and statuses as
 * sinew_linearize. */
SINEW_API sinew_status sinew_linearize_reduced(sinew_instance *s, double t, const double *x,
                                               const double *u, double *A, double *B, double *C,
                                               double *D);
/* ---- Jacobian -------------------------------------------------------------------------- */

/* Writes the state Jacobian df/dx at (t, x, u) into dfdx, num_states x num_states, row-major
 * (dfdx[i * nx + j] = d xdot_i / d x_j), by forward differences with steps
 * sqrt(eps) max(|x_j|, typical_j) (typical: 1 for coordinates and speeds, a muscle state's
 * default value). Columns are grouped by the model's structure: state k of every muscle shares
 * one evaluation, so arm26 (16 states) takes 12 evaluations (13 on the first call), not 17.
 * u may be null for a model without inputs. Statuses as sinew_derivatives (DISCARD or ERROR
 * leave dfdx partly written). Allocates nothing after the instance's first call. */
SINEW_API sinew_status sinew_jacobian(sinew_instance *s, double t, const double *x, const double *u,
                                      double *dfdx);

#ifdef __cplusplus
}
#endif

#endif /* SINEW_SINEW_H */
