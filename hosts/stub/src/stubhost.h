// The stub host's entry points for the command line: `sinew simulate ...` (the lead's CLI calls
// sinew_stub_simulate_main with the arguments after "simulate") and the standalone
// sinew-stubhost executable.
#pragma once
#include <string>

#include "bundled_files.h"
#include "description.h"
#include "stub_commands.h"

namespace sinew::stub {

// The description text of a preset ("arm26-open-loop"), with its paths filled in; throws
// HostError for an unknown preset.
struct PresetPaths {
    std::string model = bundled_file("models/arm26.osim");
    std::string controls = bundled_file("models/arm26_flexion_controls.xml");
    std::string initial_states;  // "" : the model's defaults
    std::string model_options;   // e.g. "thelen=deprecated"
    std::string out = "arm26_open_loop_states.sto";
    double tf = 1.0;
    std::string solver = "ode45 reltol=1e-3 abstol=auto max_step=auto";  // the solver line
};
std::string preset_description(const std::string &preset, const PresetPaths &paths);

// `sinew simulate`, as sinew_stub_simulate_main (stub_commands.h) describes it.
int simulate_main(int argc, char **argv);

}  // namespace sinew::stub
