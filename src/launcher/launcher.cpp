// The `sinew` executable: a thin launcher. `sinew --version` answers by itself; every other
// command loads the commands' module (sinew_commands.so, src/cli/*.cpp with Simbody, SUNDIALS
// and the rest) and runs it, so a call that needs none of those libraries does not pay for
// loading and relocating them (design note 37).
#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using CommandsMain = int (*)(int, char **);

// The folder of the running executable, with a trailing '/'; "" when unknown.
std::string executable_folder() {
    char path[4096];
    const ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    if (n <= 0) return "";
    path[n] = '\0';
    char *slash = std::strrchr(path, '/');
    if (slash == nullptr) return "";
    slash[1] = '\0';
    return path;
}

// The module beside the executable (a build tree), else where the install puts it.
void *open_commands(std::string &tried) {
    const std::string folder = executable_folder();
    for (const char *relative : {"", SINEW_COMMANDS_INSTALLED}) {
        const std::string path = folder + std::string(relative) + "sinew_commands.so";
        void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle != nullptr) return handle;
        const char *why = dlerror();
        tried += "\n  " + path + ": " + (why ? why : "cannot be loaded");
    }
    return nullptr;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc == 2 &&
        (std::strcmp(argv[1], "--version") == 0 || std::strcmp(argv[1], "version") == 0)) {
        std::printf("sinew %s\n", SINEW_VERSION_STRING);
        return 0;
    }
    // Simbody's small matrices gain nothing from BLAS threads; a user's own setting wins.
    setenv("OPENBLAS_NUM_THREADS", "1", 0);
    std::string tried;
    void *module = open_commands(tried);
    if (module == nullptr) {
        std::fprintf(stderr, "sinew: cannot load its commands (sinew_commands.so):%s\n",
                     tried.c_str());
        return 1;
    }
    auto run = reinterpret_cast<CommandsMain>(dlsym(module, "sinew_cli_main"));
    if (run == nullptr) {
        std::fprintf(stderr, "sinew: sinew_commands.so has no sinew_cli_main\n");
        return 1;
    }
    return run(argc, argv);
}
