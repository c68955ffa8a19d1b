// The .osim reader: the reference arm26 models in both layouts, the gait models, Sinew's own
// models, frame composition, and one bad input per validation rule with its message.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <string>

#include "io/osim_reader.h"
#include "model/error.h"
#include "test_support.h"

using namespace sinew;
using sinew::test::reference_path;
using sinew::test::source_path;

namespace {

const ForceSpec &force(const ModelSpec &m, const std::string &name) {
    const int i = m.find_force(name);
    EXPECT_GE(i, 0) << name;
    return m.forces.at(i < 0 ? 0 : i);
}

int wrap_index(const ModelSpec &m, const std::string &name) {
    for (std::size_t i = 0; i < m.wrap_objects.size(); ++i)
        if (m.wrap_objects[i].name == name) return static_cast<int>(i);
    return -1;
}

// The message of the Error that reading `xml` throws ("" if none).
std::string error_of(const std::string &xml, const std::string &file = "bad.osim") {
    try {
        read_osim_string(xml, file);
    } catch (const Error &e) {
        return e.what();
    }
    return "";
}

// A small 4.0 model; `bodies`, `joints`, `forces` and `extra` are spliced in.
std::string model40(const std::string &bodies, const std::string &joints,
                    const std::string &forces = "", const std::string &extra = "") {
    return "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<Model name=\"m\">\n"
           "<Ground name=\"ground\"/>\n<BodySet><objects>\n" +
           bodies + "</objects></BodySet>\n<JointSet><objects>\n" + joints +
           "</objects></JointSet>\n<ForceSet><objects>\n" + forces + "</objects></ForceSet>\n" +
           extra + "</Model>\n</OpenSimDocument>\n";
}

const std::string kBody =
    "<Body name=\"b\"><mass>1</mass><mass_center>0 0 0</mass_center>"
    "<inertia>1 1 1 0 0 0</inertia>\n"
    "<WrapObjectSet><objects><WrapCylinder name=\"cyl\"><radius>0.02</radius></WrapCylinder>"
    "</objects></WrapObjectSet></Body>\n";
const std::string kPin =
    "<PinJoint name=\"pin\"><socket_parent_frame>/ground</socket_parent_frame>"
    "<socket_child_frame>/bodyset/b</socket_child_frame><coordinates><Coordinate name=\"q\">"
    "<range>-1 1</range></Coordinate></coordinates></PinJoint>\n";

std::string muscle(const std::string &points, const std::string &wraps = "") {
    return "<Thelen2003Muscle name=\"mus\"><GeometryPath><PathPointSet><objects>\n" + points +
           "</objects></PathPointSet><PathWrapSet><objects>" + wraps +
           "</objects></PathWrapSet></GeometryPath><max_isometric_force>100"
           "</max_isometric_force></Thelen2003Muscle>\n";
}

const std::string kTwoPoints =
    "<PathPoint name=\"p1\"><socket_parent_frame>/ground</socket_parent_frame>"
    "<location>0 0 0</location></PathPoint>\n"
    "<PathPoint name=\"p2\"><socket_parent_frame>/bodyset/b</socket_parent_frame>"
    "<location>0 1 0</location></PathPoint>\n";

void expect_contains(const std::string &msg, std::initializer_list<const char *> parts) {
    EXPECT_FALSE(msg.empty()) << "no error was thrown";
    for (const char *p : parts)
        EXPECT_NE(msg.find(p), std::string::npos) << msg << "\n  lacks: " << p;
}

}  // namespace

