// Path geometry: active points, wrap surfaces against hand-computed answers, continuity at the
// onset of wrapping, the envelope property behind the force computation, no allocation in
// compute(), and arm26's BRA over the TRI cylinder (numbers hand-copied from arm26.osim).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "allocation_counter.h"
#include "model/error.h"
#include "path/geometry_path.h"
#include "path/wrap_surfaces.h"

namespace {

using SimTK::Transform;
using SimTK::Vec3;
using sinew::ForceSpec;
using sinew::ModelSpec;
using sinew::PathPointSpec;
using sinew::PathPointType;
using sinew::PathWrapSpec;
using sinew::WrapMethod;
using sinew::WrapObjectSpec;
using sinew::WrapType;
using sinew::path::GeometryPath;
using sinew::path::PathResult;

const double kPi = SimTK::Pi;

Vec3 unit(const Vec3 &v) {
    return v / v.norm();
}

class Linear : public sinew::Function {
  public:
    Linear(double slope, double intercept) : a_(slope), b_(intercept) {}
    double value(double x) const override { return a_ * x + b_; }
    double derivative(double, int order) const override { return order == 1 ? a_ : 0.0; }
    std::string kind() const override { return "Linear"; }

  private:
    double a_, b_;
};

// ground (0) and two free bodies (1, 2); one coordinate "q" with range [-1, 1].
ModelSpec base_model() {
    ModelSpec m;
    m.bodies.resize(3);
    m.bodies[0].name = "ground";
    m.bodies[1].name = "b1";
    m.bodies[2].name = "b2";
    sinew::CoordinateSpec c;
    c.name = "q";
    c.range_min = -1;
    c.range_max = 1;
    m.coordinates.push_back(c);
    return m;
}

PathPointSpec fixed_point(int body, Vec3 p) {
    PathPointSpec s;
    s.body = body;
    s.location = {p[0], p[1], p[2]};
    return s;
}

ForceSpec muscle(std::vector<PathPointSpec> points, std::vector<PathWrapSpec> wraps = {}) {
    ForceSpec f;
    f.type = "Thelen2003Muscle";
    f.name = "m";
    f.has_path = true;
    f.path.points = std::move(points);
    f.path.wraps = std::move(wraps);
    return f;
}

int add_wrap(ModelSpec &m, WrapType type, int body, const std::string &quadrant = "all") {
    WrapObjectSpec w;
    w.name = "w" + std::to_string(m.wrap_objects.size());
    w.type = type;
    w.body = body;
    w.quadrant = quadrant;
    m.wrap_objects.push_back(w);
    return static_cast<int>(m.wrap_objects.size()) - 1;
}

PathWrapSpec path_wrap(int object, WrapMethod method = WrapMethod::Hybrid) {
    PathWrapSpec w;
    w.wrap_object = object;
    w.method = method;
    return w;
}

// Length of the shortest planar path from a to b (both outside the circle of radius r at the
// origin) around the circle, when it sweeps the angle `sweep` (seen from the centre) between
// the directions of a and b.
double planar_wrap_length(double r, Vec3 a, Vec3 b, double sweep) {
    const double da = a.norm(), db = b.norm();
    const double arc = sweep - std::acos(r / da) - std::acos(r / db);
    return std::sqrt(da * da - r * r) + std::sqrt(db * db - r * r) + r * arc;
}

struct Poses {
    Transform X[3];
};

double length_of(const GeometryPath &path, const Poses &poses, double q = 0) {
    PathResult r = path.make_result();
    path.compute(poses.X, &q, r);
    return r.length;
}

// Gradient of the path length with respect to translating body 2 (the far end), by central
// differences.
Vec3 gradient_at_far_end(const GeometryPath &path, Poses &P) {
    const double eps = 1e-6;
    Vec3 grad;
    for (int k = 0; k < 3; ++k) {
        Vec3 d(0, 0, 0);
        d[k] = eps;
        P.X[2] = Transform(d);
        const double lp = length_of(path, P);
        P.X[2] = Transform(-d);
        const double lm = length_of(path, P);
        grad[k] = (lp - lm) / (2 * eps);
    }
    P.X[2] = Transform();
    return grad;
}

// For a two-point path wrapping once: |dL/d(far end) - unit vector of the last segment|, the
// envelope property (infinity if the path does not wrap).
double envelope_error(const GeometryPath &path, Poses &P) {
    PathResult r = path.make_result();
    const double q = 0;
    path.compute(P.X, &q, r);
    if (r.nodes.size() != 4) return std::numeric_limits<double>::infinity();
    const Vec3 expected = unit(r.nodes[3].position - r.nodes[2].position);
    return (gradient_at_far_end(path, P) - expected).norm();
}

int count_arcs(const PathResult &r) {
    int n = 0;
    for (const auto &node : r.nodes) n += node.arc_to_next ? 1 : 0;
    return n;
}

TEST(PathWrapping, StraightPathLengthAndNodes) {
    ModelSpec m = base_model();
    const Vec3 a(0, 0, 0), b(0.1, 0.2, -0.05), c(0.3, 0.1, 0.0);
    GeometryPath path(m, muscle({fixed_point(0, a), fixed_point(1, b), fixed_point(2, c)}));
    Poses P;
    P.X[1] = Transform(Vec3(0.01, 0, 0));
    PathResult r = path.make_result();
    const double q = 0;
    path.compute(P.X, &q, r);
    ASSERT_EQ(r.nodes.size(), 3u);
    const double expected = (b + Vec3(0.01, 0, 0) - a).norm() + (c - (b + Vec3(0.01, 0, 0))).norm();
    EXPECT_NEAR(r.length, expected, 1e-15);
    EXPECT_EQ(count_arcs(r), 0);
    EXPECT_EQ(r.nodes[1].path_point, 1);
    EXPECT_EQ(r.nodes[1].body, 1);
    EXPECT_NEAR((r.nodes[1].position - (b + Vec3(0.01, 0, 0))).norm(), 0, 1e-15);
}

TEST(PathWrapping, ConditionalAndMovingPoints) {
    ModelSpec m = base_model();
    PathPointSpec via = fixed_point(0, Vec3(0.05, 0.05, 0));
    via.type = PathPointType::Conditional;
    via.coordinate = 0;
    via.range_min = 0.2;
    via.range_max = 0.5;
    PathPointSpec mover = fixed_point(0, Vec3(0.1, 0.0, 0.02));
    mover.type = PathPointType::Moving;
    mover.moving_coordinates = {0, -1, -1};
    mover.moving_functions[0] = std::make_shared<Linear>(0.1, 0.2);   // x = 0.1 q + 0.2
    mover.moving_functions[1] = std::make_shared<Linear>(5.0, 0.03);  // no coordinate: f(0)
    GeometryPath path(m, muscle({fixed_point(0, Vec3(0, 0, 0)), via, mover}));
    Poses P;
    PathResult r = path.make_result();
    // OpenSim's 1e-5 slack on the range.
    double q = 0.2 - 0.9e-5;
    path.compute(P.X, &q, r);
    EXPECT_EQ(r.nodes.size(), 3u);
    q = 0.2 - 1.1e-5;
    path.compute(P.X, &q, r);
    EXPECT_EQ(r.nodes.size(), 2u);
    q = 0.5 + 0.9e-5;
    path.compute(P.X, &q, r);
    EXPECT_EQ(r.nodes.size(), 3u);
    // Moving point: f(clamped q) for x, f(0) for y, the fixed location for z.
    q = 0.7;
    Vec3 p = path.point_location(2, &q);
    EXPECT_NEAR(p[0], 0.27, 1e-15);
    EXPECT_NEAR(p[1], 0.03, 1e-15);
    EXPECT_NEAR(p[2], 0.02, 1e-15);
    q = 3.0;  // beyond the range [-1, 1]: clamped to 1
    p = path.point_location(2, &q);
    EXPECT_NEAR(p[0], 0.3, 1e-15);
    Vec3 d = path.point_location_derivative(2, &q, 0);
    EXPECT_NEAR(d[0], 0.1, 1e-15);
    EXPECT_EQ(d[1], 0.0);  // its function has no coordinate
    EXPECT_EQ(d[2], 0.0);
    EXPECT_EQ(path.point_location_derivative(0, &q, 0).norm(), 0.0);
}

TEST(PathWrapping, BadSpecsThrowNamingTheMuscle) {
    ModelSpec m = base_model();
    ForceSpec one = muscle({fixed_point(0, Vec3(0, 0, 0))});
    one.where.file = "x.osim";
    one.where.line = 12;
    try {
        GeometryPath p(m, one);
        FAIL() << "no throw";
    } catch (const sinew::Error &e) {
        EXPECT_NE(std::string(e.what()).find("x.osim:12: Thelen2003Muscle 'm'"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(GeometryPath(m, muscle({fixed_point(0, Vec3()), fixed_point(7, Vec3())})),
                 sinew::Error);
    EXPECT_THROW(
        GeometryPath(m, muscle({fixed_point(0, Vec3()), fixed_point(1, Vec3())}, {path_wrap(3)})),
        sinew::Error);
    const int w = add_wrap(m, WrapType::Cylinder, 0, "sideways");
    EXPECT_THROW(
        GeometryPath(m, muscle({fixed_point(0, Vec3()), fixed_point(1, Vec3())}, {path_wrap(w)})),
        sinew::Error);
}

// A segment over a cylinder (axis z, radius r): planar tangent lines plus the arc.
TEST(PathWrapping, CylinderMatchesTangentLinesPlusArc) {
    ModelSpec m = base_model();
    const int w = add_wrap(m, WrapType::Cylinder, 0);
    m.wrap_objects[w].radius = 0.02;
    m.wrap_objects[w].length = 0.1;
    const Vec3 a(-0.08, 0.01, 0), b(0.07, 0.005, 0);
    GeometryPath path(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(w)}));
    Poses P;
    PathResult r = path.make_result();
    const double q = 0;
    path.compute(P.X, &q, r);
    ASSERT_EQ(r.nodes.size(), 4u);
    EXPECT_TRUE(r.nodes[1].arc_to_next);
    EXPECT_EQ(r.nodes[1].wrap, 0);
    EXPECT_EQ(r.nodes[1].path_point, -1);
    const double sweep = std::acos(SimTK::dot(unit(a), unit(b)));  // over the top (+y)
    const double expected = planar_wrap_length(0.02, a, b, sweep);
    EXPECT_NEAR(r.length, expected, 1e-12);
    // Tangent points lie on the surface, above the axis.
    for (int i : {1, 2}) {
        const Vec3 t = r.nodes[i].position;
        EXPECT_NEAR(std::hypot(t[0], t[1]), 0.02, 1e-12);
        EXPECT_GT(t[1], 0);
    }
    EXPECT_NEAR(
        r.nodes[1].arc_length + (r.nodes[1].position - a).norm() + (b - r.nodes[2].position).norm(),
        r.length, 1e-14);

    // The same wrap on a moving body with a placement (body-fixed XYZ
    // angles): the same length, tangent points fixed on that body.
    ModelSpec m2 = base_model();
    const int w2 = add_wrap(m2, WrapType::Cylinder, 1);
    m2.wrap_objects[w2].radius = 0.02;
    m2.wrap_objects[w2].length = 0.1;
    m2.wrap_objects[w2].placement.translation = {0.01, -0.02, 0.03};
    m2.wrap_objects[w2].placement.xyz_body_rotation = {0.3, -0.7, 1.1};
    // Body-fixed X-Y-Z: successive rotations about the new x, y, z axes.
    const SimTK::Rotation R = SimTK::Rotation(0.3, SimTK::XAxis) *
                              SimTK::Rotation(-0.7, SimTK::YAxis) *
                              SimTK::Rotation(1.1, SimTK::ZAxis);
    Poses P2;
    P2.X[1] = Transform(SimTK::Rotation(0.4, SimTK::UnitVec3(1, 2, 3)), Vec3(0.1, 0.2, -0.1));
    const Transform X_GW = P2.X[1] * Transform(R, Vec3(0.01, -0.02, 0.03));
    GeometryPath moved(
        m2, muscle({fixed_point(0, X_GW * a), fixed_point(0, X_GW * b)}, {path_wrap(w2)}));
    PathResult r2 = moved.make_result();
    moved.compute(P2.X, &q, r2);
    ASSERT_EQ(r2.nodes.size(), 4u);
    EXPECT_NEAR(r2.length, expected, 1e-12);
    EXPECT_EQ(r2.nodes[1].body, 1);
    EXPECT_NEAR((P2.X[1] * r2.nodes[1].location_in_body - r2.nodes[1].position).norm(), 0, 1e-15);
    EXPECT_NEAR((r2.nodes[1].position - X_GW * r.nodes[1].position).norm(), 0, 1e-12);
}

// Ends at different heights along the axis: the geodesic unrolls to a straight line,
// length = sqrt(planar^2 + dz^2). OpenSim's tangent refinement gets within its 0.1 degree
// tangency test; without the refinement (OpenSim >= 4.4 single wrap) the length is longer.
TEST(PathWrapping, CylinderHelixNearGeodesic) {
    ModelSpec m = base_model();
    const int w = add_wrap(m, WrapType::Cylinder, 0);
    m.wrap_objects[w].radius = 0.02;
    m.wrap_objects[w].length = 0.2;
    const Vec3 a(-0.08, 0.01, -0.03), b(0.07, 0.005, 0.04);
    const Vec3 a2(a[0], a[1], 0), b2(b[0], b[1], 0);
    const double planar =
        planar_wrap_length(0.02, a2, b2, std::acos(SimTK::dot(unit(a2), unit(b2))));
    const double geodesic = std::sqrt(planar * planar + 0.07 * 0.07);
    Poses P;
    GeometryPath refined(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(w)}));
    const double L = length_of(refined, P);
    std::printf("helix: geodesic %.9f, OpenSim 4.1 method %.9f (diff %.3g)\n", geodesic, L,
                L - geodesic);
    EXPECT_NEAR(L, geodesic, 2e-5 * geodesic);
    EXPECT_GE(L, geodesic - 1e-12);
    sinew::path::PathOptions opt;
    opt.wrap.skip_cylinder_refinement = true;
    GeometryPath coarse(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(w)}), opt);
    const double Lc = length_of(coarse, P);
    std::printf("helix without refinement %.9f (diff %.3g)\n", Lc, Lc - geodesic);
    EXPECT_GE(Lc, geodesic - 1e-12);
}

