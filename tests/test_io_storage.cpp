// Storage (.sto/.mot) reading, writing and streaming, against OpenSim's own files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/storage.h"
#include "model/error.h"
#include "test_support.h"

using sinew::Storage;
using sinew::test::reference_path;
using sinew::test::scratch_dir;
using sinew::test::write_scratch_file;

namespace {

std::string slurp(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The message of the sinew::Error that f throws ("" if it throws none).
template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const sinew::Error &e) {
        return e.what();
    }
    return "";
}

const std::string kForward = "opensim-core/HEAD/Forward/";
const std::string kFD = "opensim-models/CMC_tutorial/OutputReference/ForwardDynamics/";
const std::string kSO = "opensim-models/CMC_tutorial/OutputReference/StaticOptimization/";

}  // namespace

// Every .sto/.mot in the reference folder reads, and its row count matches its header.
TEST(IoStorage, ReadsEveryReferenceFile) {
    SINEW_REQUIRE_REFERENCE("opensim-core", "opensim-models", "opensim41");
    int files = 0;
    for (const auto &entry : std::filesystem::recursive_directory_iterator(reference_path(""))) {
        std::string ext = entry.path().extension().string();
        if (ext != ".sto" && ext != ".mot") continue;
        SCOPED_TRACE(entry.path().string());
        Storage s = sinew::read_storage(entry.path().string());
        EXPECT_GT(s.num_rows(), 0);
        EXPECT_GE(s.num_columns(), 2);
        EXPECT_EQ(s.labels[0], "time");
        EXPECT_EQ(s.num_rows(), s.declared_rows);
        EXPECT_FALSE(s.name.empty());
        for (const auto &row : s.rows) ASSERT_EQ(row.size(), s.labels.size());
        EXPECT_TRUE(sinew::times_nondecreasing(s));
        ++files;
    }
    EXPECT_GE(files, 30);  // 31 in the snapshot of 2024
}

TEST(IoStorage, ForwardStandardHeaderAndValues) {
    // Version-0 header (name, nRows, nColumns, endheader), 20-decimal values.
    Storage s = sinew::read_storage(sinew::test::data_path(kForward + "std_arm26_states.sto"));
    EXPECT_EQ(s.name, "arm26_states");
    EXPECT_EQ(s.version, 0);
    EXPECT_FALSE(s.in_degrees);
    EXPECT_EQ(s.num_rows(), 389);
    EXPECT_EQ(s.num_columns(), 17);
    EXPECT_TRUE(s.comments.empty());
    EXPECT_EQ(s.labels[2], "r_elbow_flex");
    EXPECT_EQ(s.labels[16], "BRA.fiber_length");
    EXPECT_EQ(s.column("TRIlong.activation"), 5);
    EXPECT_EQ(s.column("nothing"), -1);
    EXPECT_EQ(s.rows[0][5], 0.01);
    EXPECT_EQ(s.rows[1][0], 1e-8);
    EXPECT_EQ(s.rows[1][1], -0.00000000000010384189);
    EXPECT_EQ(s.rows.back()[0], 1.0);
    // Elbow at 1 s: 89.61 deg (README).
    EXPECT_NEAR(s.rows.back()[2] * 180 / 3.14159265358979323846, 89.61, 0.01);
}