TEST(OsimReader, Arm26Version40) {
    SINEW_REQUIRE_REFERENCE("arm26.osim");
    const ModelSpec m = read_osim_file(reference_path("arm26.osim"));
    EXPECT_EQ(m.file_version, 40000);
    EXPECT_NEAR(m.gravity[1], -9.8066, 1e-12);
    ASSERT_EQ(m.bodies.size(), 4u);  // ground, base, r_humerus, r_ulna_radius_hand
    EXPECT_EQ(m.bodies[0].name, "ground");
    const BodySpec &hum = m.bodies.at(m.find_body("r_humerus"));
    EXPECT_NEAR(hum.mass, 1.864572, 1e-12);
    EXPECT_NEAR(hum.mass_center[1], -0.180496, 1e-12);
    EXPECT_NEAR(hum.inertia[0], 0.01481, 1e-12);
    EXPECT_NEAR(hum.inertia[1], 0.004551, 1e-12);
    EXPECT_NEAR(hum.inertia[2], 0.013193, 1e-12);
    const BodySpec &ulna = m.bodies.at(m.find_body("r_ulna_radius_hand"));
    EXPECT_NEAR(ulna.mass, 1.534315, 1e-12);
    EXPECT_NEAR(ulna.inertia[2], 0.020062, 1e-12);

    ASSERT_EQ(m.joints.size(), 3u);
    const JointSpec &weld = m.joints[0];
    EXPECT_EQ(weld.type, JointType::Weld);
    EXPECT_EQ(weld.parent_body, 0);
    EXPECT_EQ(weld.child_body, m.find_body("base"));
    EXPECT_NEAR(weld.parent_frame.translation[1], 0.8, 1e-12);
    const JointSpec &sh = m.joints[1];
    EXPECT_EQ(sh.name, "r_shoulder");
    EXPECT_EQ(sh.type, JointType::Custom);
    EXPECT_EQ(sh.parent_body, m.find_body("base"));
    EXPECT_EQ(sh.child_body, m.find_body("r_humerus"));
    EXPECT_NEAR(sh.parent_frame.translation[0], -0.017545, 1e-12);
    EXPECT_NEAR(sh.parent_frame.translation[1], -0.007, 1e-12);
    EXPECT_NEAR(sh.parent_frame.translation[2], 0.17, 1e-12);
    EXPECT_NEAR(sh.spatial_transform[0].axis[0], -0.05889802, 1e-12);
    EXPECT_NEAR(sh.spatial_transform[0].axis[2], 0.99826136, 1e-12);
    ASSERT_EQ(sh.spatial_transform[0].coordinates.size(), 1u);
    EXPECT_EQ(sh.spatial_transform[0].coordinates[0], m.find_coordinate("r_shoulder_elev"));
    EXPECT_EQ(sh.spatial_transform[0].function->kind(), "LinearFunction");
    EXPECT_TRUE(sh.spatial_transform[4].coordinates.empty());
    EXPECT_EQ(sh.spatial_transform[4].function->value(1.0), 0.0);
    const JointSpec &el = m.joints[2];
    EXPECT_NEAR(el.parent_frame.translation[1], -0.2904, 1e-12);

    ASSERT_EQ(m.coordinates.size(), 2u);
    const CoordinateSpec &se = m.coordinates.at(m.find_coordinate("r_shoulder_elev"));
    EXPECT_NEAR(se.range_min, -M_PI / 2, 1e-8);
    EXPECT_NEAR(se.range_max, M_PI, 1e-8);
    EXPECT_EQ(se.motion, MotionType::Rotational);
    EXPECT_EQ(se.joint, 1);
    const CoordinateSpec &ef = m.coordinates.at(m.find_coordinate("r_elbow_flex"));
    EXPECT_NEAR(ef.range_max, 2.26893, 1e-5);
    EXPECT_FALSE(ef.clamped);

    ASSERT_EQ(m.forces.size(), 6u);
    struct Row {
        const char *name;
        double fmax, lopt, lts, penn;
        std::size_t points, wraps;
    };
    const Row rows[] = {{"TRIlong", 798.52, 0.134, 0.143, 0.20943951, 5, 3},
                        {"TRIlat", 624.3, 0.1138, 0.098, 0.15707963, 5, 1},
                        {"TRImed", 624.3, 0.1138, 0.0908, 0.15707963, 5, 1},
                        {"BIClong", 624.3, 0.1157, 0.2723, 0, 9, 1},
                        {"BICshort", 435.56, 0.1321, 0.1923, 0, 6, 0},
                        {"BRA", 987.26, 0.0858, 0.0535, 0, 2, 1}};
    for (const Row &r : rows) {
        const ForceSpec &f = force(m, r.name);
        EXPECT_EQ(f.type, "Thelen2003Muscle");
        EXPECT_TRUE(f.is_muscle);
        EXPECT_TRUE(f.applies_force);
        EXPECT_TRUE(f.has_path);
        EXPECT_EQ(f.path.points.size(), r.points) << r.name;
        EXPECT_EQ(f.path.wraps.size(), r.wraps) << r.name;
        EXPECT_NEAR(std::stod(f.properties.at("max_isometric_force")), r.fmax, 1e-9);
        EXPECT_NEAR(std::stod(f.properties.at("optimal_fiber_length")), r.lopt, 1e-12);
        EXPECT_NEAR(std::stod(f.properties.at("tendon_slack_length")), r.lts, 1e-12);
        EXPECT_NEAR(std::stod(f.properties.at("pennation_angle_at_optimal")), r.penn, 1e-12);
        EXPECT_EQ(f.properties.at("FmaxTendonStrain"), "0.033000000000000002");
    }
    const ForceSpec &tl = force(m, "TRIlong");
    EXPECT_EQ(tl.path.points[0].body, m.find_body("base"));
    EXPECT_EQ(tl.path.points[4].body, m.find_body("r_ulna_radius_hand"));
    EXPECT_NEAR(tl.path.points[0].location[0], -0.05365, 1e-12);
    EXPECT_EQ(tl.path.wraps[0].wrap_object, wrap_index(m, "TRI"));
    EXPECT_EQ(tl.path.wraps[1].wrap_object, wrap_index(m, "TRIlonghh"));
    EXPECT_EQ(tl.path.wraps[2].wrap_object, wrap_index(m, "TRIlongglen"));
    EXPECT_EQ(tl.path.wraps[0].method, WrapMethod::Hybrid);
    EXPECT_EQ(tl.path.wraps[0].range_begin, -1);
    const ForceSpec &bl = force(m, "BIClong");
    EXPECT_EQ(bl.path.wraps[0].range_begin, 2);
    EXPECT_EQ(bl.path.wraps[0].range_end, 3);

    ASSERT_EQ(m.wrap_objects.size(), 4u);
    const WrapObjectSpec &glen = m.wrap_objects.at(wrap_index(m, "TRIlongglen"));
    EXPECT_EQ(glen.type, WrapType::Cylinder);
    EXPECT_EQ(glen.body, m.find_body("base"));
    EXPECT_NEAR(glen.radius, 0.003, 1e-15);
    EXPECT_NEAR(glen.length, 0.03, 1e-15);
    EXPECT_EQ(glen.quadrant, "x");
    EXPECT_NEAR(glen.placement.xyz_body_rotation[0], 1.37532, 1e-12);
    const WrapObjectSpec &hh = m.wrap_objects.at(wrap_index(m, "TRIlonghh"));
    EXPECT_EQ(hh.type, WrapType::Ellipsoid);
    EXPECT_NEAR(hh.dimensions[0], 0.035, 1e-15);
    EXPECT_EQ(hh.quadrant, "z");
    EXPECT_EQ(m.wrap_objects.at(wrap_index(m, "BIClonghh")).quadrant, "-y");
    const WrapObjectSpec &tri = m.wrap_objects.at(wrap_index(m, "TRI"));
    EXPECT_EQ(tri.quadrant, "all");
    EXPECT_NEAR(tri.radius, 0.016, 1e-15);
    EXPECT_EQ(tri.body, m.find_body("r_humerus"));

    ASSERT_EQ(m.markers.size(), 3u);
    EXPECT_EQ(m.markers[2].name, "r_radius_styloid");
    EXPECT_EQ(m.markers[2].body, m.find_body("r_ulna_radius_hand"));
    EXPECT_NEAR(m.markers[2].location[1], -0.23559, 1e-12);
    EXPECT_NEAR(m.markers[2].location[2], 0.0943, 1e-12);
    EXPECT_TRUE(m.constraints.empty());
}

