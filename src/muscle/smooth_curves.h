// Smooth muscle curves made of quintic Bezier segments, as used by OpenSim's Millard 2012
// muscle (ActiveForceLengthCurve, ForceVelocityCurve, ForceVelocityInverseCurve,
// FiberForceLengthCurve, TendonForceLengthCurve). Each segment is a "corner": a quintic Bezier
// between two points with given end slopes, its inner control points placed on the lines
// towards the intersection of the two end tangents (Millard et al. 2013, J Biomech Eng
// 135:021005, appendix). Outside its domain a curve continues linearly with its end slope.
//
// A Bezier segment gives x(u) and y(u); y(x) needs u(x). Each segment keeps a table of u and
// du/dx at evenly spaced x, built at construction; an evaluation indexes the table directly,
// takes the cubic Hermite interpolant of u(x) as first guess and refines it by one
// third-order step, accepted if the Taylor remainder bound proves |x(u) - x| within the
// tolerance of the safeguarded Newton iteration that takes over otherwise (the tolerance the
// table bisection used before). The hot path evaluates the polynomials in power form.
// No allocation after construction; curves are immutable and safe to share between threads.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace sinew::muscle {

class SmoothCurve {
  public:
    static constexpr int kMaxSegments = 5;
    static constexpr int kTableIntervals = 16;  // per segment, evenly spaced in x

    // One segment's six control points in x and in y.
    struct Segment {
        std::array<double, 6> x{};
        std::array<double, 6> y{};
    };

    SmoothCurve() = default;

    // Builds a curve from 1..kMaxSegments segments joined end to end (x increasing), with
    // the linear extensions y = y_lo + slope_lo (x - x_lo) below x_lo and
    // y = y_hi + slope_hi (x - x_hi) above x_hi. Throws sinew::Error if the segments are not
    // monotone in x or do not join.
    SmoothCurve(const Segment *segments, int count, double x_lo, double x_hi, double y_lo,
                double y_hi, double slope_lo, double slope_hi);

    double value(double x) const;
    double slope(double x) const;  // dy/dx
    // Value and first derivative at once (one inversion).
    void evaluate(double x, double &y, double &dydx) const;
    // Second derivative d2y/dx2 (0 outside the domain).
    double curvature(double x) const;

    double x_lo() const { return x_lo_; }
    double x_hi() const { return x_hi_; }
    int num_segments() const { return count_; }
    const Segment &segment(int i) const { return seg_[i]; }
    // True if both curves were built from the same segments, ends and extensions (then every
    // evaluation of one equals the other's, bit for bit).
    bool same_as(const SmoothCurve &other) const;

    // Quintic Bezier helpers on six control values.
    static double bezier(const std::array<double, 6> &p, double u);
    static double bezier_d1(const std::array<double, 6> &p, double u);
    static double bezier_d2(const std::array<double, 6> &p, double u);

    // The Bezier parameter u of x on segment s, and the number of evaluations of x(u) it took
    // (for tests: one, unless the table's guess was too poor for a single step).
    double parameter(int s, double x, int *evaluations = nullptr) const;

  private:
    // A segment in the form the hot path uses, in four cache lines: its first x, the table
    // scale, a bound on |x''''| / 24, x(u) in power form (for the inversion), the control
    // points of y (y and dy/du in Bernstein form, exact at the ends, as before), and the
    // table: u and h du/dx (h: the spacing in x) at evenly spaced x, interleaved, in single
    // precision (they only seed the step, whose result is checked in double).
    struct alignas(64) Poly {
        double x_first = 0, scale = 0, fourth = 0;  // scale: kTableIntervals / x width
        std::array<double, 6> x{}, y{};
        std::array<float, 2 * (kTableIntervals + 1)> table{};
    };

    // The segment whose x range holds x (the last one for x at or beyond its end, or NaN).
    int find_segment(double x) const;
    // Bezier parameter of x on segment s.
    double invert(int s, double x, int *evaluations) const;

    // What every evaluation reads first, together.
    double x_lo_ = 0, x_hi_ = 0;
    std::array<double, kMaxSegments - 1> start_{};  // first x of segments 1..; +inf past the last
    int count_ = 0;
    double y_lo_ = 0, y_hi_ = 0, slope_lo_ = 0, slope_hi_ = 0;
    std::array<Poly, kMaxSegments> poly_{};
    std::array<Segment, kMaxSegments> seg_{};
};

