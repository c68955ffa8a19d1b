// GeometryPath: active points, then the wrap passes. See geometry_path.h.
#include "path/geometry_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "model/error.h"

namespace sinew::path {

using SimTK::Transform;
using SimTK::Vec3;

namespace {

// OpenSim's slack on a ConditionalPathPoint's range.
constexpr double kConditionalSlack = 1e-5;

const char *wrap_type_name(WrapType t) {
    switch (t) {
        case WrapType::Cylinder:
            return "WrapCylinder";
        case WrapType::Ellipsoid:
            return "WrapEllipsoid";
        case WrapType::Sphere:
            return "WrapSphere";
        case WrapType::Torus:
            return "WrapTorus";
    }
    return "WrapObject";
}

Transform placement_transform(const Placement &p) {
    // Body-fixed X-Y-Z: R = Rx(a) Ry(b) Rz(c). (Built by hand: GCC 12 warns falsely inside
    // SimTK's setRotationToBodyFixedXYZ.)
    const double ca = std::cos(p.xyz_body_rotation[0]), sa = std::sin(p.xyz_body_rotation[0]);
    const double cb = std::cos(p.xyz_body_rotation[1]), sb = std::sin(p.xyz_body_rotation[1]);
    const double cc = std::cos(p.xyz_body_rotation[2]), sc = std::sin(p.xyz_body_rotation[2]);
    const SimTK::Mat33 Rx(1, 0, 0, 0, ca, -sa, 0, sa, ca);
    const SimTK::Mat33 Ry(cb, 0, sb, 0, 1, 0, -sb, 0, cb);
    const SimTK::Mat33 Rz(cc, -sc, 0, sc, cc, 0, 0, 0, 1);
    const SimTK::Rotation R(Rx * Ry * Rz, true);
    return Transform(R, Vec3(p.translation[0], p.translation[1], p.translation[2]));
}

}  // namespace

GeometryPath::GeometryPath(const ModelSpec &model, const ForceSpec &owner,
                           const PathOptions &options)
    : spec_(owner.path), options_(options), owner_name_(owner.name), where_(owner.where) {
    const std::string who = where_text(owner.where) + (owner.type.empty() ? "Force" : owner.type) +
                            " '" + owner.name + "': ";
    const auto &pts = owner.path.points;
    if (pts.size() < 2)
        throw Error(who + "a path needs at least 2 path points, got " + std::to_string(pts.size()));
    for (size_t i = 0; i < pts.size(); ++i) points_.push_back(make_point(model, pts[i], i, who));
    const int npts = static_cast<int>(pts.size());
    for (size_t i = 0; i < owner.path.wraps.size(); ++i)
        wraps_.push_back(make_wrap(model, owner.path.wraps[i], i, npts, who));
}

GeometryPath::Point GeometryPath::make_point(const ModelSpec &model, const PathPointSpec &ps,
                                             size_t i, const std::string &who) {
    const std::string pname = "path point " + std::to_string(i + 1) + " '" + ps.name + "'";
    const std::string pwhere = ps.where.file.empty() ? "" : " (" + where_text(ps.where) + ")";
    auto fail = [&](const std::string &what) { throw Error(who + pname + pwhere + ": " + what); };
    const int nbodies = static_cast<int>(model.bodies.size());
    const int ncoords = static_cast<int>(model.coordinates.size());
    if (ps.body < 0 || ps.body >= nbodies)
        fail("body index " + std::to_string(ps.body) + " does not exist");
    Point p;
    p.type = ps.type;
    p.body = ps.body;
    p.location = Vec3(ps.location[0], ps.location[1], ps.location[2]);
    for (int k = 0; k < 3; ++k)
        if (!std::isfinite(p.location[k])) fail("location is not finite");
    if (ps.type == PathPointType::Conditional) {
        if (ps.coordinate < 0 || ps.coordinate >= ncoords)
            fail("ConditionalPathPoint coordinate index " + std::to_string(ps.coordinate) +
                 " does not exist");
        if (!(ps.range_min <= ps.range_max)) {
            std::ostringstream s;
            s << "ConditionalPathPoint range must satisfy min <= max, got " << ps.range_min << " "
              << ps.range_max;
            fail(s.str());
        }
        p.coordinate = ps.coordinate;
        p.range_min = ps.range_min;
        p.range_max = ps.range_max;
    } else if (ps.type == PathPointType::Moving) {
        for (int k = 0; k < 3; ++k) {
            const int c = ps.moving_coordinates[k];
            if (c < -1 || c >= ncoords)
                fail("MovingPathPoint coordinate index " + std::to_string(c) + " does not exist");
            p.moving_coordinates[k] = c;
            p.functions[k] = ps.moving_functions[k];
            if (c >= 0) {
                p.clamp_min[k] = model.coordinates[c].range_min;
                p.clamp_max[k] = model.coordinates[c].range_max;
            }
        }
    }
    return p;
}

namespace {

// The surface's dimensions from its wrap object, checked; `fail` names the PathWrap and the
// object.
template <class Fail>
void set_surface_dimensions(const WrapObjectSpec &wo, WrapSurface &s, const Fail &fail) {
    auto bad = [&](const std::string &prop, double v, const char *rule) {
        std::ostringstream m;
        m << prop << " must be " << rule << ", got " << v;
        fail(m.str());
    };
    switch (wo.type) {
        case WrapType::Cylinder:
            if (!(wo.radius > 0)) bad("radius", wo.radius, "> 0");
            if (!(wo.length >= 0)) bad("length", wo.length, ">= 0");
            s.radius = wo.radius;
            s.length = wo.length;
            break;
        case WrapType::Sphere:
            if (!(wo.radius > 0)) bad("radius", wo.radius, "> 0");
            s.radius = wo.radius;
            break;
        case WrapType::Ellipsoid:
            for (int k = 0; k < 3; ++k)
                if (!(wo.dimensions[k] > 0)) bad("dimensions", wo.dimensions[k], "> 0");
            s.dimensions = Vec3(wo.dimensions[0], wo.dimensions[1], wo.dimensions[2]);
            break;
        case WrapType::Torus:
            if (!(wo.inner_radius > 0)) bad("inner_radius", wo.inner_radius, "> 0");
            if (!(wo.outer_radius > wo.inner_radius))
                bad("outer_radius", wo.outer_radius, "> inner_radius");
            s.inner_radius = wo.inner_radius;
            s.outer_radius = wo.outer_radius;
            break;
    }
}

}  // namespace

GeometryPath::Wrap GeometryPath::make_wrap(const ModelSpec &model, const PathWrapSpec &pw, size_t i,
                                           int npts, const std::string &who) {
    const std::string wname = "PathWrap " + std::to_string(i + 1);
    auto fail = [&](const std::string &what) { throw Error(who + wname + what); };
    if (pw.wrap_object < 0 || pw.wrap_object >= static_cast<int>(model.wrap_objects.size()))
        fail(": wrap object index " + std::to_string(pw.wrap_object) + " does not exist");
    const WrapObjectSpec &wo = model.wrap_objects[pw.wrap_object];
    const std::string oname = where_text(wo.where) + wrap_type_name(wo.type) + " '" + wo.name + "'";
    if (wo.body < 0 || wo.body >= static_cast<int>(model.bodies.size()))
        fail(": " + oname + ": body index " + std::to_string(wo.body) + " does not exist");
    Wrap w;
    w.object = pw.wrap_object;
    w.body = wo.body;
    w.X_BW = placement_transform(wo.placement);
    w.active = wo.active;
    w.method = pw.method;
    WrapSurface &s = w.surface;
    s.type = wo.type;
    if (!parse_quadrant(wo.quadrant, s.wrap_axis, s.wrap_sign))
        fail(": " + oname + ": quadrant '" + wo.quadrant +
             "' is not one of all, x, -x, y, -y, z, -z");
    set_surface_dimensions(wo, s,
                           [&](const std::string &what) { fail(": " + oname + ": " + what); });
    // 1-based point range; anything below 1 means "from the first" / "to the last".
    w.first_point = pw.range_begin < 1 ? 0 : pw.range_begin - 1;
    w.last_point = pw.range_end < 1 ? npts - 1 : pw.range_end - 1;
    if (w.first_point >= npts || w.last_point >= npts || w.first_point > w.last_point) {
        std::ostringstream m;
        m << " over " << oname << ": range " << pw.range_begin << " " << pw.range_end
          << " is not within the " << npts << " path points";
        fail(m.str());
    }
    return w;
}

PathResult GeometryPath::make_result() const {
    PathResult r;
    r.nodes.reserve(points_.size() + 2 * wraps_.size());
    r.wrap_order_.assign(wraps_.size(), 0);
    r.wrap_status_.assign(wraps_.size(), 0);
    r.wrap_to_ground_.resize(wraps_.size());
    r.wrap_from_ground_.resize(wraps_.size());
    r.wrap_memo_.resize(wraps_.size() * PathResult::kWrapMemoSize);
    r.wrap_memo_count_.assign(wraps_.size(), 0);
    return r;
}

bool GeometryPath::is_active(const Point &p, const double *q) const {
    if (p.type != PathPointType::Conditional) return true;
    const double v = q[p.coordinate];
    return v >= p.range_min - kConditionalSlack && v <= p.range_max + kConditionalSlack;
}

Vec3 GeometryPath::point_location(int point, const double *q) const {
    const Point &p = points_.at(point);
    if (p.type != PathPointType::Moving) return p.location;
    Vec3 loc = p.location;
    for (int k = 0; k < 3; ++k) {
        if (!p.functions[k]) continue;  // no function: the fixed location component
        const int c = p.moving_coordinates[k];
        // As OpenSim: the coordinate clamped to its range; no coordinate means f(0).
        const double x = c >= 0 ? SimTK::clamp(p.clamp_min[k], q[c], p.clamp_max[k]) : 0.0;
        loc[k] = p.functions[k]->value(x);
    }
    return loc;
}

Vec3 GeometryPath::point_location_derivative(int point, const double *q, int c) const {
    const Point &p = points_.at(point);
    Vec3 d(0, 0, 0);
    if (p.type != PathPointType::Moving) return d;
    for (int k = 0; k < 3; ++k) {
        if (!p.functions[k] || p.moving_coordinates[k] != c || c < 0) continue;
        // OpenSim (MovingPathPoint::getdPointdQ) differentiates at the unclamped value.
        d[k] = p.functions[k]->derivative(q[c], 1);
    }
    return d;
}

bool GeometryPath::same_wrap_object(const PathNode &a, const PathNode &b) const {
    return a.wrap >= 0 && b.wrap >= 0 && wraps_[a.wrap].object == wraps_[b.wrap].object;
}

double GeometryPath::path_length(const std::vector<PathNode> &nodes) const {
    double length = 0;
    for (size_t i = 0; i + 1 < nodes.size(); ++i) {
        const PathNode &a = nodes[i], &b = nodes[i + 1];
        if (same_wrap_object(a, b)) {
            // Consecutive tangent points on one object: the surface arc (OpenSim adds the
            // second point's stored wrap length, which is nonzero only for a wrap's own pair).
            if (a.wrap == b.wrap && a.arc_to_next) length += a.arc_length;
        } else {
            length += (b.position - a.position).norm();
        }
    }
    return length;
}

namespace {

// Removes wrap w's two tangent nodes (always adjacent), if present.
void remove_wrap_nodes(std::vector<PathNode> &nodes, int w) {
    for (size_t j = 0; j < nodes.size(); ++j) {
        if (nodes[j].wrap == w) {
            nodes.erase(nodes.begin() + j, nodes.begin() + j + 2);
            return;
        }
    }
}

}  // namespace

WrapStatus GeometryPath::wrap_recalled(int w, const Vec3 &pa, const Vec3 &pb, bool recall,
                                       PathResult &out, WrapSegmentResult &r) const {
    const Wrap &wr = wraps_[w];
    const bool single = wraps_.size() == 1;
    if (!recall) return wrap_segment(wr.surface, wr.method, pa, pb, single, options_.wrap, r);
    constexpr int K = PathResult::kWrapMemoSize;
    PathResult::WrapMemo *memo = &out.wrap_memo_[static_cast<size_t>(w) * K];
    int &count = out.wrap_memo_count_[w];
    for (int k = 0; k < std::min(count, K); ++k) {
        if (memo[k].pa == pa && memo[k].pb == pb) {
            r = memo[k].result;
            return memo[k].status;
        }
    }
    const WrapStatus st = wrap_segment(wr.surface, wr.method, pa, pb, single, options_.wrap, r);
    PathResult::WrapMemo &slot = memo[count % K];
    slot.pa = pa;
    slot.pb = pb;
    slot.status = st;
    slot.result = r;
    ++count;
    return st;
}

bool GeometryPath::best_wrapped_segment(int w, int start, int end, bool recall, PathResult &out,
                                        int &status, WrapSegmentResult &best, int &best_end) const {
    const std::vector<PathNode> &nodes = out.nodes;
    const Transform &X_WG = out.wrap_from_ground_[w];
    bool found = false;
    double least_increase = std::numeric_limits<double>::infinity();
    // Each node in the wrap's frame once: a segment's second end is the next one's first.
    Vec3 last_pb(0, 0, 0);
    int last_pb_node = -1;
    for (int a = start; a < end; ++a) {
        const PathNode &na = nodes[a], &nb = nodes[a + 1];
        if (same_wrap_object(na, nb)) continue;  // an arc of another wrap on this object
        const Vec3 pa = last_pb_node == a ? last_pb : X_WG * na.position;
        const Vec3 pb = X_WG * nb.position;
        last_pb = pb;
        last_pb_node = a + 1;
        WrapSegmentResult r;
        const WrapStatus st = wrap_recalled(w, pa, pb, recall, out, r);
        status = static_cast<int>(st);
        if (st == WrapStatus::Mandatory) {
            // The segment cuts the object: it must wrap (the first such segment wins).
            best = r;
            best_end = a + 1;
            return true;
        }
        if (st == WrapStatus::Wrapped) {
            const double increase =
                (pa - r.r1).norm() + r.arc_length + (r.r2 - pb).norm() - (pa - pb).norm();
            if (increase < least_increase) {
                best = r;
                best_end = a + 1;
                found = true;
                least_increase = increase;
            }
        }
    }
    return found;
}

void GeometryPath::insert_tangent_points(int w, const WrapSegmentResult &best, int at,
                                         PathResult &out) const {
    const Wrap &wr = wraps_[w];
    if (best.geodesic_missed) out.geodesic_missed_wrap = w;
    PathNode t1, t2;
    t1.body = t2.body = wr.body;
    t1.location_in_body = wr.X_BW * best.r1;
    t2.location_in_body = wr.X_BW * best.r2;
    const Transform &X_GW = out.wrap_to_ground_[w];
    t1.position = X_GW * best.r1;
    t2.position = X_GW * best.r2;
    t1.wrap = t2.wrap = w;
    t1.arc_to_next = true;
    t1.arc_length = best.arc_length;
    const PathNode pair[2] = {t1, t2};  // one shift of the nodes after them (within capacity)
    out.nodes.insert(out.nodes.begin() + at, pair, pair + 2);
}

namespace {

// The first and last nodes of the current node list (which also holds other wraps' tangent
// points) whose path points lie in [first_point, last_point]; false if there is none. The nodes
// hold exactly the active points, in order.
bool nodes_in_range(const std::vector<PathNode> &nodes, int first_point, int last_point, int &start,
                    int &end) {
    start = -1;
    end = -1;
    for (int j = 0; j < static_cast<int>(nodes.size()); ++j) {
        const int pp = nodes[j].path_point;
        if (pp >= first_point && pp <= last_point) {
            if (start < 0) start = j;
            end = j;
        }
    }
    return start >= 0;
}

}  // namespace

bool GeometryPath::wrap_pass(const int *order, bool recall, PathResult &out) const {
    const int nw = static_cast<int>(wraps_.size());
    int *status = out.wrap_status_.data();
    out.geodesic_missed_wrap = -1;  // the last pass's wraps are the result
    for (int i = 0; i < nw; ++i) {
        status[i] = static_cast<int>(WrapStatus::NoWrap);
        const int w = order[i];
        const Wrap &wr = wraps_[w];
        remove_wrap_nodes(out.nodes, w);
        if (!wr.active) continue;
        int start = -1, end = -1;
        // No active point in the range: OpenSim stops wrapping altogether.
        if (!nodes_in_range(out.nodes, wr.first_point, wr.last_point, start, end)) return false;
        WrapSegmentResult best;
        int best_end = -1;
        if (best_wrapped_segment(w, start, end, recall, out, status[i], best, best_end))
            insert_tangent_points(w, best, best_end, out);
    }
    return true;
}

void GeometryPath::apply_wraps(const Transform *X_GB, PathResult &out) const {
    const int nw = static_cast<int>(wraps_.size());
    if (nw < 1) return;
    int *order = out.wrap_order_.data();
    const int *status = out.wrap_status_.data();
    for (int i = 0; i < nw; ++i) order[i] = i;
    const int max_passes = nw < 2 ? 1 : options_.max_passes;
    std::fill(out.wrap_memo_count_.begin(), out.wrap_memo_count_.end(), 0);
    // The surfaces' frames, once for all passes.
    for (int w = 0; w < nw; ++w) {
        if (!wraps_[w].active) continue;
        out.wrap_to_ground_[w] = X_GB[wraps_[w].body] * wraps_[w].X_BW;
        out.wrap_from_ground_[w] = ~out.wrap_to_ground_[w];
    }
    // With one pass there is nothing to recall from an earlier one.
    const bool recall = max_passes > 1;
    double last_length = std::numeric_limits<double>::infinity();
    for (int pass = 0; pass < max_passes; ++pass) {
        if (!wrap_pass(order, recall, out)) return;
        // The length only decides whether another pass follows (the first pass never stops
        // here: the last length is infinite), so the last pass allowed does not need it.
        if (pass + 1 < max_passes) {
            const double length = path_length(out.nodes);
            if (std::fabs(length - last_length) < options_.pass_tolerance) break;
            last_length = length;
        }

        // If the first wrap did not wrap and the second failed because an end was inside
        // it, OpenSim swaps the first two and tries again.
        if (pass == 0 && nw > 1 && status[0] == static_cast<int>(WrapStatus::NoWrap) &&
            status[1] == static_cast<int>(WrapStatus::InsideRadius)) {
            order[0] = 1;
            order[1] = 0;
            remove_wrap_nodes(out.nodes, 0);
        }
    }
}

void GeometryPath::compute(const Transform *X_GB, const double *q, PathResult &out) const {
    std::vector<PathNode> &nodes = out.nodes;
    nodes.clear();
    for (int i = 0; i < static_cast<int>(points_.size()); ++i) {
        const Point &p = points_[i];
        if (!is_active(p, q)) continue;
        PathNode n;
        n.body = p.body;
        n.location_in_body = p.type == PathPointType::Moving ? point_location(i, q) : p.location;
        n.position = X_GB[p.body] * n.location_in_body;
        n.path_point = i;
        nodes.push_back(n);
    }
    apply_wraps(X_GB, out);
    // The length as path_length sums it, with each straight segment's direction kept for the
    // forces and speeds. Two adjacent tangent points on one object that are not
    // one wrap's pair (two PathWraps over the same object): OpenSim counts neither a straight
    // piece nor an arc there.
    double length = 0;
    for (size_t i = 0; i + 1 < nodes.size(); ++i) {
        PathNode &a = nodes[i];
        const PathNode &b = nodes[i + 1];
        a.direction = Vec3(0);
        if (same_wrap_object(a, b)) {
            if (a.wrap == b.wrap && a.arc_to_next) {
                length += a.arc_length;
            } else {
                a.arc_to_next = true;
                a.arc_length = 0;
            }
        } else {
            const Vec3 d = b.position - a.position;
            const double segment = d.norm();
            length += segment;
            if (segment > 0) a.direction = d / segment;
        }
    }
    if (!nodes.empty()) nodes.back().direction = Vec3(0);
    out.length = length;
}

}  // namespace sinew::path
