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
 *                               "<actuator>.control"; "<marker>.x", ".y", ".z" (ground frame). */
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

#ifdef __cplusplus
}
#endif

#endif /* SINEW_SINEW_H */