TEST(PathWrapping, CylinderQuadrants) {
    const double r = 0.02;
    const Vec3 a(-0.1, 0.03, 0), b(0.1, 0.03, 0);  // passes above the cylinder, misses it
    const double straight = (b - a).norm();
    Poses P;
    auto length_with = [&](const std::string &quadrant, Vec3 pa, Vec3 pb) {
        ModelSpec m = base_model();
        const int w = add_wrap(m, WrapType::Cylinder, 0, quadrant);
        m.wrap_objects[w].radius = r;
        m.wrap_objects[w].length = 0.1;
        GeometryPath path(m, muscle({fixed_point(0, pa), fixed_point(0, pb)}, {path_wrap(w)}));
        return length_of(path, P);
    };
    // "all" and "+y": the segment misses on the active side, no wrap.
    EXPECT_NEAR(length_with("all", a, b), straight, 1e-15);
    EXPECT_NEAR(length_with("y", a, b), straight, 1e-15);
    // "-y": the path must pass on the -y side, so it is pulled round underneath.
    const double under =
        planar_wrap_length(r, a, b, 2 * kPi - std::acos(SimTK::dot(unit(a), unit(b))));
    EXPECT_NEAR(length_with("-y", a, b), under, 1e-12);
    EXPECT_GT(under, straight + 0.01);
    // A segment cutting the cylinder wraps over the top with "all" and "+y".
    const Vec3 c(-0.1, 0.01, 0), d(0.1, 0.01, 0);
    const double over = planar_wrap_length(r, c, d, std::acos(SimTK::dot(unit(c), unit(d))));
    EXPECT_NEAR(length_with("all", c, d), over, 1e-12);
    EXPECT_NEAR(length_with("+y", c, d), over, 1e-12);
    // Tangent points beyond both ends of the (finite) cylinder: no wrap.
    const Vec3 e(-0.1, 0.01, 0.2), f(0.1, 0.01, 0.2);
    EXPECT_NEAR(length_with("all", e, f), (f - e).norm(), 1e-15);
}

