// The command-line parser: declared options are parsed and checked (kind, finite, range,
// choices), unknown ones name the closest known option, and the usage lists every option.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "options/options.h"

using namespace sinew::cli;

namespace {

Command sample_command() {
    Option tolerance{"tolerance", Kind::Number, "TOL", "1e-5", "error tolerance", 0, 1, true, {}};
    Option steps{"max-steps", Kind::Integer, "N", "20000", "step limit", 1, 1e9, false, {}};
    Option method{"integrator", Kind::Choice, "", "rk", "integrator", 0, 0, false, {"rk", "bdf"}};
    Option quiet{"quiet", Kind::Flag, "", "", "no output", 0, 0, false, {}};
    Option model{"model", Kind::Text, "FILE", "", "the model", 0, 0, false, {}};
    return Command{"run", "[SETUP]", "runs", 0, 1, {tolerance, steps, method, quiet, model}, ""};
}

// Parses the words after "sinew run".
Args parse_words(std::vector<std::string> words) {
    words.insert(words.begin(), {"sinew", "run"});
    std::vector<char *> argv;
    for (auto &w : words) argv.push_back(w.data());
    return parse(sample_command(), static_cast<int>(argv.size()), argv.data(), 2);
}

// The UsageError message for these words ("" when they parse).
std::string error_of(const std::vector<std::string> &words) {
    try {
        parse_words(words);
    } catch (const UsageError &e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(CliOptions, ParsesValuesFlagsAndPositionals) {
    Args a = parse_words({"setup.xml", "--tolerance", "1e-8", "--max-steps=50", "--quiet",
                          "--integrator", "bdf", "--model", "-m.osim"});
    ASSERT_EQ(a.positional, std::vector<std::string>{"setup.xml"});
    EXPECT_EQ(a.number("tolerance", 0), 1e-8);
    EXPECT_EQ(a.integer("max-steps", 0), 50);
    EXPECT_TRUE(a.has("quiet"));
    EXPECT_EQ(*a.text("integrator"), "bdf");
    EXPECT_EQ(*a.text("model"), "-m.osim");  // a value may start with '-'
    EXPECT_EQ(a.number("absent", 3.5), 3.5);
    EXPECT_FALSE(a.help);
    EXPECT_TRUE(parse_words({"-h"}).help);
    EXPECT_TRUE(parse_words({"--tolerance", "1e-6", "--help"}).help);
}

TEST(CliOptions, ShortNameStandsForItsOption) {
    Command c = sample_command();
    c.options[4].short_name = 'm';  // -m FILE is --model FILE
    std::vector<std::string> words = {"sinew", "run", "-m", "a.osim", "--model", "-m"};
    std::vector<char *> argv;
    for (auto &w : words) argv.push_back(w.data());
    Args a = parse(c, static_cast<int>(argv.size()), argv.data(), 2);
    EXPECT_EQ(*a.text("model"), "-m");  // the value of --model, not the short name
    ASSERT_EQ(a.values.size(), 2u);
    EXPECT_EQ(a.values[0].second, "a.osim");
    EXPECT_NE(usage(c).find("-m, --model FILE"), std::string::npos) << usage(c);
    EXPECT_NE(error_of({"-m", "x"}).find("unknown option -m"), std::string::npos);  // no 'm' here
}

TEST(CliOptions, RefusesBadValuesNamingTheRange) {
    EXPECT_EQ(error_of({"--tolerance", "0"}),
              "--tolerance 0: out of range (allowed: a number > 0 and <= 1)");
    EXPECT_EQ(error_of({"--tolerance", "nan"}),
              "--tolerance nan: must be a finite number (allowed: a number > 0 and <= 1)");
    EXPECT_EQ(error_of({"--tolerance", "1e400"}),
              "--tolerance 1e400: must be a finite number (allowed: a number > 0 and <= 1)");
    EXPECT_EQ(error_of({"--tolerance", "small"}),
              "--tolerance small: not a number (allowed: a number > 0 and <= 1)");
    EXPECT_EQ(error_of({"--max-steps", "0"}),
              "--max-steps 0: out of range (allowed: a whole number from 1 to 1e+09)");
    EXPECT_EQ(error_of({"--max-steps", "2.5"}),
              "--max-steps 2.5: must be a whole number (allowed: a whole number from 1 to 1e+09)");
    EXPECT_EQ(error_of({"--integrator", "euler"}), "--integrator euler: must be one of rk, bdf");
    EXPECT_EQ(error_of({"--quiet=1"}), "--quiet takes no value");
    EXPECT_EQ(error_of({"--tolerance"}), "--tolerance needs a value (TOL)");
    EXPECT_EQ(error_of({"--tolerence", "1"}),
              "unknown option --tolerence (did you mean --tolerance?)");
    EXPECT_EQ(error_of({"--xyz", "1"}), "unknown option --xyz");
    EXPECT_EQ(error_of({"-q"}), "unknown option -q (options start with --)");
    EXPECT_EQ(error_of({"a", "b"}), "expected [SETUP], got 2 argument(s) ('a'...)");
    EXPECT_EQ(error_of({"--tolerance", "0.5"}), "");
}

TEST(CliOptions, UsageListsEveryOptionWithItsDefault) {
    const std::string text = usage(sample_command());
    EXPECT_EQ(text.rfind("usage: sinew run [SETUP] [options]\n", 0), 0u) << text;
    for (const char *line : {"--tolerance TOL", "(default: 1e-5)", "--max-steps N",
                             "--integrator rk|bdf", "--quiet", "--model FILE", "-h, --help"})
        EXPECT_NE(text.find(line), std::string::npos) << line << " missing from\n" << text;
    for (size_t start = 0, end; start < text.size(); start = end + 1) {
        end = text.find('\n', start);
        EXPECT_LE(end - start, 100u) << text.substr(start, end - start);
    }
}

TEST(CliOptions, ClosestNameIsCloseOrNothing) {
    const std::vector<std::string> names{"forward", "info", "compare", "analyze"};
    EXPECT_EQ(closest("forwrd", names), "forward");
    EXPECT_EQ(closest("analyse", names), "analyze");
    EXPECT_EQ(closest("inof", names), "info");
    EXPECT_EQ(closest("banana", names), "");
}
