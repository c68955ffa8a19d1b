// Where an arm26 derivative evaluation spends its time. The same evaluation (through the C ABI,
// median of many) for variants of the model, each beside a bare Simbody realize(Acceleration) of
// its skeleton in the same run: as written; with exact cylinder geodesics; with OpenSim's
// cheaper "midpoint" ellipsoid method in place of "hybrid" (a different path: it moves arm26's
// 1 s run by about half a degree); without the ellipsoid wraps; without any wrap (straight paths
// between the path points). The variants are edited copies of the model's text in a temporary
// folder. The process's peak memory follows the times.
// usage: bench_wrap_cost [MODEL.osim]   (default: models/arm26.osim)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "derivative_timing.h"

namespace {

struct Variant {
    std::string label;
    std::string file;
    std::string options;
};

void print_timing(const Variant &v) {
    const bench::DerivativeTiming t =
        bench::time_derivative(v.file, v.options.empty() ? nullptr : v.options.c_str(), 15);
    if (!t.ok) {
        std::printf("%s: %s\n", v.label.c_str(), t.error.c_str());
        return;
    }
    std::printf("  %-44s sinew_derivatives %7.2f us | bare Simbody %6.2f us | ratio %5.2fx\n",
                v.label.c_str(), t.sinew_us, t.bare_us, t.ratio);
}

std::string read_text(const std::string &path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The model's text without the PathWrap entries whose wrap_object matches `objects`.
std::string without_wraps(const std::string &text, const std::string &objects) {
    const std::regex wrap("<PathWrap\\b[^>]*>(?:(?!</PathWrap>)[\\s\\S])*?<wrap_object>\\s*(" +
                          objects + ")\\s*</wrap_object>[\\s\\S]*?</PathWrap>");
    return std::regex_replace(text, wrap, "");
}

// Names of the model's WrapEllipsoid objects, as a regex alternation ("" if none).
std::string ellipsoid_names(const std::string &text) {
    const std::regex ellipsoid("<WrapEllipsoid\\s+name=\"([^\"]+)\"");
    std::string names;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), ellipsoid);
         it != std::sregex_iterator(); ++it)
        names += (names.empty() ? "" : "|") + (*it)[1].str();
    return names;
}

}  // namespace

int main(int argc, char **argv) {
    const std::string model =
        argc > 1 ? argv[1] : std::string(SINEW_SOURCE_DIR) + "/models/arm26.osim";
    const std::string text = read_text(model);
    if (text.empty()) {
        std::printf("%s: cannot read\n", model.c_str());
        return 1;
    }
    const auto dir = std::filesystem::temp_directory_path() / "sinew_bench_wrap_cost";
    std::filesystem::create_directories(dir);
    // Variants sit next to each other in the temporary folder; the models name no other files.
    const std::string no_ellipsoids = (dir / "no_ellipsoid_wraps.osim").string();
    const std::string no_wraps = (dir / "no_wraps.osim").string();
    const std::string midpoint = (dir / "midpoint.osim").string();
    const std::string ellipsoids = ellipsoid_names(text);
    std::ofstream(no_ellipsoids) << (ellipsoids.empty() ? text : without_wraps(text, ellipsoids));
    std::ofstream(no_wraps) << without_wraps(text, "[^<]+");
    std::ofstream(midpoint) << std::regex_replace(
        text, std::regex("<method>\\s*hybrid\\s*</method>"), "<method>midpoint</method>");

    std::printf("%s: medians of 15 alternating batches of 2000 calls each, one thread\n",
                model.c_str());
    const std::vector<Variant> variants = {
        {"as written (OpenSim 4.1's wrap algorithms)", model, ""},
        {"exact cylinder geodesics", model, "cylinder_wrap=geodesic"},
        {"all geodesic (cylinders and ellipsoids)", model,
         "cylinder_wrap=geodesic;ellipsoid_wrap=geodesic"},
        {"ellipsoid method midpoint (not hybrid)", midpoint, ""},
        {"ellipsoid midpoint, geodesic cylinders", midpoint, "cylinder_wrap=geodesic"},
        {"ellipsoid wraps removed", no_ellipsoids, ""},
        {"ellipsoid wraps removed, geodesic cylinders", no_ellipsoids, "cylinder_wrap=geodesic"},
        {"all wraps removed (straight paths)", no_wraps, ""},
    };
    for (const auto &v : variants) print_timing(v);
    std::printf("peak memory %.1f MiB\n", bench::peak_memory_mib());
    std::filesystem::remove_all(dir);
    return 0;
}
