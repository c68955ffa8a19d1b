// Quintic Bezier muscle curves. See smooth_curves.h.
#include "muscle/smooth_curves.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

#include "model/error.h"
#include "muscle/format.h"

namespace sinew::muscle {

namespace {

const double kRootEps = std::sqrt(DBL_EPSILON);
const double kSignificant = std::pow(DBL_EPSILON, 0.875);

double scaled_bend(double curviness) {
    return 0.1 + 0.8 * curviness;
}

// Binomial weights of the quintic Bernstein basis and its derivatives.
inline void bernstein5(double u, double b[6]) {
    const double v = 1.0 - u;
    const double u2 = u * u, v2 = v * v;
    b[0] = v2 * v2 * v;
    b[1] = 5.0 * u * v2 * v2;
    b[2] = 10.0 * u2 * v2 * v;
    b[3] = 10.0 * u2 * u * v2;
    b[4] = 5.0 * u2 * u2 * v;
    b[5] = u2 * u2 * u;
}

// A quintic Bezier curve and its derivative, from its control points (exact at the ends).
inline double bezier5(const std::array<double, 6> &p, double u) {
    double b[6];
    bernstein5(u, b);
    return b[0] * p[0] + b[1] * p[1] + b[2] * p[2] + b[3] * p[3] + b[4] * p[4] + b[5] * p[5];
}
inline double bezier5_d1(const std::array<double, 6> &p, double u) {
    // 5 * sum over the quartic basis of the forward differences.
    const double v = 1.0 - u;
    const double u2 = u * u, v2 = v * v;
    const double q0 = v2 * v2, q1 = 4.0 * u * v2 * v, q2 = 6.0 * u2 * v2, q3 = 4.0 * u2 * u * v,
                 q4 = u2 * u2;
    return 5.0 * (q0 * (p[1] - p[0]) + q1 * (p[2] - p[1]) + q2 * (p[3] - p[2]) +
                  q3 * (p[4] - p[3]) + q4 * (p[5] - p[4]));
}

// A quintic in power form and its derivatives, by Estrin's scheme (shorter dependency chains
// than Horner's); u2 = u * u. The derivatives' constant factors do not wait for u.
inline double quintic(const std::array<double, 6> &a, double u, double u2) {
    return (a[0] + a[1] * u) + u2 * ((a[2] + a[3] * u) + u2 * (a[4] + a[5] * u));
}
inline double quintic_d1(const std::array<double, 6> &a, double u, double u2) {
    return (a[1] + 2.0 * a[2] * u) + u2 * ((3.0 * a[3] + 4.0 * a[4] * u) + u2 * (5.0 * a[5]));
}
inline double quintic_d2(const std::array<double, 6> &a, double u, double u2) {
    return (2.0 * a[2] + 6.0 * a[3] * u) + u2 * (12.0 * a[4] + 20.0 * a[5] * u);
}
inline double quintic_d3(const std::array<double, 6> &a, double u, double u2) {
    return (6.0 * a[3] + 24.0 * a[4] * u) + u2 * (60.0 * a[5]);
}

// Power-basis coefficients of a quintic Bezier curve.
void power_basis(const std::array<double, 6> &p, std::array<double, 6> &a) {
    a[0] = p[0];
    a[1] = 5.0 * (p[1] - p[0]);
    a[2] = 10.0 * (p[2] - 2.0 * p[1] + p[0]);
    a[3] = 10.0 * (p[3] - 3.0 * p[2] + 3.0 * p[1] - p[0]);
    a[4] = 5.0 * (p[4] - 4.0 * p[3] + 6.0 * p[2] - 4.0 * p[1] + p[0]);
    a[5] = p[5] - 5.0 * p[4] + 10.0 * p[3] - 10.0 * p[2] + 5.0 * p[1] - p[0];
}

// The tolerance on |x(u) - x| at which the inversion stops.
inline double inversion_tolerance(double x) {
    return 100.0 * DBL_EPSILON * std::max(1.0, std::fabs(x));
}

// Safeguarded Newton for x(u) = x (a: x's power-basis coefficients) with the root in
// [ua, ub], from uu: a step leaving the bracket bisects instead. Returns u in [0, 1]; counts
// the evaluations of x(u).
double solve_parameter(const std::array<double, 6> &a, double x, double ua, double ub, double uu,
                       int max_iter, int &evaluations) {
    const double tol = inversion_tolerance(x);
    for (int iter = 0; iter < max_iter; ++iter) {
        const double u2 = uu * uu;
        const double f = quintic(a, uu, u2) - x;
        ++evaluations;
        if (std::fabs(f) <= tol) break;
        if (f > 0)
            ub = uu;
        else
            ua = uu;
        const double df = quintic_d1(a, uu, u2);
        double next = df > 0 ? uu - f / df : -1.0;
        if (!(next > ua && next < ub)) next = 0.5 * (ua + ub);  // safeguard: bisect
        if (next == uu || ub - ua <= 4 * DBL_EPSILON) {
            uu = next;
            break;
        }
        uu = next;
    }
    return std::min(1.0, std::max(0.0, uu));
}

}  // namespace

double SmoothCurve::bezier(const std::array<double, 6> &p, double u) {
    return bezier5(p, u);
}

double SmoothCurve::bezier_d1(const std::array<double, 6> &p, double u) {
    return bezier5_d1(p, u);
}

double SmoothCurve::bezier_d2(const std::array<double, 6> &p, double u) {
    const double v = 1.0 - u;
    const double c0 = v * v * v, c1 = 3.0 * u * v * v, c2 = 3.0 * u * u * v, c3 = u * u * u;
    return 20.0 * (c0 * (p[2] - 2 * p[1] + p[0]) + c1 * (p[3] - 2 * p[2] + p[1]) +
                   c2 * (p[4] - 2 * p[3] + p[2]) + c3 * (p[5] - 2 * p[4] + p[3]));
}

SmoothCurve::SmoothCurve(const Segment *segments, int count, double x_lo, double x_hi, double y_lo,
                         double y_hi, double slope_lo, double slope_hi)
    : x_lo_(x_lo),
      x_hi_(x_hi),
      count_(count),
      y_lo_(y_lo),
      y_hi_(y_hi),
      slope_lo_(slope_lo),
      slope_hi_(slope_hi) {
    if (count < 1 || count > kMaxSegments) throw Error("SmoothCurve: bad segment count");
    const int n = kTableIntervals;
    start_.fill(HUGE_VAL);
    for (int s = 0; s < count; ++s) {
        seg_[s] = segments[s];
        const auto &px = seg_[s].x;
        for (int i = 0; i < 5; ++i)
            if (!(px[i + 1] >= px[i]))
                throw Error("SmoothCurve: segment control points are not increasing in x");
        if (s > 0 && std::fabs(px[0] - seg_[s - 1].x[5]) > 1e-12)
            throw Error("SmoothCurve: segments do not join");
        if (s > 0) start_[s - 1] = px[0];
        Poly &g = poly_[s];
        power_basis(px, g.x);
        g.y = seg_[s].y;
        // u at evenly spaced x, solved to full precision (x(u) is monotone).
        const double width = px[5] - px[0];
        g.x_first = px[0];
        g.scale = width > 0 ? n / width : 0.0;
        std::array<double, kTableIntervals + 1> u{};
        int evaluations = 0;
        for (int k = 1; k < n; ++k)
            u[k] = solve_parameter(g.x, px[0] + width * k / n, u[k - 1], 1.0,
                                   std::max(u[k - 1], double(k) / n), 200, evaluations);
        u[n] = 1.0;
        // h du/dx = h / x'(u) at each node, capped where x' nearly vanishes.
        for (int k = 0; k <= n; ++k) {
            const double left = k > 0 ? u[k] - u[k - 1] : 0.0;
            const double right = k < n ? u[k + 1] - u[k] : 0.0;
            const double cap = 3.0 * std::max(left, right);
            const double dxdu = bezier_d1(px, u[k]);
            g.table[2 * k] = static_cast<float>(u[k]);
            g.table[2 * k + 1] =
                static_cast<float>(dxdu > 0 ? std::min((width / n) / dxdu, cap) : cap);
        }
        // |x''''| <= 120 max |fourth differences| (a Bezier curve's derivatives lie in the
        // convex hull of its control differences).
        double d4 = 0;
        for (int i = 0; i < 2; ++i)
            d4 = std::max(
                d4, std::fabs(px[i + 4] - 4 * px[i + 3] + 6 * px[i + 2] - 4 * px[i + 1] + px[i]));
        g.fourth = 120.0 * d4 / 24.0;
    }
}

inline int SmoothCurve::find_segment(double x) const {
    // Count the segment starts at or below x (branch free: x varies from call to call).
    if (x != x) return count_ - 1;
    int s = 0;
    for (int i = 0; i < kMaxSegments - 1; ++i) s += x >= start_[i];
    return s;
}

inline double SmoothCurve::invert(int s, double x, int *evaluations) const {
    const Poly &g = poly_[s];
    int evals = 0;
    double u = 0.0;  // for NaN, as the table bisection this replaced gave
    if (x == x) {
        const int n = kTableIntervals;
        // Table interval and position t in it, clamped to the segment.
        const double t_all = (x - g.x_first) * g.scale;
        const int k = t_all >= 1.0 ? (t_all < n - 1 ? static_cast<int>(t_all) : n - 1) : 0;
        const double t = t_all - k;
        const float *node = &g.table[2 * k];
        const double ua = node[0], da = node[1], ub = node[2], db = node[3];
        // Cubic Hermite interpolant of u(x) as the first guess.
        const double du = ub - ua;
        const double c2 = 3.0 * du - 2.0 * da - db, c3 = da + db - 2.0 * du;
        const double hermite = (ua + t * da) + (t * t) * (c2 + t * c3);
        const double u0 = std::min(1.0, std::max(0.0, hermite));
        // One third-order step (the cubic Taylor model of x inverted by series reversion),
        // accepted if the remainder bound proves |x(u1) - x| within the tolerance the
        // iteration below stops at. With this guess it almost always is.
        const double u02 = u0 * u0;
        const double f = quintic(g.x, u0, u02) - x;
        const double d1 = quintic_d1(g.x, u0, u02);
        const double b2 = 0.5 * quintic_d2(g.x, u0, u02), b3 = quintic_d3(g.x, u0, u02) / 6.0;
        evals = 1;
        const double tol = inversion_tolerance(x);
        const double inv_d1 = 1.0 / d1;  // one division: it sits on the critical path
        const double n1 = -f * inv_d1, r2 = b2 * inv_d1, r3 = b3 * inv_d1;
        const double step = n1 + n1 * n1 * ((2.0 * r2 * r2 - r3) * n1 - r2);
        const double u1 = u0 + step;
        // x(u0 + h) = x(u0) + h x' + h^2 x'' / 2 + h^3 x''' / 6 + x''''(xi) h^4 / 24.
        const double model = f + step * (d1 + step * (b2 + step * b3));
        const double h2 = step * step;
        if (std::fabs(f) <= tol)
            u = u0;
        else if (d1 > 0 && u1 >= 0.0 && u1 <= 1.0 && std::fabs(model) + g.fourth * h2 * h2 <= tol)
            u = u1;
        else  // the bracket is the whole segment: the table is only single precision
            u = solve_parameter(g.x, x, 0.0, 1.0, u0, 100, evals);
    }
    if (evaluations) *evaluations = evals;
    return u;
}

double SmoothCurve::parameter(int s, double x, int *evaluations) const {
    return invert(s, x, evaluations);
}

double SmoothCurve::value(double x) const {
    if (x < x_lo_) return y_lo_ + slope_lo_ * (x - x_lo_);
    if (x > x_hi_) return y_hi_ + slope_hi_ * (x - x_hi_);
    const int s = find_segment(x);
    return bezier5(poly_[s].y, invert(s, x, nullptr));
}

double SmoothCurve::slope(double x) const {
    if (x < x_lo_) return slope_lo_;
    if (x > x_hi_) return slope_hi_;
    const int s = find_segment(x);
    const double u = invert(s, x, nullptr);
    return bezier5_d1(poly_[s].y, u) / quintic_d1(poly_[s].x, u, u * u);
}

void SmoothCurve::evaluate(double x, double &y, double &dydx) const {
    if (x < x_lo_) {
        y = y_lo_ + slope_lo_ * (x - x_lo_);
        dydx = slope_lo_;
        return;
    }
    if (x > x_hi_) {
        y = y_hi_ + slope_hi_ * (x - x_hi_);
        dydx = slope_hi_;
        return;
    }
    const int s = find_segment(x);
    const Poly &g = poly_[s];
    const double u = invert(s, x, nullptr);
    y = bezier5(g.y, u);
    dydx = bezier5_d1(g.y, u) / quintic_d1(g.x, u, u * u);
}

double SmoothCurve::curvature(double x) const {
    if (x < x_lo_ || x > x_hi_) return 0.0;
    const int s = find_segment(x);
    const double u = invert(s, x, nullptr);
    const double xu = bezier_d1(seg_[s].x, u), yu = bezier_d1(seg_[s].y, u);
    const double xuu = bezier_d2(seg_[s].x, u), yuu = bezier_d2(seg_[s].y, u);
    return (yuu * xu - yu * xuu) / (xu * xu * xu);
}

bool SmoothCurve::same_as(const SmoothCurve &o) const {
    if (count_ != o.count_ || x_lo_ != o.x_lo_ || x_hi_ != o.x_hi_ || y_lo_ != o.y_lo_ ||
        y_hi_ != o.y_hi_ || slope_lo_ != o.slope_lo_ || slope_hi_ != o.slope_hi_)
        return false;
    for (int i = 0; i < count_; ++i)
        if (seg_[i].x != o.seg_[i].x || seg_[i].y != o.seg_[i].y) return false;
    return true;
}

std::shared_ptr<const SmoothCurve> CurvePool::share(SmoothCurve curve) {
    for (const auto &c : curves_)
        if (c->same_as(curve)) return c;
    curves_.push_back(std::make_shared<const SmoothCurve>(std::move(curve)));
    return curves_.back();
}

SmoothCurve::Segment corner_segment(double x0, double y0, double dydx0, double x1, double y1,
                                    double dydx1, double bend, const char *what) {
    // Where the two end tangents meet.
    double xc;
    if (std::fabs(dydx0 - dydx1) > kRootEps)
        xc = (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1);
    else
        xc = 0.5 * (x0 + x1);
    const double yc = (xc - x1) * dydx1 + y1;
    // A C-shaped corner: the chord is longer than either end's distance to the meeting point.
    const double a = (xc - x0) * (xc - x0) + (yc - y0) * (yc - y0);
    const double b = (xc - x1) * (xc - x1) + (yc - y1) * (yc - y1);
    const double c = (x1 - x0) * (x1 - x0) + (y1 - y0) * (y1 - y0);
    if (!(c > a && c > b)) {
        std::ostringstream s;
        s << what << ": the end slopes " << dydx0 << " at (" << x0 << ", " << y0 << ") and "
          << dydx1 << " at (" << x1 << ", " << y1 << ") do not form a C-shaped corner";
        throw Error(s.str());
    }
    SmoothCurve::Segment seg;
    const double xa = x0 + bend * (xc - x0), ya = y0 + bend * (yc - y0);
    const double xb = x1 + bend * (xc - x1), yb = y1 + bend * (yc - y1);
    seg.x = {x0, xa, xa, xb, xb, x1};
    seg.y = {y0, ya, ya, yb, yb, y1};
    return seg;
}

// ---- Validation ---------------------------------------------------------------------------

std::string validate(const ActiveForceLengthParams &p) {
    const std::string k = "ActiveForceLengthCurve.";
    const double x0 = p.min_norm_active_fiber_length, x1 = p.transition_norm_fiber_length,
                 x3 = p.max_norm_active_fiber_length;
    if (!(x0 >= 0)) return k + "min_norm_active_fiber_length must be >= 0, got " + fmt(x0);
    if (!(x1 > x0 + kRootEps))
        return k + "transition_norm_fiber_length (" + fmt(x1) +
               ") must exceed min_norm_active_fiber_length (" + fmt(x0) + ")";
    if (!(1.0 > x1 + kRootEps))
        return k + "transition_norm_fiber_length must be < 1, got " + fmt(x1);
    if (!(x3 > 1.0 + kRootEps))
        return k + "max_norm_active_fiber_length must be > 1, got " + fmt(x3);
    if (!(p.minimum_value >= 0))
        return k + "minimum_value must be >= 0, got " + fmt(p.minimum_value);
    const double upper = (1.0 - p.minimum_value) / (1.0 - x1);
    if (!(p.shallow_ascending_slope >= 0 && p.shallow_ascending_slope < upper))
        return k + "shallow_ascending_slope must be in [0, " + fmt(upper) + "), got " +
               fmt(p.shallow_ascending_slope);
    return {};
}

std::string validate(const ForceVelocityParams &p, bool for_inverse) {
    const std::string k = "ForceVelocityCurve.";
    const double fmax = p.max_eccentric_velocity_force_multiplier;
    if (!(fmax > 1.0))
        return k + "max_eccentric_velocity_force_multiplier must be > 1, got " + fmt(fmax);
    const double c_lo = for_inverse ? kSignificant : 0.0;
    if (!(p.concentric_slope_at_vmax >= c_lo && p.concentric_slope_at_vmax < 1.0 &&
          (!for_inverse || p.concentric_slope_at_vmax > c_lo)))
        return k + "concentric_slope_at_vmax must be in [0, 1), got " +
               fmt(p.concentric_slope_at_vmax);
    if (!(p.concentric_slope_near_vmax > p.concentric_slope_at_vmax &&
          (for_inverse ? p.concentric_slope_near_vmax < 1.0 : p.concentric_slope_near_vmax <= 1.0)))
        return k + "concentric_slope_near_vmax must be in (concentric_slope_at_vmax, 1], got " +
               fmt(p.concentric_slope_near_vmax);
    if (!(p.isometric_slope > 1.0))
        return k + "isometric_slope must be > 1, got " + fmt(p.isometric_slope);
    if (!(p.eccentric_slope_at_vmax >= c_lo && p.eccentric_slope_at_vmax < fmax - 1.0 &&
          (!for_inverse || p.eccentric_slope_at_vmax > c_lo)))
        return k + "eccentric_slope_at_vmax must be in [0, " + fmt(fmax - 1.0) + "), got " +
               fmt(p.eccentric_slope_at_vmax);
    if (!(p.eccentric_slope_near_vmax >= p.eccentric_slope_at_vmax &&
          p.eccentric_slope_near_vmax < fmax - 1.0))
        return k + "eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, " +
               fmt(fmax - 1.0) + "), got " + fmt(p.eccentric_slope_near_vmax);
    if (!(p.concentric_curviness >= 0 && p.concentric_curviness <= 1))
        return k + "concentric_curviness must be in [0, 1], got " + fmt(p.concentric_curviness);
    if (!(p.eccentric_curviness >= 0 && p.eccentric_curviness <= 1))
        return k + "eccentric_curviness must be in [0, 1], got " + fmt(p.eccentric_curviness);
    return {};
}

std::string validate(const FiberForceLengthParams &p) {
    const std::string k = "FiberForceLengthCurve.";
    const double e0 = p.strain_at_zero_force, e1 = p.strain_at_one_norm_force;
    if (!(e1 > e0))
        return k + "strain_at_one_norm_force (" + fmt(e1) + ") must exceed strain_at_zero_force (" +
               fmt(e0) + ")";
    const double kiso = p.iso_stiffness(), klow = p.low_stiffness();
    if (!(kiso > 1.0 / (e1 - e0)))
        return k + "stiffness_at_one_norm_force must be > " + fmt(1.0 / (e1 - e0)) + ", got " +
               fmt(kiso);
    if (!(klow > 0 && klow < 1.0 / (e1 - e0)))
        return k + "stiffness_at_low_force must be in (0, " + fmt(1.0 / (e1 - e0)) + "), got " +
               fmt(klow);
    if (!(p.bend() >= 0 && p.bend() <= 1))
        return k + "curviness must be in [0, 1], got " + fmt(p.bend());
    return {};
}

std::string validate(const TendonForceLengthParams &p) {
    const std::string k = "TendonForceLengthCurve.";
    const double e = p.strain_at_one_norm_force;
    if (!(e > 0)) return k + "strain_at_one_norm_force must be > 0, got " + fmt(e);
    if (!(p.toe_force() > 0 && p.toe_force() < 1))
        return k + "norm_force_at_toe_end must be in (0, 1), got " + fmt(p.toe_force());
    if (!(p.iso_stiffness() > 1.0 / e))
        return k + "stiffness_at_one_norm_force must be > " + fmt(1.0 / e) + ", got " +
               fmt(p.iso_stiffness());
    if (!(p.bend() >= 0 && p.bend() <= 1))
        return k + "curviness must be in [0, 1], got " + fmt(p.bend());
    return {};
}

// ---- Builders -----------------------------------------------------------------------------

SmoothCurve make_active_force_length_curve(const ActiveForceLengthParams &p) {
    const char *what = "ActiveForceLengthCurve";
    const double bend = scaled_bend(1.0);  // the class fixes its curviness at 1
    const double x0 = p.min_norm_active_fiber_length;
    const double x1 = p.transition_norm_fiber_length;
    const double x2 = 1.0;
    const double x3 = p.max_norm_active_fiber_length;
    const double ylow = p.minimum_value;
    const double k = p.shallow_ascending_slope;
    // The plateau is widened by 5% of optimal length on either side of the peak.
    const double half_width = 0.05 * x2;
    const double x_shoulder = x2 - half_width;
    // Ascending limb: from the foot to the end of the steep part.
    const double y1 = 1.0 - k * (x_shoulder - x1);
    const double k01 = 1.25 * y1 / (x1 - x0);
    const double x01 = x0 + 0.5 * (x1 - x0);
    const double y01 = 0.5 * y1;
    // Shallow ascending part.
    const double x1s = x1 + 0.5 * (x_shoulder - x1);
    const double y1s = y1 + 0.5 * (1.0 - y1);
    // Descending limb.
    const double x23 = (x2 + half_width) + 0.5 * (x3 - (x2 + half_width));
    const double y23 = 0.5;
    const double k23 = -1.0 / ((x3 - half_width) - (x2 + half_width));

    SmoothCurve::Segment s[5] = {
        corner_segment(x0, ylow, 0.0, x01, y01, k01, bend, what),
        corner_segment(x01, y01, k01, x1s, y1s, k, bend, what),
        corner_segment(x1s, y1s, k, x2, 1.0, 0.0, bend, what),
        corner_segment(x2, 1.0, 0.0, x23, y23, k23, bend, what),
        corner_segment(x23, y23, k23, x3, ylow, 0.0, bend, what),
    };
    return SmoothCurve(s, 5, x0, x3, ylow, ylow, 0.0, 0.0);
}

namespace {

void force_velocity_segments(const ForceVelocityParams &p, SmoothCurve::Segment out[4]) {
    const char *what = "ForceVelocityCurve";
    const double bc = scaled_bend(p.concentric_curviness);
    const double be = scaled_bend(p.eccentric_curviness);
    const double fmax = p.max_eccentric_velocity_force_multiplier;
    const double kc = p.concentric_slope_at_vmax, kcn = p.concentric_slope_near_vmax;
    const double ke = p.eccentric_slope_at_vmax, ken = p.eccentric_slope_near_vmax;
    const double kiso = p.isometric_slope;
    // Points near the velocity limits, placed with the mean of the two slopes.
    const double xnc = -0.9, ync = 0.5 * (kcn + kc) * (xnc + 1.0);
    const double xne = 0.9, yne = fmax + 0.5 * (ken + ke) * (xne - 1.0);
    out[0] = corner_segment(-1.0, 0.0, kc, xnc, ync, kcn, bc, what);
    out[1] = corner_segment(xnc, ync, kcn, 0.0, 1.0, kiso, bc, what);
    out[2] = corner_segment(0.0, 1.0, kiso, xne, yne, ken, be, what);
    out[3] = corner_segment(xne, yne, ken, 1.0, fmax, ke, be, what);
}

}  // namespace

SmoothCurve make_force_velocity_curve(const ForceVelocityParams &p) {
    SmoothCurve::Segment s[4];
    force_velocity_segments(p, s);
    return SmoothCurve(s, 4, -1.0, 1.0, 0.0, p.max_eccentric_velocity_force_multiplier,
                       p.concentric_slope_at_vmax, p.eccentric_slope_at_vmax);
}

SmoothCurve make_force_velocity_inverse_curve(const ForceVelocityParams &p) {
    SmoothCurve::Segment s[4];
    force_velocity_segments(p, s);
    for (auto &seg : s) std::swap(seg.x, seg.y);
    return SmoothCurve(s, 4, 0.0, p.max_eccentric_velocity_force_multiplier, -1.0, 1.0,
                       1.0 / p.concentric_slope_at_vmax, 1.0 / p.eccentric_slope_at_vmax);
}

SmoothCurve make_fiber_force_length_curve(const FiberForceLengthParams &p) {
    const char *what = "FiberForceLengthCurve";
    const double bend = scaled_bend(p.bend());
    const double kiso = p.iso_stiffness(), klow = p.low_stiffness();
    const double x_zero = 1.0 + p.strain_at_zero_force;
    const double x_iso = 1.0 + p.strain_at_one_norm_force;
    const double dx = std::min(0.1 / kiso, 0.1 * (x_iso - x_zero));
    const double x_low = x_zero + dx;
    const double x_foot = x_zero + 0.5 * (x_low - x_zero);
    const double y_low = klow * (x_low - x_foot);
    SmoothCurve::Segment s[2] = {
        corner_segment(x_zero, 0.0, 0.0, x_low, y_low, klow, bend, what),
        corner_segment(x_low, y_low, klow, x_iso, 1.0, kiso, bend, what),
    };
    return SmoothCurve(s, 2, x_zero, x_iso, 0.0, 1.0, 0.0, kiso);
}

SmoothCurve make_tendon_force_length_curve(const TendonForceLengthParams &p) {
    const char *what = "TendonForceLengthCurve";
    const double bend = scaled_bend(p.bend());
    const double kiso = p.iso_stiffness();
    const double x_iso = 1.0 + p.strain_at_one_norm_force;
    // End of the toe: the linear part, traced back from (x_iso, 1), reaches the toe force.
    const double y_toe = p.toe_force();
    const double x_toe = (y_toe - 1.0) / kiso + x_iso;
    // The toe's tangent meets the strain axis a tenth of the way into the toe.
    const double x_foot = 1.0 + (x_toe - 1.0) / 10.0;
    const double y_mid = 0.5 * y_toe;
    const double x_mid = (y_mid - 1.0) / kiso + x_iso;
    const double k_mid = y_mid / (x_mid - x_foot);
    const double x_ctrl = x_foot + 0.5 * (x_mid - x_foot);
    const double y_ctrl = k_mid * (x_ctrl - x_foot);
    SmoothCurve::Segment s[2] = {
        corner_segment(1.0, 0.0, 0.0, x_ctrl, y_ctrl, k_mid, bend, what),
        corner_segment(x_ctrl, y_ctrl, k_mid, x_toe, y_toe, kiso, bend, what),
    };
    return SmoothCurve(s, 2, 1.0, x_toe, 0.0, y_toe, 0.0, kiso);
}

}  // namespace sinew::muscle
