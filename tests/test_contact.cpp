// Compliant contact (HuntCrossleyForce on ContactSphere / ContactHalfSpace, parameters in the
// 4.x file form): a sphere hitting a half space against Hunt-Crossley's closed-form largest
// penetration, its mechanical energy never rising; and WalkerModel over 1 s (its feet meet the
// platform, the pelvis stays above it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "io/model_reader.h"
#include "plant/instance.h"
#include "plant/plant.h"
#include "plant/spec_geometry.h"
#include "test_support.h"
#include "tools/forward_tool.h"

using namespace sinew;

namespace {

constexpr double kMass = 1.0, kRadius = 0.1, kModulus = 1e6, kDissipation = 0.5;
constexpr double kGap = 0.01, kImpactSpeed = 1.0;

// A 1 kg sphere (radius 0.1) on a vertical slider (coordinate y, the height of its centre)
// above a half space whose surface is the plane y = 0; no gravity. It starts kGap above the
// surface moving down at kImpactSpeed, so it meets the plane at exactly that speed. Contact
// parameters in the 4.x form (<HuntCrossleyForce::ContactParametersSet
// name="contact_parameters">), no friction.
std::string sphere_model() {
    char text[4096];
    std::snprintf(
        text, sizeof text,
        "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"40000\">"
        "<Model name=\"drop\"><Ground name=\"ground\" /><gravity>0 0 0</gravity>"
        "<BodySet name=\"bodyset\"><objects><Body name=\"ball\"><mass>%.17g</mass>"
        "<mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body></objects>"
        "</BodySet><JointSet name=\"jointset\"><objects><SliderJoint name=\"j\">"
        "<socket_parent_frame>p</socket_parent_frame><socket_child_frame>c</socket_child_frame>"
        "<coordinates><Coordinate name=\"y\"><default_value>%.17g</default_value>"
        "<default_speed_value>%.17g</default_speed_value><range>-10 10</range></Coordinate>"
        "</coordinates><frames><PhysicalOffsetFrame name=\"p\"><socket_parent>/ground"
        "</socket_parent><translation>0 0 0</translation><orientation>0 0 1.5707963267948966"
        "</orientation></PhysicalOffsetFrame><PhysicalOffsetFrame name=\"c\"><socket_parent>"
        "/bodyset/ball</socket_parent><translation>0 0 0</translation><orientation>0 0 "
        "1.5707963267948966</orientation></PhysicalOffsetFrame></frames></SliderJoint>"
        "</objects></JointSet><ContactGeometrySet name=\"contactgeometryset\"><objects>"
        "<ContactHalfSpace name=\"floor\"><socket_frame>/ground</socket_frame><location>0 0 0"
        "</location><orientation>0 0 -1.5707963267948966</orientation></ContactHalfSpace>"
        "<ContactSphere name=\"ball_surface\"><socket_frame>/bodyset/ball</socket_frame>"
        "<location>0 0 0</location><orientation>0 0 0</orientation><radius>%.17g</radius>"
        "</ContactSphere></objects></ContactGeometrySet><ForceSet name=\"forceset\"><objects>"
        "<HuntCrossleyForce name=\"contact\"><HuntCrossleyForce::ContactParametersSet "
        "name=\"contact_parameters\"><objects><HuntCrossleyForce::ContactParameters>"
        "<geometry>floor ball_surface</geometry><stiffness>%.17g</stiffness><dissipation>%.17g"
        "</dissipation><static_friction>0</static_friction><dynamic_friction>0"
        "</dynamic_friction><viscous_friction>0</viscous_friction>"
        "</HuntCrossleyForce::ContactParameters></objects></HuntCrossleyForce::"
        "ContactParametersSet><transition_velocity>0.01</transition_velocity>"
        "</HuntCrossleyForce></objects></ForceSet></Model></OpenSimDocument>\n",
        kMass, kRadius + kGap, -kImpactSpeed, kRadius, kModulus, kDissipation);
    return text;
}

// Simbody's Hunt-Crossley force for a sphere of radius R on a half space, both of stiffness
// E and dissipation c: f = K x^(3/2) (1 + 3/2 c xdot), K = 4/3 sqrt(R) E / 2^(3/2) (the two
// surfaces' stiffnesses combine as E / 2^(3/2); SimTK::HuntCrossleyForce's documentation).
double contact_stiffness() {
    return 4.0 / 3.0 * std::sqrt(kRadius) * kModulus / std::pow(2.0, 1.5);
}

}  // namespace