// The corner segment from (x0, y0) with slope dydx0 to (x1, y1) with slope dydx1; `bend` is
// the scaled curviness 0.1 + 0.8 c, c in [0, 1]. Throws sinew::Error (message naming
// `what`) if the two tangents do not form a C-shaped corner.
SmoothCurve::Segment corner_segment(double x0, double y0, double dydx0, double x1, double y1,
                                    double dydx1, double bend, const char *what);

// ---- The Millard 2012 curves, with OpenSim 4's property names and class defaults ----------

struct ActiveForceLengthParams {
    double min_norm_active_fiber_length = 0.47 - 0.0259;
    double transition_norm_fiber_length = 0.73;
    double max_norm_active_fiber_length = 1.8123;
    double shallow_ascending_slope = 0.8616;
    double minimum_value = 0.1;
};

struct ForceVelocityParams {
    double concentric_slope_at_vmax = 0.0;
    double concentric_slope_near_vmax = 0.25;
    double isometric_slope = 5.0;
    double eccentric_slope_at_vmax = 0.0;
    double eccentric_slope_near_vmax = 0.15;
    double max_eccentric_velocity_force_multiplier = 1.4;
    double concentric_curviness = 0.6;
    double eccentric_curviness = 0.9;
};

// Optional properties (stiffness_at_low_force, stiffness_at_one_norm_force, curviness) are
// either all given or all absent; absent means the fitted defaults 0.2, 2 / (e1 - e0), 0.75.
struct FiberForceLengthParams {
    double strain_at_zero_force = 0.0;
    double strain_at_one_norm_force = 0.7;
    bool optional_given = false;
    double stiffness_at_low_force = 0.2;
    double stiffness_at_one_norm_force = 0.0;  // used only if optional_given
    double curviness = 0.75;
    double low_stiffness() const { return optional_given ? stiffness_at_low_force : 0.2; }
    double iso_stiffness() const {
        return optional_given ? stiffness_at_one_norm_force
                              : 2.0 / (strain_at_one_norm_force - strain_at_zero_force);
    }
    double bend() const { return optional_given ? curviness : 0.75; }
};

// Optional properties (stiffness_at_one_norm_force, norm_force_at_toe_end, curviness): all or
// none; none means 1.375 / e0, 2/3, 0.5.
struct TendonForceLengthParams {
    double strain_at_one_norm_force = 0.049;
    bool optional_given = false;
    double stiffness_at_one_norm_force = 0.0;
    double norm_force_at_toe_end = 2.0 / 3.0;
    double curviness = 0.5;
    double iso_stiffness() const {
        return optional_given ? stiffness_at_one_norm_force : 1.375 / strain_at_one_norm_force;
    }
    double toe_force() const { return optional_given ? norm_force_at_toe_end : 2.0 / 3.0; }
    double bend() const { return optional_given ? curviness : 0.5; }
};

// Each returns "" if the parameters are valid, else a message naming the property (with the
// curve's element name as prefix, e.g. "ActiveForceLengthCurve.minimum_value ...").
std::string validate(const ActiveForceLengthParams &p);
std::string validate(const ForceVelocityParams &p, bool for_inverse);
std::string validate(const FiberForceLengthParams &p);
std::string validate(const TendonForceLengthParams &p);

// Hands out one shared copy of each distinct curve given to it. A model's muscles mostly use the
// same curve parameters (OpenSim's defaults); sharing their curves keeps the data an evaluation
// reads small enough for the first-level cache (gait2392: 5 distinct curves instead of 460).
// One pool serves one model build; the curves it hands out are immutable.
class CurvePool {
  public:
    std::shared_ptr<const SmoothCurve> share(SmoothCurve curve);
    size_t size() const { return curves_.size(); }

  private:
    std::vector<std::shared_ptr<const SmoothCurve>> curves_;
};

// Builders (parameters must be valid). Curviness is scaled 0.1 + 0.8 c inside.
SmoothCurve make_active_force_length_curve(const ActiveForceLengthParams &p);
SmoothCurve make_force_velocity_curve(const ForceVelocityParams &p);
// The inverse: normalized velocity as a function of the force-velocity multiplier (the same
// segments with x and y exchanged); both slopes at vmax must be > 0.
SmoothCurve make_force_velocity_inverse_curve(const ForceVelocityParams &p);
SmoothCurve make_fiber_force_length_curve(const FiberForceLengthParams &p);
SmoothCurve make_tendon_force_length_curve(const TendonForceLengthParams &p);

}  // namespace sinew::muscle