TEST(PathWrapping, SphereAndEllipsoidAsSphere) {
    const double R = 0.025;
    const Vec3 a(-0.07, 0.01, 0.02), b(0.06, 0.004, -0.01);
    // Great circle in the plane through the centre and both ends.
    const double expected = planar_wrap_length(R, a, b, std::acos(SimTK::dot(unit(a), unit(b))));
    Poses P;
    ModelSpec m = base_model();
    const int s = add_wrap(m, WrapType::Sphere, 0);
    m.wrap_objects[s].radius = R;
    const int e = add_wrap(m, WrapType::Ellipsoid, 0);
    m.wrap_objects[e].dimensions = {R, R, R};
    GeometryPath sphere(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(s)}));
    const double Ls = length_of(sphere, P);
    EXPECT_NEAR(Ls, expected, 1e-12);
    for (WrapMethod method : {WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial}) {
        GeometryPath ell(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(e, method)}));
        PathResult r = ell.make_result();
        const double q = 0;
        ell.compute(P.X, &q, r);
        ASSERT_EQ(r.nodes.size(), 4u);
        std::printf("ellipsoid-as-sphere (method %d): %.9f vs sphere %.9f (diff %.3g)\n",
                    static_cast<int>(method), r.length, Ls, r.length - Ls);
        // The ellipsoid arc is a polyline of 1 mm chords and its tangent iteration stops at a
        // residual of 1e-8 (squared, scaled units): a few micrometres.
        EXPECT_NEAR(r.length, Ls, 2e-5);
        EXPECT_NEAR(r.nodes[1].position.norm(), R, 1e-5);
    }
    // Missing the sphere: no wrap.
    const Vec3 c(-0.07, 0.03, 0), d(0.07, 0.03, 0);
    GeometryPath miss(m, muscle({fixed_point(0, c), fixed_point(0, d)}, {path_wrap(s)}));
    EXPECT_NEAR(length_of(miss, P), (d - c).norm(), 1e-15);
}