TEST(OsimReader, Arm26Version20302) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/Forward/arm26.osim");
    const ModelSpec m = read_osim_file(reference_path("opensim-core/HEAD/Forward/arm26.osim"));
    EXPECT_EQ(m.file_version, 20302);
    ASSERT_EQ(m.bodies.size(), 3u);  // ground is a Body here; no base
    EXPECT_EQ(m.bodies[0].name, "ground");
    EXPECT_NEAR(m.gravity[1], -9.80665, 1e-12);
    const BodySpec &ulna = m.bodies.at(m.find_body("r_ulna_radius_hand"));
    EXPECT_NEAR(ulna.inertia[0], 0.019281, 1e-12);
    EXPECT_NEAR(ulna.inertia[1], 0.001571, 1e-12);
    ASSERT_EQ(m.joints.size(), 2u);
    const JointSpec &el = m.joints[1];
    EXPECT_EQ(el.name, "r_elbow");
    EXPECT_EQ(el.parent_body, m.find_body("r_humerus"));
    EXPECT_NEAR(el.parent_frame.translation[0], 0.0061, 1e-12);
    EXPECT_NEAR(el.parent_frame.translation[2], -0.0123, 1e-12);
    // The elbow's coordinate drives rotation3 in this file.
    ASSERT_EQ(el.spatial_transform[2].coordinates.size(), 1u);
    EXPECT_EQ(el.spatial_transform[2].coordinates[0], m.find_coordinate("r_elbow_flex"));
    EXPECT_NEAR(el.spatial_transform[2].axis[2], 0.99810825, 1e-12);
    ASSERT_EQ(m.coordinates.size(), 2u);
    const CoordinateSpec &ef = m.coordinates.at(m.find_coordinate("r_elbow_flex"));
    EXPECT_TRUE(ef.clamped);
    EXPECT_NEAR(ef.range_max, 2.26892803, 1e-12);
    ASSERT_EQ(m.forces.size(), 6u);
    const ForceSpec &tl = force(m, "TRIlong");
    EXPECT_TRUE(tl.applies_force);
    EXPECT_EQ(tl.path.points.size(), 5u);
    EXPECT_EQ(tl.path.points[0].body, 0);  // on ground
    EXPECT_EQ(tl.path.wraps.size(), 3u);
    EXPECT_EQ(tl.properties.at("Vmax0"), "5.00000000");
    EXPECT_EQ(tl.properties.at("damping"), "0.05000000");
    EXPECT_EQ(tl.properties.at("min_control"), "0.00000000");
    EXPECT_EQ(force(m, "BIClong").path.points.size(), 9u);
    EXPECT_EQ(m.wrap_objects.size(), 4u);
    EXPECT_EQ(m.wrap_objects.at(wrap_index(m, "TRIlongglen")).body, 0);
    ASSERT_EQ(m.markers.size(), 3u);
    EXPECT_EQ(m.markers[0].body, 0);
}

