// The reader's side of the force elements: bodies and frames of non-path forces resolved into
// ForceSpec::attachments (4.0 sockets, 4.0 frames owned by the force, 3.x body names and
// offsets), HuntCrossleyForce contact parameters, and the ContactGeometrySet.
#include <gtest/gtest.h>

#include <string>

#include "io/osim_reader.h"
#include "model/error.h"

using namespace sinew;

namespace {

std::string model40(const std::string &forces, const std::string &contact = "") {
    return "<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"40000\">\n<Model name=\"m\">\n"
           "<Ground name=\"ground\"/>\n<BodySet><objects>\n"
           "<Body name=\"a\"><mass>1</mass><inertia>1 1 1 0 0 0</inertia></Body>\n"
           "<Body name=\"b\"><mass>1</mass><inertia>1 1 1 0 0 0</inertia></Body>\n"
           "</objects></BodySet>\n<JointSet><objects>\n"
           "<PinJoint name=\"ja\"><socket_parent_frame>/ground</socket_parent_frame>"
           "<socket_child_frame>/bodyset/a</socket_child_frame><coordinates><Coordinate "
           "name=\"qa\"/></coordinates></PinJoint>\n"
           "<PinJoint name=\"jb\"><socket_parent_frame>/bodyset/a</socket_parent_frame>"
           "<socket_child_frame>/bodyset/b</socket_child_frame><coordinates><Coordinate "
           "name=\"qb\"/></coordinates></PinJoint>\n"
           "</objects></JointSet>\n<ContactGeometrySet><objects>\n" +
           contact + "</objects></ContactGeometrySet>\n<ForceSet><objects>\n" + forces +
           "</objects></ForceSet>\n</Model>\n</OpenSimDocument>\n";
}

const ForceAttachmentSpec *find(const ForceSpec &f, const std::string &socket) {
    for (const auto &a : f.attachments)
        if (a.socket == socket) return &a;
    return nullptr;
}

}  // namespace

TEST(ForceAttachments, Version40SocketsAndOwnFrames) {
    const std::string forces =
        "<PointToPointSpring name=\"s\"><socket_body1>/bodyset/a</socket_body1>"
        "<socket_body2>/bodyset/b</socket_body2><point1>0 1 0</point1></PointToPointSpring>\n"
        "<BushingForce name=\"bu\"><socket_frame1>a_offset</socket_frame1>"
        "<socket_frame2>/bodyset/b</socket_frame2><frames><PhysicalOffsetFrame name=\"a_offset\">"
        "<socket_parent>/bodyset/a</socket_parent><translation>0.1 0.2 0.3</translation>"
        "<orientation>0 0 0.5</orientation></PhysicalOffsetFrame></frames>"
        "<rotational_stiffness>1 2 3</rotational_stiffness></BushingForce>\n"
        "<TorqueActuator name=\"t\"><bodyA>b</bodyA><bodyB>ground</bodyB></TorqueActuator>\n"
        "<PointActuator name=\"p\"><body>a</body></PointActuator>\n";
    const ModelSpec m = read_osim_string(model40(forces), "m.osim");
    ASSERT_EQ(m.forces.size(), 4u);
    const ForceSpec &s = m.forces[0];
    ASSERT_EQ(s.attachments.size(), 2u);
    EXPECT_EQ(find(s, "body1")->body, m.find_body("a"));
    EXPECT_EQ(find(s, "body2")->body, m.find_body("b"));
    EXPECT_EQ(s.properties.at("point1"), "0 1 0");
    const ForceSpec &bu = m.forces[1];
    ASSERT_NE(find(bu, "frame1"), nullptr);
    EXPECT_EQ(find(bu, "frame1")->body, m.find_body("a"));
    EXPECT_EQ(find(bu, "frame1")->placement.translation[2], 0.3);
    EXPECT_EQ(find(bu, "frame1")->placement.xyz_body_rotation[2], 0.5);
    EXPECT_EQ(find(bu, "frame2")->body, m.find_body("b"));
    EXPECT_EQ(bu.properties.count("frames.PhysicalOffsetFrame.translation"), 0u);
    EXPECT_EQ(find(m.forces[2], "bodyA")->body, m.find_body("b"));
    EXPECT_EQ(find(m.forces[2], "bodyB")->body, 0);
    EXPECT_EQ(find(m.forces[3], "body")->body, m.find_body("a"));
}

