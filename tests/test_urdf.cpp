// URDF skeletons with the muscle sidecar: models/arm26.urdf + models/arm26_muscles.xml against
// models/arm26.osim (trajectory, path lengths, moment arms), export-urdf round trips and
// refusals, the URDF joint mapping against direct kinematics, and errors for bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "io/model_reader.h"
#include "io/urdf_reader.h"
#include "io/urdf_writer.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/plant.h"
#include "test_support.h"
#include "tools/export_urdf.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

constexpr double kTrajectoryTolerance = 1e-9;  // rad, both joints, every reported row
constexpr double kPathTolerance = 1e-12;       // m, lengths and moment arms

ForwardResult run_arm(const std::string &model, const std::string &name) {
    ForwardOptions o;
    o.model_file = model;
    o.controls_file =
        test::data_path("opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml");
    o.tolerance = 1e-10;
    o.report_interval = 0.01;
    o.initial_time = 0;
    o.final_time = 1;
    o.results_directory = test::scratch_dir("urdf");
    o.name = name;
    o.quiet = true;
    return run_forward(o);
}

// Max |difference| of the two coordinate columns over all rows; fails if nothing compared.
double max_coordinate_difference(const Storage &a, const Storage &b, int &rows) {
    EXPECT_EQ(a.labels, b.labels);
    EXPECT_EQ(a.rows.size(), b.rows.size());
    double worst = 0;
    rows = 0;
    for (std::size_t i = 0; i < std::min(a.rows.size(), b.rows.size()); ++i) {
        EXPECT_EQ(a.rows[i][0], b.rows[i][0]);
        for (const char *c : {"r_shoulder_elev", "r_elbow_flex"}) {
            const int k = a.column(c);
            EXPECT_GE(k, 0) << c;
            if (k < 0) continue;
            worst = std::max(worst, std::fabs(a.rows[i][k] - b.rows[i][k]));
        }
        ++rows;
    }
    return worst;
}

std::string message_of(const std::function<void()> &f) {
    try {
        f();
    } catch (const Error &e) {
        return e.what();
    }
    return "(no error)";
}

// Line (1-based) of the first occurrence of `needle` in text.
int line_of(const std::string &text, const std::string &needle) {
    const auto pos = text.find(needle);
    EXPECT_NE(pos, std::string::npos) << needle;
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

const char *kHeader = "<?xml version=\"1.0\"?>\n";

}  // namespace

TEST(UrdfArm26, SkeletonAloneReadsAsURDF) {
    const ModelSpec spec = read_model_file(test::source_path("models/arm26.urdf"));
    ASSERT_EQ(spec.bodies.size(), 4u);
    EXPECT_EQ(spec.bodies[0].name, "ground");
    EXPECT_EQ(spec.bodies[1].name, "base");
    ASSERT_EQ(spec.coordinates.size(), 2u);
    EXPECT_EQ(spec.coordinates[0].name, "r_shoulder_elev");
    EXPECT_EQ(spec.coordinates[1].name, "r_elbow_flex");
    EXPECT_DOUBLE_EQ(spec.coordinates[1].range_max, 2.26892803);
    EXPECT_TRUE(spec.forces.empty());
    EXPECT_EQ(spec.gravity, (Vec3d{0, 0, -9.80665}));  // URDF's convention
    auto plant = Plant::build(spec, LoadOptions{});
    EXPECT_EQ(plant->num_states(), 4);
    EXPECT_EQ(plant->num_inputs(), 0);
}

