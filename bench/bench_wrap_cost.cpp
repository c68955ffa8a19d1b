// Where an arm26 derivative evaluation spends its time. The same evaluation (through the C ABI,
// median of many) for variants of the model, each beside a bare Simbody realize(Acceleration) of
// its skeleton in the same run: as written; with exact cylinder geodesics; with OpenSim's
// cheaper "midpoint" ellipsoid method in place of "hybrid" (a different path: it moves arm26's
// 1 s run by about half a degree); without the ellipsoid wraps; without any wrap (straight paths
// between the path points). The variants are edited copies of the model's text in a temporary
// folder.
// usage: bench_wrap_cost [MODEL.osim]   (default: models/arm26.osim)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sinew/sinew.h"

namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double median_us(F &&f, int batches, int calls) {
    std::vector<double> t;
    for (int b = 0; b < batches; ++b) {
        auto start = Clock::now();
        for (int i = 0; i < calls; ++i) f(i);
        t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() /
                    calls);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

struct Variant {
    std::string label;
    std::string file;
    std::string options;
};

void bench(const Variant &v) {
    char err[1024];
    sinew_model *m = nullptr;
    if (sinew_model_load_ex(v.file.c_str(), v.options.empty() ? nullptr : v.options.c_str(), &m,
                            err, sizeof err) != SINEW_OK) {
        std::printf("%s: %s\n", v.label.c_str(), err);
        return;
    }
    sinew_instance *s = nullptr;
    sinew_instance_new(m, &s);
    const int nx = sinew_num_states(m), nu = sinew_num_inputs(m);
    std::vector<double> x(nx), xdot(nx), u(nu, 0.2);
    sinew_initial_states(s, 0.0, x.data());
    sinew_equilibrate(s, 0.0, x.data(), u.data());
    const double x0 = x[0];
    auto abi_call = [&](int i) {
        x[0] = x0 + 1e-9 * (i & 7);
        sinew_derivatives(s, 1e-6 * i, x.data(), u.data(), xdot.data());
    };
    auto skeleton = sinew::Plant::build(sinew::read_model_file(v.file),
                                        sinew::parse_load_options("muscles=off"));
    SimTK::State st = skeleton->default_state();
    skeleton->system().realize(st, SimTK::Stage::Instance);
    const double q0 = st.getQ()[0];
    auto bare_call = [&](int i) {
        st.updQ()[0] = q0 + 1e-9 * (i & 7);
        st.setTime(1e-6 * i);
        skeleton->system().realize(st, SimTK::Stage::Acceleration);
    };
    const int batches = 15, calls = 2000;
    abi_call(0);
    bare_call(0);
    const double abi = median_us(abi_call, batches, calls);
    const double bare = median_us(bare_call, batches, calls);
    std::printf("  %-44s sinew_derivatives %7.2f us | bare Simbody %6.2f us | ratio %5.1fx\n",
                v.label.c_str(), abi, bare, abi / bare);
    sinew_instance_free(s);
    sinew_model_free(m);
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

    std::printf("%s: median of 15 batches of 2000 calls each, one thread\n", model.c_str());
    const std::vector<Variant> variants = {
        {"as written (OpenSim 4.1's wrap algorithms)", model, ""},
        {"exact cylinder geodesics", model, "cylinder_wrap=geodesic"},
        {"ellipsoid method midpoint (not hybrid)", midpoint, ""},
        {"ellipsoid midpoint, geodesic cylinders", midpoint, "cylinder_wrap=geodesic"},
        {"ellipsoid wraps removed", no_ellipsoids, ""},
        {"ellipsoid wraps removed, geodesic cylinders", no_ellipsoids, "cylinder_wrap=geodesic"},
        {"all wraps removed (straight paths)", no_wraps, ""},
    };
    for (const auto &v : variants) bench(v);
    std::filesystem::remove_all(dir);
    return 0;
}