TEST(PathWrapping, EllipsoidWrapsAndIsTangent) {
    ModelSpec m = base_model();
    const int e = add_wrap(m, WrapType::Ellipsoid, 0);
    m.wrap_objects[e].dimensions = {0.035, 0.02, 0.02};
    const Vec3 a(-0.06, 0.01, 0.01), b(0.05, 0.005, -0.02);
    Poses P;
    for (WrapMethod method : {WrapMethod::Hybrid, WrapMethod::Midpoint, WrapMethod::Axial}) {
        GeometryPath path(m,
                          muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(e, method)}));
        PathResult r = path.make_result();
        const double q = 0;
        path.compute(P.X, &q, r);
        ASSERT_EQ(r.nodes.size(), 4u);
        EXPECT_GT(r.length, (b - a).norm());
        // Tangent points on the surface, and the straight pieces tangent there.
        for (int i : {1, 2}) {
            const Vec3 t = r.nodes[i].position;
            const Vec3 dims(0.035, 0.02, 0.02);
            double f = 0;
            for (int k = 0; k < 3; ++k) f += (t[k] / dims[k]) * (t[k] / dims[k]);
            EXPECT_NEAR(f, 1.0, 1e-3);
            Vec3 normal(t[0] / (dims[0] * dims[0]), t[1] / (dims[1] * dims[1]),
                        t[2] / (dims[2] * dims[2]));
            normal = unit(normal);
            const Vec3 end = i == 1 ? a : b;
            EXPECT_NEAR(SimTK::dot(unit(end - t), normal), 0.0, 2e-3);
        }
        std::printf("ellipsoid method %d: length %.9f\n", static_cast<int>(method), r.length);
    }
}

TEST(PathWrapping, TorusBasic) {
    ModelSpec m = base_model();
    const int t = add_wrap(m, WrapType::Torus, 0);
    m.wrap_objects[t].inner_radius = 0.02;
    m.wrap_objects[t].outer_radius = 0.1;
    Poses P;
    // Through the tube near its inner side: wraps round the inner side of the tube, in the
    // plane y = 0 (a circle of radius 0.02 centred at (0.1, 0, 0)).
    const Vec3 a(0.09, 0, 0.05), b(0.09, 0, -0.05);
    GeometryPath path(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(t)}));
    const Vec3 c(0.1, 0, 0);
    const Vec3 ra = a - c, rb = b - c;
    const double expected =
        planar_wrap_length(0.02, ra, rb, std::acos(SimTK::dot(unit(ra), unit(rb))));
    const double L = length_of(path, P);
    EXPECT_NEAR(L, expected, 1e-9);
    // Through the middle of the hole: no wrap.
    GeometryPath hole(
        m, muscle({fixed_point(0, Vec3(0.01, 0, 0.05)), fixed_point(0, Vec3(0.01, 0, -0.05))},
                  {path_wrap(t)}));
    EXPECT_NEAR(length_of(hole, P), 0.1, 1e-15);
}

// The length is continuous as the segment moves into the obstacle.
TEST(PathWrapping, LengthContinuousAtOnset) {
    for (WrapType type : {WrapType::Cylinder, WrapType::Sphere, WrapType::Ellipsoid}) {
        ModelSpec m = base_model();
        const int w = add_wrap(m, type, 0);
        m.wrap_objects[w].radius = 0.02;
        m.wrap_objects[w].length = 0.1;
        m.wrap_objects[w].dimensions = {0.03, 0.02, 0.025};
        GeometryPath path(m, muscle({fixed_point(1, Vec3(-0.08, 0, 0.003)),
                                     fixed_point(2, Vec3(0.07, 0, -0.002))},
                                    {path_wrap(w)}));
        Poses P;
        const double h0 = 0.0215, step = 2e-6;
        double prev = NAN, worst = 0;
        int wrapped = 0, straight = 0;
        for (int k = 0; k <= 1500; ++k) {
            const double h = h0 - k * step;  // height of both ends above the axis
            P.X[1] = Transform(Vec3(0, h, 0));
            P.X[2] = Transform(Vec3(0, h, 0));
            PathResult r = path.make_result();
            const double q = 0;
            path.compute(P.X, &q, r);
            (r.nodes.size() == 4 ? wrapped : straight)++;
            if (k > 0) worst = std::max(worst, std::fabs(r.length - prev));
            prev = r.length;
        }
        std::printf("type %d: %d straight, %d wrapped, largest step %.3g m for %.1g m moves\n",
                    static_cast<int>(type), straight, wrapped, worst, step);
        EXPECT_GT(wrapped, 100);
        EXPECT_GT(straight, 100);
        // A jump would show as a step much larger than the move itself.
        EXPECT_LT(worst, step);
    }
}

