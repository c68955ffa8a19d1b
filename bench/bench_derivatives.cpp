// One derivative evaluation (x, u in; xdot out) through the C ABI, median of many, beside a
// bare Simbody realize(Acceleration) of the same skeleton (muscles left out) in the same run.
// usage: bench_derivatives [MODEL.osim ...]   (default: models/arm26.osim, at its default pose
// and along its bundled 1 s flexion run, then Rajagopal2016 and the Hamner full-body model from
// the reference collection when they are there). Each model is timed in its own child process,
// whose peak resident memory (getrusage ru_maxrss) is printed beside the times.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "derivative_timing.h"
#include "tools/forward_tool.h"

namespace {

// Big models get fewer calls a batch, so that a run stays within a minute or so.
void print_timing_here(const std::string &path) {
    sinew_model *probe = nullptr;
    char err[1024];
    int calls = 2000;
    if (sinew_model_load(path.c_str(), &probe, err, sizeof err) == SINEW_OK) {
        if (sinew_num_states(probe) > 100) calls = 100;
        sinew_model_free(probe);
    }
    const bench::DerivativeTiming t = bench::time_derivative(path, nullptr, 21, calls);
    if (!t.ok) {
        std::printf("%s: %s\n", path.c_str(), t.error.c_str());
        return;
    }
    std::printf(
        "%-40s states %3d inputs %3d | sinew_derivatives %8.2f us | bare Simbody "
        "realize(Acceleration) %8.2f us | ratio %5.2fx | peak memory %6.1f MB\n",
        path.substr(path.find_last_of('/') + 1).c_str(), t.num_states, t.num_inputs, t.sinew_us,
        t.bare_us, t.ratio, bench::peak_memory_mib());
}

// In a child process: its own peak memory, and a crash is reported rather than shared.
void print_timing(const std::string &path) {
    std::fflush(stdout);
    const pid_t child = fork();
    if (child == 0) {
        print_timing_here(path);
        std::fflush(stdout);
        _exit(0);
    }
    int status = 0;
    if (child < 0 || waitpid(child, &status, 0) != child) {
        print_timing_here(path);
        return;
    }
    if (WIFSIGNALED(status))
        std::printf("%s: the timing process died of signal %d\n", path.c_str(), WTERMSIG(status));
}

}  // namespace

// arm26 at every step of its bundled 1 s flexion run (the forward tool's, at 1e-5), where
// more of the wraps are active than at the default pose.
void print_timing_along_flexion() {
    const std::string dir = std::string(SINEW_SOURCE_DIR) + "/models/";
    sinew::ForwardOptions o;
    o.model_file = dir + "arm26.osim";
    o.controls_file = dir + "arm26_flexion_controls.xml";
    o.equilibrate = true;
    o.quiet = true;
    char tmpl[] = "/tmp/sinew_bench_XXXXXX";
    if (!mkdtemp(tmpl)) return;
    o.results_directory = tmpl;
    o.name = "flexion";
    const sinew::ForwardResult run = sinew::run_forward(o);
    std::remove(run.states_path.c_str());
    rmdir(tmpl);
    if (!run.ok) {
        std::printf("flexion run: %s\n", run.message.c_str());
        return;
    }
    const bench::DerivativeTiming t = bench::time_derivative_along(o.model_file, run.states);
    if (!t.ok) {
        std::printf("flexion run: %s\n", t.error.c_str());
        return;
    }
    std::printf(
        "%-40s                       | sinew_derivatives %8.2f us | bare Simbody "
        "realize(Acceleration) %6.2f us | ratio %5.2fx\n",
        ("  along its flexion run (batches of its " + std::to_string(run.states.rows.size()) +
         " states)")
            .c_str(),
        t.sinew_us, t.bare_us, t.ratio);
}

int main(int argc, char **argv) {
    std::printf(
        "medians of 21 batches of 2000 calls each (100 for models of more than 100 states), the "
        "two kinds alternating; one thread\n");
    if (argc < 2) {
        print_timing(std::string(SINEW_SOURCE_DIR) + "/models/arm26.osim");
        print_timing_along_flexion();
        for (const char *big : {"Rajagopal2016.osim", "FullBodyModel_Hamner2010_v2_0.osim"}) {
            const std::string path = std::string(SINEW_REFERENCE_DIR) + "/models/" + big;
            if (access(path.c_str(), R_OK) == 0) print_timing(path);
        }
    } else {
        for (int i = 1; i < argc; ++i) print_timing(argv[i]);
    }
    return 0;
}
