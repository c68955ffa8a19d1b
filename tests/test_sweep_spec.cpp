// The sweep spec and table without running anything: how values expand into runs, that random
// draws depend on the run alone, and that the table's rows survive a cut and read back.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "model/error.h"
#include "sweep/sweep_spec.h"
#include "sweep/sweep_table.h"
#include "test_support.h"

namespace {

using namespace sinew::sweep;

Spec spec_of(const std::string &json) {
    return parse_spec(json, "test.json");
}

double value(const RunValues &r, const std::string &name) {
    for (const auto &[n, v] : r.values)
        if (n == name) return v.number;
    ADD_FAILURE() << "no value " << name;
    return NAN;
}

// The message of the error parsing this spec throws ("" when none).
std::string spec_error(const std::string &json) {
    try {
        spec_of(json);
    } catch (const sinew::Error &e) {
        return e.what();
    }
    return "";
}

TEST(SweepSpec, ListedValuesNestFirstOutermost) {
    const Spec s = spec_of(R"({"kind": "pole", "fixed": {"duration": 0.2},
        "vary": {"kp": {"grid": [0, 1, 3]}, "seed": {"range": [5, 6]}},
        "metrics": ["max_pole_angle"]})");
    ASSERT_EQ(run_count(s), 6);
    const double kp[] = {0, 0, 0.5, 0.5, 1, 1};
    const double seed[] = {5, 6, 5, 6, 5, 6};
    for (long i = 0; i < 6; ++i) {
        const RunValues r = run_values(s, i);
        EXPECT_EQ(value(r, "kp"), kp[i]) << "run " << i;
        EXPECT_EQ(value(r, "seed"), seed[i]) << "run " << i;
        EXPECT_EQ(value(r, "duration"), 0.2);
    }
    EXPECT_EQ(table_header(s), (std::vector<std::string>{"run", "kp", "seed", "max_pole_angle",
                                                         "status", "message"}));
}

TEST(SweepSpec, RangeStepsDoNotAccumulateRounding) {
    const Spec s = spec_of(
        R"({"kind": "pole", "vary": {"amplitude": {"range": [0, 1, 0.1]}}, "metrics": ["steps"]})");
    ASSERT_EQ(run_count(s), 11);  // 0, 0.1, ..., 1 with 1 included
    for (long k = 0; k < 11; ++k)
        EXPECT_EQ(value(run_values(s, k), "amplitude"), static_cast<double>(k) * 0.1);
}

TEST(SweepSpec, DrawsDependOnTheRunAloneAndRepeatPerCombination) {
    const std::string text = R"({"kind": "pole", "samples": 50, "random_seed": 3,
        "vary": {"seed": [1, 2], "amplitude": {"uniform": [10, 20]},
                 "cocontraction": {"integers": [1, 4]}}, "metrics": ["steps"]})";
    const Spec s = spec_of(text);
    ASSERT_EQ(run_count(s), 100);
    std::set<double> amplitudes, whole;
    for (long i = 0; i < 50; ++i) {
        const RunValues first = run_values(s, i), second = run_values(s, 50 + i);
        // The same draw for sample i of both seeds (common random numbers), from a fresh parse.
        EXPECT_EQ(value(first, "amplitude"), value(second, "amplitude"));
        EXPECT_EQ(value(first, "amplitude"), value(run_values(spec_of(text), i), "amplitude"));
        EXPECT_GE(value(first, "amplitude"), 10);
        EXPECT_LT(value(first, "amplitude"), 20);
        amplitudes.insert(value(first, "amplitude"));
        const double n = value(first, "cocontraction");
        EXPECT_EQ(n, std::floor(n));
        EXPECT_TRUE(n >= 1 && n <= 4) << n;
        whole.insert(n);
    }
    EXPECT_EQ(amplitudes.size(), 50u);
    EXPECT_EQ(whole.size(), 4u);  // 50 draws from 4 values meet them all
    // Another seed draws other values.
    const Spec other = spec_of(R"({"kind": "pole", "random_seed": 4,
        "vary": {"amplitude": {"uniform": [10, 20]}}, "metrics": ["steps"]})");
    EXPECT_NE(value(run_values(other, 0), "amplitude"), value(run_values(s, 0), "amplitude"));
}

TEST(SweepSpec, MistakesAreNamed) {
    EXPECT_NE(spec_error(R"({"kind": "pol", "metrics": ["steps"]})").find("unknown kind 'pol'"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metric": ["steps"]})").find("\"metrics\""),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"], "varry": {}})")
                  .find("unknown key 'varry'"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"], "vary": {"kp": {"grd": [1]}}})")
                  .find("unknown way to vary 'grd'"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"], "vary": {"kp": [1]},
                             "fixed": {"kp": 2}})")
                  .find("'kp' is given twice"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"],
                             "vary": {"kp": {"range": [0, 1, 0]}}})")
                  .find("the step must be > 0"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"],
                             "vary": {"kp": {"range": [0, 1e300]}}})")
                  .find("more than 10^7 values"),
              std::string::npos);
    EXPECT_NE(spec_error(R"({"kind": "pole", "metrics": ["steps"], "vary": {"kp": [1e400]}})")
                  .find("test.json: cannot be read as JSON"),
              std::string::npos);
    EXPECT_NE(spec_error("{\"kind\": \"pole\",").find("test.json: cannot be read as JSON"),
              std::string::npos);
}

TEST(SweepTable, CellsQuoteAndReadBack) {
    const std::vector<std::string> cells{"3", "a,b", "say \"hi\"", "", "two\nlines"};
    const std::string line = csv_line(cells);
    EXPECT_EQ(line, "3,\"a,b\",\"say \"\"hi\"\"\",,two lines\n");
    EXPECT_EQ(csv_cells(line.substr(0, line.size() - 1)),
              (std::vector<std::string>{"3", "a,b", "say \"hi\"", "", "two lines"}));
}

TEST(SweepTable, ResumeDropsACutRowAndRefusesAnotherSpecsTable) {
    const std::string dir = sinew::test::scratch_dir("sweep_table");
    const std::vector<std::string> header{"run", "seed", "status", "message"};
    const std::string path = dir + "/t.csv";
    {
        TableWriter t(path, header, false);
        t.write(csv_line({"2", "3", "ok", ""}));
        t.write(csv_line({"0", "1", "failed", "it fell"}));
    }
    {
        std::ofstream cut(path, std::ios::app);
        cut << "1,2,o";  // a row a kill cut short
    }
    EXPECT_EQ(completed_runs(path, header), (std::set<long>{0, 2}));
    {
        TableWriter t(path, header, true);
        t.write(csv_line({"1", "2", "ok", ""}));
    }
    sort_table(path);
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text, "run,seed,status,message\n0,1,failed,it fell\n1,2,ok,\n2,3,ok,\n");
    EXPECT_THROW(completed_runs(path, {"run", "kp", "status", "message"}), sinew::Error);
    EXPECT_TRUE(completed_runs(dir + "/absent.csv", header).empty());
}

}  // namespace
