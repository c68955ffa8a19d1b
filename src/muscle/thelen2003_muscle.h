// The Thelen (2003) muscle in its two OpenSim forms:
//  - Thelen2003Muscle: the OpenSim 3.0+ (4.x) formulation, with activation-dependent time
//    constants, a fixed-width pennation model with a maximum pennation angle, a fiber-length
//    floor, and a force-velocity relation inverted for fiber velocity with linear extrapolation.
//  - Thelen2003MuscleDeprecated: the OpenSim 2.x formulation (Thelen2003Muscle_Deprecated),
//    with constant time constants, activation-scaled maximum velocity, damping in the
//    force-velocity inverse and a small tendon stiffness that never vanishes.
// Pure math (no Simbody). Equations: Thelen, J Biomech Eng 125:70-77 (2003), and
// ../shared/reference/EQUATIONS.md.
#pragma once
#include <string>

#include "muscle/muscle_model.h"

namespace sinew::muscle {

// Properties of Thelen2003Muscle, with OpenSim 4.x class defaults.
struct Thelen2003Params {
    double max_isometric_force = 1000.0;
    double optimal_fiber_length = 0.1;
    double tendon_slack_length = 0.2;
    double pennation_angle_at_optimal = 0.0;
    double max_contraction_velocity = 10.0;  // optimal fiber lengths per second
    double FmaxTendonStrain = 0.04;
    double FmaxMuscleStrain = 0.6;
    double KshapeActive = 0.45;
    double KshapePassive = 5.0;
    double Af = 0.25;
    double Flen = 1.4;
    double fv_linear_extrap_threshold = 0.95;
    double maximum_pennation_angle = 1.4706289056333368;  // acos(0.1)
    double activation_time_constant = 0.015;
    double deactivation_time_constant = 0.050;
    double minimum_activation = 0.01;
    double min_control = 0.01;  // the class sets it to the default minimum activation
    double max_control = 1.0;
    double default_activation = 0.05;
    double default_fiber_length = 0.1;
};

// Returns an empty string if the parameters are valid, else a message naming the first bad
// property and its value (e.g. "optimal_fiber_length must be > 0, got -0.1").
std::string validate(const Thelen2003Params &p);

class Thelen2003Muscle final : public ActivationFiberMuscle {
  public:
    // p must be valid (see validate()).
    Thelen2003Muscle(std::string name, const Thelen2003Params &p);

    const char *type_name() const override { return "Thelen2003Muscle"; }
    void default_states(double *z) const override;

    EvalStatus evaluate(const double *z, double excitation, double mt_length, double mt_speed,
                        MuscleOutputs &out, double *zdot) const override;
    void equilibrate(double *z, double excitation, double mt_length,
                     double mt_speed) const override;

    const Thelen2003Params &params() const { return p_; }

    // --- The model's pieces, exposed for tests and tools. Normalized quantities. ---
    double active_force_length(double lceN) const;         // f_L
    double active_force_length_slope(double lceN) const;   // df_L / dlceN
    double passive_force_length(double lceN) const;        // f_PE
    double passive_force_length_slope(double lceN) const;  // df_PE / dlceN
    double tendon_force_length(double tlN) const;          // f_T of l_T / l_ts
    double tendon_force_length_slope(double tlN) const;    // df_T / dtlN
    double toe_strain() const { return toe_strain_; }
    // Normalized fiber velocity (in Vmax * l_opt, lengthening positive) that develops the
    // velocity-dependent active force `active_force` (= a f_L f_V) at activation a and f_L.
    double normalized_fiber_velocity(double a, double fal, double active_force) const;
    // Its slope with respect to active_force.
    double normalized_fiber_velocity_slope(double a, double fal, double active_force) const;
    // Newton inverse: the force-velocity multiplier f_V for a normalized velocity. Returns NaN
    // if it does not converge to `tolerance` (on velocity) in `max_iterations`.
    double force_velocity_multiplier(double a, double fal, double dlceN, double tolerance,
                                     int max_iterations) const;
    double pennation_angle(double fiber_length) const;
    double minimum_fiber_length() const { return min_fiber_length_; }
    double clamp_activation(double a) const;
    // da/dt for a state activation and an excitation (activation clamped first).
    double activation_rate(double activation, double excitation) const;