TEST(UrdfArm26, SameOneSecondTrajectoryAsOsim) {
    const ModelSpec side = read_model_file(test::source_path("models/arm26_muscles.xml"));
    EXPECT_EQ(side.gravity, (Vec3d{0, -9.8066, 0}));
    EXPECT_EQ(side.forces.size(), 6u);
    EXPECT_EQ(side.wrap_objects.size(), 4u);
    EXPECT_EQ(side.markers.size(), 3u);
    ForwardResult osim = run_arm(test::source_path("models/arm26.osim"), "arm26_osim");
    ForwardResult urdf = run_arm(test::source_path("models/arm26_muscles.xml"), "arm26_urdf");
    ASSERT_TRUE(osim.ok) << osim.message;
    ASSERT_TRUE(urdf.ok) << urdf.message;
    int rows = 0;
    const double worst = max_coordinate_difference(osim.states, urdf.states, rows);
    std::printf(
        "URDF+sidecar vs .osim arm26, 1 s: %d rows, max |dq| = %.3e rad (tolerance %.0e); "
        "elbow at 1 s %.6f rad\n",
        rows, worst, kTrajectoryTolerance,
        urdf.states.rows.back()[urdf.states.column("r_elbow_flex")]);
    EXPECT_GE(rows, 101);
    EXPECT_LT(worst, kTrajectoryTolerance);
    // The arm moves: the comparison is not of two resting arms.
    EXPECT_GT(std::fabs(osim.states.rows.back()[osim.states.column("r_elbow_flex")]), 0.1);
}

TEST(UrdfArm26, SameMuscleLengthsAndMomentArmsAtFiftyPoses) {
    auto a = Plant::build(read_model_file(test::source_path("models/arm26.osim")), LoadOptions{});
    auto b =
        Plant::build(read_model_file(test::source_path("models/arm26_muscles.xml")), LoadOptions{});
    ASSERT_EQ(a->num_muscles(), b->num_muscles());
    ASSERT_EQ(a->num_coordinates(), b->num_coordinates());
    const int nc = a->num_coordinates();
    std::mt19937 rng(2005);
    double worst_length = 0, worst_arm = 0;
    int lengths = 0, arms = 0;
    std::vector<double> ra(nc), rb(nc);
    for (int pose = 0; pose < 50; ++pose) {
        SimTK::State sa = a->default_state(), sb = b->default_state();
        for (int c = 0; c < nc; ++c) {
            const auto &cs = a->spec().coordinates[c];
            std::uniform_real_distribution<double> d(cs.range_min, cs.range_max);
            const double q = d(rng);
            sa.updQ()[a->coordinate_q_index(c)] = q;
            sb.updQ()[b->coordinate_q_index(c)] = q;
        }
        a->system().realize(sa, SimTK::Stage::Velocity);
        b->system().realize(sb, SimTK::Stage::Velocity);
        for (int m = 0; m < a->num_muscles(); ++m) {
            ASSERT_EQ(a->muscles()[m].model->name(), b->muscles()[m].model->name());
            double la = 0, lb = 0, va = 0, vb = 0;
            a->path_length_and_speed(sa, m, la, va);
            b->path_length_and_speed(sb, m, lb, vb);
            worst_length = std::max(worst_length, std::fabs(la - lb));
            ++lengths;
            a->moment_arms(sa, m, ra.data());
            b->moment_arms(sb, m, rb.data());
            for (int c = 0; c < nc; ++c) {
                worst_arm = std::max(worst_arm, std::fabs(ra[c] - rb[c]));
                ++arms;
            }
        }
    }
    std::printf(
        "50 poses: %d lengths max |dL| = %.3e m, %d moment arms max |dr| = %.3e m "
        "(tolerance %.0e)\n",
        lengths, worst_length, arms, worst_arm, kPathTolerance);
    EXPECT_EQ(lengths, 300);
    EXPECT_EQ(arms, 600);
    EXPECT_LT(worst_length, kPathTolerance);
    EXPECT_LT(worst_arm, kPathTolerance);
}

