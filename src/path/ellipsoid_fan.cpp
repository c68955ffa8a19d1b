// The ellipsoid's fan of closest-point directions. See ellipsoid_fan.h.
#include "path/ellipsoid_fan.h"

#include <algorithm>
#include <cmath>

#include "path/ellipsoid_closest.h"
#include "path/wrap_surfaces.h"

namespace sinew::path {

namespace internal {

namespace {

// The fan's sample fractions (j + 1) / 300, computed once at compile time.
struct FanFractions {
    double at[kFanSamples - 2];
    constexpr FanFractions() : at() {
        for (int j = 0; j < kFanSamples - 2; ++j) at[j] = static_cast<double>(j + 1) / kFanSamples;
    }
};
constexpr FanFractions kFanFractions;

}  // namespace

Vec3 fan_direction_sum(const Vec3 &ax, const Vec3 &r1, const Vec3 &r12) {
    constexpr int kSamples = kFanSamples - 2, kLanes = 4;
    constexpr int kRun = (kSamples + kLanes - 1) / kLanes;
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    Vec3 dir[kSamples];
    double history[kLanes][4];
    int known[kLanes] = {0, 0, 0, 0};  // multipliers in the lane's history
    for (int step = 0; step < kRun; ++step) {
        Vec3 p[kLanes];
        double t[kLanes];
        bool found[kLanes], warm[kLanes];
        int lane_of[kLanes], n = 0;
        for (int lane = 0; lane < kLanes; ++lane) {
            const int j = lane * kRun + step;
            if (j >= kSamples) continue;
            const Vec3 sample = r1 + kFanFractions.at[j] * r12;
            if (on_a_coordinate_plane(sample)) {
                unit_or_zero(nearest_on_ellipsoid(ax, sample) - sample, dir[j]);
                known[lane] = 0;
                continue;
            }
            const double *h = history[lane];
            const int m = known[lane];
            p[n] = sample;
            t[n] = m >= 4   ? 4.0 * h[0] - 6.0 * h[1] + 4.0 * h[2] - h[3]
                   : m == 3 ? 3.0 * h[0] - 3.0 * h[1] + h[2]
                   : m == 2 ? 2.0 * h[0] - h[1]
                   : m == 1 ? h[0]
                            : closest_point_start(ax, sample);
            warm[n] = m > 0;
            lane_of[n++] = lane;
        }
        if (n == 0) continue;
        closest_point_multipliers<kLanes, true>(a2, p, t, found, n);
        for (int k = 0; k < n; ++k) {
            if (!found[k] && warm[k]) {
                t[k] = closest_point_start(ax, p[k]);
                closest_point_multipliers<1>(a2, &p[k], &t[k], &found[k], 1);
            }
            const double P = t[k] + a2[0], Q = t[k] + a2[1], R = t[k] + a2[2];
            const Vec3 towards(-t[k] * p[k][0] * Q * R, -t[k] * p[k][1] * P * R,
                               -t[k] * p[k][2] * P * Q);
            const int lane = lane_of[k];
            unit_or_zero(towards, dir[lane * kRun + step]);
            double *h = history[lane];
            h[3] = h[2];
            h[2] = h[1];
            h[1] = h[0];
            h[0] = t[k];
            if (known[lane] < 4) ++known[lane];
        }
    }
    Vec3 sum(0, 0, 0);
    for (int j = 0; j < kSamples; ++j) sum += dir[j];
    return sum;
}

namespace {

// The fan's sum from a few of its directions. Along the chord, the direction from a sample to
// its closest surface point is the surface normal there, an analytic function of the position
// on the chord as long as the closest point moves smoothly (it does unless the chord passes the
// ellipsoid's medial region). So it is interpolated by a polynomial through the Chebyshev-Lobatto
// nodes, and the 298 samples' sum becomes a fixed weighted sum of the node directions. First 33
// nodes; if the interpolant's last Chebyshev coefficients are not below kFanTail (the function
// is not resolved), 32 more in between (65 nodes, nested); if still not, the caller sums all
// 298 samples.
constexpr int kFanNodes = 64;     // the finer set; the coarser one is every other node
constexpr int kFanTailTerms = 4;  // the coefficients of degree n - 3 .. n
// Their largest size that counts as resolved. The sum's error stays near 1e-3 of it, far below
// what OpenSim's own stopping rule leaves in the sum; a tighter bound buys no accuracy that
// matters and sends more fans to the finer set (docs/design_notes.md item 12).
constexpr double kFanTail = 1e-8;

// One node set: n + 1 Chebyshev-Lobatto nodes.
template <int n>
struct FanNodeSet {
    double node[n + 1];  // positions on the chord, 0..1
    double sum[n + 1];   // the 298 samples' sum of each node's Lagrange basis polynomial
    // The Chebyshev coefficients of degree n - 3 .. n from the node values: c_r = sum_i
    // tail[i][r] g_i (node-major, so that one pass over the nodes serves all four).
    double tail[n + 1][kFanTailTerms];
};

struct FanQuadrature {
    FanNodeSet<kFanNodes / 2> coarse;
    FanNodeSet<kFanNodes> fine;
    // Coarse node i's multiplier extrapolated from nodes i - 1 .. i - 4 (a cubic; fewer near the
    // start, where the chord meets the surface and t = 0). The nodes are symmetric about the
    // middle, so the same weights serve the sweep from the other end.
    double extrapolation[kFanNodes / 4 + 1][4];
    // Fine node 2i + 1's multiplier interpolated from the coarse nodes first_of[i] .. + 3.
    double between[kFanNodes / 2][4];
    int first_of[kFanNodes / 2];
};

// Weights of the cubic (or lower, m < 4 points) through (x[k], .) evaluated at x0.
void lagrange_weights(double x0, const double *x, int m, double *w) {
    for (int k = 0; k < 4; ++k) {
        w[k] = k < m ? 1.0 : 0.0;
        for (int l = 0; l < m && k < m; ++l)
            if (l != k) w[k] *= (x0 - x[l]) / (x[k] - x[l]);
    }
}

template <int n>
void make_node_set(FanNodeSet<n> &set) {
    for (int i = 0; i <= n; ++i)
        set.node[i] = 0.5 * (1.0 - std::cos(kPi * static_cast<double>(i) / n));
    // Sum over the samples x_j = j / 300 (j = 1..298) of each Lagrange basis polynomial
    // (barycentric weights (-1)^i, halved at the ends).
    for (int i = 0; i <= n; ++i) set.sum[i] = 0.0;
    for (int j = 1; j < kFanSamples - 1; ++j) {
        const double xj = static_cast<double>(j) / kFanSamples;
        double b[n + 1], total = 0.0;
        int exact = -1;
        for (int i = 0; i <= n && exact < 0; ++i) {
            if (xj == set.node[i]) exact = i;
            const double w = ((i % 2) ? -1.0 : 1.0) * ((i == 0 || i == n) ? 0.5 : 1.0);
            b[i] = w / (xj - set.node[i]);
            total += b[i];
        }
        if (exact >= 0) {
            set.sum[exact] += 1.0;
            continue;
        }
        for (int i = 0; i <= n; ++i) set.sum[i] += b[i] / total;
    }
    // c_k = (2 / n) sum'' g_i cos(pi k i / n), the end terms halved (up to a sign per k).
    for (int r = 0; r < kFanTailTerms; ++r) {
        const int k = n - kFanTailTerms + 1 + r;
        for (int i = 0; i <= n; ++i)
            set.tail[i][r] = (2.0 / n) * ((i == 0 || i == n) ? 0.5 : 1.0) *
                             std::cos(kPi * static_cast<double>(k) * i / n);
    }
}

FanQuadrature make_fan_quadrature() {
    FanQuadrature q{};
    make_node_set(q.coarse);
    make_node_set(q.fine);
    const double *x = q.coarse.node;
    for (int i = 0; i <= kFanNodes / 4; ++i) {
        const int m = std::min(i, 4);
        const double before[4] = {x[std::max(i - 1, 0)], x[std::max(i - 2, 0)],
                                  x[std::max(i - 3, 0)], x[std::max(i - 4, 0)]};
        lagrange_weights(x[i], before, m, q.extrapolation[i]);
    }
    for (int i = 0; i < kFanNodes / 2; ++i) {
        const int first = std::min(std::max(i - 1, 0), kFanNodes / 2 - 3);
        q.first_of[i] = first;
        lagrange_weights(q.fine.node[2 * i + 1], x + first, 4, q.between[i]);
    }
    return q;
}

const FanQuadrature &fan_quadrature() {
    static const FanQuadrature q = make_fan_quadrature();  // immutable once built
    return q;
}

// The size of the largest of the interpolant's last Chebyshev coefficients (node i's value at
// g[stride * i]).
template <int n>
double fan_tail(const FanNodeSet<n> &set, const Vec3 *g, int stride) {
    // Each coefficient's sum runs over the nodes in order, as one dot product per coefficient
    // would; the four are accumulated side by side, each node's direction loaded once.
    double c[3][kFanTailTerms] = {};
    for (int i = 0; i <= n; ++i) {
        const Vec3 &gi = g[stride * i];
        for (int k = 0; k < 3; ++k)
            for (int r = 0; r < kFanTailTerms; ++r) c[k][r] += set.tail[i][r] * gi[k];
    }
    double largest = 0.0;
    for (int r = 0; r < kFanTailTerms; ++r)
        largest = std::max(largest, Vec3(c[0][r], c[1][r], c[2][r]).norm());
    return largest;
}

}  // namespace

}  // namespace internal

namespace detail {

using namespace internal;

// The fan's sum by interpolation (see above).
bool fan_direction_sum_interpolated(const Vec3 &ax, const Vec3 &r1, const Vec3 &r12, Vec3 &sum) {
    const FanQuadrature &fq = fan_quadrature();
    const double a2[3] = {ax[0] * ax[0], ax[1] * ax[1], ax[2] * ax[2]};
    constexpr int kCoarse = kFanNodes / 2;
    Vec3 g[kFanNodes + 1];  // directions at the fine nodes (coarse node i is fine node 2i)
    double t_at[kCoarse + 1];
    // The normal at chord position s, Newton starting from t; false if it fails.
    auto solve = [&](double s, double &t, Vec3 &normal) {
        const Vec3 p = r1 + s * r12;
        if (on_a_coordinate_plane(p)) return false;
        if (closest_normal(a2, p, t, normal)) return true;
        t = closest_point_start(ax, p);
        return closest_normal(a2, p, t, normal);
    };
    // The coarse nodes in two sweeps, from each end of the chord to its middle, side by side, so
    // the processor works on one sweep's Newton iteration while the other waits on a division.
    double t_prev[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
    for (int i = 0; i <= kCoarse / 2; ++i) {
        const int sweeps = i < kCoarse / 2 ? 2 : 1;  // the middle node once
        for (int w = 0; w < sweeps; ++w) {
            const int node = w == 0 ? i : kCoarse - i;
            double t = 0.0;
            for (int k = 0; k < 4; ++k) t += fq.extrapolation[i][k] * t_prev[w][k];
            if (!solve(fq.coarse.node[node], t, g[2 * node])) return false;
            t_at[node] = t;
            for (int k = 3; k > 0; --k) t_prev[w][k] = t_prev[w][k - 1];
            t_prev[w][0] = t;
        }
    }
    if (fan_tail(fq.coarse, g, 2) <= kFanTail) {
        sum = Vec3(0, 0, 0);
        for (int i = 0; i <= kCoarse; ++i) sum += fq.coarse.sum[i] * g[2 * i];
        return true;
    }
    // The nodes in between, each started from the cubic through its coarse neighbours.
    for (int i = 0; i < kCoarse; ++i) {
        double t = 0.0;
        for (int k = 0; k < 4; ++k) t += fq.between[i][k] * t_at[fq.first_of[i] + k];
        if (!solve(fq.fine.node[2 * i + 1], t, g[2 * i + 1])) return false;
    }
    if (!(fan_tail(fq.fine, g, 1) <= kFanTail)) return false;
    sum = Vec3(0, 0, 0);
    for (int i = 0; i <= kFanNodes; ++i) sum += fq.fine.sum[i] * g[i];
    return true;
}

}  // namespace detail

}  // namespace sinew::path
