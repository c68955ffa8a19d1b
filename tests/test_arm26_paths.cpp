// arm26.osim through the reader and the path module: every muscle's path over the elbow's
// range (lengths finite and continuous, moment arms with the right sign), and BRA equal to the
// hand-built BRA of test_path_wrapping.cpp. Body poses come from a minimal forward kinematics
// that handles what arm26 uses (WeldJoint; CustomJoint with rotations about fixed axes).
#include <gtest/gtest.h>

#include <cmath>

#include "io/osim_reader.h"
#include "model/error.h"
#include "path/geometry_path.h"
#include "test_support.h"

namespace {

using SimTK::Rotation;
using SimTK::Transform;
using SimTK::Vec3;
using sinew::JointType;
using sinew::ModelSpec;
using sinew::path::GeometryPath;
using sinew::path::PathResult;

Transform placement(const sinew::Placement &p) {
    // Body-fixed X-Y-Z angles: successive rotations about the new x, y, z axes.
    const Rotation R = Rotation(p.xyz_body_rotation[0], SimTK::XAxis) *
                       Rotation(p.xyz_body_rotation[1], SimTK::YAxis) *
                       Rotation(p.xyz_body_rotation[2], SimTK::ZAxis);
    return Transform(R, Vec3(p.translation[0], p.translation[1], p.translation[2]));
}

// Rotation matrix for `angle` about `axis` (Rodrigues; built from plain numbers because GCC 12
// warns falsely inside SimTK's Rotation constructors).
SimTK::Mat33 axis_angle(double angle, Vec3 axis) {
    axis = axis / axis.norm();
    const double c = std::cos(angle), s = std::sin(angle), v = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    return SimTK::Mat33(c + x * x * v, x * y * v - z * s, x * z * v + y * s, y * x * v + z * s,
                        c + y * y * v, y * z * v - x * s, z * x * v - y * s, z * y * v + x * s,
                        c + z * z * v);
}

// Poses of all bodies for coordinates q. Only rotations about the three rotation axes of a
// CustomJoint (applied in order) and no translations: enough for arm26.
std::vector<Transform> poses(const ModelSpec &m, const std::vector<double> &q) {
    std::vector<Transform> X(m.bodies.size());
    std::vector<bool> done(m.bodies.size(), false);
    done[0] = true;
    for (size_t pass = 0; pass < m.joints.size(); ++pass) {
        for (const auto &j : m.joints) {
            if (!done[j.parent_body] || done[j.child_body]) continue;
            Transform X_FM;
            if (j.type == JointType::Custom) {
                SimTK::Mat33 R(1, 0, 0, 0, 1, 0, 0, 0, 1);
                for (int i = 0; i < 3; ++i) {
                    const auto &ax = j.spatial_transform[i];
                    double angle = 0;
                    if (ax.function)
                        angle =
                            ax.function->value(ax.coordinates.empty() ? 0.0 : q[ax.coordinates[0]]);
                    R = R * axis_angle(angle, Vec3(ax.axis[0], ax.axis[1], ax.axis[2]));
                }
                for (int i = 3; i < 6; ++i) {
                    const auto &ax = j.spatial_transform[i];
                    const double t = ax.function
                                         ? ax.function->value(
                                               ax.coordinates.empty() ? 0.0 : q[ax.coordinates[0]])
                                         : 0.0;
                    EXPECT_EQ(t, 0.0) << "translations not supported by this test's kinematics";
                }
                X_FM = Transform(Rotation(R, true), Vec3(0));
            } else {
                EXPECT_EQ(j.type, JointType::Weld) << j.name;
            }
            X[j.child_body] =
                X[j.parent_body] * placement(j.parent_frame) * X_FM * ~placement(j.child_frame);
            done[j.child_body] = true;
        }
    }
    for (size_t b = 0; b < done.size(); ++b) EXPECT_TRUE(done[b]) << b;
    return X;
}

TEST(Arm26Paths, AllMusclesOverTheElbowRange) {
    ModelSpec m = sinew::read_osim_file(sinew::test::source_path("models/arm26.osim"));
    const int elbow = m.find_coordinate("r_elbow_flex");
    const int shoulder = m.find_coordinate("r_shoulder_elev");
    ASSERT_GE(elbow, 0);
    ASSERT_GE(shoulder, 0);
    ASSERT_EQ(m.wrap_objects.size(), 4u);
    int checked = 0;
    for (const auto &f : m.forces) {
        if (!f.has_path) continue;
        GeometryPath path(m, f);
        PathResult r = path.make_result();
        const bool flexor = f.name == "BIClong" || f.name == "BICshort" || f.name == "BRA";
        const int n = 130;
        double prev = NAN, worst = 0;
        int wrapped = 0;
        for (int k = 0; k <= n; ++k) {
            std::vector<double> q(m.coordinates.size(), 0.0);
            q[elbow] = m.coordinates[elbow].range_max * k / n;
            auto X = poses(m, q);
            path.compute(X.data(), q.data(), r);
            ASSERT_TRUE(std::isfinite(r.length)) << f.name;
            wrapped += r.nodes.size() > f.path.points.size() ? 1 : 0;
            if (k > 0) worst = std::max(worst, std::fabs(r.length - prev));
            prev = r.length;
            // Elbow moment arm by central differences.
            const double h = 1e-6;
            auto qp = q, qm = q;
            qp[elbow] += h;
            qm[elbow] -= h;
            PathResult rp = path.make_result(), rm = path.make_result();
            auto Xp = poses(m, qp), Xm = poses(m, qm);
            path.compute(Xp.data(), qp.data(), rp);
            path.compute(Xm.data(), qm.data(), rm);
            const double ma = -(rp.length - rm.length) / (2 * h);
            if (k % 65 == 0)
                std::printf(
                    "%-8s elbow %5.1f deg: length %.6f m, %zu nodes, elbow moment arm %+.5f m\n",
                    f.name.c_str(), q[elbow] * 180 / SimTK::Pi, r.length, r.nodes.size(), ma);
            if (flexor)
                EXPECT_GT(ma, 0.0) << f.name << " at " << q[elbow];
            else
                EXPECT_LT(ma, 0.0) << f.name << " at " << q[elbow];
            EXPECT_LT(std::fabs(ma), 0.06) << f.name;
        }
        std::printf("%-8s wraps at %d of %d poses, largest step %.3g m\n", f.name.c_str(), wrapped,
                    n + 1, worst);
        EXPECT_LT(worst, 0.06 * m.coordinates[elbow].range_max / n) << f.name;
        ++checked;
    }
    EXPECT_EQ(checked, 6);
}

TEST(Arm26Paths, BrachialisMatchesHandBuiltNumbers) {
    ModelSpec m = sinew::read_osim_file(sinew::test::source_path("models/arm26.osim"));
    const int bra = m.find_force("BRA");
    ASSERT_GE(bra, 0);
    GeometryPath path(m, m.forces[bra]);
    std::vector<double> q(m.coordinates.size(), 0.0);
    q[m.find_coordinate("r_elbow_flex")] = 0.3;
    auto X = poses(m, q);
    PathResult r = path.make_result();
    path.compute(X.data(), q.data(), r);
    // Hand-built in the humerus frame (see test_path_wrapping.cpp): the humerus at identity.
    ModelSpec h;
    h.bodies.resize(3);
    h.coordinates.resize(1);
    sinew::WrapObjectSpec tri = m.wrap_objects[m.forces[bra].path.wraps[0].wrap_object];
    tri.body = 1;
    h.wrap_objects.push_back(tri);
    sinew::ForceSpec f = m.forces[bra];
    f.path.points[0].body = 1;
    f.path.points[1].body = 2;
    f.path.wraps[0].wrap_object = 0;
    GeometryPath hand(h, f);
    const int hum = m.find_body("r_humerus"), uln = m.find_body("r_ulna_radius_hand");
    Transform Xh[3] = {Transform(), Transform(), ~X[hum] * X[uln]};
    PathResult rh = hand.make_result();
    const double qh = 0.3;
    hand.compute(Xh, &qh, rh);
    EXPECT_NEAR(r.length, rh.length, 1e-12);
    EXPECT_EQ(r.nodes.size(), rh.nodes.size());
}

}  // namespace
