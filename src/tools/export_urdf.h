// `sinew export-urdf`: writes the skeleton of a model as URDF and its muscles as the Sinew muscle
// sidecar (docs/urdf.md).
#pragma once
#include <string>
#include <vector>

namespace sinew {

struct ExportUrdfOptions {
    std::string model_file;
    std::string urdf_file;     // empty: MODEL.urdf in the current folder
    std::string sidecar_file;  // empty: <urdf stem>_muscles.xml beside the URDF
};

struct ExportUrdfResult {
    std::string urdf_file, sidecar_file;  // as written
    std::vector<std::string> notes;       // what the URDF leaves to the sidecar
};

// Writes both files. Throws sinew::Error naming the element when the model is not
// representable in URDF, or the file that cannot be read or written.
ExportUrdfResult export_urdf(const ExportUrdfOptions &options);

}  // namespace sinew