TEST(UrdfExport, Arm26RoundTripReproducesTrajectory) {
    const std::string dir = test::scratch_dir("urdf_export");
    const std::string urdf = dir + "/arm26_export.urdf";
    const std::string sidecar = dir + "/arm26_export_muscles.xml";
    std::string model = test::source_path("models/arm26.osim");
    ExportUrdfOptions options;
    options.model_file = model;
    options.urdf_file = urdf;
    const ExportUrdfResult written = export_urdf(options);
    EXPECT_EQ(written.sidecar_file, sidecar);
    ASSERT_TRUE(is_muscle_sidecar(sidecar));
    const ModelSpec back = read_model_file(sidecar);
    const ModelSpec orig = read_model_file(model);
    ASSERT_EQ(back.bodies.size(), orig.bodies.size());
    ASSERT_EQ(back.coordinates.size(), orig.coordinates.size());
    for (std::size_t c = 0; c < orig.coordinates.size(); ++c) {
        EXPECT_EQ(back.coordinates[c].name, orig.coordinates[c].name);
        EXPECT_EQ(back.coordinates[c].range_min, orig.coordinates[c].range_min);
        EXPECT_EQ(back.coordinates[c].range_max, orig.coordinates[c].range_max);
    }
    EXPECT_EQ(back.forces.size(), orig.forces.size());
    for (std::size_t f = 0; f < orig.forces.size(); ++f)
        EXPECT_EQ(back.forces[f].properties, orig.forces[f].properties) << orig.forces[f].name;
    EXPECT_EQ(back.gravity, orig.gravity);
    ForwardResult a = run_arm(model, "arm26_osim_rt");
    ForwardResult b = run_arm(sidecar, "arm26_export_rt");
    ASSERT_TRUE(a.ok) << a.message;
    ASSERT_TRUE(b.ok) << b.message;
    int rows = 0;
    const double worst = max_coordinate_difference(a.states, b.states, rows);
    std::printf("export-urdf round trip, 1 s: %d rows, max |dq| = %.3e rad (tolerance %.0e)\n",
                rows, worst, kTrajectoryTolerance);
    EXPECT_GE(rows, 101);
    EXPECT_LT(worst, kTrajectoryTolerance);
}

// Child offset frames that are not identity: the link frames move, and everything on the bodies
// is re-expressed in them. Dynamics and paths must not change.
TEST(UrdfExport, ChildOffsetFramesAreReexpressed) {
    ModelSpec spec = read_model_file(test::source_path("models/arm26.osim"));
    spec.joints[1].child_frame = {{0.01, -0.02, 0.005}, {0.3, -0.2, 0.5}};
    spec.joints[2].child_frame = {{-0.03, 0.01, 0.02}, {-0.4, 0.6, 0.1}};
    spec.joints[2].parent_frame.xyz_body_rotation = {0.2, 0.1, -0.3};
    const std::string dir = test::scratch_dir("urdf_export");
    std::string sidecar;
    const std::string urdf = write_urdf(spec, &sidecar, "offset.urdf");
    test::write_scratch_file(dir, "offset.urdf", urdf);
    const std::string path = test::write_scratch_file(dir, "offset_muscles.xml", sidecar);
    auto a = Plant::build(spec, LoadOptions{});
    auto b = Plant::build(read_model_file(path), LoadOptions{});
    ASSERT_EQ(a->num_states(), b->num_states());
    Instance ia(a), ib(b);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> angle(0.0, 1.5), speed(-2, 2), act(0.05, 0.9);
    std::vector<double> x(a->num_states()), xa(x.size()), xb(x.size()), u(a->num_inputs(), 0.3);
    std::vector<double> ra(2), rb(2);
    double worst_xdot = 0, worst_path = 0;
    int compared = 0;
    for (int k = 0; k < 20; ++k) {
        ASSERT_EQ(ia.initial_states(0, x.data()), Status::Ok);
        for (int c = 0; c < 2; ++c) x[c] = angle(rng), x[2 + c] = speed(rng);
        ASSERT_EQ(ia.derivatives(0, x.data(), u.data(), xa.data()), Status::Ok) << ia.message();
        ASSERT_EQ(ib.derivatives(0, x.data(), u.data(), xb.data()), Status::Ok) << ib.message();
        for (std::size_t i = 0; i < x.size(); ++i)
            worst_xdot = std::max(worst_xdot, std::fabs(xa[i] - xb[i]) / (1 + std::fabs(xa[i])));
        // Moment arms need the Position stage (the derivatives' own kinematics leave the state
        // unrealized); the same arguments set nothing.
        ASSERT_EQ(ia.load(0, x.data(), u.data(), SimTK::Stage::Position), Status::Ok);
        ASSERT_EQ(ib.load(0, x.data(), u.data(), SimTK::Stage::Position), Status::Ok);
        for (int m = 0; m < a->num_muscles(); ++m) {
            a->moment_arms(ia.state(), m, ra.data());
            b->moment_arms(ib.state(), m, rb.data());
            worst_path = std::max({worst_path, std::fabs(ra[0] - rb[0]), std::fabs(ra[1] - rb[1]),
                                   std::fabs(a->muscle_path_length(ia.state(), m) -
                                             b->muscle_path_length(ib.state(), m))});
        }
        ++compared;
    }
    std::printf(
        "moved link frames: %d states, max relative |dxdot| = %.2e, max path/arm diff "
        "%.2e m\n",
        compared, worst_xdot, worst_path);
    EXPECT_EQ(compared, 20);
    EXPECT_LT(worst_xdot, 1e-9);
    EXPECT_LT(worst_path, 1e-12);
}