TEST(OsimReader, OtherArm26Copies) {
    SINEW_REQUIRE_REFERENCE("opensim-core/HEAD/CMC/arm26.osim",
                            "opensim-models/CMC_tutorial/InverseKinematics/arm26.osim");
    for (const char *f :
         {"opensim-core/HEAD/CMC/arm26.osim", "opensim-core/HEAD/Tools_Test/arm26.osim",
          "opensim-core/HEAD/Tests_shared/arm26.osim",
          "opensim-core/HEAD/Tools_Test/std_arm26_latest.osim",
          "opensim-models/CMC_tutorial/InverseKinematics/arm26.osim"}) {
        SCOPED_TRACE(f);
        const ModelSpec m = read_osim_file(reference_path(f));
        EXPECT_EQ(m.coordinates.size(), 2u);
        EXPECT_EQ(m.forces.size(), 6u);
        int points = 0;
        for (const auto &fs : m.forces) points += static_cast<int>(fs.path.points.size());
        EXPECT_EQ(points, 32);
        EXPECT_EQ(m.wrap_objects.size(), 4u);
    }
    // The 1.9.1 file is outside the supported versions.
    const std::string msg = [] {
        try {
            read_osim_file(reference_path("opensim-core/HEAD/Simulation_Test/arm26.osim"));
        } catch (const Error &e) {
            return std::string(e.what());
        }
        return std::string();
    }();
    expect_contains(msg, {"Simulation_Test/arm26.osim", "unsupported document version", "10901"});
}

TEST(OsimReader, GaitModels) {
    SINEW_REQUIRE_REFERENCE("models");
    struct Expect {
        const char *file;
        std::size_t bodies, joints, coords, forces, constraints;
    };
    const Expect models[] = {{"models/leg6dof9musc.osim", 8, 7, 7, 9, 1},
                             {"models/gait10dof18musc.osim", 13, 12, 0, 18, 0},
                             {"models/gait2392_millard2012muscle.osim", 0, 0, 0, 92, 0},
                             {"models/Tug_of_War_Millard.osim", 0, 0, 0, 2, 0},
                             {"models/double_pendulum.osim", 3, 2, 2, 2, 0}};
    for (const Expect &e : models) {
        SCOPED_TRACE(e.file);
        const ModelSpec m = read_osim_file(reference_path(e.file));
        int points = 0, conditional = 0, moving = 0;
        for (const auto &f : m.forces)
            for (const auto &p : f.path.points) {
                ++points;
                conditional += p.type == PathPointType::Conditional;
                moving += p.type == PathPointType::Moving;
            }
        std::cout << e.file << ": bodies " << m.bodies.size() << ", joints " << m.joints.size()
                  << ", coordinates " << m.coordinates.size() << ", forces " << m.forces.size()
                  << ", constraints " << m.constraints.size() << ", markers " << m.markers.size()
                  << ", wrap objects " << m.wrap_objects.size() << ", path points " << points
                  << " (conditional " << conditional << ", moving " << moving << ")\n";
        if (e.bodies) {
            EXPECT_EQ(m.bodies.size(), e.bodies);
        }
        if (e.joints) {
            EXPECT_EQ(m.joints.size(), e.joints);
        }
        if (e.coords) {
            EXPECT_EQ(m.coordinates.size(), e.coords);
        }
        EXPECT_EQ(m.forces.size(), e.forces);
        EXPECT_EQ(m.constraints.size(), e.constraints);
        EXPECT_EQ(m.bodies.size(), m.joints.size() + 1);
    }
    const ModelSpec leg = read_osim_file(reference_path("models/leg6dof9musc.osim"));
    ASSERT_EQ(leg.constraints.size(), 1u);
    const ConstraintSpec &cc = leg.constraints[0];
    EXPECT_EQ(cc.type, ConstraintType::CoordinateCoupler);
    EXPECT_EQ(cc.dependent_coordinate, leg.find_coordinate("knee_angle_pat_r"));
    ASSERT_EQ(cc.independent_coordinates.size(), 1u);
    EXPECT_EQ(cc.independent_coordinates[0], leg.find_coordinate("knee_angle_r"));
    EXPECT_DOUBLE_EQ(cc.coupler_function->value(0.3), 0.3);
    // knee translation1 is a MultiplierFunction of a SimmSpline of knee_angle_r.
    const JointSpec &knee = leg.joints.at(2);
    EXPECT_EQ(knee.name, "knee_r");
    EXPECT_EQ(knee.spatial_transform[3].function->kind(), "MultiplierFunction");
    EXPECT_NEAR(knee.spatial_transform[3].function->value(-2.0944), -0.0037561, 1e-12);
    EXPECT_NEAR(knee.spatial_transform[4].function->value(0.159149), -0.463953, 1e-12);
    EXPECT_EQ(leg.coordinates.at(leg.find_coordinate("knee_angle_r")).motion,
              MotionType::Rotational);
    EXPECT_EQ(leg.coordinates.at(leg.find_coordinate("pelvis_tx")).motion,
              MotionType::Translational);
    const ForceSpec &rf = force(leg, "rect_fem_r");
    const PathPointSpec &p2 = rf.path.points.at(1);
    EXPECT_EQ(p2.type, PathPointType::Conditional);
    EXPECT_EQ(p2.coordinate, leg.find_coordinate("knee_angle_r"));
    const PathPointSpec &p3 = rf.path.points.at(2);
    EXPECT_EQ(p3.type, PathPointType::Moving);
    EXPECT_EQ(p3.moving_coordinates[0], leg.find_coordinate("knee_angle_r"));
    EXPECT_NEAR(p3.moving_functions[0]->value(0), 0.0693987, 1e-12);
    EXPECT_NEAR(p3.moving_functions[2]->value(-1), 0.00157322, 1e-12);
    EXPECT_EQ(leg.markers.size(), 12u);

    const ModelSpec gait = read_osim_file(reference_path("models/gait10dof18musc.osim"));
    const ForceSpec &ham = force(gait, "hamstrings_r");
    EXPECT_EQ(ham.type, "Millard2012EquilibriumMuscle");
    EXPECT_EQ(ham.properties.at("ActiveForceLengthCurve.minimum_value"), "0");
    EXPECT_EQ(ham.properties.at("ForceVelocityCurve.isometric_slope"), "5");
    EXPECT_EQ(ham.properties.count("GeometryPath.Appearance.color"), 0u);

    const ModelSpec tug = read_osim_file(reference_path("models/Tug_of_War_Millard.osim"));
    bool slider = false;
    for (const auto &j : tug.joints) slider = slider || j.type == JointType::Slider;
    EXPECT_TRUE(slider);
    const ModelSpec dp = read_osim_file(reference_path("models/double_pendulum.osim"));
    EXPECT_EQ(force(dp, "Torq1").properties.at("coordinate"), "q1");
    EXPECT_FALSE(force(dp, "Torq1").is_muscle);
    EXPECT_NEAR(dp.joints[0].parent_frame.translation[1], 1.1, 1e-12);
    EXPECT_NEAR(dp.joints[0].child_frame.translation[1], 0.5, 1e-12);
    EXPECT_EQ(dp.joints[1].parent_body, dp.find_body("rod1"));
}