    enum class EquilibriumStatus { Converged, AtLowerBound, MaxIterations };
    struct EquilibriumResult {
        EquilibriumStatus status = EquilibriumStatus::MaxIterations;
        int iterations = 0;
        double residual = 0;  // N, fiber force along tendon minus tendon force
        double fiber_length = 0;
        double tendon_force = 0;
        double tolerance = 0;
    };
    // OpenSim's initialisation: Newton on the force balance (tolerance 1e-8 F_max, 20
    // iterations, start at l_T = 1.01 l_ts), velocity shared by relative stiffness.
    EquilibriumResult solve_equilibrium(double activation, double mt_length, double mt_speed) const;

  private:
    struct EquilibriumSearch;  // solve_equilibrium's state
    Thelen2003Params p_;
    double height_;  // l_opt sin(phi_opt), the constant parallelogram height
    double max_sin_pennation_;
    double min_fiber_length_;
    double min_fiber_length_along_tendon_;
    double toe_strain_;
    double linear_stiffness_;
};

// Properties of Thelen2003Muscle_Deprecated, with OpenSim's class defaults.
struct Thelen2003DeprecatedParams {
    double max_isometric_force = 1000.0;
    double optimal_fiber_length = 0.1;
    double tendon_slack_length = 0.2;
    double pennation_angle_at_optimal = 0.0;
    double activation_time_constant = 0.01;
    double deactivation_time_constant = 0.04;
    double Vmax = 10.0;  // at full activation, optimal fiber lengths per second
    double Vmax0 = 5.0;  // at zero activation
    double FmaxTendonStrain = 0.033;
    double FmaxMuscleStrain = 0.6;
    double KshapeActive = 0.5;
    double KshapePassive = 4.0;
    double damping = 0.05;
    double Af = 0.3;
    double Flen = 1.8;
    double min_control = 0.0;
    double max_control = 1.0;
    // OpenSim keeps these as plain members initialised to 0 (degenerate); these defaults give
    // a usable state when the file gives none (see default_states()).
    double default_activation = 0.05;
    double default_fiber_length = -1;  // < 0: the optimal fiber length
};

std::string validate(const Thelen2003DeprecatedParams &p);

class Thelen2003MuscleDeprecated final : public ActivationFiberMuscle {
  public:
    Thelen2003MuscleDeprecated(std::string name, const Thelen2003DeprecatedParams &p);

    const char *type_name() const override { return "Thelen2003Muscle_Deprecated"; }
    void default_states(double *z) const override;

    EvalStatus evaluate(const double *z, double excitation, double mt_length, double mt_speed,
                        MuscleOutputs &out, double *zdot) const override;
    void equilibrate(double *z, double excitation, double mt_length,
                     double mt_speed) const override;

    const Thelen2003DeprecatedParams &params() const { return p_; }

    double active_force_length(double lceN) const;
    double passive_force_length(double lceN) const;
    // Tendon force for a tendon length normalized by the OPTIMAL FIBER length (2.x form);
    // includes the 0.001 (1 + strain) stiffness floor.
    double tendon_force(double tendon_length_over_lopt) const;
    // Normalized velocity (in Vmax(a) * l_opt) for the velocity-dependent force
    // F' = f_T / cos(phi) - f_PE, with damping and linear extrapolation.
    double normalized_fiber_velocity(double activation, double fal, double force) const;
    // Pennation for a normalized fiber length (constant width, 90 deg when the width is reached).
    double pennation_angle_normalized(double lceN) const;
    double activation_rate(double activation, double excitation) const;
    double max_velocity(double activation) const;  // Vmax(a) l_opt, m/s

    struct EquilibriumResult {
        int iterations = 0;
        double residual = 0;  // N, tendon force minus fiber force along tendon
        double fiber_length = 0;
        double tendon_force = 0;
    };
    // OpenSim 2.x computeIsometricForce: secant/stiffness iteration to 0.01 N, 100 iterations.
    EquilibriumResult solve_equilibrium(double activation, double mt_length) const;

  private:
    Thelen2003DeprecatedParams p_;
};

}  // namespace sinew::muscle