TEST(UrdfExport, RefusesGait2392WithTheReason) {
    SINEW_REQUIRE_REFERENCE("models/gait2392_millard2012muscle.osim");
    const ModelSpec spec =
        read_model_file(test::reference_path("models/gait2392_millard2012muscle.osim"));
    const std::string msg = message_of([&] { write_urdf(spec, nullptr); });
    std::printf("gait2392 refusal:\n%s\n", msg.c_str());
    EXPECT_NE(msg.find("not representable"), std::string::npos) << msg;
    EXPECT_NE(msg.find("CustomJoint 'knee_r'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("SimmSpline of coordinate 'knee_angle_r'"), std::string::npos) << msg;
    // The export refuses too, naming the joint.
    ExportUrdfOptions options;
    options.model_file = test::reference_path("models/gait2392_millard2012muscle.osim");
    options.urdf_file = test::scratch_dir("urdf_export") + "/gait2392.urdf";
    try {
        export_urdf(options);
        ADD_FAILURE() << "export_urdf accepted gait2392";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("CustomJoint 'knee_r'"), std::string::npos)
            << e.what();
    }
}

TEST(UrdfExport, RefusesBallJointAndLockedCoordinate) {
    ModelSpec spec = read_model_file(test::source_path("models/arm26.osim"));
    ModelSpec ball = spec;
    ball.joints[1].type = JointType::Ball;
    EXPECT_NE(message_of([&] { write_urdf(ball, nullptr); }).find("BallJoint 'r_shoulder'"),
              std::string::npos);
    spec.coordinates[1].locked = true;
    EXPECT_NE(message_of([&] { write_urdf(spec, nullptr); }).find("'r_elbow_flex' is locked"),
              std::string::npos);
}

// A chain with every 1-dof joint type, rotated origins, an arbitrary axis and a rotated inertial
// frame: the plant's link poses must be those of URDF's definition, X = origin * motion(q).
TEST(UrdfReader, JointFramesFollowTheURDFDefinition) {
    const std::string text = std::string(kHeader) + R"(<robot name="chain">
  <link name="world"/>
  <link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.5 1.1"/><mass value="2"/>
    <inertia ixx="0.5" iyy="0.4" izz="0.3" ixy="0.01" ixz="-0.02" iyz="0.03"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="d"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="world"/><child link="a"/>
    <origin xyz="0.1 -0.2 0.3" rpy="0.4 -0.7 2.1"/><axis xyz="0.2 -0.5 0.8"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/><dynamics damping="0.5" friction="0.1"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0 0.5 0" rpy="-1.2 0.3 0.2"/><axis xyz="0.3 0.4 -0.5"/>
    <limit lower="-0.1" upper="0.4" effort="1" velocity="1"/></joint>
  <joint name="j3" type="fixed"><parent link="b"/><child link="c"/>
    <origin xyz="0.05 0 -0.1" rpy="0.5 1.2 -0.3"/></joint>
  <joint name="j4" type="continuous"><parent link="c"/><child link="d"/>
    <origin xyz="0 0 0.2" rpy="3.0 -0.2 0.9"/><axis xyz="0 1 0"/></joint>
</robot>
)";
    const std::string path =
        test::write_scratch_file(test::scratch_dir("urdf"), "chain.urdf", text);
    const ModelSpec spec = read_urdf_file(path);
    ASSERT_EQ(spec.coordinates.size(), 3u);
    EXPECT_EQ(spec.coordinates[0].name, "j1");
    EXPECT_EQ(spec.coordinates[0].range_min, -2);
    EXPECT_EQ(spec.coordinates[0].damping, 0.5);
    EXPECT_EQ(spec.coordinates[0].friction, 0.1);
    EXPECT_EQ(spec.coordinates[1].motion, MotionType::Translational);
    EXPECT_EQ(spec.coordinates[2].range_max, 10);  // continuous: OpenSim's default range
    EXPECT_FALSE(spec.warnings.empty());           // damping recorded, not applied
    EXPECT_EQ(spec.joints[0].where.line, line_of(text, "<joint name=\"j1\""));

    // Inertia about the mass centre in link axes: R I R^T with R from the inertial rpy.
    using namespace SimTK;
    auto rpy = [](double r, double p, double y) {
        return Rotation(SpaceRotationSequence, r, XAxis, p, YAxis, y, ZAxis);
    };
    const Rotation R_in = rpy(0.3, -0.5, 1.1);
    const Mat33 I_in(0.5, 0.01, -0.02, 0.01, 0.4, 0.03, -0.02, 0.03, 0.3);
    const Mat33 I_link = R_in * I_in * ~R_in;
    const auto &in = spec.bodies[1].inertia;
    const double inertia_err =
        std::max({std::fabs(in[0] - I_link(0, 0)), std::fabs(in[1] - I_link(1, 1)),
                  std::fabs(in[2] - I_link(2, 2)), std::fabs(in[3] - I_link(0, 1)),
                  std::fabs(in[4] - I_link(0, 2)), std::fabs(in[5] - I_link(1, 2))});
    EXPECT_LT(inertia_err, 1e-15);
    EXPECT_EQ(spec.bodies[1].mass_center, (Vec3d{0.1, 0.2, 0.3}));

    auto plant = Plant::build(spec, LoadOptions{});
    const double q[3] = {0.7, 0.25, -1.3};
    SimTK::State s = plant->default_state();
    for (int c = 0; c < 3; ++c) s.updQ()[plant->coordinate_q_index(c)] = q[c];
    plant->system().realize(s, SimTK::Stage::Position);
    auto origin = [&](Vec3 p, double r, double pi, double y) {
        return Transform(rpy(r, pi, y), p);
    };
    const Transform X_a = origin(Vec3(0.1, -0.2, 0.3), 0.4, -0.7, 2.1) *
                          Transform(Rotation(q[0], UnitVec3(0.2, -0.5, 0.8)), Vec3(0));
    const Transform X_b = X_a * origin(Vec3(0, 0.5, 0), -1.2, 0.3, 0.2) *
                          Transform(Vec3(q[1] * UnitVec3(0.3, 0.4, -0.5)));
    const Transform X_c = X_b * origin(Vec3(0.05, 0, -0.1), 0.5, 1.2, -0.3);
    const Transform X_d =
        X_c * origin(Vec3(0, 0, 0.2), 3.0, -0.2, 0.9) * Transform(Rotation(q[2], YAxis), Vec3(0));
    const Transform expected[4] = {X_a, X_b, X_c, X_d};
    double worst = 0;
    for (int b = 1; b <= 4; ++b) {
        const Transform X =
            plant->matter().getMobilizedBody(plant->body_mobod(b)).getBodyTransform(s);
        const Transform &E = expected[b - 1];
        worst = std::max(worst, (X.p() - E.p()).norm());
        worst = std::max(
            worst, std::fabs(1 - std::fabs((~X.R() * E.R()).convertRotationToQuaternion()[0])));
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::fabs(X.R()[i][k] - E.R()[i][k]));
    }
    std::printf("URDF chain: 4 link poses vs origin*motion(q): max error %.2e\n", worst);
    EXPECT_LT(worst, 1e-14);
}

