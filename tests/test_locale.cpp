// Numbers are read and written the same whatever the process locale: arm26 loaded and run
// under a decimal-comma locale (de_DE.UTF-8, as MATLAB, Octave or Python may set it) gives the
// same results, to the bit, as under the C locale. The locale is generated into the build
// folder with Debian's localedef when the system lacks it; without localedef the test is
// skipped (77).
#include <gtest/gtest.h>

#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "plant/load_options.h"
#include "test_support.h"
#include "tools/forward_tool.h"

namespace {

const char *const kLocale = "de_DE.UTF-8";

// Makes kLocale available to setlocale: the system's, or one generated into the build folder
// (found through LOCPATH). False if neither works.
bool make_decimal_comma_locale() {
    if (std::setlocale(LC_ALL, kLocale)) return std::setlocale(LC_ALL, "C") != nullptr;
    const std::string dir = sinew::test::scratch_dir("locale");
    const std::string cmd =
        "localedef -i de_DE -f UTF-8 '" + dir + "/" + kLocale + "' > /dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0 && !std::ifstream(dir + "/" + kLocale + "/LC_NUMERIC"))
        return false;
    setenv("LOCPATH", dir.c_str(), 1);
    const bool ok = std::setlocale(LC_ALL, kLocale) != nullptr;
    std::setlocale(LC_ALL, "C");
    return ok;
}

std::string file_text(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

sinew::ForwardResult run_arm26(const std::string &results) {
    sinew::ForwardOptions o;
    o.model_file = sinew::test::source_path("models/arm26.osim");
    o.controls_file = sinew::test::source_path("models/arm26_flexion_controls.xml");
    o.load = sinew::parse_load_options(
        "gravity=0,-9.80665,0;external_force=r_ulna_radius_hand@0.01,0,0");
    o.final_time = 0.2;
    o.equilibrate = true;
    o.results_directory = sinew::test::scratch_dir(results);
    o.quiet = true;
    return sinew::run_forward(o);
}

TEST(Locale, DecimalCommaLocaleGivesIdenticalResults) {
    const sinew::ForwardResult c = run_arm26("locale_c");
    ASSERT_TRUE(c.ok) << c.message;
    ASSERT_NE(std::setlocale(LC_ALL, kLocale), nullptr);
    char probe[16];
    std::snprintf(probe, sizeof probe, "%.1f", 0.5);
    EXPECT_STREQ(probe, "0,5") << "the locale does not use a decimal comma";
    sinew::ForwardResult de;
    try {
        de = run_arm26("locale_de");
    } catch (...) {
        std::setlocale(LC_ALL, "C");
        throw;
    }
    std::setlocale(LC_ALL, "C");
    ASSERT_TRUE(de.ok) << de.message;
    ASSERT_GT(c.states.rows.size(), 10u);
    ASSERT_EQ(de.states.rows.size(), c.states.rows.size());
    for (std::size_t r = 0; r < c.states.rows.size(); ++r)
        for (std::size_t k = 0; k < c.states.rows[r].size(); ++k)
            ASSERT_EQ(std::memcmp(&de.states.rows[r][k], &c.states.rows[r][k], sizeof(double)), 0)
                << "row " << r << " column " << c.states.labels[k] << ": " << de.states.rows[r][k]
                << " vs " << c.states.rows[r][k];
    const std::string c_file = file_text(c.states_path), de_file = file_text(de.states_path);
    EXPECT_FALSE(c_file.empty());
    EXPECT_EQ(de_file, c_file) << de.states_path << " differs from " << c.states_path;
}

}  // namespace

int main(int argc, char **argv) {
    if (!make_decimal_comma_locale()) {
        std::printf("test_locale: needs the %s locale (Debian's locales: localedef); skipped\n",
                    kLocale);
        return 77;
    }
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
