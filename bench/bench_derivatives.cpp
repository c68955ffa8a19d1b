// One derivative evaluation (x, u in; xdot out) through the C ABI, median of many, beside a
// bare Simbody realize(Acceleration) of the same skeleton (muscles left out) in the same run.
// usage: bench_derivatives [MODEL.osim ...]   (default: models/arm26.osim)
#include <cstdio>
#include <string>

#include "derivative_timing.h"

namespace {

void print_timing(const std::string &path) {
    const bench::DerivativeTiming t = bench::time_derivative(path, nullptr);
    if (!t.ok) {
        std::printf("%s: %s\n", path.c_str(), t.error.c_str());
        return;
    }
    std::printf(
        "%-40s states %3d inputs %3d | sinew_derivatives %8.2f us | bare Simbody "
        "realize(Acceleration) %6.2f us | ratio %5.2fx\n",
        path.substr(path.find_last_of('/') + 1).c_str(), t.num_states, t.num_inputs, t.sinew_us,
        t.bare_us, t.ratio);
}

}  // namespace

int main(int argc, char **argv) {
    std::printf(
        "medians of 21 batches of 2000 calls each, the two kinds alternating; one thread\n");
    if (argc < 2) {
        print_timing(std::string(SINEW_SOURCE_DIR) + "/models/arm26.osim");
    } else {
        for (int i = 1; i < argc; ++i) print_timing(argv[i]);
    }
    return 0;
}