TEST(UrdfReader, PlanarFloatingAndMimic) {
    const std::string text = std::string(kHeader) + R"(<robot name="multi">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="p"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="f"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="pl" type="planar"><parent link="base"/><child link="p"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="1 1 0"/></joint>
  <joint name="fl" type="floating"><parent link="base"/><child link="f"/></joint>
</robot>
)";
    const ModelSpec spec = read_urdf_string(text, "multi.urdf");
    ASSERT_EQ(spec.bodies.size(), 4u);  // ground + 3 links; the root 'base' is welded to ground
    EXPECT_EQ(spec.joints[0].type, JointType::Weld);
    ASSERT_EQ(spec.coordinates.size(), 9u);
    EXPECT_EQ(spec.coordinates[0].name, "pl_rz");
    EXPECT_EQ(spec.coordinates[3].name, "fl_rx");
    EXPECT_EQ(spec.coordinates[8].name, "fl_tz");
    auto plant = Plant::build(spec, LoadOptions{});
    SimTK::State s = plant->default_state();
    s.updQ()[plant->coordinate_q_index(0)] = 0.5;
    s.updQ()[plant->coordinate_q_index(1)] = 0.3;
    s.updQ()[plant->coordinate_q_index(2)] = -0.2;
    plant->system().realize(s, SimTK::Stage::Position);
    const SimTK::Transform X =
        plant->matter().getMobilizedBody(plant->body_mobod(2)).getBodyTransform(s);
    const SimTK::UnitVec3 axis(1, 1, 0);
    const SimTK::Vec3 d = X.p() - SimTK::Vec3(0, 0, 1);
    EXPECT_LT(std::fabs(SimTK::dot(d, axis)), 1e-15);  // moves in the plane normal to the axis
    EXPECT_NEAR(d.norm(), std::sqrt(0.13), 1e-15);
    const SimTK::Rotation expected(0.5, axis);
    EXPECT_LT((X.R().asMat33() - expected.asMat33()).norm(), 1e-15);
    // Floating: body-fixed X-Y-Z angles, then the translation in the parent (the root link).
    const double fq[6] = {0.3, -0.4, 1.2, 0.5, -0.6, 0.7};
    for (int k = 0; k < 6; ++k) s.updQ()[plant->coordinate_q_index(3 + k)] = fq[k];
    plant->system().realize(s, SimTK::Stage::Position);
    const SimTK::Transform F =
        plant->matter().getMobilizedBody(plant->body_mobod(3)).getBodyTransform(s);
    const SimTK::Rotation Rf(SimTK::BodyRotationSequence, fq[0], SimTK::XAxis, fq[1], SimTK::YAxis,
                             fq[2], SimTK::ZAxis);
    EXPECT_LT((F.R().asMat33() - Rf.asMat33()).norm(), 1e-15);
    EXPECT_LT((F.p() - SimTK::Vec3(fq[3], fq[4], fq[5])).norm(), 1e-15);

    const std::string mimic = std::string(kHeader) + R"(<robot name="m">
  <link name="world"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="world"/><child link="a"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="j1" multiplier="-2" offset="0.1"/></joint>
