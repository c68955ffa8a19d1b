// One simulation of a plant: its evaluation (its own Simbody State, the stages' cache and
// results; evaluation.h), inputs and message. Evaluates xdot = f(t, x, u) and y = g(t, x, u)
// without allocating after the first call.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "plant/evaluation.h"
#include "plant/plant.h"

namespace sinew {

enum class Status { Ok = 0, Warning = 1, Discard = 2, Error = 3, Fatal = 4 };

class Instance {
  public:
    explicit Instance(std::shared_ptr<const Plant> plant);

    const Plant &plant() const { return *plant_; }
    const std::string &message() const { return message_; }

    Status initial_states(double t0, double *x0);
    Status equilibrate(double t, double *x, const double *u);
    Status derivatives(double t, const double *x, const double *u, double *xdot);
    Status outputs(double t, const double *x, const double *u, double *y);
    // Projects positions to position_tolerance, then speeds to velocity_tolerance.
    Status project(double t, double *x, double position_tolerance, double velocity_tolerance);
    Status project(double t, double *x, double tolerance) {
        return project(t, x, tolerance, tolerance);
    }
    long num_derivative_calls() const { return derivative_calls_; }

    // The State after the last evaluation, holding its t, x and u (realized as far as a call
    // asked; evaluations on Sinew's own kinematics realize nothing past Instance).
    const SimTK::State &state() const { return evaluation_.state(); }
    // Mutable access: the caller may change the state, so the next load sets everything again.
    SimTK::State &upd_state() { return evaluation_.upd_state(); }

    // Loads x, t and u into the state and realizes it to `stage`; checks inputs. Returns
    // Warning when excitations were clamped. Throws on failure.
    Status load(double t, const double *x, const double *u, SimTK::Stage stage);

  private:
    Status fail(Status status, const std::string &message);
    // Loads the point into the evaluation: Warning (with a message) when excitations were
    // bounded. Throws on a non-finite value.
    Status load_point(double t, const double *x, const double *u);
    // Warning (with the plant's message) if the evaluation just done reported one about the
    // muscle paths and `status` was Ok; otherwise `status`.
    Status note_path_warning(Status status);

    std::shared_ptr<const Plant> plant_;
    EvaluationPipeline evaluation_;
    // Results are computed here and copied to the caller's buffer only when the call succeeds,
    // so a failed (DISCARD/ERROR) call leaves the host's buffers untouched.
    std::vector<double> x_scratch_;
    std::string message_;
    long derivative_calls_ = 0;
};

}  // namespace sinew