// The envelope property: with the tangent points held fixed on the wrap body, the derivative
// of the length with respect to moving an end is the unit vector of the adjacent straight
// segment. Checked by central differences of the full wrap computation.
TEST(PathWrapping, EnvelopeGradientIsSegmentDirection) {
    struct Case {
        const char *what;
        WrapType type;
        Vec3 a, b;
        Vec3 dims;
        double tol;
    };
    const Vec3 ell(0.035, 0.02, 0.02), round(0.025, 0.025, 0.025);
    // Tolerances: exact tangents give FD accuracy. The helix is refined only to OpenSim's 0.1
    // degree tangency test. OpenSim's ellipsoid path lies in a plane through both ends that is
    // not a geodesic plane, so its length gradient is not exactly the segment direction (its
    // forces use the segment direction all the same); the same for the torus, wrapped over a
    // tangent cylinder. With equal semi-axes the ellipsoid plane is a great circle.
    const Case cases[] = {
        {"cylinder, planar", WrapType::Cylinder, Vec3(-0.08, 0.01, 0.0), Vec3(0.07, 0.005, 0.0),
         ell, 1e-6},
        {"cylinder, helix", WrapType::Cylinder, Vec3(-0.08, 0.01, -0.03), Vec3(0.07, 0.005, 0.04),
         ell, 3e-3},
        {"sphere", WrapType::Sphere, Vec3(-0.07, 0.01, 0.02), Vec3(0.06, 0.004, -0.01), ell, 1e-6},
        {"ellipsoid, equal axes", WrapType::Ellipsoid, Vec3(-0.07, 0.01, 0.02),
         Vec3(0.06, 0.004, -0.01), round, 2e-3},
        {"ellipsoid", WrapType::Ellipsoid, Vec3(-0.06, 0.01, 0.01), Vec3(0.05, 0.005, -0.02), ell,
         0.05},
        {"torus", WrapType::Torus, Vec3(0.09, 0.01, 0.05), Vec3(0.092, -0.005, -0.05), ell, 2e-3},
    };
    for (const Case &c : cases) {
        ModelSpec m = base_model();
        const int w = add_wrap(m, c.type, 0);
        m.wrap_objects[w].radius = c.type == WrapType::Sphere ? 0.025 : 0.02;
        m.wrap_objects[w].length = 0.2;
        m.wrap_objects[w].dimensions = {c.dims[0], c.dims[1], c.dims[2]};
        m.wrap_objects[w].inner_radius = 0.02;
        m.wrap_objects[w].outer_radius = 0.1;
        // The wrap object sits on ground; the far end is on body 2, moved by translation.
        GeometryPath path(m, muscle({fixed_point(0, c.a), fixed_point(2, c.b)}, {path_wrap(w)}));
        Poses P;
        const double error = envelope_error(path, P);
        std::printf("%s: |grad - unit| = %.3g\n", c.what, error);
        EXPECT_LT(error, c.tol) << c.what;
    }
}

// With geodesic wrapping the path is a true shortest path: its length's gradient with respect to
// an end is that end's segment direction, to finite-difference accuracy, for prolate and
// three-axis ellipsoids and the cylinder's helix; on a sphere-shaped ellipsoid the geodesic is
// the great circle; and compute() still allocates nothing.
TEST(PathWrapping, GeodesicWrapsAreShortestPaths) {
    sinew::path::PathOptions exact;
    exact.wrap.cylinder_geodesic = true;
    exact.wrap.ellipsoid_geodesic = true;
    exact.pass_tolerance = 1e-14;
    exact.max_passes = 100;
    struct Case {
        const char *what;
        WrapType type;
        Vec3 a, b, dims;
    };
    const Case cases[] = {
        {"cylinder, helix", WrapType::Cylinder, Vec3(-0.08, 0.01, -0.03), Vec3(0.07, 0.005, 0.04),
         Vec3(0)},
        {"prolate ellipsoid", WrapType::Ellipsoid, Vec3(-0.06, 0.01, 0.01),
         Vec3(0.05, 0.005, -0.02), Vec3(0.035, 0.02, 0.02)},
        {"three-axis ellipsoid", WrapType::Ellipsoid, Vec3(-0.05, 0.02, 0.015),
         Vec3(0.045, -0.01, -0.025), Vec3(0.03, 0.022, 0.015)},
        {"round the long axis's end", WrapType::Ellipsoid, Vec3(-0.0344, 0.0151, -0.0076),
         Vec3(0.056, -0.093, 0.0281), Vec3(0.035, 0.02, 0.02)},
    };
    for (const Case &c : cases) {
        ModelSpec m = base_model();
        const int w = add_wrap(m, c.type, 0);
        m.wrap_objects[w].radius = 0.02;
        m.wrap_objects[w].length = 0.2;
        m.wrap_objects[w].dimensions = {c.dims[0], c.dims[1], c.dims[2]};
        GeometryPath path(m, muscle({fixed_point(0, c.a), fixed_point(2, c.b)}, {path_wrap(w)}),
                          exact);
        GeometryPath opensim(m, muscle({fixed_point(0, c.a), fixed_point(2, c.b)}, {path_wrap(w)}));
        Poses P;
        const double error = envelope_error(path, P);
        std::printf("%s: geodesic length %.9f m (OpenSim's %.9f), |grad - unit| = %.3g\n", c.what,
                    length_of(path, P), length_of(opensim, P), error);
        EXPECT_LT(error, 1e-7) << c.what;
    }

    // Equal semi-axes: the great circle of the sphere wrap.
    const double R = 0.025;
    const Vec3 a(-0.07, 0.01, 0.02), b(0.06, 0.004, -0.01);
    ModelSpec m = base_model();
    const int e = add_wrap(m, WrapType::Ellipsoid, 0);
    m.wrap_objects[e].dimensions = {R, R, R};
    GeometryPath round(m, muscle({fixed_point(0, a), fixed_point(0, b)}, {path_wrap(e)}), exact);
    Poses P;
    const double expected = planar_wrap_length(R, a, b, std::acos(SimTK::dot(unit(a), unit(b))));
    EXPECT_NEAR(length_of(round, P), expected, 1e-10);

    // No allocation, with an ellipsoid and a cylinder on one path (the passes to the fixed point).
    const int c = add_wrap(m, WrapType::Cylinder, 0);
    m.wrap_objects[c].radius = 0.02;
    m.wrap_objects[c].length = 0.1;
    m.wrap_objects[e].dimensions = {0.03, 0.02, 0.02};
    m.wrap_objects[e].placement.translation = {0.15, 0, 0};
    GeometryPath two(
        m,
        muscle({fixed_point(0, Vec3(-0.08, 0.01, 0)), fixed_point(0, Vec3(0.22, 0.005, 0))},
               {path_wrap(c), path_wrap(e)}),
        exact);
    PathResult r = two.make_result();
    EXPECT_EQ(allocation_counter::during([&] {
                  for (double q : {0.5, -0.5}) two.compute(P.X, &q, r);
              }),
              0);
    EXPECT_EQ(count_arcs(r), 2);
}