</robot>
)";
    const ModelSpec ms = read_urdf_string(mimic, "mimic.urdf");
    ASSERT_EQ(ms.constraints.size(), 1u);
    const ConstraintSpec &c = ms.constraints[0];
    EXPECT_EQ(c.type, ConstraintType::CoordinateCoupler);
    EXPECT_EQ(ms.coordinates[c.dependent_coordinate].name, "j2");
    ASSERT_EQ(c.independent_coordinates.size(), 1u);
    EXPECT_EQ(ms.coordinates[c.independent_coordinates[0]].name, "j1");
    EXPECT_DOUBLE_EQ(c.coupler_function->value(0.5), -2 * 0.5 + 0.1);
    // The plant builds the coupler: projection puts x on q_j2 = -2 q_j1 + 0.1.
    auto coupled = Plant::build(ms, LoadOptions{});
    EXPECT_EQ(coupled->num_constraints(), 1);
    Instance inst(coupled);
    std::vector<double> x(coupled->num_states(), 0.0);
    x[0] = 0.5;
    ASSERT_EQ(inst.project(0, x.data(), 1e-12), Status::Ok) << inst.message();
    EXPECT_NEAR(x[1], -2 * x[0] + 0.1, 1e-10);
    EXPECT_NE(x[1], 0.0);  // it moved off the initial x
    // Export writes the mimic back.
    const std::string again = write_urdf(ms, nullptr);
    EXPECT_NE(again.find("<mimic joint=\"j1\" multiplier=\"-2\" offset=\"0.1\"/>"),
              std::string::npos)
        << again;
}