TEST(OsimReader, SinewModels) {
    const ModelSpec p = read_osim_file(source_path("models/pendulum.osim"));
    ASSERT_EQ(p.bodies.size(), 2u);
    EXPECT_EQ(p.bodies[1].name, "bob");
    EXPECT_EQ(p.bodies[1].mass, 1.0);
    EXPECT_EQ(p.bodies[1].mass_center[1], -1.0);
    EXPECT_EQ(p.bodies[1].inertia[0], 1e-6);
    ASSERT_EQ(p.joints.size(), 1u);
    EXPECT_EQ(p.joints[0].type, JointType::Pin);
    EXPECT_EQ(p.joints[0].parent_body, 0);
    ASSERT_EQ(p.coordinates.size(), 1u);
    EXPECT_EQ(p.coordinates[0].name, "theta");
    EXPECT_EQ(p.coordinates[0].default_value, 1.0);
    EXPECT_EQ(p.coordinates[0].range_min, -10.0);  // OpenSim's default range
    EXPECT_EQ(p.gravity[1], -9.80665);

    const ModelSpec d = read_osim_file(source_path("models/double_pendulum.osim"));
    ASSERT_EQ(d.joints.size(), 2u);
    EXPECT_EQ(d.joints[1].parent_body, d.find_body("link1"));
    EXPECT_EQ(d.joints[1].parent_frame.translation[1], -1.0);
    EXPECT_EQ(d.joints[1].child_body, d.find_body("link2"));
    EXPECT_EQ(d.coordinates.at(d.find_coordinate("q1")).default_value, 0.5);
    EXPECT_EQ(d.coordinates.at(d.find_coordinate("q2")).default_value, -0.3);
    EXPECT_EQ(d.bodies.at(2).inertia[2], 1e-3);
}