TEST(Contact, SphereOnHalfSpaceReachesHuntCrossleysLargestPenetration) {
    const std::string dir = test::scratch_dir("contact");
    test::write_scratch_file(dir, "drop.osim", sphere_model());
    ForwardOptions o;
    o.model_file = dir + "/drop.osim";
    o.final_time = 0.05;
    o.tolerance = 1e-10;
    o.max_step = 1e-5;  // rows dense enough that the peak is sampled to ~1e-9 m
    o.precision = 16;
    o.quiet = true;
    o.name = "drop";
    o.results_directory = dir;
    ForwardResult r = run_forward(o);
    ASSERT_TRUE(r.ok) << r.message;
    {
        // A host's derivatives (the instance, not the forward tool's integrator) see the same
        // contact force: K x^(3/2) at rest.
        auto plant = Plant::build(read_model_file(o.model_file), LoadOptions{});
        Instance inst(plant);
        std::vector<double> x{kRadius - 1e-3, 0.0}, xdot(2);
        ASSERT_EQ(inst.derivatives(0.0, x.data(), nullptr, xdot.data()), Status::Ok)
            << inst.message();
        EXPECT_NEAR(xdot[1] * kMass, contact_stiffness() * std::pow(1e-3, 1.5),
                    1e-9 * contact_stiffness() * std::pow(1e-3, 1.5));
    }

    // Largest penetration (Hunt & Crossley 1975; e.g. Gilardi & Sharf 2002, Mech Mach Theory
    // 37:1213, eq. for the Hunt-Crossley model): with a = 3/2 c, m v dv/dx = -K x^(3/2) (1 + a
    // v) separates into m v dv / (1 + a v) = -K x^(3/2) dx; integrating from the impact speed
    // v0 to 0 and from 0 to x_max gives 2/5 K x_max^(5/2) = m / a^2 (a v0 - ln(1 + a v0)).
    const double K = contact_stiffness(), a = 1.5 * kDissipation, v0 = kImpactSpeed;
    const double x_max = std::pow(kMass / (a * a) * (a * v0 - std::log1p(a * v0)) / (0.4 * K), 0.4);

    // Mechanical energy: kinetic plus the contact's elastic 2/5 K x^(5/2).
    auto energy = [&](double y, double v) {
        const double x = kRadius - y;
        return 0.5 * kMass * v * v + (x > 0 ? 0.4 * K * std::pow(x, 2.5) : 0.0);
    };
    const double e0 = energy(kRadius + kGap, -kImpactSpeed);
    const double kEnergyTolerance = 1e-9;  // relative to e0: integrator error, not physics
    double deepest = 0, previous = e0, largest_rise = 0, final_speed = 0;
    int rows = 0;
    for (const auto &row : r.states.rows) {
        const double y = row[1], v = row[2];
        deepest = std::max(deepest, kRadius - y);
        const double e = energy(y, v);
        largest_rise = std::max(largest_rise, e - previous);
        previous = e;
        final_speed = v;
        ++rows;
    }
    const double kPenetrationTolerance = 1e-5;  // relative: sampling and integration
    std::printf(
        "sphere on half space: largest penetration %.9e m, Hunt-Crossley closed form %.9e m "
        "(relative %.2e, tolerance %.0e); %d rows, largest energy rise %.2e J of %.3f J; "
        "rebound speed %.4f m/s\n",
        deepest, x_max, std::fabs(deepest / x_max - 1), kPenetrationTolerance, rows, largest_rise,
        e0, final_speed);
    ASSERT_GT(rows, 1000);
    EXPECT_NEAR(deepest, x_max, kPenetrationTolerance * x_max);
    EXPECT_LE(largest_rise, kEnergyTolerance * e0);
    // It bounced: it leaves upward, slower than it came (energy was dissipated).
    EXPECT_GT(final_speed, 0.0);
    EXPECT_LT(final_speed, kImpactSpeed);
    EXPECT_LT(previous, e0 * (1 - 1e-3));
}

