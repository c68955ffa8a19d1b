// The ellipsoid "hybrid" method's fan: the sum of the unit vectors from samples along a chord
// inside the ellipsoid to their closest surface points (OpenSim's WrapEllipsoid), directly or by
// interpolation (detail::fan_direction_sum_interpolated in wrap_surfaces.h).
#pragma once
#include "path/wrap_math.h"

namespace sinew::path::internal {

// OpenSim's number of fan samples along the chord (the first and last are left out).
constexpr int kFanSamples = 300;

// The hybrid fan's estimate: the sum, in sample order, of the unit vectors from the samples
// r1 + (j / 300) r12 (j = 1..298) on the chord to their closest surface points. The chord lies
// inside, where the closest point q of p satisfies q - p = -t (p_x / P, p_y / Q, p_z / R) with
// P = t + a^2 etc., so the direction needs no division. Each of four lanes walks a contiguous
// run of samples and starts Newton's iteration from a cubic extrapolation of the run's last four
// multipliers (OpenSim starts every one afresh): the multipliers vary smoothly along the chord,
// so a warm start needs far fewer Newton steps (design note 33). Both stop at the same
// |f| < 1e-9, so the directions agree to about 1e-10. A warm start that misses the right root
// is redone from OpenSim's start.
Vec3 fan_direction_sum(const Vec3 &ax, const Vec3 &r1, const Vec3 &r12);

}  // namespace sinew::path::internal