// An offset frame on an offset frame: the reader composes the two placements.
TEST(OsimReader, NestedOffsetFramesCompose) {
    const std::string joint =
        "<PinJoint name=\"pin\"><socket_parent_frame>outer</socket_parent_frame>"
        "<socket_child_frame>/bodyset/b</socket_child_frame><frames>"
        "<PhysicalOffsetFrame name=\"inner\"><socket_parent>/bodyset/b</socket_parent>"
        "<translation>1 2 3</translation><orientation>0.3 -0.4 0.5</orientation>"
        "</PhysicalOffsetFrame>"
        "<PhysicalOffsetFrame name=\"outer\"><socket_parent>../inner</socket_parent>"
        "<translation>0.5 -1 2</translation><orientation>-0.2 0.7 0.1</orientation>"
        "</PhysicalOffsetFrame></frames></PinJoint>\n";
    // Parent is b too, so use a second body as child.
    const std::string bodies = kBody +
                               "<Body name=\"c\"><mass>1</mass><inertia>1 1 1 0 0 0</inertia>"
                               "</Body>\n";
    std::string j = joint;
    j.replace(j.find("<socket_child_frame>/bodyset/b"), 30, "<socket_child_frame>/bodyset/c");
    const ModelSpec m = read_osim_string(model40(bodies, j), "nested.osim");
    ASSERT_EQ(m.joints.size(), 1u);
    const Placement &p = m.joints[0].parent_frame;
    EXPECT_EQ(m.joints[0].parent_body, m.find_body("b"));
    // Reference: R = Rx Ry Rz for each, composed by matrix products written out here.
    auto rot = [](double a, double b, double c) {
        const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b),
                     cc = std::cos(c), sc = std::sin(c);
        double Rx[3][3] = {{1, 0, 0}, {0, ca, -sa}, {0, sa, ca}};
        double Ry[3][3] = {{cb, 0, sb}, {0, 1, 0}, {-sb, 0, cb}};
        double Rz[3][3] = {{cc, -sc, 0}, {sc, cc, 0}, {0, 0, 1}};
        std::array<std::array<double, 3>, 3> t{}, r{};
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) t[i][k] += Rx[i][l] * Ry[l][k];
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k)
                for (int l = 0; l < 3; ++l) r[i][k] += t[i][l] * Rz[l][k];
        return r;
    };
    const auto R1 = rot(0.3, -0.4, 0.5), R2 = rot(-0.2, 0.7, 0.1);
    const auto Rp = rot(p.xyz_body_rotation[0], p.xyz_body_rotation[1], p.xyz_body_rotation[2]);
    const double t2[3] = {0.5, -1, 2};
    for (int i = 0; i < 3; ++i) {
        double expected_t = (i == 0 ? 1 : i == 1 ? 2 : 3);
        for (int k = 0; k < 3; ++k) expected_t += R1[i][k] * t2[k];
        EXPECT_NEAR(p.translation[i], expected_t, 1e-12) << i;
        for (int k = 0; k < 3; ++k) {
            double expected_r = 0;
            for (int l = 0; l < 3; ++l) expected_r += R1[i][l] * R2[l][k];
            EXPECT_NEAR(Rp[i][k], expected_r, 1e-12) << i << "," << k;
        }
    }
}

TEST(OsimReader, DefaultsWhenAbsent) {
    const std::string wraps = "<PathWrap name=\"w\"><wrap_object>cyl</wrap_object></PathWrap>";
    const ModelSpec m = read_osim_string(model40(kBody, kPin, muscle(kTwoPoints, wraps)), "d.osim");
    ASSERT_EQ(m.wrap_objects.size(), 1u);
    EXPECT_EQ(m.wrap_objects[0].length, 1.0);  // WrapCylinder default length
    EXPECT_EQ(m.wrap_objects[0].quadrant, "all");
    EXPECT_TRUE(m.wrap_objects[0].active);
    const ForceSpec &f = m.forces.at(0);
    ASSERT_EQ(f.path.wraps.size(), 1u);
    EXPECT_EQ(f.path.wraps[0].method, WrapMethod::Hybrid);
    EXPECT_EQ(f.path.wraps[0].range_begin, -1);
    EXPECT_EQ(f.path.wraps[0].range_end, -1);
    const CoordinateSpec &q = m.coordinates.at(0);
    EXPECT_EQ(q.default_value, 0.0);
    EXPECT_FALSE(q.clamped);
    EXPECT_FALSE(q.locked);
    EXPECT_EQ(m.gravity[1], -9.80665);
}