TEST(IoStorage, HeaderQuirks) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/CMC/arm26_InverseKinematics.mot",
                            kFD + "PhysiologicalResults/arm26_states_degrees.mot",
                            kSO + "PhysiologicalResults/arm26_StaticOptimization_force.sto");
    // Trailing tabs on every header line.
    Storage init = sinew::read_storage(reference_path(kForward + "arm26_InitialStates.sto"));
    EXPECT_EQ(init.name, "S26pre_CMC_states");
    EXPECT_EQ(init.num_rows(), 1);
    EXPECT_EQ(init.num_columns(), 17);
    EXPECT_EQ(init.rows[0][6], 0.134);

    // SIMM .mot without a version line: in degrees.
    Storage ik =
        sinew::read_storage(reference_path("opensim-core/HEAD/CMC/arm26_InverseKinematics.mot"));
    EXPECT_EQ(ik.version, 0);
    EXPECT_TRUE(ik.in_degrees);
    EXPECT_EQ(ik.name, "inverse kinematics");
    EXPECT_EQ(ik.num_rows(), 121);
    EXPECT_EQ(ik.num_columns(), 12);
    EXPECT_EQ(ik.rows.back()[2], 90.10762135);

    // Version 1 with inDegrees=yes and a SIMM block kept as comments.
    Storage mot =
        sinew::read_storage(reference_path(kFD + "PhysiologicalResults/arm26_states_degrees.mot"));
    EXPECT_EQ(mot.version, 1);
    EXPECT_TRUE(mot.in_degrees);
    EXPECT_EQ(mot.num_rows(), 348);
    ASSERT_EQ(mot.comments.size(), 7u);
    EXPECT_EQ(mot.comments[1], "# SIMM Motion File Header:");
    EXPECT_EQ(mot.comments[6], "range 0.000000 1.000000");
    EXPECT_EQ(mot.rows.back()[2], 84.15307957);

    // Description lines before endheader.
    Storage so = sinew::read_storage(
        reference_path(kSO + "PhysiologicalResults/arm26_StaticOptimization_force.sto"));
    EXPECT_EQ(so.name, "Static Optimization");
    ASSERT_EQ(so.comments.size(), 2u);
    EXPECT_EQ(so.comments[0], "This file contains static optimization results.");
    EXPECT_EQ(so.comments[1], "");
    EXPECT_EQ(so.rows[0][0], -0.0000002);

    // 4.x column labels.
    Storage v4 = sinew::read_storage(reference_path("opensim41/arm26_SO_tol1e-8_states.sto"));
    EXPECT_EQ(v4.num_rows(), 827);
    EXPECT_EQ(v4.labels[3], "/jointset/r_elbow/r_elbow_flex/value");
}

// Reading an OpenSim 4 file and writing it at the tool's output precision gives the same bytes.
TEST(IoStorage, RewritesOpenSimFilesByteForByte) {
    SINEW_REQUIRE_REFERENCE("opensim41", "opensim-models", "opensim-core/HEAD/CMC");
    struct Case {
        std::string file;
        int precision;
    };
    const Case cases[] = {
        {"opensim41/arm26_SO_tol1e-3_states.sto", 10},
        {"opensim41/arm26_SO_tol1e-5_states.sto", 10},
        {"opensim41/arm26_SO_tol1e-8_states.sto", 10},
        {kFD + "PhysiologicalResults/arm26_states.sto", 8},
        {kFD + "PhysiologicalResults/arm26_controls.sto", 8},
        {kFD + "PhysiologicalResults/arm26_states_degrees.mot", 8},
        {kFD + "NonphysiologicalResults/arm26_states.sto", 8},
        {kSO + "PhysiologicalResults/arm26_StaticOptimization_force.sto", 8},
        {"opensim-core/HEAD/CMC/std_arm26_states.sto", 8},
    };
    std::string dir = scratch_dir("io_storage_rewrite");
    for (const Case &c : cases) {
        SCOPED_TRACE(c.file);
        std::string original = slurp(reference_path(c.file));
        ASSERT_FALSE(original.empty());
        Storage s = sinew::parse_storage(original, c.file);
        EXPECT_EQ(sinew::format_storage(s, c.precision), original);
        std::string out = dir + "/" + std::filesystem::path(c.file).filename().string();
        sinew::write_storage(out, s, c.precision);
        EXPECT_EQ(slurp(out), original);
    }
}

TEST(IoStorage, SimmHeaderMatchesOpenSims) {
    SINEW_REQUIRE_REFERENCE(kFD + "PhysiologicalResults/arm26_states_degrees.mot");
    std::string file = kFD + "PhysiologicalResults/arm26_states_degrees.mot";
    std::string original = slurp(reference_path(file));
    Storage s = sinew::parse_storage(original, file);
    std::vector<std::string> read_comments = s.comments;
    s.comments.clear();
    s.in_degrees = false;
    sinew::set_simm_header(s);
    EXPECT_TRUE(s.in_degrees);
    EXPECT_EQ(s.comments, read_comments);
    EXPECT_EQ(sinew::format_storage(s, 8), original);
}

