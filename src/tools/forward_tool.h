// The forward tool: integrates a model over time, by default with Runge-Kutta-Merson (the
// method of OpenSim's Forward Dynamics Tool, with Simbody's error control) on Sinew's
// evaluation pipeline, or with SUNDIALS CVODE on the pipeline, or with Simbody's own
// integrators over Simbody's realize, and writes the states at every internal step (or at a
// report interval) in OpenSim's storage format.
#pragma once
#include <string>
#include <vector>

#include "io/storage.h"
#include "model/model_spec.h"
#include "plant/load_options.h"

namespace sinew {

// OpenSim's minimum_integrator_step_size default. CVODE does not take it as a hard floor (its
// first steps at tight tolerances are smaller); any other value it does.
constexpr double kDefaultMinStep = 1e-8;

class Plant;

struct ForwardOptions {
    std::string model_file;
    LoadOptions load;
    std::string name;  // result prefix: <results_directory>/<name>_states.sto
    double initial_time = 0;
    double final_time = 1;
    double tolerance = 1e-5;          // integrator_error_tolerance
    double constraint_tolerance = 0;  // projection tolerance; 0: tolerance / 10
    double max_step = 1;
    double min_step = kDefaultMinStep;
    int max_steps = 20000;
    std::string integrator = "rk-merson";  // one of forward_integrators()
    std::string states_file;  // initial states (.sto), matched by name; empty: model defaults
    // ControlSet XML, or a .sto/.mot table with columns named after the inputs (a column
    // "X.excitation" or ".../X" controls input X); empty: zero excitations.
    std::string controls_file;
    bool equilibrate = false;  // solve_for_equilibrium_for_auxiliary_states (CLI: on for --model)
    std::string results_directory = "Results";
    int precision = 8;           // output_precision
    double report_interval = 0;  // > 0: also write rows at this fixed interval, not every step
    bool quiet = false;          // no progress line even on a terminal
    bool strict = false;         // inputs without a control are an error, not a warning
    // Warnings met reading the setup file (forward_options_from_setup); run_forward reports
    // them, or with load.strict refuses to run.
    std::vector<std::string> setup_warnings;
    // Also write <name>_coordinates.mot: the coordinates in degrees (inDegrees=yes), a motion
    // OpenSim's GUI loads (docs/viewing.md).
    bool write_mot = false;
    bool state_path_names = false;  // label the states file with OpenSim 4's full state paths
};

struct ForwardResult {
    bool ok = false;
    std::string message;                // failure reason (time and last good state included)
    std::string states_path;            // <dir>/<name>_states.sto, written when ok
    std::string partial_path;           // <dir>/<name>_states.partial.sto: what a failed run kept
    std::vector<std::string> warnings;  // one line each: setup, model and states files, controls
    Storage states;                     // what was written
    int steps = 0;                      // integrator steps taken
    std::string mot_path;               // the coordinates .mot (write_mot), else empty
    long derivative_evaluations = 0;
    double wall_seconds = 0;
    double integration_seconds = 0;  // the integrator's part of wall_seconds (rows included)
};

// The integrators run_forward accepts.
const std::vector<std::string> &forward_integrators();

// Throws sinew::Error naming the setup property, its flag and the allowed range when a value
// (from a setup file or the command line) cannot be used; run_forward calls it first, before
// anything reaches Simbody.
void validate_forward_options(const ForwardOptions &options);

// Runs the simulation. Throws sinew::Error for bad setup (values, model, files); an integrator
// failure returns ok = false with the message, and the rows computed so far stay in
// partial_path. Rows stream to partial_path, renamed to states_path on success, so an earlier
// good result is never replaced by a failed run's.
// A states-file column that names no state is a warning (with the closest state names); with
// options.load.strict, unknown names in the setup, model and states files are errors.
ForwardResult run_forward(const ForwardOptions &options);

// The coordinate columns of a states table as a motion: coordinate names, rotational
// coordinates in degrees, translations in metres, in_degrees set.
Storage coordinates_motion(const Plant &plant, const Storage &states);

// Reads an OpenSim ForwardTool setup file into options (paths resolved against its folder).
ForwardOptions forward_options_from_setup(const std::string &setup_path);

}  // namespace sinew
