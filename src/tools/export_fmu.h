// FMI 2.0 Model Exchange export: `sinew export-fmu MODEL.osim -o MODEL.fmu`.
//
// The FMU is a zip (stored entries) holding
//   modelDescription.xml            states, their derivatives, one input per excitation, the
//                                   selected outputs, the model structure and a GUID;
//   binaries/linux64/<id>.so        the prebuilt FMU binary (target sinew_fmu, src/fmu/), which
//                                   links the core statically and exports the fmi2* functions;
//   resources/<model file>          the model, read by fmi2Instantiate;
//   resources/sinew_fmu.cfg         "model=<file>" and "load_options=<string>" lines.
// The binary is generic: each instance recomputes the GUID from the model file in resources and
// the load options, and refuses a GUID that differs (a changed model, a stale description).
//
// The variable layout (value reference = position in ModelVariables, from 0) is shared by the
// exporter and the binary through fmu_layout(): states x, then derivatives der(x), then the
// inputs u (excitations), then the selected outputs that are not states (state outputs are the
// state variables themselves, with causality "output").
#pragma once
#include <string>
#include <vector>

#include "model/model_spec.h"

namespace sinew {

class Plant;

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

FmuLayout fmu_layout(const FmuModelNames &names);
FmuLayout fmu_layout(const Plant &plant);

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

struct ExportFmuOptions {
    std::string model_file;
    std::string output_file;       // .fmu
    std::string load_options;      // e.g. "outputs=states,muscle_forces"
    std::string model_identifier;  // empty: from the model's name
    std::string fmu_binary;        // empty: found next to the sinew executable (see below)
};

// Writes the FMU. The prebuilt binary is options.fmu_binary, else $SINEW_FMU_BINARY, else
// sinew_fmu.so beside the running executable, else <exe dir>/../lib/sinew/sinew_fmu.so.
// Throws sinew::Error naming the file or element at fault.
void export_fmu(const ExportFmuOptions &options);

// The command: argv[0] is the command's name ("export-fmu"), then
//   MODEL.osim -o OUT.fmu [--load-options S] [--model-identifier ID] [--fmu-binary PATH]
// Returns the process exit status (0 done, 1 failed, 2 usage); prints errors to stderr.
int export_fmu_main(int argc, char **argv);

}  // namespace sinew
