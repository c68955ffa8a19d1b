// One evaluation of a plant at a point (t, x, u), as a fixed pipeline of named stages (the idea
// of MuJoCo's mj_forward, with Drake's cache entries that know what they depend on):
//
//   positions -> velocities -> muscles and paths -> forces -> accelerations -> outputs
//
// Each stage declares the variables it reads (stage_reads). One EvaluationCache holds the point
// last loaded and which stages are valid for it; a load compares the new point with it bitwise
// and invalidates every stage that reads a changed variable, so a host's outputs and
// derivatives at one point (Simulink's minor steps), or a difference-quotient Jacobian's
// columns for speeds and muscle states, reuse what did not change. The results equal a fresh
// instance's, bit for bit. The stages' arithmetic is an EvaluationStages implementation the
// plant chose when it was built (evaluation_stages.h): Simbody's realize, or Sinew's own tree
// dynamics. Internal to src/plant; Instance is its user.
#pragma once
#include <Simbody.h>

#include <vector>

#include "plant/evaluation_stages.h"

namespace sinew {

class Plant;

enum class Stage {
    None,             // nothing beyond the loaded point (outputs that are states or inputs)
    Positions,        // body poses (and Simbody's constraint errors)
    Velocities,       // body velocities
    MusclesAndPaths,  // path lengths, speeds, moment arms; muscle states to tensions and rates
    Forces,           // gravity, muscles, actuators, contact, external loads summed
    Accelerations,    // tree or constrained solve: xdot complete
    Outputs,          // the selected outputs y
};
const char *stage_name(Stage stage);

// The variables of a point (t, x, u), as bits.
enum PointVariable : unsigned {
    kTime = 1u,
    kCoordinates = 2u,   // x[0 .. nc)
    kSpeeds = 4u,        // x[nc .. 2 nc)
    kMuscleStates = 8u,  // x[2 nc ..)
    kInputs = 16u,       // u (bounded)
    kAllVariables = 31u,
};
// What a stage reads (PointVariable bits); a stage reads everything its predecessors read.
unsigned stage_reads(Stage stage);

// The loaded point and which stages are valid for it.
class EvaluationCache {
  public:
    EvaluationCache(int num_coordinates, int num_states, int num_inputs);
    // Makes (t, x, u) the point. Returns the variables that differ from the last point (x and
    // u bitwise; every variable when none is known) and invalidates the stages that read them.
    unsigned load(double t, const double *x, const double *u);
    bool valid(Stage stage) const { return (valid_ & bit(stage)) != 0; }
    void mark_valid(Stage stage) { valid_ |= bit(stage); }
    // Invalidates `stage` and every stage after it.
    void invalidate_from(Stage stage);
    // Nothing known: the next load changes every variable.
    void forget();

    double t() const { return t_; }
    const double *x() const { return x_.data(); }
    const double *u() const { return u_.data(); }
    int num_coordinates() const { return nc_; }

  private:
    static unsigned bit(Stage stage) { return 1u << static_cast<unsigned>(stage); }
    bool same(const double *a, const double *b, int n) const;

    int nc_;
    bool known_ = false;
    unsigned valid_ = 0;
    double t_ = 0;
    std::vector<double> x_, u_;
};

// One instance's evaluation: its Simbody State, the cache and the stages' results. Allocates
// nothing after construction (the stages' own Simbody calls aside).
class EvaluationPipeline {
  public:
    explicit EvaluationPipeline(const Plant &plant);

    // Validates (t, x, u) (throws sinew::Error naming a non-finite value), bounds the muscle
    // excitations to [0, 1] and loads the point. Returns how many excitations were bounded.
    int load(double t, const double *x, const double *u);
    // Runs the stages up to `stage` that are not valid (Outputs: those the selected outputs
    // need, then the outputs). Throws as the stages do (DiscardError, Error); nothing is then
    // valid, and the next load sets everything again.
    void run(Stage stage);
    // The stage the selected outputs need before they are written.
    Stage output_prerequisite() const { return output_prerequisite_; }

    const std::vector<double> &xdot() const { return data_.xdot; }   // after run(Accelerations)
    const std::vector<double> &outputs() const { return outputs_; }  // after run(Outputs)
    const double *inputs() const { return cache_.u(); }              // the bounded u loaded

    // Simbody's State holding the loaded point, realized to `stage` (markers, the muscles'
    // equilibrium, the tools). Realizing Dynamics there re-evaluates the muscle workspace the
    // tree stages share, so their muscle stages are invalidated.
    SimTK::State &realized_state(SimTK::Stage stage);
    // The State holding the point (realized as far as some call asked).
    const SimTK::State &state() const;
    // The State holding the muscle workspace (the results of the muscles stage), which on
    // Sinew's own kinematics need not hold the point.
    const SimTK::State &workspace_state() const { return data_.state; }
    // Mutable access: the caller may change the State, so nothing is known afterwards.
    SimTK::State &upd_state();
    // The plant's default State at t0, realized to Instance; nothing loaded.
    void reset(double t0);
    // Nothing known (the State no longer holds the point, e.g. after a projection).
    void forget() { cache_.forget(); }

  private:
    void run_stage(Stage stage);
    void write_outputs();
    double marker_coordinate(int marker, int axis);

    const Plant &plant_;
    const EvaluationStages &stages_;
    EvaluationCache cache_;
    mutable StageData data_;  // state() brings a lagging State up to the point
    std::vector<double> bounded_u_, outputs_;
    Stage output_prerequisite_ = Stage::None;
};

}  // namespace sinew