TEST(ForceAttachments, ContactGeometryAndHuntCrossleyParameters) {
    const std::string contact =
        "<ContactHalfSpace name=\"floor\"><socket_frame>/ground</socket_frame><location>0 0.1 0"
        "</location><orientation>0 0 -1.5</orientation></ContactHalfSpace>\n"
        "<ContactSphere name=\"ball\"><socket_frame>/bodyset/b</socket_frame><radius>0.05"
        "</radius></ContactSphere>\n"
        "<ContactMesh name=\"mesh\"><socket_frame>/bodyset/a</socket_frame></ContactMesh>\n";
    const std::string hc =
        "<HuntCrossleyForce name=\"h\"><contact_parameters><HuntCrossleyForce::"
        "ContactParametersSet><objects><HuntCrossleyForce::ContactParameters><geometry>floor"
        "</geometry><stiffness>1e7</stiffness><dissipation>0.5</dissipation>"
        "</HuntCrossleyForce::ContactParameters><HuntCrossleyForce::ContactParameters>"
        "<geometry>ball mesh</geometry><stiffness>2e6</stiffness><static_friction>0.9"
        "</static_friction></HuntCrossleyForce::ContactParameters></objects>"
        "</HuntCrossleyForce::ContactParametersSet></contact_parameters><transition_velocity>"
        "0.2</transition_velocity></HuntCrossleyForce>\n";
    const ModelSpec m = read_osim_string(model40(hc, contact), "m.osim");
    ASSERT_EQ(m.contact_geometry.size(), 3u);
    EXPECT_EQ(m.contact_geometry[0].type, ContactGeometryType::HalfSpace);
    EXPECT_EQ(m.contact_geometry[0].body, 0);
    EXPECT_EQ(m.contact_geometry[0].placement.translation[1], 0.1);
    EXPECT_EQ(m.contact_geometry[0].placement.xyz_body_rotation[2], -1.5);
    EXPECT_EQ(m.contact_geometry[1].type, ContactGeometryType::Sphere);
    EXPECT_EQ(m.contact_geometry[1].radius, 0.05);
    EXPECT_EQ(m.contact_geometry[1].body, m.find_body("b"));
    EXPECT_EQ(m.contact_geometry[2].type, ContactGeometryType::Mesh);
    EXPECT_EQ(m.contact_geometry[2].mesh_file, "");  // no filename: only an error if used
    EXPECT_EQ(m.contact_geometry[2].type_name, "ContactMesh");
    const ForceSpec &h = m.forces[0];
    ASSERT_EQ(h.contact_parameters.size(), 2u);
    EXPECT_EQ(h.contact_parameters[0].geometry, std::vector<std::string>{"floor"});
    EXPECT_EQ(h.contact_parameters[0].stiffness, 1e7);
    EXPECT_EQ(h.contact_parameters[0].dissipation, 0.5);
    EXPECT_EQ(h.contact_parameters[1].geometry, (std::vector<std::string>{"ball", "mesh"}));
    EXPECT_EQ(h.contact_parameters[1].static_friction, 0.9);
    EXPECT_EQ(h.properties.at("transition_velocity"), "0.2");
    // A sphere needs a positive radius.
    try {
        read_osim_string(model40("",
                                 "<ContactSphere name=\"s\"><socket_frame>/ground"
                                 "</socket_frame><radius>-1</radius></ContactSphere>"),
                         "r.osim");
        ADD_FAILURE() << "no error";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("radius must be > 0"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("r.osim:"), std::string::npos) << e.what();
    }
}

TEST(ForceAttachments, OldLayoutBodyNamesAndBushingOffsets) {
    const std::string doc =
        "<OpenSimDocument Version=\"30000\"><Model name=\"old\"><BodySet><objects>\n"
        "<Body name=\"ground\"><mass>0</mass><Joint/></Body>\n"
        "<Body name=\"arm\"><mass>2</mass><inertia_xx>0.1</inertia_xx><inertia_yy>0.1"
        "</inertia_yy><inertia_zz>0.1</inertia_zz>\n"
        "<Joint><PinJoint name=\"hinge\"><parent_body>ground</parent_body>"
        "<CoordinateSet><objects><Coordinate name=\"a\"/></objects></CoordinateSet>"
        "</PinJoint></Joint></Body>\n</objects></BodySet>\n"
        "<ContactGeometrySet><objects><ContactSphere name=\"ball\"><body_name>arm</body_name>"
        "<location>0 -1 0</location><radius>0.1</radius></ContactSphere></objects>"
        "</ContactGeometrySet>\n"
        "<ForceSet><objects>\n"
        "<PointToPointSpring name=\"s\"><body1>ground</body1><body2>arm</body2>"
        "</PointToPointSpring>\n"
        "<BushingForce name=\"bu\"><body_1>ground</body_1><body_2>arm</body_2>"
        "<location_body_1>0 1 0</location_body_1><orientation_body_2>0.1 0 0"
        "</orientation_body_2></BushingForce>\n"
        "</objects></ForceSet></Model></OpenSimDocument>\n";
    const ModelSpec m = read_osim_string(doc, "old.osim");
    ASSERT_EQ(m.forces.size(), 2u);
    EXPECT_EQ(find(m.forces[0], "body1")->body, 0);
    EXPECT_EQ(find(m.forces[0], "body2")->body, 1);
    const ForceSpec &bu = m.forces[1];
    EXPECT_EQ(find(bu, "frame1")->body, 0);
    EXPECT_EQ(find(bu, "frame1")->placement.translation[1], 1.0);
    EXPECT_EQ(find(bu, "frame2")->body, 1);
    EXPECT_EQ(find(bu, "frame2")->placement.xyz_body_rotation[0], 0.1);
    ASSERT_EQ(m.contact_geometry.size(), 1u);
    EXPECT_EQ(m.contact_geometry[0].body, 1);
    EXPECT_EQ(m.contact_geometry[0].placement.translation[1], -1.0);
}
