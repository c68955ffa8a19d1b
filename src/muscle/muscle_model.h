// A muscle's own dynamics, as pure math: given its states, its excitation and the length and
// lengthening speed of its path, the state derivatives and the tendon force it pulls with.
// No Simbody here: the plant supplies path length and speed and applies the returned tension.
#pragma once
#include <memory>
#include <string>
#include <utility>

#include "model/model_spec.h"

namespace sinew::muscle {

// Everything a muscle reports at one evaluation (SI units; NaN where a model lacks it).
struct MuscleOutputs {
    double tendon_force = 0;    // N, the tension applied along the path
    double activation = 0;      // clamped activation used
    double fiber_length = 0;    // m
    double fiber_velocity = 0;  // m/s (lengthening positive)
    double normalized_fiber_length = 0;
    double pennation_angle = 0;      // rad
    double tendon_length = 0;        // m
    double active_fiber_force = 0;   // N, along the fiber
    double passive_fiber_force = 0;  // N, along the fiber
    double fiber_force = 0;          // N, along the fiber (active + passive)
    double excitation = 0;           // clamped excitation used
};

// Result of an evaluation. Not OK means the state cannot be evaluated: the caller reports
// DISCARD with `describe_failure`.
enum class EvalStatus { Ok, FiberTooShort, NotFinite };

class MuscleModel {
  public:
    virtual ~MuscleModel() = default;

    const std::string &name() const { return name_; }
    // OpenSim class name this model implements, e.g. "Thelen2003Muscle".
    virtual const char *type_name() const = 0;

    // Number of continuous states and their OpenSim suffixes ("activation", "fiber_length"):
    // the state is named "<muscle>.<suffix>".
    virtual int num_states() const = 0;
    virtual const char *state_suffix(int i) const = 0;
    // Default state values (default_activation, default_fiber_length).
    virtual void default_states(double *z) const = 0;

    // Bounds OpenSim applies to the excitation (min_control, max_control).
    double min_control() const { return basics_.min_control; }
    double max_control() const { return basics_.max_control; }
    double max_isometric_force() const { return basics_.max_isometric_force; }
    double optimal_fiber_length() const { return basics_.optimal_fiber_length; }
    double tendon_slack_length() const { return basics_.tendon_slack_length; }

    // The hot path: no allocation, no throw. z has num_states() entries; zdot receives their
    // time derivatives; mt_length and mt_speed are the path's length and lengthening speed.
    virtual EvalStatus evaluate(const double *z, double excitation, double mt_length,
                                double mt_speed, MuscleOutputs &out, double *zdot) const = 0;

    // Sets the fiber length in z (activation kept) so that fiber and tendon forces balance at
    // this path length and speed (the Forward tool's equilibrium). Throws sinew::Error if it
    // does not converge.
    virtual void equilibrate(double *z, double excitation, double mt_length,
                             double mt_speed) const = 0;

    // A message for a failed evaluate(), naming the muscle and the value (may allocate).
    std::string describe_failure(EvalStatus status, const double *z, double mt_length) const;

  protected:
    // The properties every muscle model has, as its parameters give them.
    struct Basics {
        double max_isometric_force = 0;
        double optimal_fiber_length = 0;
        double tendon_slack_length = 0;
        double min_control = 0;
        double max_control = 1;
    };
    // The basics of a parameter set with members of these names (each model's *Params).
    template <class Params>
    static Basics basics_of(const Params &p) {
        return {p.max_isometric_force, p.optimal_fiber_length, p.tendon_slack_length, p.min_control,
                p.max_control};
    }
    MuscleModel(std::string name, const Basics &basics) : name_(std::move(name)), basics_(basics) {}

    std::string name_;

  private:
    Basics basics_;
};

// A muscle whose two states are its activation and its fiber length (Thelen 2003 in both forms,
// Schutte 1993).
class ActivationFiberMuscle : public MuscleModel {
  public:
    int num_states() const final { return 2; }
    const char *state_suffix(int i) const final {
        return i == 0 ? "activation" : (i == 1 ? "fiber_length" : "");
    }

  protected:
    using MuscleModel::MuscleModel;
};

using MusclePtr = std::shared_ptr<const MuscleModel>;

class CurvePool;

// The load's choices a muscle model's build depends on.
struct MuscleBuildOptions {
    bool thelen_deprecated = false;  // Thelen2003Muscle in its OpenSim 2.x form
};

// Builds the muscle model a ForceSpec asks for ("Thelen2003Muscle",
// "Thelen2003Muscle_Deprecated"; with options.thelen_deprecated, Thelen2003Muscle is built in
// the deprecated form). Properties absent from the spec take OpenSim's class defaults. Throws
// sinew::Error naming file, line, muscle and property for invalid values or unsupported types.
// `curves` (nullable): a pool the model's muscles share their curves through (Millard).
MusclePtr make_muscle(const ForceSpec &spec, const MuscleBuildOptions &options = {},
                      CurvePool *curves = nullptr);

// True if make_muscle knows this OpenSim class name.
bool is_supported_muscle_type(const std::string &type);

}  // namespace sinew::muscle