TEST(IoStorage, WriteReadRoundTrip) {
    Storage s;
    s.name = "round trip";
    s.labels = {"time", "a", "b", "c"};
    s.comments = {"a description line"};
    const double specials[] = {0.0,
                               -0.0,
                               1e-300,
                               4.9e-324,
                               -1.7976931348623157e308,
                               1.0 / 3.0,
                               -2.0 / 3.0,
                               123456.789012345678};
    double t = 0;
    for (double x : specials) {
        s.rows.push_back({t, x, std::sqrt(2.0) * (t + 1), std::nextafter(x, 1.0)});
        t += 0.1;
    }
    std::string path = scratch_dir("io_storage_roundtrip") + "/exact.sto";
    sinew::write_storage(path, s, sinew::kRoundTripPrecision);
    Storage r = sinew::read_storage(path);
    EXPECT_EQ(r.name, s.name);
    EXPECT_EQ(r.labels, s.labels);
    EXPECT_EQ(r.comments, s.comments);
    EXPECT_EQ(r.version, 1);
    ASSERT_EQ(r.num_rows(), s.num_rows());
    for (int i = 0; i < s.num_rows(); ++i) {
        for (int j = 0; j < s.num_columns(); ++j) {
            // Bit-exact, including the sign of zero.
            EXPECT_EQ(std::memcmp(&r.rows[i][j], &s.rows[i][j], sizeof(double)), 0)
                << "row " << i << " column " << j << ": " << s.rows[i][j];
        }
    }

    // Fixed 20-decimal output (OpenSim's high-precision setting) is exact for |x| in [0.1, 1e5).
    Storage f;
    f.name = "fixed";
    f.labels = {"time", "x"};
    for (int i = 0; i < 200; ++i) {
        double x = 0.1 + i * 0.0731234567891234;
        f.rows.push_back({i * 1e-3 + 0.5, x * (i % 2 ? -1 : 1)});
    }
    std::string fixed = scratch_dir("io_storage_roundtrip") + "/fixed20.sto";
    sinew::write_storage(fixed, f, 20);
    Storage g = sinew::read_storage(fixed);
    ASSERT_EQ(g.num_rows(), 200);
    for (int i = 0; i < 200; ++i) {
        EXPECT_EQ(g.rows[i][1], f.rows[i][1]);
        EXPECT_EQ(g.rows[i][0], f.rows[i][0]);
    }

    // NaN and infinities survive (printed as nan/inf, as printf does).
    Storage n;
    n.name = "nan";
    n.labels = {"time", "x", "y"};
    n.rows = {{0, std::numeric_limits<double>::quiet_NaN(), -INFINITY}};
    Storage m = sinew::parse_storage(sinew::format_storage(n, 8), "nan.sto");
    EXPECT_TRUE(std::isnan(m.rows[0][1]));
    EXPECT_EQ(m.rows[0][2], -INFINITY);
}

TEST(IoStorage, NumberFormatIsOpenSims) {
    Storage s;
    s.name = "fmt";
    s.labels = {"time", "x"};
    s.rows = {{0, -0.29040154}, {1, 1234.5}};
    std::string text = sinew::format_storage(s, 8);
    EXPECT_EQ(text,
              "fmt\nversion=1\nnRows=2\nnColumns=2\ninDegrees=no\nendheader\ntime\tx\n"
              "      0.00000000\t     -0.29040154\n      1.00000000\t   1234.50000000\n");
    EXPECT_NE(sinew::format_storage(s, 0).find("       0\t      -0\n"), std::string::npos);
    EXPECT_THROW(sinew::format_storage(s, 41), sinew::Error);
    EXPECT_THROW(sinew::format_storage(s, -2), sinew::Error);
}

TEST(IoStorage, WhitespaceSeparatedAndCrlf) {
    Storage s = sinew::parse_storage(
        "demo\r\nversion=1\r\nnRows=2\r\nnColumns=3\r\ninDegrees=no\r\nendheader\r\n"
        "time a b\r\n0 1 2\r\n\r\n 0.5   +3e-1\t-4 \r\n",
        "demo.sto");
    EXPECT_EQ(s.labels, (std::vector<std::string>{"time", "a", "b"}));
    ASSERT_EQ(s.num_rows(), 2);
    EXPECT_EQ(s.rows[1][1], 0.3);
    EXPECT_EQ(s.rows[1][2], -4);
    // A version-0 .sto stays in radians; a version-0 .mot is in degrees.
    const std::string v0 = "x\nnRows=1\nnColumns=2\nendheader\ntime\tq\n0\t1\n";
    EXPECT_FALSE(sinew::parse_storage(v0, "x.sto").in_degrees);
    EXPECT_TRUE(sinew::parse_storage(v0, "x.MOT").in_degrees);
    EXPECT_TRUE(
        sinew::parse_storage("x\nAngles are in degrees.\nendheader\ntime\tq\n0\t1\n", "x.sto")
            .in_degrees);
}

