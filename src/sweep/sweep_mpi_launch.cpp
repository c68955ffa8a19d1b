#include "sweep/sweep_mpi_launch.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "model/error.h"

namespace sinew::sweep {

bool under_mpirun() {
    const char *size = std::getenv("OMPI_COMM_WORLD_SIZE");
    return size != nullptr && *size != '\0';
}

std::vector<std::string> mpi_arguments(const SweepOptions &o) {
    std::vector<std::string> a{o.spec};
    if (!o.output.empty()) a.insert(a.end(), {"--output", o.output});
    if (!o.sto_dir.empty()) a.insert(a.end(), {"--sto-dir", o.sto_dir});
    if (o.resume) a.push_back("--resume");
    if (o.quiet) a.push_back("--quiet");
    return a;
}

SweepOptions parse_mpi_arguments(int argc, char **argv) {
    SweepOptions o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(arg + " needs a value");
            return argv[++i];
        };
        if (arg == "--output") {
            o.output = value();
        } else if (arg == "--sto-dir") {
            o.sto_dir = value();
        } else if (arg == "--resume") {
            o.resume = true;
        } else if (arg == "--quiet") {
            o.quiet = true;
        } else if (o.spec.empty() && arg.rfind("--", 0) != 0) {
            o.spec = arg;
        } else {
            throw Error("unexpected argument '" + arg +
                        "' (run `mpirun ... sinew sweep SPEC` rather than this program)");
        }
    }
    if (o.spec.empty()) throw Error("no spec file (run `mpirun ... sinew sweep SPEC`)");
    return o;
}

int exec_mpi_sweep(const SweepOptions &options) {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::string program = (self.parent_path() / "sinew-sweep-mpi").string();
    if (ec || !std::filesystem::exists(program)) {
        std::fprintf(stderr,
                     "sinew sweep: started by mpirun, but %s is missing (this sinew was built "
                     "without Open MPI: install libopenmpi-dev and rebuild)\n",
                     program.c_str());
        return 1;
    }
    std::vector<std::string> args = mpi_arguments(options);
    args.insert(args.begin(), program);
    std::vector<char *> argv;
    for (auto &a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(nullptr);
    execv(program.c_str(), argv.data());
    std::fprintf(stderr, "sinew sweep: cannot start %s: %s\n", program.c_str(),
                 std::strerror(errno));
    return 1;
}

}  // namespace sinew::sweep