namespace {

// Height of each contact sphere's centre above the half space (along its outward normal),
// for each row of a states table of `plant`.
struct SphereHeights {
    std::vector<std::string> names;
    std::vector<double> radius;
    std::vector<int> body;
    std::vector<std::vector<double>> height;  // [row][sphere]
};

SphereHeights sphere_heights(const Plant &plant, const Storage &states) {
    const ModelSpec &spec = plant.spec();
    SphereHeights h;
    int plane = -1;
    for (size_t g = 0; g < spec.contact_geometry.size(); ++g) {
        const auto &c = spec.contact_geometry[g];
        if (c.type == ContactGeometryType::HalfSpace) plane = static_cast<int>(g);
        if (c.type != ContactGeometryType::Sphere) continue;
        h.names.push_back(c.name);
        h.radius.push_back(c.radius);
        h.body.push_back(c.body);
    }
    if (plane < 0) return h;
    SimTK::State s = plant.default_state();
    std::vector<double> x(plant.num_states());
    for (const auto &row : states.rows) {
        for (int i = 0; i < plant.num_states(); ++i) x[i] = row[1 + i];
        plant.x_to_state(x.data(), s);
        plant.system().realize(s, SimTK::Stage::Position);
        auto pose = [&](int g) {
            const auto &c = spec.contact_geometry[g];
            return plant.matter().getMobilizedBody(plant.body_mobod(c.body)).getBodyTransform(s) *
                   to_transform(c.placement);
        };
        const SimTK::Transform X_GP = pose(plane);
        // A half space fills local x > 0: its outward normal is local -x.
        const SimTK::Vec3 normal = X_GP.R() * SimTK::Vec3(-1, 0, 0);
        std::vector<double> heights;
        for (size_t g = 0; g < spec.contact_geometry.size(); ++g)
            if (spec.contact_geometry[g].type == ContactGeometryType::Sphere)
                heights.push_back(SimTK::dot(pose(static_cast<int>(g)).p() - X_GP.p(), normal));
        h.height.push_back(heights);
    }
    return h;
}

}  // namespace

TEST(Contact, WalkerModelFeetMeetThePlatformAndThePelvisStaysAboveIt) {
    const std::string model = test::reference_path("models/WalkerModel.osim");
    if (!std::ifstream(model)) {
        std::printf("needs %s (../shared/reference)\n", model.c_str());
        std::exit(77);
    }
    ForwardOptions o;
    o.model_file = model;
    o.final_time = 1.0;
    o.quiet = true;
    o.name = "walker";
    o.results_directory = test::scratch_dir("contact");
    ForwardResult r = run_forward(o);
    ASSERT_TRUE(r.ok) << r.message;
    auto plant = Plant::build(read_model_file(model), LoadOptions{});
    const SphereHeights h = sphere_heights(*plant, r.states);
    ASSERT_EQ(h.names.size(), 6u);
    ASSERT_GT(h.height.size(), 10u);
    ASSERT_GT(r.states.rows.back()[0], 1.0 - 1e-9);
    // A foot touches when its sphere's centre comes within its radius of the plane (the model's
    // initial pose already presses the right foot 2.6 cm in; the walker then falls and its feet
    // land again). No sphere's centre ever goes below the plane (nothing falls through), and the
    // pelvis's hip spheres, which it lands on, sink less than half their radius.
    const int pelvis = plant->spec().find_body("Pelvis");
    double deepest_foot = -1, lowest_centre = 1e9, lowest_pelvis = 1e9;
    int landing_rows = 0;  // rows after 0.1 s with a foot on the platform
    for (size_t i = 0; i < h.height.size(); ++i) {
        const auto &row = h.height[i];
        for (size_t k = 0; k < row.size(); ++k) {
            lowest_centre = std::min(lowest_centre, row[k]);
            if (h.names[k].find("Foot") != std::string::npos) {
                deepest_foot = std::max(deepest_foot, h.radius[k] - row[k]);
                if (r.states.rows[i][0] > 0.1 && row[k] < h.radius[k]) ++landing_rows;
            }
            if (h.body[k] == pelvis) lowest_pelvis = std::min(lowest_pelvis, row[k]);
        }
    }
    std::printf(
        "WalkerModel, 1 s, %zu rows: deepest foot penetration %.3e m, %d rows after 0.1 s "
        "with a foot on the platform, lowest sphere centre %.4f m, lowest hip sphere centre "
        "%.4f m above it (radius 0.05)\n",
        h.height.size(), deepest_foot, landing_rows, lowest_centre, lowest_pelvis);
    EXPECT_GT(deepest_foot, 0.0);   // the feet meet the platform
    EXPECT_LT(deepest_foot, 0.05);  // and do not sink through it (radius 0.05)
    EXPECT_GT(lowest_centre, 0.0);
    EXPECT_GT(lowest_pelvis, 0.0);
}

