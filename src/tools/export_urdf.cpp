#include "tools/export_urdf.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "io/urdf_writer.h"
#include "model/error.h"

namespace sinew {
namespace {

void write_file(const std::filesystem::path &path, const std::string &text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw Error(path.string() + ": cannot write");
}

}  // namespace

ExportUrdfResult export_urdf(const ExportUrdfOptions &options) {
    namespace fs = std::filesystem;
    const fs::path urdf_path =
        options.urdf_file.empty() ? fs::path(fs::path(options.model_file).stem().string() + ".urdf")
                                  : fs::path(options.urdf_file);
    const fs::path sidecar_path =
        options.sidecar_file.empty()
            ? urdf_path.parent_path() / (urdf_path.stem().string() + "_muscles.xml")
            : fs::path(options.sidecar_file);
    // The sidecar names its URDF relative to its own folder.
    const fs::path sidecar_dir = fs::absolute(sidecar_path).parent_path();
    const std::string urdf_name =
        fs::absolute(urdf_path).lexically_relative(sidecar_dir).generic_string();
    const ModelSpec spec = read_model_file(options.model_file);
    ExportUrdfResult r;
    std::string sidecar;
    const std::string urdf = write_urdf(spec, &sidecar, urdf_name, &r.notes);
    write_file(urdf_path, urdf);
    write_file(sidecar_path, sidecar);
    r.urdf_file = urdf_path.string();
    r.sidecar_file = sidecar_path.string();
    return r;
}

}  // namespace sinew
