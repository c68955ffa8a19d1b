// Numbers are read and written the same whatever the process locale: arm26 loaded and run
// under a decimal-comma locale (de_DE.UTF-8, as MATLAB, Octave or Python may set it) gives the
// same results, to the bit, as under the C locale; so do a ControlSet read through the C ABI
// and a CLI option's value. The locale is generated into the build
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
#include <vector>

#include "options/options.h"
#include "plant/load_options.h"
#include "sinew/sinew.h"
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

// Runs f with the decimal-comma locale set, restoring the C locale even when f throws.
template <typename F>
auto in_decimal_comma_locale(F &&f) {
    EXPECT_NE(std::setlocale(LC_ALL, kLocale), nullptr);
    try {
        auto result = f();
        std::setlocale(LC_ALL, "C");
        return result;
    } catch (...) {
        std::setlocale(LC_ALL, "C");
        throw;
    }
}

// Every control's value at t = 0, 0.01, ... 1.2, through the C ABI's reader.
std::vector<double> controls_through_the_abi(const std::string &path) {
    sinew_controls *c = nullptr;
    char err[1024];
    EXPECT_EQ(sinew_controls_load(path.c_str(), nullptr, &c, err, sizeof err), SINEW_OK) << err;
    std::vector<double> values;
    for (int k = 0; k <= 120; ++k)
        for (int i = 0; i < sinew_controls_num(c); ++i)
            values.push_back(sinew_controls_value(c, i, 0.01 * k));
    sinew_controls_free(c);
    return values;
}

TEST(Locale, ControlSetThroughTheAbiReadsTheSame) {
    const std::string path = sinew::test::source_path("models/arm26_flexion_controls.xml");
    const std::vector<double> c = controls_through_the_abi(path);
    const std::vector<double> de =
        in_decimal_comma_locale([&] { return controls_through_the_abi(path); });
    ASSERT_GT(c.size(), 120u);
    ASSERT_EQ(de.size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i)
        ASSERT_EQ(std::memcmp(&de[i], &c[i], sizeof(double)), 0)
            << i << ": " << de[i] << " vs " << c[i];
}

TEST(Locale, CliOptionValuesReadTheSame) {
    sinew::cli::Command command;
    command.name = "forward";
    sinew::cli::Option tolerance;
    tolerance.name = "tolerance";
    tolerance.kind = sinew::cli::Kind::Number;
    tolerance.min = 0;
    tolerance.min_exclusive = true;
    command.options.push_back(tolerance);
    std::string program = "sinew", option = "--tolerance", value = "2.5e-7";
    char *argv[] = {program.data(), option.data(), value.data()};
    const double c = sinew::cli::parse(command, 3, argv, 1).number("tolerance", 0);
    const double de = in_decimal_comma_locale(
        [&] { return sinew::cli::parse(command, 3, argv, 1).number("tolerance", 0); });
    EXPECT_EQ(c, 2.5e-7);
    EXPECT_EQ(std::memcmp(&de, &c, sizeof c), 0) << de << " vs " << c;
    // The decimal comma stays a mistake, whatever the locale.
    std::string comma = "2,5";
    char *bad[] = {program.data(), option.data(), comma.data()};
    EXPECT_THROW(in_decimal_comma_locale([&] { return sinew::cli::parse(command, 3, bad, 1); }),
                 sinew::cli::UsageError);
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
