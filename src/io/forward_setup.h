// OpenSim ForwardTool setup XML (<OpenSimDocument><ForwardTool name="...">), 2.x to 4.x.
//
// Properties absent from the file take OpenSim 4's defaults (AbstractTool/ForwardTool):
// initial_time 0, final_time 1, integrator_error_tolerance 1e-5, maximum_integrator_step_size 1,
// minimum_integrator_step_size 1e-8, maximum_number_of_integrator_steps 20000,
// output_precision 8, results_directory "./", solve_for_equilibrium_for_auxiliary_states false,
// replace_force_set false (ForwardTool's own default).
// File names (model_file, states_file, controls files, external_loads_file, results_directory,
// force_set_files) are resolved against the setup file's folder, as OpenSim does by changing
// into that folder; an empty value stays empty.
// Controls come from ControlSetController entries of <ControllerSet><objects>, or from the
// pre-2.0 top-level <controls_file>; other controller types are listed in other_controllers so
// a caller can refuse them rather than silently ignore them.
// Results are named <name>_states.sto, <name>_controls.sto and <name>_states_degrees.mot in
// results_directory (see results_file()).
// Errors name the file, line, element and value. A child of <ForwardTool> (or of a
// ControlSetController) that OpenSim does not define, e.g. <final_tme>, is a warning in
// ForwardSetup::warnings naming file:line and the closest known name; with `strict`, an error.
#pragma once
#include <string>
#include <vector>

namespace sinew {

struct ControllerEntry {
    std::string type;  // "ControlSetController", or another OpenSim controller class
    std::string name;
    std::string controls_file;           // resolved; ControlSetController only
    std::vector<std::string> actuators;  // actuator_list / actuators; empty or "ALL" = all
    bool enabled = true;                 // <enabled> (4.x) or !<isDisabled> (2.x/3.x)
    int line = 0;
};

struct ForwardSetup {
    std::string setup_file;    // the file read
    std::string name;          // the tool's name: the prefix of its result files
    int document_version = 0;  // OpenSimDocument Version attribute (0 if none)

    std::string model_file;  // resolved
    bool replace_force_set = false;
    std::vector<std::string> force_set_files;  // resolved
    std::string results_directory = "./";      // resolved against the setup's folder
    int output_precision = 8;
    double initial_time = 0.0;
    double final_time = 1.0;
    bool solve_for_equilibrium_for_auxiliary_states = false;
    int maximum_number_of_integrator_steps = 20000;
    double maximum_integrator_step_size = 1.0;
    double minimum_integrator_step_size = 1e-8;
    double integrator_error_tolerance = 1e-5;
    std::string states_file;          // resolved; empty if none
    std::string external_loads_file;  // resolved; empty if none
    // 2.x/3.x: take the time steps from the states file. Read for completeness.
    bool use_specified_dt = false;

    std::vector<ControllerEntry> controllers;        // the ControlSetControllers, in file order
    std::vector<ControllerEntry> other_controllers;  // any other controller types
    std::vector<std::string> analyses;               // class names in the AnalysisSet (not run)
    std::vector<std::string> warnings;               // unknown elements, one line each

    // The first enabled ControlSetController's controls file, or "".
    std::string controls_file() const;
    // results_directory + "/" + name + suffix, e.g. results_file("_states.sto").
    std::string results_file(const std::string &suffix) const;
};

ForwardSetup read_forward_setup(const std::string &path, bool strict = false);
// Parses setup XML text as if read from the file `path` (messages; file names resolve against
// its folder).
ForwardSetup parse_forward_setup(const std::string &xml, const std::string &path,
                                 bool strict = false);

}  // namespace sinew
