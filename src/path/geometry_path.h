// A muscle's path through the model: its active points and the wrap surfaces it passes over,
// as pure geometry. Given the pose of every body and the coordinate values, it returns the
// path as a sequence of nodes, each fixed on some body, and the total length (straight segments
// plus arcs on the wrap surfaces). The plant turns nodes into speeds and forces: by the
// envelope argument (wrap tangent points are optimal), a tension applied along each straight
// segment at its two nodes, with nodes treated as fixed on their bodies, gives the generalized
// forces -T dL/dq, and the relative node velocities along the segments give dL/dt.
//
// The path logic follows OpenSim 4.1's GeometryPath (active points, then each PathWrap in
// order over its point range; the segment that must wrap, or else the one whose wrap adds the
// least length; with two or more wraps up to 8 passes until the length changes by < 0.5 mm).
// A GeometryPath is immutable after construction: copy it or share it between threads freely;
// compute() is const, allocation-free (given a result from make_result()) and thread-safe.
#pragma once
#include <SimTKcommon.h>

#include <array>
#include <string>
#include <vector>

#include "model/model_spec.h"
#include "path/wrap_surfaces.h"

namespace sinew::path {

struct PathNode {
    int body = -1;                 // index into ModelSpec::bodies
    SimTK::Vec3 location_in_body;  // position in the body frame
    SimTK::Vec3 position;          // position in ground
    int path_point = -1;  // index into GeometryPathSpec::points, -1 for a wrap tangent point
    int wrap = -1;        // index into GeometryPathSpec::wraps for a tangent point, else -1
    // True if the piece from this node to the next is an arc on a wrap surface (its length is
    // in arc_length and it carries no force), false for a straight segment.
    bool arc_to_next = false;
    double arc_length = 0;
    // Unit direction of the straight segment to the next node (0 for an arc, a null segment
    // and the last node). Set by compute() once the path is final.
    SimTK::Vec3 direction{0, 0, 0};
};

// Per-evaluation results; sized once, reused without allocation.
struct PathResult {
    std::vector<PathNode> nodes;  // reserved at construction; size() is the current count
    double length = 0;
    // With ellipsoid_wrap=geodesic: a PathWrap (index) over which no geodesic was found, so that
    // OpenSim's path stands in; -1 if none.
    int geodesic_missed_wrap = -1;

    // Scratch space for compute() (one entry per PathWrap); not part of the result.
    std::vector<int> wrap_order_;
    std::vector<int> wrap_status_;
    std::vector<SimTK::Transform> wrap_to_ground_;    // X_GW of each wrap surface's frame
    std::vector<SimTK::Transform> wrap_from_ground_;  // and its inverse X_WG
    // The wraps of segments computed earlier in this compute(), kWrapMemoSize per PathWrap: a
    // later pass that hands a wrap the very same segment (bit for bit) takes the result from
    // here instead of computing it again.
    struct WrapMemo {
        SimTK::Vec3 pa, pb;
        WrapStatus status = WrapStatus::NoWrap;
        WrapSegmentResult result;
    };
    static constexpr int kWrapMemoSize = 4;
    std::vector<WrapMemo> wrap_memo_;
    std::vector<int> wrap_memo_count_;  // entries written per PathWrap (ring, newest last)
};

// Choices that differ between OpenSim releases (the defaults reproduce OpenSim 4.1).
struct PathOptions {
    WrapOptions wrap;
    // Several wraps on one path are applied in turn, pass after pass, each to the segment its
    // neighbours leave it. OpenSim stops when a pass changes the length by less than 0.5 mm;
    // with geodesic wraps the passes go on to the fixed point, where every segment between two
    // obstacles is tangent to both and the whole path is a shortest path.
    double pass_tolerance = 0.0005;  // m
    int max_passes = 8;
};

class GeometryPath {
  public:
    // Validates the spec (bodies, coordinates, wrap objects exist; ranges valid). Throws
    // sinew::Error naming the muscle.
    GeometryPath(const ModelSpec &model, const ForceSpec &owner, const PathOptions &options = {});

    // Prepares a result with enough capacity that compute() never allocates.
    PathResult make_result() const;

    // X_GB[b] is the pose of body b in ground; q[c] is the value of coordinate c (by
    // ModelSpec::coordinates index). Fills `out` without allocating.
    void compute(const SimTK::Transform *X_GB, const double *q, PathResult &out) const;

    // Position of a path point in its body frame at these coordinates (moving points move),
    // and its partial derivative with respect to coordinate c (zero for fixed points).
    SimTK::Vec3 point_location(int point, const double *q) const;
    SimTK::Vec3 point_location_derivative(int point, const double *q, int c) const;

    const GeometryPathSpec &spec() const { return spec_; }

  private:
    struct Point {
        PathPointType type = PathPointType::Fixed;
        int body = -1;
        SimTK::Vec3 location{0, 0, 0};
        int coordinate = -1;  // conditional
        double range_min = 0, range_max = 0;
        std::array<int, 3> moving_coordinates{-1, -1, -1};
        std::array<FunctionPtr, 3> functions;
        std::array<double, 3> clamp_min{0, 0, 0}, clamp_max{0, 0, 0};  // coordinate ranges
    };
    struct Wrap {
        int object = -1;  // index into ModelSpec::wrap_objects
        int body = -1;
        SimTK::Transform X_BW;  // wrap frame in its body
        WrapSurface surface;
        bool active = true;
        WrapMethod method = WrapMethod::Hybrid;
        int first_point = 0, last_point = 0;  // 0-based, inclusive, into points_
    };

    // One path point or PathWrap from its spec, checked; errors start with `who`.
    static Point make_point(const ModelSpec &model, const PathPointSpec &ps, size_t index,
                            const std::string &who);
    static Wrap make_wrap(const ModelSpec &model, const PathWrapSpec &pw, size_t index, int npts,
                          const std::string &who);
    bool is_active(const Point &p, const double *q) const;
    double path_length(const std::vector<PathNode> &nodes) const;
    bool same_wrap_object(const PathNode &a, const PathNode &b) const;
    void apply_wraps(const SimTK::Transform *X_GB, PathResult &out) const;
    // One pass over the wraps in `order`; false where OpenSim stops wrapping (a wrap's range
    // has no active point).
    bool wrap_pass(const int *order, bool recall, PathResult &out) const;
    // Wrap w over the segment (pa, pb) in its frame; `recall`: reuse an earlier pass's answer.
    WrapStatus wrap_recalled(int w, const SimTK::Vec3 &pa, const SimTK::Vec3 &pb, bool recall,
                             PathResult &out, WrapSegmentResult &r) const;
    // The segment between nodes start..end that wrap w wraps (the first that must, else the
    // one that lengthens the path least); `status` receives the last segment's WrapStatus.
    bool best_wrapped_segment(int w, int start, int end, bool recall, PathResult &out, int &status,
                              WrapSegmentResult &best, int &best_end) const;
    void insert_tangent_points(int w, const WrapSegmentResult &best, int at, PathResult &out) const;

    GeometryPathSpec spec_;
    std::vector<Point> points_;
    std::vector<Wrap> wraps_;
    PathOptions options_;
    std::string owner_name_;
    SourceLocation where_;
};

}  // namespace sinew::path