// Two wraps on one path (multi-pass), conditional point changing the count, no allocation.
// Where the geodesic search fails (a path end on the surface of a thin one-sided ellipsoid,
// found by a random scan), OpenSim's path stands in and the result names the wrap; elsewhere it
// names none.
TEST(PathWrapping, GeodesicMissIsReported) {
    sinew::path::PathOptions exact;
    exact.wrap.ellipsoid_geodesic = true;
    ModelSpec m = base_model();
    const int w = add_wrap(m, WrapType::Ellipsoid, 0, "+z");
    m.wrap_objects[w].dimensions = {0.04, 0.02, 0.01};
    const Vec3 on_surface(-0.0010868664860474581, -0.01588604612197602, -0.0060699616508685522);
    const Vec3 far(0.026900269060206497, -0.028912286644323878, 0.046873969372826008);
    Poses P;
    double q = 0;
    GeometryPath missed(
        m, muscle({fixed_point(0, on_surface), fixed_point(0, far)}, {path_wrap(w)}), exact);
    PathResult r = missed.make_result();
    missed.compute(P.X, &q, r);
    EXPECT_EQ(r.geodesic_missed_wrap, 0);
    EXPECT_EQ(count_arcs(r), 1);  // OpenSim's wrap, not a straight line
    // Ends off the surface: the same ellipsoid's wrap finds its geodesic.
    GeometryPath found(m,
                       muscle({fixed_point(0, Vec3(-0.000736, -0.014609, -0.028442)),
                               fixed_point(0, Vec3(0.047365, 0.026583, 0.041330))},
                              {path_wrap(w)}),
                       exact);
    PathResult f = found.make_result();
    found.compute(P.X, &q, f);
    EXPECT_EQ(count_arcs(f), 1);
    EXPECT_EQ(f.geodesic_missed_wrap, -1);
}

TEST(PathWrapping, ComputeDoesNotAllocate) {
    ModelSpec m = base_model();
    const int c = add_wrap(m, WrapType::Cylinder, 0);
    m.wrap_objects[c].radius = 0.02;
    m.wrap_objects[c].length = 0.1;
    const int e = add_wrap(m, WrapType::Ellipsoid, 0);
    m.wrap_objects[e].dimensions = {0.03, 0.02, 0.02};
    m.wrap_objects[e].placement.translation = {0.15, 0, 0};
    PathPointSpec via = fixed_point(0, Vec3(0.075, 0.02, 0));
    via.type = PathPointType::Conditional;
    via.coordinate = 0;
    via.range_min = 0;
    via.range_max = 1;
    GeometryPath path(
        m, muscle({fixed_point(0, Vec3(-0.08, 0.01, 0)), via, fixed_point(0, Vec3(0.22, 0.005, 0))},
                  {path_wrap(c), path_wrap(e)}));
    Poses P;
    PathResult r = path.make_result();
    const size_t cap = r.nodes.capacity();
    const void *data = r.nodes.data();
    size_t most = 0;
    EXPECT_EQ(allocation_counter::during([&] {
                  for (double q : {0.5, -0.5, 0.2, -0.9, 0.9}) {
                      path.compute(P.X, &q, r);
                      most = std::max(most, r.nodes.size());
                  }
              }),
              0);
    EXPECT_EQ(r.nodes.capacity(), cap);
    EXPECT_EQ(static_cast<const void *>(r.nodes.data()), data);
    EXPECT_EQ(most, 7u);  // 3 points and both wraps' tangent pairs
    // A copy computes the same.
    GeometryPath copy = path;
    PathResult r2 = copy.make_result();
    const double q = 0.5;
    path.compute(P.X, &q, r);
    copy.compute(P.X, &q, r2);
    EXPECT_EQ(r.length, r2.length);
}