namespace {

// A cube of side 0.2 centred on its body's origin, triangles wound outward.
const char *kCubeObj =
    "v -0.1 -0.1 -0.1\nv 0.1 -0.1 -0.1\nv 0.1 0.1 -0.1\nv -0.1 0.1 -0.1\n"
    "v -0.1 -0.1 0.1\nv 0.1 -0.1 0.1\nv 0.1 0.1 0.1\nv -0.1 0.1 0.1\n"
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
    "f 4 8 7\nf 4 7 3\nf 1 5 8\nf 1 8 4\nf 2 3 7\nf 2 7 6\n";

}  // namespace

TEST(Contact, ElasticFoundationMeshOnHalfSpacePushesWithStiffnessTimesAreaTimesDepth) {
    const std::string dir = test::scratch_dir("contact");
    test::write_scratch_file(dir, "cube.obj", kCubeObj);
    std::string text = sphere_model();
    // The sphere becomes a mesh cube, the Hunt-Crossley force an elastic foundation.
    auto replace = [&text](const std::string &from, const std::string &to) {
        const auto at = text.find(from);
        ASSERT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
    };
    const auto sphere_begin = text.find("<ContactSphere");
    const auto sphere_end = text.find("</ContactSphere>") + std::string("</ContactSphere>").size();
    text.replace(sphere_begin, sphere_end - sphere_begin,
                 "<ContactMesh name=\"ball_surface\"><socket_frame>/bodyset/ball</socket_frame>"
                 "<location>0 0 0</location><orientation>0 0 0</orientation>"
                 "<filename>cube.obj</filename></ContactMesh>");
    for (int i = 0; i < 2; ++i)
        replace("HuntCrossleyForce::ContactParametersSet",
                "ElasticFoundationForce::ContactParametersSet");
    replace("<HuntCrossleyForce::ContactParameters>",
            "<ElasticFoundationForce::ContactParameters>");
    replace("</HuntCrossleyForce::ContactParameters>",
            "</ElasticFoundationForce::ContactParameters>");
    replace("<HuntCrossleyForce name", "<ElasticFoundationForce name");
    replace("</HuntCrossleyForce>", "</ElasticFoundationForce>");
    const std::string path = test::write_scratch_file(dir, "cube.osim", text);
    auto plant = Plant::build(read_model_file(path), LoadOptions{});
    // At rest, only the bottom face (two triangles, area A = 0.04) is inside the half space, its
    // centroids at the depth x: Simbody's elastic foundation pushes with k A x (the mesh's
    // stiffness k; no gravity in this model).
    const double A = 0.04, kTolerance = 1e-9;
    int compared = 0;
    for (double x : {1e-4, 1e-3, 5e-3}) {
        Instance inst(plant);
        std::vector<double> state(plant->num_states(), 0.0), xdot(plant->num_states());
        state[0] = 0.1 - x;
        ASSERT_EQ(inst.derivatives(0.0, state.data(), nullptr, xdot.data()), Status::Ok)
            << inst.message();
        EXPECT_NEAR(xdot[1] * kMass, kModulus * A * x, kTolerance * kModulus * A * x) << x;
        ++compared;
    }
    EXPECT_EQ(compared, 3);
    Instance inst(plant);
    std::vector<double> above{0.15, 0.0}, xdot(2);
    ASSERT_EQ(inst.derivatives(0.0, above.data(), nullptr, xdot.data()), Status::Ok);
    EXPECT_EQ(xdot[1], 0.0);  // clear of the floor: no force
}

TEST(Contact, ContactMeshNeedsAReadableFileAndAnElasticFoundation) {
    const std::string dir = test::scratch_dir("contact");
    std::string text = sphere_model();
    const auto b = text.find("<ContactSphere");
    const auto e = text.find("</ContactSphere>") + std::string("</ContactSphere>").size();
    text.replace(b, e - b,
                 "<ContactMesh name=\"ball_surface\"><socket_frame>/bodyset/ball</socket_frame>"
                 "<filename>cube.obj</filename></ContactMesh>");
    test::write_scratch_file(dir, "cube.obj", kCubeObj);
    const std::string path = test::write_scratch_file(dir, "mesh_hunt.osim", text);
    try {
        Plant::build(read_model_file(path), LoadOptions{});
        FAIL() << "a mesh under a HuntCrossleyForce was accepted";
    } catch (const std::exception &err) {
        EXPECT_NE(std::string(err.what()).find("meshes take an ElasticFoundationForce"),
                  std::string::npos)
            << err.what();
    }
}
