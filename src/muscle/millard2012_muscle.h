// Millard2012EquilibriumMuscle as OpenSim 4 defines it (Millard, Uchida, Seth & Delp 2013,
// J Biomech Eng 135:021005): quintic Bezier curves, optional fiber damping, elastic or rigid
// tendon, optional activation dynamics, a fixed-width pennation model capped at acos(0.1),
// and a fiber-length floor. Pure math (no Simbody).
//
// States, in order: "activation" (unless ignore_activation_dynamics) and "fiber_length"
// (unless ignore_tendon_compliance). Fiber velocity comes from the force balance:
//  - damped (fiber_damping >= 0.001): Newton on a f_L f_V(v) + f_PE + beta v = f_T / cos(phi);
//  - undamped: the inverse force-velocity curve of f_V = (f_T / cos(phi) - f_PE) / (a f_L);
//  - rigid tendon: the path speed projected on the fiber.
#pragma once
#include <string>

#include "muscle/muscle_model.h"
#include "muscle/smooth_curves.h"

namespace sinew::muscle {

struct Millard2012Params {
    double max_isometric_force = 1000.0;
    double optimal_fiber_length = 0.1;
    double tendon_slack_length = 0.2;
    double pennation_angle_at_optimal = 0.0;
    double max_contraction_velocity = 10.0;
    double fiber_damping = 0.1;
    double default_activation = 0.05;
    // OpenSim constructs this property from the class-default optimal length (0.1 m) before
    // reading the file, so a file without it gets 0.1, whatever its optimal_fiber_length.
    double default_fiber_length = 0.1;
    double activation_time_constant = 0.010;
    double deactivation_time_constant = 0.040;
    double minimum_activation = 0.01;
    double min_control = 0.0;
    double max_control = 1.0;
    bool ignore_tendon_compliance = false;
    bool ignore_activation_dynamics = false;
    ActiveForceLengthParams active_force_length;
    ForceVelocityParams force_velocity;
    FiberForceLengthParams fiber_force_length;
    TendonForceLengthParams tendon_force_length;
};

// "" if valid, else a message naming the first bad property and its value.
std::string validate(const Millard2012Params &p);

class Millard2012Muscle final : public MuscleModel {
  public:
    // p must be valid (validate()); throws sinew::Error if a curve cannot be built.
    // Curves come from `pool` when given (shared with the model's other muscles), else are
    // the muscle's own.
    Millard2012Muscle(std::string name, const Millard2012Params &p, CurvePool *pool = nullptr);

    const char *type_name() const override { return "Millard2012EquilibriumMuscle"; }
    int num_states() const override { return num_states_; }
    const char *state_suffix(int i) const override;
    void default_states(double *z) const override;

    EvalStatus evaluate(const double *z, double excitation, double mt_length, double mt_speed,
                        MuscleOutputs &out, double *zdot) const override;
    // Elastic tendon: OpenSim's computeInitialFiberEquilibrium (the activation state is
    // clamped to [minimum_activation, 1] first, as OpenSim does). Rigid tendon: nothing to do.
    void equilibrate(double *z, double excitation, double mt_length,
                     double mt_speed) const override;

    const Millard2012Params &params() const { return p_; }

    // --- Pieces, for tests and tools -----------------------------------------------------
    // The curves in use, after the muscle's adjustments: with damping or a rigid tendon the
    // active force-length minimum and both force-velocity slopes at vmax are set to 0; with an
    // undamped elastic tendon they are raised to at least 0.1.
    const SmoothCurve &active_force_length_curve() const { return *fal_; }
    const SmoothCurve &force_velocity_curve() const { return *fv_; }
    const SmoothCurve &force_velocity_inverse_curve() const { return *fv_inv_; }
    const SmoothCurve &fiber_force_length_curve() const { return *fpe_; }
    const SmoothCurve &tendon_force_length_curve() const { return *fse_; }
    bool uses_damping() const { return damped_; }
    double minimum_activation_in_use() const { return min_activation_; }
    double minimum_fiber_length() const { return min_fiber_length_; }
    double pennation_angle(double fiber_length) const;
    // Rigid-path fiber length for a tendon length (the pennation model's inverse).
    double fiber_length_for(double mt_length, double tendon_length) const;
    double clamp_activation(double a) const;
    double activation_rate(double activation, double excitation) const;
    bool has_activation_state() const { return !p_.ignore_activation_dynamics; }
    bool has_fiber_state() const { return !p_.ignore_tendon_compliance; }

    // Damped fiber velocity (normalized): Newton on the force balance along the tendon.
    // Returns false if it does not converge in 20 iterations (tolerance 1e-10 F_max). If it
    // does, fv_out (if given) receives the force-velocity multiplier at dlceN.
    bool damped_velocity(double a, double fal, double fpe, double fse, double cosphi, double &dlceN,
                         double *fv_out = nullptr) const;

    enum class EquilibriumStatus { Converged, AtLowerBound, Diverged };
    struct EquilibriumResult {
        EquilibriumStatus status = EquilibriumStatus::Diverged;
        int iterations = 0;
        double residual = 0;  // N, fiber force along tendon minus tendon force
        double fiber_length = 0;
        double fiber_velocity = 0;
        double tendon_force = 0;
        double tolerance = 0;
    };
    // OpenSim's estimateMuscleFiberState: Newton on the fiber length (tolerance 1e-8 F_max,
    // 200 iterations, start at l_T = 1.01 l_ts), the path speed shared between fiber and
    // tendon by their stiffnesses (static when |speed| is negligible).
    EquilibriumResult solve_equilibrium(double activation, double mt_length, double mt_speed) const;

  private:
    // The result at the fiber-length floor, where OpenSim stops the search.
    void at_lower_bound(double mt_length, EquilibriumResult &r) const;
    Millard2012Params p_;
    int num_states_ = 2;
    bool damped_ = true;
    double min_activation_ = 0.01;
    double height_ = 0;         // l_opt sin(phi_opt)
    double max_pennation_ = 0;  // acos(0.1)
    double max_sin_pennation_ = 0;
    double cos_max_pennation_ = 1;
    double min_fiber_length_ = 0;  // the floor: max(active-curve minimum, pennation limit)
    double pen_min_fiber_length_ = 0;
    double pen_min_fiber_length_along_tendon_ = 0;
    std::shared_ptr<const SmoothCurve> fal_, fv_, fv_inv_, fpe_, fse_;

    double dphi_dlce(double lce) const;
    // pennation_angle(lce) and its cosine.
    void pennation(double lce, double &phi, double &cosphi) const;
};

}  // namespace sinew::muscle