// arm26: BRA (humerus -> ulna) over the TRI cylinder on the humerus, numbers from arm26.osim.
TEST(PathWrapping, Arm26BrachialisOverTricepsCylinder) {
    ModelSpec m;
    m.bodies.resize(3);
    m.bodies[0].name = "ground";
    m.bodies[1].name = "r_humerus";
    m.bodies[2].name = "r_ulna_radius_hand";
    sinew::CoordinateSpec elbow;
    elbow.name = "r_elbow_flex";
    elbow.range_min = 0;
    elbow.range_max = 2.26893;
    m.coordinates.push_back(elbow);
    WrapObjectSpec tri;
    tri.name = "TRI";
    tri.type = WrapType::Cylinder;
    tri.body = 1;
    tri.placement.xyz_body_rotation = {-0.14015, -0.0062831900000000001, 0.15498500000000001};
    tri.placement.translation = {0.0028, -0.29189999999999999, -0.0068999999999999999};
    tri.quadrant = "all";
    tri.radius = 0.016;
    tri.length = 0.05;
    m.wrap_objects.push_back(tri);
    ForceSpec bra = muscle(
        {fixed_point(1, Vec3(0.0067999999999999996, -0.1739, -0.0035999999999999999)),
         fixed_point(2,
                     Vec3(-0.0032000000000000002, -0.023900000000000001, 0.00089999999999999998))},
        {path_wrap(0)});
    bra.name = "BRA";
    GeometryPath path(m, bra);
    // r_elbow: parent frame on the humerus at (0.0061, -0.2904, -0.0123), child frame at the
    // ulna origin, rotation q about (0.04940001, 0.03660001, 0.99810825).
    const Vec3 axis(0.049400010000000001, 0.036600010000000002, 0.99810825000000003);
    auto poses = [&](double q) {
        Poses P;
        P.X[1] = Transform();
        P.X[2] = Transform(Vec3(0.0061000000000000004, -0.29039999999999999, -0.0123)) *
                 Transform(SimTK::Rotation(q, SimTK::UnitVec3(axis)), Vec3(0));
        return P;
    };
    double prev = NAN, worst = 0;
    int wrapped = 0;
    const int n = 130;
    for (int k = 0; k <= n; ++k) {
        const double q = elbow.range_max * k / n;
        Poses P = poses(q);
        PathResult r = path.make_result();
        path.compute(P.X, &q, r);
        wrapped += r.nodes.size() == 4 ? 1 : 0;
        if (k > 0) worst = std::max(worst, std::fabs(r.length - prev));
        prev = r.length;
        // Moment arm -dL/dq by central differences.
        const double h = 1e-6;
        const double ma =
            -(length_of(path, poses(q + h), q + h) - length_of(path, poses(q - h), q - h)) /
            (2 * h);
        if (k % 26 == 0)
            std::printf("BRA q = %6.1f deg: length %.6f m, wraps %d, moment arm %.5f m\n",
                        q * 180 / kPi, r.length, r.nodes.size() == 4 ? 1 : 0, ma);
        EXPECT_GT(ma, 0.0) << q;   // a flexor over the whole range
        EXPECT_LT(ma, 0.04) << q;  // and a plausible size
    }
    EXPECT_GT(wrapped, 0);                 // the TRI cylinder is in play near full extension
    EXPECT_LT(worst, 0.04 * 2.26893 / n);  // no jumps (moment arm < 4 cm times the step)
}

// The closest point on the ellipsoid (semi-axes a, centred at the origin) to p inside it, by
// bisection on the Lagrange multiplier: t in (-min a^2, 0] with sum a_i^2 p_i^2 / (t + a_i^2)^2
// = 1, where that sum falls monotonically. Returns the outward unit normal there.
Vec3 normal_at_closest_point_by_bisection(const Vec3 &a, const Vec3 &p) {
    const Vec3 a2(a[0] * a[0], a[1] * a[1], a[2] * a[2]);
    double lo = -std::min(a2[0], std::min(a2[1], a2[2])), hi = 0.0;
    for (int i = 0; i < 200 && hi - lo > 0.0; ++i) {
        const double t = 0.5 * (lo + hi);
        if (t == lo || t == hi) break;
        double sum = 0.0;
        for (int k = 0; k < 3; ++k) sum += a2[k] * p[k] * p[k] / ((t + a2[k]) * (t + a2[k]));
        (sum > 1.0 ? lo : hi) = t;
    }
    const double t = 0.5 * (lo + hi);
    const Vec3 n(p[0] / (t + a2[0]), p[1] / (t + a2[1]), p[2] / (t + a2[2]));
    return n / n.norm();
}

// The point of the ellipsoid's surface in direction u from its centre.
Vec3 surface_point(const Vec3 &a, const Vec3 &u) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) s += u[k] * u[k] / (a[k] * a[k]);
    return u / std::sqrt(s);
}

// The hybrid fan's sum from its interpolant (src/path/ellipsoid_fan.cpp) against the 298
// samples themselves, each closest point found by bisection instead (an independent route):
// within 1e-12 of the sum's size wherever the interpolant is accepted, and accepted for most
// chords a wrap makes (ends on the surface up to 40 degrees apart seen from the centre).
TEST(PathWrapping, EllipsoidFanInterpolationMatchesTheSampledSum) {
    std::mt19937 rng(11);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> spread(0.05, 0.7);  // rad, about the centre
    const Vec3 shapes[] = {Vec3(1.0, 1.0, 1.0), Vec3(0.9, 1.4, 0.7), Vec3(0.5, 1.0, 1.5),
                           Vec3(1.2, 1.2, 0.6)};
    int tried = 0, accepted = 0;
    double worst = 0.0;
    for (const Vec3 &a : shapes) {
        for (int c = 0; c < 150; ++c) {
            Vec3 u(gauss(rng), gauss(rng), gauss(rng));
            u /= u.norm();
            Vec3 side = SimTK::cross(u, Vec3(gauss(rng), gauss(rng), gauss(rng)));
            side /= side.norm();
            const double angle = spread(rng);
            const Vec3 r1 = surface_point(a, u);
            const Vec3 r2 = surface_point(a, std::cos(angle) * u + std::sin(angle) * side);
            const Vec3 r12 = r2 - r1;
            Vec3 reference(0, 0, 0);
            for (int j = 1; j <= 298; ++j)
                reference += normal_at_closest_point_by_bisection(a, r1 + (j / 300.0) * r12);
            Vec3 sum;
            ++tried;
            if (!sinew::path::detail::fan_direction_sum_interpolated(a, r1, r12, sum)) continue;
            ++accepted;
            worst = std::max(worst, (sum - reference).norm() / reference.norm());
        }
    }
    std::printf("fan interpolation: %d of %d chords accepted; largest difference %.2e of the sum\n",
                accepted, tried, worst);
    EXPECT_LT(worst, 1e-12);
    EXPECT_GE(accepted, tried * 8 / 10);
}