TEST(IoStorage, BadFilesGiveLocatedMessages) {
    auto parse = [](const std::string &text) {
        return error_of([&] { sinew::parse_storage(text, "bad.sto"); });
    };
    const std::string head = "bad\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\n";

    std::string m = parse("");
    EXPECT_NE(m.find("bad.sto"), std::string::npos) << m;
    EXPECT_NE(m.find("empty"), std::string::npos) << m;

    m = parse("bad\nnRows=1\nnColumns=2\ntime\tx\n0\t1\n");
    EXPECT_NE(m.find("bad.sto:5:"), std::string::npos) << m;
    EXPECT_NE(m.find("endheader"), std::string::npos) << m;

    m = parse(head + "time\ta\tb\n0\t1\t2\n0.1\t1\n");
    EXPECT_NE(m.find("bad.sto:9:"), std::string::npos) << m;
    EXPECT_NE(m.find("row has 2 values, expected 3"), std::string::npos) << m;

    m = parse(head + "time\ta\tb\n0\t1\t2\n0.1\t1\t2\t3\n");
    EXPECT_NE(m.find("bad.sto:9: row has 4 values"), std::string::npos) << m;

    m = parse(head + "time\ta\tb\n0\t1\tabc\n");
    EXPECT_NE(m.find("bad.sto:8:"), std::string::npos) << m;
    EXPECT_NE(m.find("column 3 (b)"), std::string::npos) << m;
    EXPECT_NE(m.find("'abc' is not a number"), std::string::npos) << m;

    m = parse(head + "time\ta\tb\n0\t1,5\t2\n");
    EXPECT_NE(m.find("'1,5' is not a number"), std::string::npos) << m;

    m = parse(head + "\n\n");
    EXPECT_NE(m.find("no column label line"), std::string::npos) << m;

    m = parse(head + "time\ta\n0\t1\n");
    EXPECT_NE(m.find("bad.sto:7:"), std::string::npos) << m;
    EXPECT_NE(m.find("nColumns=3 but the label line has 2"), std::string::npos) << m;

    m = parse(head + "t\ta\tb\n0\t1\t2\n");
    EXPECT_NE(m.find("first column label must be 'time'"), std::string::npos) << m;

    m = parse("bad\ninDegrees=maybe\nendheader\ntime\n0\n");
    EXPECT_NE(m.find("bad.sto:2: inDegrees must be yes or no, got 'maybe'"), std::string::npos)
        << m;

    m = parse("bad\nnRows=many\nendheader\ntime\n0\n");
    EXPECT_NE(m.find("bad.sto:2: nRows"), std::string::npos) << m;

    m = error_of([] { sinew::read_storage("/nonexistent/dir/x.sto"); });
    EXPECT_NE(m.find("/nonexistent/dir/x.sto"), std::string::npos) << m;
}

TEST(IoStorage, Interpolate) {
    Storage s;
    s.labels = {"time", "x"};
    s.rows = {{0.0, 0.0}, {1.0, 10.0}, {1.0, 20.0}, {3.0, 0.0}};
    EXPECT_EQ(sinew::interpolate(s, 1, 0.0), 0.0);
    EXPECT_DOUBLE_EQ(sinew::interpolate(s, 1, 0.25), 2.5);
    EXPECT_EQ(sinew::interpolate(s, 1, 1.0), 20.0);  // repeated time: the later row
    EXPECT_DOUBLE_EQ(sinew::interpolate(s, 1, 2.0), 10.0);
    EXPECT_EQ(sinew::interpolate(s, 1, -5.0), 0.0);  // held, not extrapolated
    EXPECT_EQ(sinew::interpolate(s, 1, 9.0), 0.0);
    EXPECT_TRUE(std::isnan(sinew::interpolate(s, 2, 0.5)));
    EXPECT_TRUE(std::isnan(sinew::interpolate(Storage{}, 0, 0.5)));

    // On the reference file: exact at a row's time, between neighbours at midpoints.
    Storage ref = sinew::read_storage(sinew::test::data_path(kForward + "std_arm26_states.sto"));
    for (int i = 100; i < 110; ++i) {
        EXPECT_EQ(sinew::interpolate(ref, 2, ref.time(i)), ref.rows[i][2]);
        double mid = 0.5 * (ref.time(i) + ref.time(i + 1));
        EXPECT_NEAR(sinew::interpolate(ref, 2, mid), 0.5 * (ref.rows[i][2] + ref.rows[i + 1][2]),
                    1e-14);
    }
}

