// One derivative evaluation (x, u in; xdot out) through the C ABI, median of many, beside a
// bare Simbody realize(Acceleration) of the same skeleton (muscles left out) in the same run.
// usage: bench_derivatives [MODEL.osim ...]   (default: models/arm26.osim)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sinew/sinew.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// Time per call of f over one batch of `calls` calls, in microseconds.
template <typename F>
double batch_us(F &&f, int calls) {
    auto start = Clock::now();
    for (int i = 0; i < calls; ++i) f(i);
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count() / calls;
}

void bench(const std::string &path) {
    char err[1024];
    sinew_model *m = nullptr;
    if (sinew_model_load(path.c_str(), &m, err, sizeof err) != SINEW_OK) {
        std::printf("%s: %s\n", path.c_str(), err);
        return;
    }
    sinew_instance *s = nullptr;
    sinew_instance_new(m, &s);
    const int nx = sinew_num_states(m), nu = sinew_num_inputs(m);
    std::vector<double> x(nx), xdot(nx), u(nu, 0.2), x0(nx);
    sinew_initial_states(s, 0.0, x0.data());
    x = x0;
    sinew_equilibrate(s, 0.0, x.data(), u.data());
    x0 = x;
    // Vary the state a little from call to call, so no cache can serve a repeat.
    auto abi_call = [&](int i) {
        x[0] = x0[0] + 1e-9 * (i & 7);
        sinew_derivatives(s, 1e-6 * i, x.data(), u.data(), xdot.data());
    };

    auto skeleton =
        sinew::Plant::build(sinew::read_model_file(path), sinew::parse_load_options("muscles=off"));
    SimTK::State st = skeleton->default_state();
    skeleton->system().realize(st, SimTK::Stage::Instance);
    const double q0 = st.getQ()[0];
    auto bare_call = [&](int i) {
        st.updQ()[0] = q0 + 1e-9 * (i & 7);
        st.setTime(1e-6 * i);
        skeleton->system().realize(st, SimTK::Stage::Acceleration);
    };
    const int batches = 21, calls = 2000;
    abi_call(0);
    bare_call(0);
    // Batches alternate between the two, so a slow spell of a shared machine slows both; the
    // ratio is the median of the batch pairs' ratios.
    std::vector<double> abi, bare, ratio;
    for (int b = 0; b < batches; ++b) {
        abi.push_back(batch_us(abi_call, calls));
        bare.push_back(batch_us(bare_call, calls));
        ratio.push_back(abi.back() / bare.back());
    }
    std::printf(
        "%-40s states %3d inputs %3d | sinew_derivatives %8.2f us | bare Simbody "
        "realize(Acceleration) %6.2f us | ratio %5.2fx\n",
        path.substr(path.find_last_of('/') + 1).c_str(), nx, nu, median(abi), median(bare),
        median(ratio));
    sinew_instance_free(s);
    sinew_model_free(m);
}

}  // namespace

int main(int argc, char **argv) {
    std::printf(
        "medians of 21 batches of 2000 calls each, the two kinds alternating; one thread\n");
    if (argc < 2) {
        bench(std::string(SINEW_SOURCE_DIR) + "/models/arm26.osim");
    } else {
        for (int i = 1; i < argc; ++i) bench(argv[i]);
    }
    return 0;
}
