// Helpers shared by the test programs: where the data is, scratch folders, comparisons.
#pragma once
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace sinew::test {

// Path of a file in the project's source tree, e.g. source_path("models/pendulum.osim").
std::string source_path(const std::string &relative);
// Path of a file in tests/data/ (OpenSim results shipped with the project, tests/data/README.md).
std::string data_path(const std::string &relative);
// The reference collection: $SINEW_REFERENCE_DIR when set, else the build's default
// (<source>/../shared/reference).
std::string reference_dir();
// Path of a file in the reference collection, e.g. reference_path("arm26.osim").
std::string reference_path(const std::string &relative);
// "" when every file exists in the reference collection (a relative path, or an absolute one
// from reference_path); else one line naming what is missing (the test is then skipped, and
// the program exits 77: CTest's SKIPPED).
std::string missing_reference(std::initializer_list<std::string> relative);
// A fresh scratch folder for one test, created if absent.
std::string scratch_dir(const std::string &name);
// Writes text to a file in the scratch folder and returns its path.
std::string write_scratch_file(const std::string &dir, const std::string &name,
                               const std::string &text);

}  // namespace sinew::test

// Skips the current test unless the named files exist in the reference collection.
#define SINEW_REQUIRE_REFERENCE(...)                                                        \
    do {                                                                                    \
        const std::string sinew_missing_ = ::sinew::test::missing_reference({__VA_ARGS__}); \
        if (!sinew_missing_.empty()) GTEST_SKIP() << sinew_missing_;                        \
    } while (0)
