// The Simbody build check: the configure step's choice matches the Simbody this test loads
// (Debian's Simbody 3.7 is built without NDEBUG, so Sinew is too), the start-up check passes,
// and a mismatch of either kind is refused with a message naming both kinds and the library.
#include <gtest/gtest.h>
#include <limits.h>
#include <stdlib.h>

#include "model/error.h"
#include "plant/simbody_build.h"

using sinew::SimbodyBuild;
using sinew::SimbodyKind;

namespace {
std::string real_path(const std::string &path) {
    char resolved[PATH_MAX];
    return realpath(path.c_str(), resolved) ? resolved : "(none: " + path + ")";
}
}  // namespace

TEST(SimbodyBuild, TheLoadedSimbodyIsTheKindCompiledFor) {
    const SimbodyBuild build = sinew::simbody_build();
    ASSERT_NE(build.loaded, SimbodyKind::Unknown) << "libSimTKcommon not found in the process";
    EXPECT_NE(build.library.find("SimTKcommon"), std::string::npos) << build.library;
    EXPECT_EQ(build.loaded == SimbodyKind::WithNdebug, build.compiled_with_ndebug)
        << "the configure step chose otherwise than " << build.library << " is built";
    EXPECT_EQ(sinew::simbody_mismatch(build), "");
    EXPECT_NO_THROW(sinew::require_matching_simbody());
}

TEST(SimbodyBuild, DebiansSimbodyMeansWithoutNdebug) {
    const SimbodyBuild build = sinew::simbody_build();
    if (real_path(build.library) != real_path("/usr/lib/x86_64-linux-gnu/libSimTKcommon.so.3.7"))
        GTEST_SKIP() << "not Debian's Simbody 3.7: " << build.library;
    EXPECT_EQ(build.loaded, SimbodyKind::WithoutNdebug);
    EXPECT_FALSE(build.compiled_with_ndebug);
#ifdef NDEBUG
    ADD_FAILURE() << "this file was compiled with NDEBUG against a Simbody built without it";
#endif
}

TEST(SimbodyBuild, AMismatchIsRefusedWithAClearMessage) {
    for (bool compiled_ndebug : {false, true}) {
        SimbodyBuild build;
        build.library = "/opt/simbody/lib/libSimTKcommon.so.3.7";
        build.compiled_with_ndebug = compiled_ndebug;
        build.loaded = compiled_ndebug ? SimbodyKind::WithoutNdebug : SimbodyKind::WithNdebug;
        const std::string message = sinew::simbody_mismatch(build);
        EXPECT_NE(message.find(compiled_ndebug ? "built with NDEBUG" : "built without NDEBUG"),
                  std::string::npos)
            << message;
        EXPECT_NE(message.find("/opt/simbody/lib/libSimTKcommon.so.3.7) was built " +
                               std::string(compiled_ndebug ? "without" : "with") + " NDEBUG"),
                  std::string::npos)
            << message;
        EXPECT_NE(message.find("Rebuild Sinew"), std::string::npos) << message;
        build.loaded = SimbodyKind::Unknown;  // cannot tell: not refused
        EXPECT_EQ(sinew::simbody_mismatch(build), "");
    }
}
