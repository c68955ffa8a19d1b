// Number formatting for the muscle module's error messages (12 significant digits).
#pragma once
#include <sstream>
#include <string>

namespace sinew::muscle {

inline std::string fmt(double v);

// The checks every Hill-type muscle's parameters share: "" when they hold, else the message.
inline std::string validate_hill_basics(double max_isometric_force, double optimal_fiber_length,
                                        double tendon_slack_length, double pennation_at_optimal);

inline std::string fmt(double v) {
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
}

inline std::string validate_hill_basics(double max_isometric_force, double optimal_fiber_length,
                                        double tendon_slack_length, double pennation_at_optimal) {
    const double half_pi = 1.57079632679489661923;
    if (!(max_isometric_force >= 0))
        return "max_isometric_force must be >= 0, got " + fmt(max_isometric_force);
    if (!(optimal_fiber_length > 0))
        return "optimal_fiber_length must be > 0, got " + fmt(optimal_fiber_length);
    if (!(tendon_slack_length > 0))
        return "tendon_slack_length must be > 0, got " + fmt(tendon_slack_length);
    if (!(pennation_at_optimal >= 0 && pennation_at_optimal < half_pi))
        return "pennation_angle_at_optimal must be in [0, pi/2), got " + fmt(pennation_at_optimal);
    return {};
}

}  // namespace sinew::muscle