TEST(OsimReader, BadInputs) {
    // Missing file.
    try {
        read_osim_file("/nonexistent/nowhere.osim");
        ADD_FAILURE() << "no error";
    } catch (const Error &e) {
        expect_contains(e.what(), {"nowhere.osim", "cannot open"});
    }
    // Not XML, truncated XML.
    expect_contains(error_of("this is not xml", "notxml.osim"), {"notxml.osim", "XML"});
    const std::string good = model40(kBody, kPin);
    expect_contains(error_of(good.substr(0, good.size() / 2), "cut.osim"), {"cut.osim:", "XML"});
    // Wrong root, unsupported version.
    expect_contains(error_of("<Model name=\"m\"/>", "root.osim"),
                    {"root.osim:1", "OpenSimDocument", "Model"});
    std::string v = good;
    v.replace(v.find("40000"), 5, "10901");
    expect_contains(error_of(v, "old.osim"),
                    {"old.osim:2", "unsupported document version", "10901"});
    // Unknown joint type.
    std::string uj = kPin;
    uj.replace(uj.find("<PinJoint"), 9, "<ScrewJoint")
        .replace(uj.find("</PinJoint>"), 11, "</ScrewJoint>");
    expect_contains(error_of(model40(kBody, uj)),
                    {"bad.osim:", "ScrewJoint 'pin'", "unsupported joint type"});
    // A joint naming a missing body / frame.
    std::string mb = kPin;
    mb.replace(mb.find("/bodyset/b"), 10, "/bodyset/nobody");
    expect_contains(error_of(model40(kBody, mb)),
                    {"bad.osim:", "PinJoint 'pin'", "socket_child_frame", "/bodyset/nobody"});
    std::string mf = kPin;
    mf.replace(mf.find("/ground"), 7, "missing_offset");
    expect_contains(error_of(model40(kBody, mf)), {"PinJoint 'pin'", "missing_offset", "names no"});
    // Non-numeric, negative mass; bad inertia; wrong count; non-finite.
    auto body_with = [](const std::string &from, const std::string &to) {
        std::string b = kBody;
        b.replace(b.find(from), from.size(), to);
        return b;
    };
    expect_contains(error_of(model40(body_with("<mass>1", "<mass>abc"), kPin)),
                    {"bad.osim:", "Body 'b'", "mass", "abc"});
    expect_contains(error_of(model40(body_with("<mass>1", "<mass>-2"), kPin)),
                    {"Body 'b'", "mass must be >= 0", "-2"});
    // Numbers are read by io_text's parse_double: a sign after '+' is no number, an overflow
    // is infinite (refused), an underflow is zero.
    expect_contains(error_of(model40(body_with("<mass>1", "<mass>+-2"), kPin)),
                    {"Body 'b'", "mass must be numeric", "+-2"});
    expect_contains(error_of(model40(body_with("<mass>1", "<mass>1e999"), kPin)),
                    {"Body 'b'", "mass must be finite", "1e999"});
    EXPECT_EQ(read_osim_string(model40(body_with("<mass>1", "<mass>1e-400"), kPin), "tiny.osim")
                  .bodies.at(1)
                  .mass,
              0.0);
    // A triangle-inequality violation is repaired as OpenSim does (released models have one),
    // with a warning naming the body and the values.
    const ModelSpec tri =
        read_osim_string(model40(body_with("1 1 1 0 0 0", "1 1 3 0 0 0"), kPin), "tri.osim");
    ASSERT_EQ(tri.warnings.size(), 1u);
    expect_contains(tri.warnings[0], {"tri.osim:", "Body 'b'", "triangle inequality", "(1, 1, 3)"});
    EXPECT_NEAR(tri.bodies.at(1).inertia[0], std::sqrt(11.0 / 3.0), 1e-12);
    EXPECT_EQ(tri.bodies.at(1).inertia[0], tri.bodies.at(1).inertia[2]);
    expect_contains(error_of(model40(body_with("1 1 1 0 0 0", "-1 1 1 0 0 0"), kPin)),
                    {"Body 'b'", "inertia moments must be >= 0", "-1"});
    expect_contains(error_of(model40(body_with("1 1 1 0 0 0", "1 1 1"), kPin)),
                    {"Body 'b'", "inertia must have 6 numbers, got 3", "1 1 1"});
    expect_contains(
        error_of(model40(body_with("<mass_center>0 0 0", "<mass_center>0 nan 0"), kPin)),
        {"Body 'b'", "mass_center must be finite", "nan"});
    expect_contains(
        error_of(model40(body_with("<mass_center>0 0 0", "<mass_center>0 inf 0"), kPin)),
        {"Body 'b'", "finite", "inf"});
    // Coordinate range min > max.
    std::string rg = kPin;
    rg.replace(rg.find("-1 1"), 4, "2 1");
    expect_contains(error_of(model40(kBody, rg)), {"bad.osim:", "Coordinate 'q'", "range", "2 1"});
    // Path point on a missing body, conditional point on a missing coordinate, wrap on a
    // missing wrap object.
    std::string pb = kTwoPoints;
    pb.replace(pb.find("/bodyset/b"), 10, "/bodyset/ghost");
    expect_contains(error_of(model40(kBody, kPin, muscle(pb))),
                    {"bad.osim:", "PathPoint 'p2'", "/bodyset/ghost"});
    const std::string cond =
        kTwoPoints +
        "<ConditionalPathPoint name=\"c3\"><socket_parent_frame>/bodyset/b</socket_parent_frame>"
        "<socket_coordinate>/jointset/pin/nocoord</socket_coordinate><range>0 1</range>"
        "</ConditionalPathPoint>\n";
    expect_contains(error_of(model40(kBody, kPin, muscle(cond))),
                    {"ConditionalPathPoint 'c3'", "nocoord", "names no coordinate"});
    const std::string wraps = "<PathWrap name=\"w\"><wrap_object>nowrap</wrap_object></PathWrap>";
    expect_contains(error_of(model40(kBody, kPin, muscle(kTwoPoints, wraps))),
                    {"bad.osim:", "PathWrap 'w'", "nowrap"});
    // Unknown constraint type, contact geometry: errors; unknown forces and controller types:
    // kept (the plant refuses them); a PrescribedController's functions must match its list.
    const std::string uc =
        "<ConstraintSet><objects><RollingOnSurfaceConstraint name=\"roll\"/></objects>"
        "</ConstraintSet>";
    expect_contains(error_of(model40(kBody, kPin, "", uc)),
                    {"RollingOnSurfaceConstraint 'roll'", "unsupported constraint type"});
    const std::string ctl =
        "<ControllerSet><objects><PrescribedController name=\"pc\"><FunctionSet><objects>"
        "<Constant name=\"f\"><value>1</value></Constant></objects></FunctionSet>"
        "</PrescribedController></objects></ControllerSet>";
    expect_contains(error_of(model40(kBody, kPin, "", ctl)),
                    {"PrescribedController 'pc'", "has 1 control functions for 0 actuators"});
    const std::string cg =
        "<ContactGeometrySet><objects><ContactBlob name=\"blob\"/></objects></ContactGeometrySet>";
    expect_contains(error_of(model40(kBody, kPin, "", cg)), {"ContactBlob 'blob'", "unsupported"});
    const std::string ub = kBody + "<Bone name=\"x\"/>";
    expect_contains(error_of(model40(ub, kPin)), {"Bone 'x'", "BodySet"});
    const ModelSpec m = read_osim_string(
        model40(kBody, kPin, "<FancyForce name=\"ff\"><stiffness>3 4</stiffness></FancyForce>"),
        "ok.osim");
    ASSERT_EQ(m.forces.size(), 1u);
    EXPECT_EQ(m.forces[0].type, "FancyForce");
    EXPECT_EQ(m.forces[0].properties.at("stiffness"), "3 4");
    // A spline with mismatched x and y.
    std::string sp = kPin;
    sp = "<CustomJoint name=\"cj\"><socket_parent_frame>/ground</socket_parent_frame>"
         "<socket_child_frame>/bodyset/b</socket_child_frame><SpatialTransform>"
         "<TransformAxis name=\"rotation1\"><coordinates>q</coordinates><axis>0 0 1</axis>"
         "<SimmSpline name=\"function\"><x>0 1 2</x><y>0 1</y></SimmSpline></TransformAxis>"
         "</SpatialTransform></CustomJoint>\n";
    expect_contains(error_of(model40(kBody, sp)), {"bad.osim:", "SimmSpline", "x has 3 values"});
}

