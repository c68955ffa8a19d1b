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
// The variable layout, the GUID and the configuration file are shared with the binary through
// io/fmu_format.h.
#pragma once
#include <string>
#include <vector>

#include "io/fmu_format.h"
#include "model/model_spec.h"

namespace sinew {

class Plant;

// The layout of a built plant (its names, as the C ABI gives them).
FmuLayout fmu_layout(const Plant &plant);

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

}  // namespace sinew
