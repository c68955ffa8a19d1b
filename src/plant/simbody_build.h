// Whether the Simbody in the process was built as Sinew was compiled for it: with NDEBUG or
// without (Simbody 3.7's CacheEntryInfo has another layout in each; mixing them crashes). The
// configure step detects the Simbody found and compiles to match (CMakeLists.txt); this is the
// run-time half, for a different Simbody found by the loader.
#pragma once
#include <string>

namespace sinew {

enum class SimbodyKind { WithoutNdebug, WithNdebug, Unknown };

struct SimbodyBuild {
    SimbodyKind loaded = SimbodyKind::Unknown;  // of the libSimTKcommon in the process
    std::string library;                        // its path, "" if unknown
    bool compiled_with_ndebug = false;          // the configure step's choice for Sinew
};

// Inspects the libSimTKcommon this process has loaded.
SimbodyBuild simbody_build();

// "" when the two agree (or the loaded kind cannot be told), else a message saying what to do.
std::string simbody_mismatch(const SimbodyBuild &build);

// Throws sinew::Error with simbody_mismatch's message when they disagree.
void require_matching_simbody();

}  // namespace sinew
