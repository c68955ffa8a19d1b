// What Sinew's FMI 2.0 exporter (src/tools/export_fmu) and the FMU binary (src/fmu) must agree
// on, from the model's names alone: the variable layout, the GUID and the configuration file
// in resources/.
//
// Value reference = position in ModelVariables, from 0: states x, then derivatives der(x), then
// the inputs u (excitations), then the selected outputs that are not states (state outputs are
// the state variables themselves, with causality "output").
#pragma once
#include <string>
#include <vector>

namespace sinew {

enum class FmuVariableKind { State, Derivative, Input, Output };

struct FmuVariable {
    std::string name;
    FmuVariableKind kind = FmuVariableKind::State;
    int index = 0;           // into x (State, Derivative), u (Input) or the outputs y (Output)
    bool is_output = false;  // a State that is also a selected output
};

struct FmuLayout {
    int num_states = 0;
    int num_inputs = 0;
    int num_outputs = 0;                 // selected outputs (the ABI's y)
    std::vector<FmuVariable> variables;  // value reference = position
    std::vector<unsigned> output_refs;   // value reference of each output y[i]
    bool output_feedthrough = false;
};

// What the layout depends on: the model's names, as the C ABI gives them.
struct FmuModelNames {
    std::vector<std::string> states, inputs, outputs;  // the selected outputs, in order
    std::vector<int> output_state;                     // the state an output is, else -1
    bool output_feedthrough = false;
};

// Throws sinew::Error for two variables of one name (FMI wants every name unique).
FmuLayout fmu_layout(const FmuModelNames &names);

// "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}" from a 128-bit FNV-1a hash of the model file's bytes,
// the load options and the Sinew version.
std::string fmu_guid(const std::string &model_bytes, const std::string &load_options);

// The name of the configuration file in resources/ and its reader/writer.
constexpr const char *kFmuConfigFile = "sinew_fmu.cfg";
struct FmuConfig {
    std::string model_file;    // file name inside resources/
    std::string load_options;  // sinew_model_load_ex options
};
// Throws sinew::Error naming the file when it cannot be read or lacks the model line.
FmuConfig read_fmu_config(const std::string &path);

}  // namespace sinew