// The 2.x/3.x layout: joints inside bodies, old inertia elements, errors name the element.
TEST(OsimReader, OldLayoutStrings) {
    auto doc = [](const std::string &parent, const std::string &ixx) {
        return "<OpenSimDocument Version=\"20302\"><Model name=\"old\"><BodySet><objects>\n"
               "<Body name=\"ground\"><mass>0</mass><Joint/></Body>\n"
               "<Body name=\"arm\"><mass>2</mass><mass_center>0 -0.5 0</mass_center>\n"
               "<inertia_xx>" +
               ixx +
               "</inertia_xx><inertia_yy>0.1</inertia_yy>"
               "<inertia_zz>0.1</inertia_zz>\n"
               "<Joint><PinJoint name=\"hinge\"><parent_body>" +
               parent +
               "</parent_body>"
               "<location_in_parent>0 1 0</location_in_parent><location>0 0.2 0</location>"
               "<CoordinateSet><objects><Coordinate name=\"a\"><default_value>0.3</default_value>"
               "<range>-2 2</range><clamped>true</clamped></Coordinate></objects></CoordinateSet>"
               "</PinJoint></Joint></Body>\n</objects></BodySet></Model></OpenSimDocument>\n";
    };
    const ModelSpec m = read_osim_string(doc("ground", "0.1"), "old.osim");
    ASSERT_EQ(m.bodies.size(), 2u);
    EXPECT_EQ(m.bodies[1].inertia[0], 0.1);
    ASSERT_EQ(m.joints.size(), 1u);
    EXPECT_EQ(m.joints[0].parent_body, 0);
    EXPECT_EQ(m.joints[0].parent_frame.translation[1], 1.0);
    EXPECT_EQ(m.joints[0].child_frame.translation[1], 0.2);
    ASSERT_EQ(m.coordinates.size(), 1u);
    EXPECT_TRUE(m.coordinates[0].clamped);
    EXPECT_EQ(m.coordinates[0].default_value, 0.3);
    expect_contains(error_of(doc("nowhere", "0.1"), "old.osim"),
                    {"old.osim:", "PinJoint 'hinge'", "parent_body", "nowhere"});
    expect_contains(error_of(doc("ground", "x1"), "old.osim"),
                    {"old.osim:", "Body 'arm'", "inertia_xx", "x1"});
}