TEST(IoStorage, DegreesConversion) {
    SINEW_REQUIRE_REFERENCE(kFD + "PhysiologicalResults/arm26_states_degrees.mot",
                            kFD + "PhysiologicalResults/arm26_states.sto");
    Storage mot =
        sinew::read_storage(reference_path(kFD + "PhysiologicalResults/arm26_states_degrees.mot"));
    Storage sto =
        sinew::read_storage(reference_path(kFD + "PhysiologicalResults/arm26_states.sto"));
    ASSERT_EQ(mot.num_rows(), sto.num_rows());
    EXPECT_EQ(sinew::convert_to_radians(mot), 4);  // 2 coordinates, 2 speeds
    EXPECT_FALSE(mot.in_degrees);
    EXPECT_EQ(sinew::convert_to_radians(mot), 0);  // already radians
    // Both files carry 8 decimals: the degrees file is the finer one for angles.
    for (int i = 0; i < sto.num_rows(); ++i) {
        for (int c = 1; c < sto.num_columns(); ++c) {
            ASSERT_NEAR(mot.rows[i][c], sto.rows[i][c], 6e-9) << "row " << i << " col " << c;
        }
    }
    EXPECT_TRUE(sinew::looks_rotational("/jointset/r_elbow/r_elbow_flex/speed"));
    EXPECT_TRUE(sinew::looks_rotational("r_elbow_flex_u"));
    EXPECT_FALSE(sinew::looks_rotational("pelvis_tx"));
    EXPECT_FALSE(sinew::looks_rotational("pelvis_ty_u"));
    EXPECT_FALSE(sinew::looks_rotational("BIClong.activation"));
    EXPECT_FALSE(sinew::looks_rotational("/forceset/BIClong/fiber_length"));
    EXPECT_FALSE(sinew::looks_rotational("time"));
    EXPECT_EQ(sinew::convert_to_degrees(mot), 4);
    EXPECT_TRUE(mot.in_degrees);
    EXPECT_NEAR(mot.rows.back()[2], 84.15307957, 1e-12);
}

// The writer keeps a readable file while it runs and ends byte-identical to write_storage's.
TEST(IoStorage, StreamingWriter) {
    std::string dir = scratch_dir("io_storage_writer");
    Storage ref = sinew::read_storage(sinew::test::data_path(kForward + "std_arm26_states.sto"));
    const std::string path = dir + "/stream.sto";
    {
        sinew::StorageWriter w(path, ref.name, ref.labels, false, 8, 1, {"streamed"});
        for (int i = 0; i < 100; ++i) w.write_row(ref.rows[i]);
        EXPECT_EQ(w.rows_written(), 100);
        // Mid-run: the file reads (padded nRows) with the 100 rows so far.
        Storage mid = sinew::read_storage(path);
        EXPECT_EQ(mid.num_rows(), 100);
        EXPECT_EQ(mid.declared_rows, 100);
        EXPECT_EQ(mid.comments, std::vector<std::string>{"streamed"});
        EXPECT_NE(slurp(path).find("nRows=100       \n"), std::string::npos);
        for (int i = 100; i < ref.num_rows(); ++i) w.write_row(ref.rows[i]);
        w.close();
        w.close();  // twice is harmless
        EXPECT_THROW(w.write_row(ref.rows[0]), sinew::Error);
    }
    Storage expected = ref;
    expected.comments = {"streamed"};
    EXPECT_EQ(slurp(path), sinew::format_storage(expected, 8));
    EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

    // The destructor finishes a file whose run ended by an exception.
    const std::string path2 = dir + "/aborted.sto";
    try {
        sinew::StorageWriter w(path2, "aborted", {"time", "x"}, false, 10, 7);
        for (int i = 0; i < 20; ++i) {
            double row[2] = {i * 0.1, i * i * 1.0};
            w.write_row(row);
        }
        throw std::runtime_error("integrator failed");
    } catch (const std::runtime_error &) {
    }
    Storage aborted = sinew::read_storage(path2);
    EXPECT_EQ(aborted.num_rows(), 20);
    EXPECT_EQ(aborted.declared_rows, 20);
    EXPECT_EQ(aborted.rows[19][1], 361.0);
    EXPECT_NE(slurp(path2).find("\nnRows=20\nnColumns=2\n"), std::string::npos);

    EXPECT_THROW(sinew::StorageWriter("/nonexistent/dir/x.sto", "x", {"time"}), sinew::Error);
    EXPECT_THROW(sinew::StorageWriter(dir + "/y.sto", "x", {"t", "a"}), sinew::Error);
}
