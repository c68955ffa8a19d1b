// The forward tool: integrates a model over time with Simbody's integrators (RungeKuttaMerson,
// as OpenSim's Forward Dynamics Tool does, or CPodes) or SUNDIALS CVODE, and writes the states
// at every internal step in OpenSim's storage format.
#pragma once
#include <string>

#include "io/storage.h"
#include "model/model_spec.h"

namespace sinew {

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
    double min_step = 1e-8;
    int max_steps = 20000;
    std::string integrator = "rk-merson";  // rk-merson | cpodes | cvode-bdf | cvode-adams
    std::string states_file;    // initial states (.sto), matched by name; empty: model defaults
    std::string controls_file;  // ControlSet XML; empty: zero excitations
    bool equilibrate = false;   // solve_for_equilibrium_for_auxiliary_states
    std::string results_directory = "Results";
    int precision = 8;           // output_precision
    double report_interval = 0;  // > 0: also write rows at this fixed interval, not every step
    bool quiet = false;          // no progress line even on a terminal
    // Also write <name>_coordinates.mot: the coordinates in degrees (inDegrees=yes), a motion
    // OpenSim's GUI loads (docs/viewing.md).
    bool write_mot = false;
    bool state_path_names = false;  // label the states file with OpenSim 4's full state paths
};

struct ForwardResult {
    bool ok = false;
    std::string message;      // failure reason (time and last good state included)
    std::string states_path;  // the file written
    std::string mot_path;     // the coordinates .mot (write_mot), else empty
    Storage states;           // what was written
    int steps = 0;            // integrator steps taken
    long derivative_evaluations = 0;
    double wall_seconds = 0;
    double integration_seconds = 0;  // the integrator's part of wall_seconds (rows included)
};

// Runs the simulation. Throws sinew::Error for bad setup (model, files); an integrator failure
// returns ok = false with the message and keeps the rows written so far.
ForwardResult run_forward(const ForwardOptions &options);

// The coordinate columns of a states table as a motion: coordinate names, rotational
// coordinates in degrees, translations in metres, in_degrees set.
Storage coordinates_motion(const Plant &plant, const Storage &states);

// Reads an OpenSim ForwardTool setup file into options (paths resolved against its folder).
ForwardOptions forward_options_from_setup(const std::string &setup_path);

}  // namespace sinew
