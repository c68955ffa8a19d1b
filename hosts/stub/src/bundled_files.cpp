#include "bundled_files.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>
#include <vector>

namespace sinew::stub {

namespace {

// The folder of the running executable ("" when /proc/self/exe cannot be read).
std::filesystem::path executable_dir() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

std::string bundled_file(const std::string &relative) {
    std::vector<std::filesystem::path> candidates;
    const char *data_dir = std::getenv("SINEW_DATA_DIR");
    if (data_dir != nullptr && *data_dir != '\0') candidates.push_back(data_dir);
    const std::filesystem::path exe_dir = executable_dir();
    if (!exe_dir.empty()) candidates.push_back(exe_dir / ".." / "share" / "sinew");
#ifdef SINEW_STUB_SOURCE_DIR
    candidates.push_back(SINEW_STUB_SOURCE_DIR);
#endif
    if (candidates.empty()) return relative;
    std::error_code ec;
    for (const auto &dir : candidates) {
        const std::filesystem::path p = dir / relative;
        if (std::filesystem::exists(p, ec)) return p.lexically_normal().string();
    }
    return (candidates.back() / relative).lexically_normal().string();
}

std::string beside_executable(const std::string &relative) {
    const std::filesystem::path exe_dir = executable_dir();
    if (exe_dir.empty()) return "";
    const std::filesystem::path p = (exe_dir / relative).lexically_normal();
    std::error_code ec;
    return std::filesystem::exists(p, ec) ? p.string() : "";
}

}  // namespace sinew::stub