// The cylinder's early NoWrap decisions (a segment whose line clearly misses the axis, tangent
// points that must end beyond the cylinder's ends) give what the full computation gives, bit
// for bit: status, tangent points and arc, over random segments around cylinders of random
// size, with and without quadrants, refinement and the exact geodesic.
TEST(PathWrapping, CylinderEarlyDecisionsMatchTheFullComputation) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int quadrants[][2] = {{0, 0}, {0, 1}, {0, -1}, {1, 1}, {1, -1}};
    int compared = 0, wrapped = 0, missed_axis = 0, beyond_ends = 0;
    for (int c = 0; c < 200000; ++c) {
        sinew::path::WrapSurface cyl;
        cyl.type = WrapType::Cylinder;
        cyl.radius = 0.01 + 0.04 * unit(rng);
        cyl.length = 0.02 + 0.28 * unit(rng);
        cyl.wrap_axis = quadrants[c % 5][0];
        cyl.wrap_sign = quadrants[c % 5][1];
        auto around = [&]() {
            const double rho = cyl.radius * (1.001 + 4.0 * unit(rng));
            const double theta = 2.0 * M_PI * unit(rng);
            return Vec3(rho * std::cos(theta), rho * std::sin(theta),
                        cyl.length * (3.0 * unit(rng) - 1.5));
        };
        const Vec3 p1 = around(), p2 = around();
        const bool refine = (c / 5) % 2 == 0, geodesic = (c / 10) % 4 == 0;
        sinew::path::WrapSegmentResult full, screened;
        const auto expected =
            sinew::path::detail::wrap_cylinder_unscreened(cyl, p1, p2, refine, geodesic, full);
        sinew::path::WrapOptions options;
        options.cylinder_geodesic = geodesic;
        options.skip_cylinder_refinement = !refine;
        const auto got =
            sinew::path::wrap_segment(cyl, WrapMethod::Hybrid, p1, p2, true, options, screened);
        ++compared;
        ASSERT_EQ(static_cast<int>(got), static_cast<int>(expected)) << "segment " << c;
        if (got == sinew::path::WrapStatus::Wrapped || got == sinew::path::WrapStatus::Mandatory) {
            ++wrapped;
            for (int k = 0; k < 3; ++k) {
                ASSERT_EQ(screened.r1[k], full.r1[k]) << "segment " << c;
                ASSERT_EQ(screened.r2[k], full.r2[k]) << "segment " << c;
            }
            ASSERT_EQ(screened.arc_length, full.arc_length) << "segment " << c;
        }
        // How often the early decisions' conditions hold (so the comparison covers them).
        const double dx = p2[0] - p1[0], dy = p2[1] - p1[1];
        const double across = p1[0] * dy - p1[1] * dx;
        if (cyl.wrap_sign == 0 &&
            across * across > 1.01 * (cyl.radius * cyl.radius) * (dx * dx + dy * dy))
            ++missed_axis;
        const double lo = std::min(p1[2], p2[2]), hi = std::max(p1[2], p2[2]);
        if (2.0 * lo - hi > 0.51 * cyl.length || 2.0 * hi - lo < -0.51 * cyl.length) ++beyond_ends;
    }
    std::printf(
        "cylinder early decisions: %d segments compared, %d wrapped; line misses the "
        "axis %d, tangent points beyond the ends %d\n",
        compared, wrapped, missed_axis, beyond_ends);
    EXPECT_GT(wrapped, compared / 20);
    EXPECT_GT(missed_axis, compared / 20);
    EXPECT_GT(beyond_ends, compared / 20);
}

}  // namespace

// The cylinder refinement's tangency test decides without arc cosines where a bound settles it;
// it must answer as the arc-cosine form of OpenSim's test (the cosines' difference where it
// exceeds 0.1 degree, else the arc cosines' difference), for cosine pairs spread over [-1, 1]
// with gaps around the threshold, near +-1, just outside [-1, 1], and NaN.
TEST(PathWrapping, CylinderTangencyTestMatchesTheArcCosines) {
    const double threshold = 0.1 * M_PI / 180.0;
    auto reference = [&](double a, double b) {
        const bool clearly_off =
            std::fabs(a) <= 1.0 && std::fabs(b) <= 1.0 && std::fabs(a - b) > threshold;
        return !clearly_off && !(std::fabs(std::acos(a) - std::acos(b)) > threshold);
    };
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int compared = 0, within = 0, near_threshold = 0;
    for (int k = 0; k < 400000; ++k) {
        double a = 2.0 * unit(rng) - 1.0;
        if (k % 4 == 1) a = std::copysign(1.0 - std::pow(10.0, -12.0 * unit(rng)), a);
        // b at an angle from a's of 0 to 2 thresholds (a fifth of them within 1e-6 of it).
        const double scale = k % 5 == 0 ? 1.0 + 1e-6 * (2.0 * unit(rng) - 1.0) : 2.0 * unit(rng);
        const double angle = std::acos(a) + (k % 2 ? 1.0 : -1.0) * scale * threshold;
        double b = std::cos(angle);
        if (k % 97 == 0) b = std::copysign(1.0 + 1e-15 * unit(rng), b);
        if (k % 1009 == 0) b = std::numeric_limits<double>::quiet_NaN();
        const bool expected = reference(a, b);
        ASSERT_EQ(sinew::path::detail::cylinder_tangency_within(a, b), expected)
            << "cosines " << a << " " << b;
        ASSERT_EQ(sinew::path::detail::cylinder_tangency_within(b, a), reference(b, a))
            << "cosines " << b << " " << a;
        compared += 2;
        within += expected;
        if (std::fabs(std::fabs(std::acos(a) - std::acos(b)) - threshold) < 1e-9) ++near_threshold;
    }
    std::printf(
        "cylinder tangency test: %d pairs compared, %d within, %d within 1e-9 rad of the "
        "threshold\n",
        compared, within, near_threshold);
    EXPECT_GT(within, compared / 10);
    EXPECT_LT(within, compared * 9 / 10);
    EXPECT_GT(near_threshold, 100);
}
