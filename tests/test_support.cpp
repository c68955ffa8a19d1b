#include "test_support.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>

namespace sinew::test {

namespace {

// The reference files that tests of this program asked for and did not find.
struct MissingReferences {
    std::mutex mutex;
    std::set<std::string> files;
};

MissingReferences &missing_references() {
    static MissingReferences m;
    return m;
}

}  // namespace

// "the reference collection DIR (...)", saying whether the folder is there at all.
std::string collection_description() {
    const std::string dir = reference_dir();
    const bool absent = !std::filesystem::is_directory(dir);
    return "the reference collection " + dir +
           (absent ? " (absent; set SINEW_REFERENCE_DIR)" : " (set SINEW_REFERENCE_DIR)");
}

std::string source_path(const std::string &relative) {
    return std::string(SINEW_SOURCE_DIR) + "/" + relative;
}

std::string data_path(const std::string &relative) {
    return source_path("tests/data/" + relative);
}

std::string reference_dir() {
    const char *env = std::getenv("SINEW_REFERENCE_DIR");
    return env != nullptr && *env != '\0' ? std::string(env) : std::string(SINEW_REFERENCE_DIR);
}

std::string reference_path(const std::string &relative) {
    return reference_dir() + "/" + relative;
}

std::string missing_reference(std::initializer_list<std::string> relative) {
    std::string missing;
    const std::string dir = reference_dir() + "/";
    for (std::string file : relative) {
        const bool absolute = !file.empty() && file[0] == '/';
        if (std::filesystem::exists(absolute ? file : dir + file)) continue;
        if (absolute && file.compare(0, dir.size(), dir) == 0) file.erase(0, dir.size());
        missing += (missing.empty() ? "" : ", ") + file;
        MissingReferences &m = missing_references();
        std::lock_guard<std::mutex> lock(m.mutex);
        m.files.insert(file);
    }
    if (missing.empty()) return "";
    return "needs " + missing + " from " + collection_description();
}

std::string scratch_dir(const std::string &name) {
    const char *env = std::getenv("SINEW_TEST_TMP");
    std::string base = env ? env : std::string(SINEW_BINARY_DIR) + "/test_tmp";
    std::string dir = base + "/" + name;
    std::filesystem::create_directories(dir);
    return dir;
}

std::string write_scratch_file(const std::string &dir, const std::string &name,
                               const std::string &text) {
    std::string path = dir + "/" + name;
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path;
}

}  // namespace sinew::test

// The test programs' main: GoogleTest's, except that a program which passed but skipped tests
// for want of the reference collection exits 77, which CTest reports as SKIPPED. Weak, so that a
// program with a skip condition of its own (test_locale: the locale) can define its main.
__attribute__((weak)) int main(int argc, char **argv) {
    testing::InitGoogleTest(&argc, argv);
    const int status = RUN_ALL_TESTS();
    auto &m = sinew::test::missing_references();
    if (status != 0 || m.files.empty()) return status;
    const testing::UnitTest &u = *testing::UnitTest::GetInstance();
    std::string files;
    for (const std::string &f : m.files) files += (files.empty() ? "" : ", ") + f;
    if (!std::filesystem::is_directory(sinew::test::reference_dir())) files = "files";
    std::cout << "SKIPPED " << u.skipped_test_count() << " of " << u.total_test_count()
              << " tests: they need " << files << " from " << sinew::test::collection_description()
              << "\n";
    return 77;
}
