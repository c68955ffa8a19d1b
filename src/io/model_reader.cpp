#include "io/model_reader.h"

#include "io/osim_reader.h"
#include "io/urdf_reader.h"
#include "model/error.h"

namespace sinew {

ModelSpec read_model_file(const std::string &path, bool strict) {
    auto ends_with = [&](const std::string &suffix) {
        return path.size() >= suffix.size() &&
               path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    if (ends_with(".urdf")) return read_urdf_file(path);
    if (ends_with(".xml") && is_muscle_sidecar(path)) return read_sidecar_file(path);
    if (ends_with(".osim") || ends_with(".xml")) return read_osim_file(path, strict);
    throw Error(path + ": unknown model format (expected .osim, .urdf, or a .xml muscle sidecar)");
}

}  // namespace sinew
