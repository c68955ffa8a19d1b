// Schutte 1993 muscle as OpenSim 2.x computed it (Schutte1993Muscle_Deprecated): activation
// dynamics in a normalized time (time_scale) with an excitation-dependent rise rate
// (activation1, activation2), tendon, active and passive force-length curves given as
// splines (or the class's default curves; with no passive curve, an exponential that equals
// exp(4) / exp(4) = 1 at 1.5 optimal lengths), and an inverse force-velocity relation with
// damping (Schutte, Rodgers, Zajac & Glaser 1993, IEEE Trans Rehabil Eng 1:109-116; OpenSim's
// Schutte1993Muscle_Deprecated). Pure math (no Simbody).
#pragma once
#include <string>

#include "model/function.h"
#include "muscle/muscle_model.h"

namespace sinew::muscle {

// Properties of Schutte1993Muscle_Deprecated, with OpenSim's class defaults. A null curve is
// the class's default curve (passive: the exponential).
struct Schutte1993Params {
    double max_isometric_force = 1000.0;
    double optimal_fiber_length = 0.1;
    double tendon_slack_length = 0.2;
    double pennation_angle_at_optimal = 0.0;
    double time_scale = 0.1;  // s: the equations' time unit
    double activation1 = 7.667;
    double activation2 = 1.459854;
    double damping = 0.1;
    double min_control = 0.0;
    double max_control = 1.0;
    double default_activation = 0.05;
    double default_fiber_length = -1;  // < 0: the optimal fiber length
    FunctionPtr tendon_force_length;   // of tendon strain
    FunctionPtr active_force_length;   // of normalized fiber length
    FunctionPtr passive_force_length;  // of normalized fiber length; null: exponential
};

// Empty if valid, else a message naming the first bad property and its value.
std::string validate(const Schutte1993Params &p);

// The class's default tendon and active force-length splines (OpenSim's tables).
FunctionPtr schutte_default_tendon_curve();
FunctionPtr schutte_default_active_curve();

class Schutte1993Muscle final : public ActivationFiberMuscle {
  public:
    // Null tendon or active curves take the class defaults.
    Schutte1993Muscle(std::string name, Schutte1993Params p);

    const char *type_name() const override { return "Schutte1993Muscle_Deprecated"; }
    void default_states(double *z) const override;

    EvalStatus evaluate(const double *z, double excitation, double mt_length, double mt_speed,
                        MuscleOutputs &out, double *zdot) const override;
    // OpenSim 2.x computeIsometricForce: the fiber length where tendon and fiber forces agree
    // to 0.01 N (100 iterations at most), at the state's activation.
    void equilibrate(double *z, double excitation, double mt_length,
                     double mt_speed) const override;

    const Schutte1993Params &params() const { return p_; }

    // Normalized pieces, public for tests.
    double activation_rate(double activation, double excitation) const;  // per second
    double tendon_force(double tendon_strain) const;                     // over F_max
    double active_force(double lceN) const;                              // >= 0
    double passive_force(double lceN) const;
    double pennation(double lceN) const;
    // Normalized fiber velocity (optimal lengths per time_scale) for the velocity-dependent
    // force F = f_T / cos(phi) - f_P at activation a and active force-length fa.
    double normalized_fiber_velocity(double a, double fa, double F) const;

  private:
    Schutte1993Params p_;
};

}  // namespace sinew::muscle