TEST(UrdfReader, BadFilesNameTheLinkOrJointAndLine) {
    const std::string link =
        "<link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" "
        "iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n";
    struct Case {
        const char *what;
        std::string text;
        std::string needle;    // the element whose line the message must give
        std::string expected;  // part of the message
    };
    const std::vector<Case> cases = {
        {"missing parent link",
         std::string(kHeader) + "<robot name=\"r\">\n<link name=\"world\"/>\n" + link +
             "<joint name=\"j\" type=\"fixed\">\n  <parent link=\"nope\"/>\n  <child link=\"a\"/>\n"
             "</joint>\n</robot>\n",
         "<parent link=\"nope\"", "joint 'j': parent link 'nope' is not a link of the robot"},
        {"joint cycle",
         std::string(kHeader) +
             "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n"
             "<joint name=\"ab\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
             "<joint name=\"ba\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n"
             "</robot>\n",
         "<joint name=\"ba\"", "the joints form a cycle (joint 'ba' -> joint 'ab' -> back)"},
        {"zero mass with inertia",
         std::string(kHeader) + "<robot name=\"r\">\n<link name=\"world\"/>\n<link name=\"z\">\n"
                                "  <inertial><mass value=\"0\"/>\n"
                                "  <inertia ixx=\"0.1\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" "
                                "iyz=\"0\"/></inertial>\n"
                                "</link>\n<joint name=\"j\" type=\"fixed\"><parent "
                                "link=\"world\"/><child link=\"z\"/></joint>\n"
                                "</robot>\n",
         "<inertia ixx=\"0.1\"", "link 'z': zero mass with non-zero inertia"},
        {"two roots",
         std::string(kHeader) +
             "<robot name=\"r\">\n<link name=\"world\"/>\n<link name=\"lost\"/>\n</robot>\n",
         "<link name=\"lost\"", "2 links without a parent joint"},
        {"revolute without limit",
         std::string(kHeader) + "<robot name=\"r\">\n<link name=\"world\"/>\n" + link +
             "<joint name=\"hinge\" type=\"revolute\"><parent link=\"world\"/><child "
             "link=\"a\"/></joint>\n</robot>\n",
         "<joint name=\"hinge\"", "joint 'hinge': a revolute joint needs a <limit>"},
        {"bad number",
         std::string(kHeader) + "<robot name=\"r\">\n<link name=\"world\"/>\n" + link +
             "<joint name=\"j\" type=\"fixed\"><parent link=\"world\"/><child link=\"a\"/>\n"
             "<origin xyz=\"0 0.8\"/></joint>\n</robot>\n",
         "<origin xyz=\"0 0.8\"", "joint 'j': <origin xyz> must be 3 finite numbers, got '0 0.8'"},
    };
    int checked = 0;
    for (const auto &c : cases) {
        const std::string msg = message_of([&] { read_urdf_string(c.text, "bad.urdf"); });
        std::printf("%-24s -> %s\n", c.what, msg.c_str());
        const std::string where = "bad.urdf:" + std::to_string(line_of(c.text, c.needle)) + ":";
        EXPECT_EQ(msg.rfind(where, 0), 0u)
            << c.what << ": " << msg << " (expected " << where << ")";
        EXPECT_NE(msg.find(c.expected), std::string::npos) << c.what << ": " << msg;
        ++checked;
    }
    EXPECT_EQ(checked, 6);
}

