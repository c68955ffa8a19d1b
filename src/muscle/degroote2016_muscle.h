// DeGrooteFregly2016Muscle as OpenSim 4 defines it (De Groote, Kinney, Rao & Fregly 2016,
// Ann Biomed Eng 44:2922-2936, with OpenSim's corrections of the published coefficients):
// analytic curves, the normalized tendon force as the tendon state (explicit tendon
// compliance dynamics), tanh-smoothed activation dynamics, a constant-width pennation model.
// Pure math (no Simbody).
//
// States, in order: "activation" (unless ignore_activation_dynamics) and
// "normalized_tendon_force" (unless ignore_tendon_compliance). The implicit tendon mode is
// not supported (make_muscle rejects it).
#pragma once
#include <string>

#include "muscle/muscle_model.h"

namespace sinew::muscle {

struct DeGroote2016Params {
    double max_isometric_force = 1000.0;
    double optimal_fiber_length = 0.1;
    double tendon_slack_length = 0.2;
    double pennation_angle_at_optimal = 0.0;
    double max_contraction_velocity = 10.0;
    double activation_time_constant = 0.015;
    double deactivation_time_constant = 0.060;
    double activation_dynamics_smoothing = 0.1;  // b in 0.5 tanh(b (u - a))
    double default_activation = 0.5;
    double default_normalized_tendon_force = 0.5;
    double active_force_width_scale = 1.0;
    double fiber_damping = 0.0;
    double passive_fiber_strain_at_one_norm_force = 0.6;
    double tendon_strain_at_one_norm_force = 0.049;
    bool ignore_passive_fiber_force = false;
    bool ignore_tendon_compliance = false;
    bool ignore_activation_dynamics = false;
    double min_control = 0.0;
    double max_control = 1.0;
};

std::string validate(const DeGroote2016Params &p);

class DeGroote2016Muscle final : public MuscleModel {
  public:
    DeGroote2016Muscle(std::string name, const DeGroote2016Params &p);

    const char *type_name() const override { return "DeGrooteFregly2016Muscle"; }
    int num_states() const override { return num_states_; }
    const char *state_suffix(int i) const override;
    void default_states(double *z) const override;

    EvalStatus evaluate(const double *z, double excitation, double mt_length, double mt_speed,
                        MuscleOutputs &out, double *zdot) const override;
    // OpenSim's computeInitialFiberEquilibrium: bisection on the normalized tendon force in
    // [0, 5] (tolerance 1e-10, 100 iterations) of the force balance with the tendon force
    // held constant. Rigid tendon: nothing to do. Throws if the residual does not change
    // sign on [0, 5].
    void equilibrate(double *z, double excitation, double mt_length,
                     double mt_speed) const override;

    const DeGroote2016Params &params() const { return p_; }

    // --- The published curves (normalized) ------------------------------------------------
    double active_force_length(double lceN) const;
    double active_force_length_slope(double lceN) const;
    double passive_force_length(double lceN) const;
    double passive_force_length_slope(double lceN) const;
    double tendon_force_length(double tlN) const;
    double tendon_force_length_slope(double tlN) const;
    double tendon_length_for_force(double ftN) const;  // inverse of tendon_force_length
    static double force_velocity(double vN);
    static double force_velocity_inverse(double fv);
    double tendon_stiffness_shape() const { return kT_; }
    double activation_rate(double activation, double excitation) const;
    // Residual tendon force - fiber force along tendon (N) for a normalized tendon force,
    // with the tendon force held constant (zero tendon velocity).
    double equilibrium_residual(double activation, double ftN, double mt_length,
                                double mt_speed) const;

  private:
    DeGroote2016Params p_;
    int num_states_ = 2;
    double width_ = 0;  // l_opt sin(phi_opt)
    double kT_ = 0;     // tendon exponential shape
    double passive_offset_ = 0;
    double passive_denom_ = 0;
    double vmax_mps_ = 0;  // max contraction velocity in m/s
};

}  // namespace sinew::muscle
