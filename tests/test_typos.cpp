// Unknown names in model files: the bundled models give no warnings; the closest-name search
// finds typos and not unrelated words; strict reading refuses what a plain read warns of.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "io/io_text.h"
#include "io/model_reader.h"
#include "io/osim_known_names.h"
#include "io/osim_reader.h"
#include "model/error.h"
#include "test_support.h"

namespace {

using sinew::test::source_path;

// Every model shipped in models/ (the .osim files and the URDF muscle sidecar).
std::vector<std::string> bundled_models() {
    std::vector<std::string> files;
    for (const auto &entry : std::filesystem::directory_iterator(source_path("models"))) {
        const std::string p = entry.path().string();
        if (entry.path().extension() == ".osim" || p.find("_muscles.xml") != std::string::npos)
            files.push_back(p);
    }
    return files;
}

TEST(Typos, BundledModelsLoadWithoutWarnings) {
    const std::vector<std::string> files = bundled_models();
    ASSERT_GE(files.size(), 5u) << "expected arm26, arm26_pole, pendulum, double_pendulum, sidecar";
    for (const std::string &f : files) {
        SCOPED_TRACE(f);
        const sinew::ModelSpec spec = sinew::read_model_file(f, true);
        EXPECT_TRUE(spec.warnings.empty()) << spec.warnings.front();
        EXPECT_GE(spec.bodies.size(), 2u);
    }
}

TEST(Typos, ClosestNameIsATypoNotAnotherWord) {
    EXPECT_EQ(sinew::iotext::edit_distance("gravty", "gravity"), 1u);
    EXPECT_EQ(sinew::iotext::edit_distance("Gravity", "gravity"), 0u);
    EXPECT_EQ(sinew::iotext::edit_distance("", "mass"), 4u);
    const std::vector<std::string> known = {"mass", "mass_center", "inertia", "max_control"};
    EXPECT_EQ(sinew::iotext::did_you_mean("mas", known), " (did you mean mass?)");
    EXPECT_EQ(sinew::iotext::did_you_mean("inertai", known), " (did you mean inertia?)");
    EXPECT_EQ(sinew::iotext::did_you_mean("banana", known), "");
    const auto near = sinew::iotext::closest_names("mass_centre", known, 3);
    ASSERT_FALSE(near.empty());
    EXPECT_EQ(near.front(), "mass_center");
}

const char *const kPendulumWithTypo =
    "<OpenSimDocument Version=\"40000\"><Model name=\"p\">\n"
    "<gravty>0 -1 0</gravty>\n"
    "<BodySet><objects><Body name=\"bob\"><mass>1</mass><mass_center>0 -1 0</mass_center>\n"
    "<inertia>1e-6 1e-6 1e-6 0 0 0</inertia><attached_geometry/></Body></objects></BodySet>\n"
    "<JointSet><objects><PinJoint name=\"pin\"><socket_parent_frame>/ground"
    "</socket_parent_frame><socket_child_frame>/bodyset/bob</socket_child_frame>\n"
    "<coordinates><Coordinate name=\"q\"><default_vaule>1</default_vaule></Coordinate>"
    "</coordinates></PinJoint></objects></JointSet>\n"
    "</Model></OpenSimDocument>\n";

TEST(Typos, WarningsDoNotChangeWhatLoads) {
    const sinew::ModelSpec spec = sinew::read_osim_string(kPendulumWithTypo, "typo.osim");
    ASSERT_EQ(spec.warnings.size(), 2u);
    EXPECT_EQ(spec.warnings[0],
              "typo.osim:2: Model 'p': unknown element <gravty> (did you mean gravity?)");
    EXPECT_EQ(spec.warnings[1],
              "typo.osim:6: Coordinate 'q': unknown element <default_vaule> "
              "(did you mean default_value?)");
    // The misspelt values fall back to OpenSim's defaults, as before; visual elements pass.
    EXPECT_EQ(spec.gravity[1], -9.80665);
    ASSERT_EQ(spec.coordinates.size(), 1u);
    EXPECT_EQ(spec.coordinates[0].default_value, 0.0);
}

TEST(Typos, StrictRefusesTheFirstUnknownElementAndListsTheRest) {
    try {
        sinew::read_osim_string(kPendulumWithTypo, "typo.osim", true);
        FAIL() << "strict read accepted an unknown element";
    } catch (const sinew::Error &e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("typo.osim:2: Model 'p': unknown element <gravty>", 0), 0u) << what;
        EXPECT_NE(what.find("strict"), std::string::npos) << what;
        EXPECT_NE(what.find("typo.osim:6: Coordinate 'q'"), std::string::npos) << what;
    }
}

TEST(Typos, EveryTypeTheReaderBuildsHasKnownChildren) {
    for (const char *type : {"Model",
                             "Body",
                             "Ground",
                             "PinJoint",
                             "CustomJoint",
                             "Coordinate",
                             "TransformAxis",
                             "PhysicalOffsetFrame",
                             "WrapCylinder",
                             "WrapEllipsoid",
                             "WrapSphere",
                             "WrapTorus",
                             "GeometryPath",
                             "PathPoint",
                             "ConditionalPathPoint",
                             "MovingPathPoint",
                             "PathWrap",
                             "Marker",
                             "Thelen2003Muscle",
                             "Millard2012EquilibriumMuscle",
                             "DeGrooteFregly2016Muscle",
                             "CoordinateActuator",
                             "PointConstraint",
                             "WeldConstraint",
                             "ContactSphere",
                             "SimmSpline",
                             "LinearFunction",
                             "Constant"})
        EXPECT_TRUE(sinew::osimnames::has_known_children(type)) << type;
    EXPECT_FALSE(sinew::osimnames::has_known_children("objects"));
}

}  // namespace