TEST(UrdfReader, SidecarNamingAMissingLinkIsAnError) {
    const std::string dir = test::scratch_dir("urdf_bad_sidecar");
    std::ifstream in(test::source_path("models/arm26.urdf"));
    std::stringstream urdf;
    urdf << in.rdbuf();
    test::write_scratch_file(dir, "arm26.urdf", urdf.str());
    std::ifstream sin(test::source_path("models/arm26_muscles.xml"));
    std::stringstream side;
    side << sin.rdbuf();
    std::string text = side.str();
    const std::string from = "<socket_parent_frame>/bodyset/r_humerus</socket_parent_frame>";
    const auto pos = text.find(from);
    ASSERT_NE(pos, std::string::npos);
    text.replace(pos, from.size(),
                 "<socket_parent_frame>/bodyset/r_humerusX</socket_parent_frame>");
    const std::string path = test::write_scratch_file(dir, "bad_muscles.xml", text);
    const std::string msg = message_of([&] { read_model_file(path); });
    std::printf("sidecar with a missing link -> %s\n", msg.c_str());
    const int line = line_of(text, "r_humerusX");
    EXPECT_EQ(msg.rfind(path + ":" + std::to_string(line) + ":", 0), 0u) << msg;
    EXPECT_NE(msg.find("'/bodyset/r_humerusX' names no body or frame"), std::string::npos) << msg;

    // A wrap object on a missing link, and a sidecar without its URDF.
    std::string wrap = side.str();
    const std::string wfrom = "<socket_frame>/bodyset/base</socket_frame>";
    wrap.replace(wrap.find(wfrom), wfrom.size(), "<socket_frame>/bodyset/scapula</socket_frame>");
    const std::string wpath = test::write_scratch_file(dir, "bad_wrap.xml", wrap);
    const std::string wmsg = message_of([&] { read_model_file(wpath); });
    EXPECT_NE(wmsg.find("WrapCylinder 'TRIlongglen': socket_frame '/bodyset/scapula' names no "
                        "body or frame"),
              std::string::npos)
        << wmsg;
    std::string nourdf = side.str();
    const std::string ufrom = "<urdf_file>arm26.urdf</urdf_file>";
    nourdf.replace(nourdf.find(ufrom), ufrom.size(), "<urdf_file>missing.urdf</urdf_file>");
    const std::string npath = test::write_scratch_file(dir, "no_urdf.xml", nourdf);
    const std::string nmsg = message_of([&] { read_model_file(npath); });
    EXPECT_NE(nmsg.find("urdf_file 'missing.urdf' does not exist"), std::string::npos) << nmsg;
}
