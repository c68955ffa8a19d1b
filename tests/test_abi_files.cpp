// The C ABI's file readers (sinew_controls_*, sinew_storage_*): the values of good files against
// the src/io readers they serve, errors that name the file, line and value, the matching of
// controls to a model's inputs, evaluation without allocation, and handles that are freed twice
// or used after free.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "allocation_counter.h"
#include "io/control_set.h"
#include "io/storage.h"
#include "sinew/sinew.h"
#include "test_support.h"

namespace {

using sinew::test::scratch_dir;
using sinew::test::source_path;
using sinew::test::write_scratch_file;

constexpr double kExact = 0.0;   // the ABI returns the reader's own doubles
constexpr double kLine = 1e-15;  // a value on a straight line through two nodes
const std::string kHead = "<?xml version=\"1.0\"?>\n<OpenSimDocument><ControlSet><objects>\n";
const std::string kTail = "</objects></ControlSet></OpenSimDocument>\n";

std::string node(const char *t, const char *v) {
    return std::string("<ControlLinearNode><t>") + t + "</t><value>" + v +
           "</value></ControlLinearNode>";
}

// A ControlLinear from t = 0 (0.2) to t = 1 (0.6), extrapolating or not.
std::string ramp(const char *name, bool extrapolate) {
    return std::string("<ControlLinear name=\"") + name + "\"><extrapolate>" +
           (extrapolate ? "true" : "false") + "</extrapolate><x_nodes>" + node("0", "0.2") +
           node("1", "0.6") + "</x_nodes></ControlLinear>\n";
}

struct Loaded {
    sinew_controls *controls = nullptr;
    sinew_status status = SINEW_ERROR;
    std::string err;
};

Loaded load_controls(const std::string &path, const sinew_model *m = nullptr) {
    Loaded r;
    char err[1024] = "unset";
    r.status = sinew_controls_load(path.c_str(), m, &r.controls, err, sizeof err);
    r.err = err;
    return r;
}

sinew_model *arm26() {
    sinew_model *m = nullptr;
    char err[1024];
    EXPECT_EQ(sinew_model_load(source_path("models/arm26.osim").c_str(), &m, err, sizeof err),
              SINEW_OK)
        << err;
    return m;
}

TEST(AbiControls, ShippedControlSetGivesTheReadersValues) {
    const std::string path = source_path("models/arm26_flexion_controls.xml");
    const sinew::ControlSet reference = sinew::read_control_set(path);
    Loaded r = load_controls(path);
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    ASSERT_EQ(sinew_controls_num(r.controls), reference.size());
    ASSERT_GT(reference.size(), 0);
    std::vector<double> values(static_cast<size_t>(reference.size()));
    int compared = 0;
    for (double t = -0.25; t <= 1.25; t += 0.01) {
        ASSERT_EQ(sinew_controls_eval(r.controls, t, values.data()), SINEW_OK);
        for (int i = 0; i < reference.size(); ++i) {
            EXPECT_NEAR(values[static_cast<size_t>(i)], reference.value(i, t), kExact);
            EXPECT_NEAR(sinew_controls_value(r.controls, i, t), reference.value(i, t), kExact);
            ++compared;
        }
    }
    EXPECT_GT(compared, 100);
    for (int i = 0; i < reference.size(); ++i) {
        const sinew::ControlCurve &c = reference.controls[static_cast<size_t>(i)];
        EXPECT_EQ(sinew_controls_name(r.controls, i), c.name);
        ASSERT_EQ(sinew_controls_num_nodes(r.controls, i), static_cast<int>(c.nodes.size()));
        std::vector<double> t(c.nodes.size()), v(c.nodes.size());
        ASSERT_EQ(sinew_controls_nodes(r.controls, i, t.data(), v.data()), SINEW_OK);
        for (size_t k = 0; k < c.nodes.size(); ++k) {
            EXPECT_EQ(t[k], c.nodes[k].t);
            EXPECT_EQ(v[k], c.nodes[k].value);
        }
    }
    EXPECT_EQ(sinew_controls_name(r.controls, reference.size()), nullptr);
    EXPECT_TRUE(std::isnan(sinew_controls_value(r.controls, -1, 0.0)));
    sinew_controls_free(r.controls);
}

TEST(AbiControls, TimesBeforeAndAfterTheNodes) {
    const std::string dir = scratch_dir("abi_files_times");
    const std::string xml = write_scratch_file(
        dir, "ramps.xml",
        kHead + ramp("line.excitation", true) + ramp("held.excitation", false) + kTail);
    Loaded r = load_controls(xml);
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    EXPECT_EQ(sinew_controls_extrapolate(r.controls, 0), 1);
    EXPECT_EQ(sinew_controls_extrapolate(r.controls, 1), 0);
    EXPECT_EQ(sinew_controls_use_steps(r.controls, 0), 0);
    EXPECT_NEAR(sinew_controls_value(r.controls, 0, 0.5), 0.4, kLine);
    EXPECT_NEAR(sinew_controls_value(r.controls, 0, -1.0), -0.2, kLine);  // the line continued
    EXPECT_NEAR(sinew_controls_value(r.controls, 0, 2.0), 1.0, kLine);
    EXPECT_EQ(sinew_controls_value(r.controls, 1, -1.0), 0.2);  // end values held
    EXPECT_EQ(sinew_controls_value(r.controls, 1, 2.0), 0.6);
    sinew_controls_free(r.controls);

    // A table's columns hold their end values too.
    const std::string sto = write_scratch_file(
        dir, "table.sto",
        "t\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\ta\n0.5\t1\n1.5\t3\n");
    r = load_controls(sto);
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    ASSERT_EQ(sinew_controls_num(r.controls), 1);
    EXPECT_STREQ(sinew_controls_name(r.controls, 0), "a");
    EXPECT_EQ(sinew_controls_value(r.controls, 0, 0.0), 1.0);
    EXPECT_NEAR(sinew_controls_value(r.controls, 0, 1.0), 2.0, kLine);
    EXPECT_EQ(sinew_controls_value(r.controls, 0, 9.0), 3.0);
    sinew_controls_free(r.controls);
}

TEST(AbiControls, ErrorsNameTheFileLineAndValue) {
    const std::string dir = scratch_dir("abi_files_errors");
    Loaded r = load_controls(dir + "/absent.xml");
    EXPECT_EQ(r.status, SINEW_ERROR);
    EXPECT_EQ(r.controls, nullptr);
    EXPECT_NE(r.err.find("absent.xml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cannot open"), std::string::npos) << r.err;

    // Line 4 of the file holds the bad value.
    const std::string bad =
        write_scratch_file(dir, "comma.xml",
                           kHead + "<ControlLinear name=\"BRA.excitation\"><x_nodes>\n" +
                               node("0", "0,5") + "</x_nodes></ControlLinear>\n" + kTail);
    r = load_controls(bad);
    EXPECT_EQ(r.status, SINEW_ERROR);
    EXPECT_NE(r.err.find("comma.xml:4:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'0,5'"), std::string::npos) << r.err;

    const struct {
        const char *file, *text, *expected;
    } cases[] = {
        {"nan.xml", "<ControlConstant name=\"a\"><value>nan</value></ControlConstant>\n",
         "must be finite, got nan"},
        {"nonodes.xml", "<ControlLinear name=\"a\"><x_nodes/></ControlLinear>\n",
         "ControlLinear 'a' has no x_nodes"},
        {"empty.xml", "", "has no ControlLinear or ControlConstant"},
    };
    for (const auto &c : cases) {
        r = load_controls(write_scratch_file(dir, c.file, kHead + c.text + kTail));
        EXPECT_EQ(r.status, SINEW_ERROR) << c.file;
        EXPECT_NE(r.err.find(std::string(c.file) + ":"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    }
    const std::string backwards =
        write_scratch_file(dir, "backwards.sto", "t\nendheader\ntime\ta\n0\t1\n0.5\t1\n0.25\t1\n");
    r = load_controls(backwards);
    EXPECT_EQ(r.status, SINEW_ERROR);
    EXPECT_NE(r.err.find("backwards.sto: row 3: time 0.25 is before the previous row's 0.5"),
              std::string::npos)
        << r.err;
    char err[8] = "unset";
    sinew_controls *c = nullptr;
    EXPECT_EQ(sinew_controls_load(nullptr, nullptr, &c, err, sizeof err), SINEW_ERROR);
    EXPECT_EQ(sinew_controls_load(bad.c_str(), nullptr, &c, nullptr, 0), SINEW_ERROR);
}

TEST(AbiControls, MatchedToTheModelsInputs) {
    sinew_model *m = arm26();
    ASSERT_NE(m, nullptr);
    const int nu = sinew_num_inputs(m);
    ASSERT_GT(nu, 2);
    const std::string dir = scratch_dir("abi_files_map");
    // BIClong by path, TRIlong by its own name, DELT1 is no input of arm26.
    const std::string sto = write_scratch_file(
        dir, "partial.sto",
        "p\nendheader\ntime\t/forceset/BIClong.excitation\tTRIlong\tDELT1\n0\t0.1\t0.2\t0.3\n");
    Loaded r = load_controls(sto, m);
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    EXPECT_EQ(sinew_controls_find(r.controls, "BIClong"), 0);
    EXPECT_STREQ(sinew_controls_target(r.controls, 0), "BIClong");
    EXPECT_EQ(sinew_controls_find(r.controls, "TRIlong"), 1);
    EXPECT_EQ(sinew_controls_find(r.controls, "BRA"), -1);
    std::vector<int> of_input(static_cast<size_t>(nu), -7);
    char err[1024];
    EXPECT_EQ(sinew_controls_map(r.controls, m, 0, of_input.data(), err, sizeof err),
              SINEW_WARNING);
    const std::string lenient = err;
    EXPECT_EQ(lenient.find("no control for inputs "), 0u) << lenient;
    EXPECT_EQ(lenient.find("BIClong"), std::string::npos) << lenient;
    EXPECT_NE(lenient.find("BRA"), std::string::npos) << lenient;
    EXPECT_EQ(lenient.find("DELT1"), std::string::npos) << lenient;  // a column, not an input
    int matched = 0;
    for (int i = 0; i < nu; ++i) {
        const int k = of_input[static_cast<size_t>(i)];
        EXPECT_EQ(k, sinew_controls_find(r.controls, sinew_input_name(m, i)));
        matched += k >= 0;
    }
    EXPECT_EQ(matched, 2);
    EXPECT_EQ(sinew_controls_map(r.controls, m, 1, of_input.data(), err, sizeof err), SINEW_ERROR);
    EXPECT_EQ(lenient, err);
    sinew_controls_free(r.controls);

    // A file none of whose controls names an input is the wrong file, with a model.
    const std::string other =
        write_scratch_file(dir, "other.sto", "o\nendheader\ntime\tDELT1\tDELT2\n0\t1\t1\n");
    r = load_controls(other, m);
    EXPECT_EQ(r.status, SINEW_ERROR);
    EXPECT_EQ(r.controls, nullptr);
    EXPECT_NE(r.err.find("other.sto: no control names an input of the model (TRIlong"),
              std::string::npos)
        << r.err;
    r = load_controls(other);  // without one it reads
    EXPECT_EQ(r.status, SINEW_OK) << r.err;
    sinew_controls_free(r.controls);
    sinew_model_free(m);
}

TEST(AbiControls, EvaluationDoesNotAllocate) {
    Loaded r = load_controls(source_path("models/arm26_flexion_controls.xml"));
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    const int n = sinew_controls_num(r.controls);
    std::vector<double> values(static_cast<size_t>(n));
    double sum = 0;
    int calls = 0;
    const long allocations = allocation_counter::during([&] {
        for (double t = -0.5; t < 1.5; t += 0.001, ++calls) {
            sinew_controls_eval(r.controls, t, values.data());
            for (int i = 0; i < n; ++i) sum += sinew_controls_value(r.controls, i, t);
        }
    });
    EXPECT_EQ(allocations, 0) << "in " << calls << " evaluations";
    EXPECT_GT(calls, 1000);
    EXPECT_TRUE(std::isfinite(sum));
    sinew_controls_free(r.controls);
}

TEST(AbiControls, DoubleFreeAndUseAfterFree) {
    Loaded r = load_controls(source_path("models/arm26_flexion_controls.xml"));
    ASSERT_EQ(r.status, SINEW_OK) << r.err;
    sinew_controls *c = r.controls;
    ASSERT_GT(sinew_controls_num(c), 0);
    sinew_controls_free(c);
    sinew_controls_free(c);  // a second free does nothing
    sinew_controls_free(nullptr);
    double values[16];
    EXPECT_EQ(sinew_controls_num(c), -1);
    EXPECT_EQ(sinew_controls_name(c, 0), nullptr);
    EXPECT_EQ(sinew_controls_find(c, "BIClong"), -1);
    EXPECT_EQ(sinew_controls_eval(c, 0.0, values), SINEW_ERROR);
    EXPECT_TRUE(std::isnan(sinew_controls_value(c, 0, 0.0)));
    EXPECT_EQ(sinew_controls_num_nodes(c, 0), -1);
    EXPECT_EQ(sinew_controls_nodes(c, 0, values, values), SINEW_ERROR);
    // A storage handle is not taken for controls.
    const std::string sto = write_scratch_file(scratch_dir("abi_files_kinds"), "a.sto",
                                               "a\nendheader\ntime\ta\n0\t1\n");
    sinew_storage *s = nullptr;
    char err[512];
    ASSERT_EQ(sinew_storage_load(sto.c_str(), &s, err, sizeof err), SINEW_OK) << err;
    EXPECT_EQ(sinew_controls_num(reinterpret_cast<sinew_controls *>(s)), -1);
    EXPECT_EQ(sinew_storage_num_rows(s), 1);
    sinew_storage_free(s);
}

TEST(AbiStorage, TableReadAsTheReaderReadsIt) {
    const std::string dir = scratch_dir("abi_files_storage");
    const std::string path = write_scratch_file(
        dir, "motion.sto",
        "trial\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nmade by a test\nendheader\n"
        "time\tr_elbow_flex\tBIClong.activation\n0\t10\t0.1\n0.5\t20\t0.2\n1\t40\t0.3\n");
    const sinew::Storage reference = sinew::read_storage(path);
    sinew_storage *s = nullptr;
    char err[1024];
    ASSERT_EQ(sinew_storage_load(path.c_str(), &s, err, sizeof err), SINEW_OK) << err;
    ASSERT_EQ(sinew_storage_num_rows(s), reference.num_rows());
    ASSERT_EQ(sinew_storage_num_columns(s), reference.num_columns());
    EXPECT_STREQ(sinew_storage_name(s), "trial");
    EXPECT_EQ(sinew_storage_version(s), 1);
    EXPECT_EQ(sinew_storage_declared_rows(s), 3);
    EXPECT_EQ(sinew_storage_in_degrees(s), 1);
    ASSERT_EQ(sinew_storage_num_comments(s), 1);
    EXPECT_STREQ(sinew_storage_comment(s, 0), "made by a test");
    EXPECT_EQ(sinew_storage_column_index(s, "BIClong.activation"), 2);
    EXPECT_EQ(sinew_storage_column_index(s, "TRIlong.activation"), -1);
    EXPECT_STREQ(sinew_storage_column_name(s, 0), "time");
    std::vector<double> row(static_cast<size_t>(reference.num_columns()));
    for (int r = 0; r < reference.num_rows(); ++r) {
        EXPECT_EQ(sinew_storage_time(s, r), reference.time(r));
        ASSERT_EQ(sinew_storage_row(s, r, row.data()), SINEW_OK);
        for (int col = 0; col < reference.num_columns(); ++col) {
            EXPECT_EQ(row[static_cast<size_t>(col)], reference.rows[r][col]);
            EXPECT_EQ(sinew_storage_value(s, r, col), reference.rows[r][col]);
        }
    }
    EXPECT_TRUE(std::isnan(sinew_storage_time(s, 3)));
    EXPECT_TRUE(std::isnan(sinew_storage_value(s, 0, 3)));
    EXPECT_NEAR(sinew_storage_interpolate(s, 1, 0.75), 30.0, kLine);
    EXPECT_EQ(sinew_storage_interpolate(s, 1, -1.0), 10.0);  // end values held
    EXPECT_EQ(sinew_storage_interpolate(s, 1, 5.0), 40.0);
    sinew_storage_free(s);
    sinew_storage_free(s);
    EXPECT_EQ(sinew_storage_num_rows(s), -1);
    EXPECT_EQ(sinew_storage_column_name(s, 0), nullptr);
    EXPECT_EQ(sinew_storage_row(s, 0, row.data()), SINEW_ERROR);
    EXPECT_TRUE(std::isnan(sinew_storage_interpolate(s, 1, 0.0)));

    const std::string bad =
        write_scratch_file(dir, "cell.sto", "c\nendheader\ntime\ta\n0\t1\n0.1\t2,5\n");
    EXPECT_EQ(sinew_storage_load(bad.c_str(), &s, err, sizeof err), SINEW_ERROR);
    EXPECT_EQ(s, nullptr);
    EXPECT_NE(std::string(err).find("cell.sto:5: column 2 (a): '2,5' is not a number"),
              std::string::npos)
        << err;
}

}  // namespace
