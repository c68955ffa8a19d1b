#include "plant/simbody_build.h"

#include <SimTKcommon.h>
#include <dlfcn.h>

#include <cstring>

#include "model/error.h"

#ifndef SINEW_SIMBODY_NDEBUG
#error "SINEW_SIMBODY_NDEBUG (0 or 1) comes from CMakeLists.txt's Simbody detection"
#endif

namespace sinew {

namespace {

// Declared (and exported) by Simbody 3.7 only when built without NDEBUG.
constexpr char kSymbolWithoutNdebug[] =
    "_ZN5SimTK14CacheEntryInfo26recordPrerequisiteVersionsERKNS_9StateImplE";

// The file of the library that holds a function of libSimTKcommon we call anyway.
std::string simtk_common_file() {
    auto function = &SimTK::Pathname::getThisExecutablePath;
    void *address = nullptr;
    static_assert(sizeof address == sizeof function, "function and object pointers differ");
    std::memcpy(&address, &function, sizeof address);
    Dl_info info{};
    if (!dladdr(address, &info) || !info.dli_fname) return "";
    const std::string file = info.dli_fname;
    return file.find("SimTKcommon") == std::string::npos ? "" : file;
}

}  // namespace

SimbodyBuild simbody_build() {
    SimbodyBuild build;
    build.compiled_with_ndebug = SINEW_SIMBODY_NDEBUG != 0;
    build.library = simtk_common_file();
    if (build.library.empty()) return build;
    // Already loaded: RTLD_NOLOAD only returns a handle to it (also when it was loaded local).
    void *handle = dlopen(build.library.c_str(), RTLD_LAZY | RTLD_NOLOAD);
    if (!handle) return build;
    build.loaded =
        dlsym(handle, kSymbolWithoutNdebug) ? SimbodyKind::WithoutNdebug : SimbodyKind::WithNdebug;
    dlclose(handle);
    return build;
}

std::string simbody_mismatch(const SimbodyBuild &build) {
    if (build.loaded == SimbodyKind::Unknown) return "";
    const bool loaded_ndebug = build.loaded == SimbodyKind::WithNdebug;
    if (loaded_ndebug == build.compiled_with_ndebug) return "";
    auto kind = [](bool ndebug) { return ndebug ? "with NDEBUG" : "without NDEBUG"; };
    return "Sinew was compiled for a Simbody built " +
           std::string(kind(build.compiled_with_ndebug)) + ", but the Simbody loaded (" +
           build.library + ") was built " + kind(loaded_ndebug) +
           "; their State layouts differ. Rebuild Sinew against this Simbody (its configure "
           "step detects the kind), or load the Simbody it was built against.";
}

void require_matching_simbody() {
    const std::string mismatch = simbody_mismatch(simbody_build());
    if (!mismatch.empty()) throw Error(mismatch);
}

}  // namespace sinew
