// One simulation of a plant: its own Simbody State, inputs and message. Evaluates
// xdot = f(t, x, u) and y = g(t, x, u) without allocating after the first call.
#pragma once
#include <memory>
#include <string>
#include <vector>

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

    // The State after the last evaluation, holding its t, x and u (realized as far as a load
    // asked; evaluations on Sinew's own kinematics realize nothing past Instance).
    const SimTK::State &state() const {
        sync_state();
        return state_;
    }
    // Mutable access: the caller may change the state, so the next load sets everything again.
    SimTK::State &upd_state() {
        sync_state();
        loaded_ = false;
        return state_;
    }

    // Loads x, t and u into the state and realizes it to `stage`; checks inputs. Returns
    // Warning when excitations were clamped. Throws on failure.
    Status load(double t, const double *x, const double *u, SimTK::Stage stage);

  private:
    Status fail(Status status, const std::string &message);
    // Warning (with the plant's message) if the evaluation just done reported one about the
    // muscle paths and `status` was Ok; otherwise `status`.
    Status note_path_warning(Status status);

    // Sets the loaded t, x and u into the State if a deferred load left them out of it.
    void sync_state() const;

    std::shared_ptr<const Plant> plant_;
    mutable SimTK::State state_;
    // False while the State lags behind the loaded t, x and u (loads to Instance stage on
    // Sinew's own kinematics do not set them).
    mutable bool state_synced_ = true;
    std::vector<double> u_clamped_;
    // Results are computed here and copied to the caller's buffer only when the call succeeds,
    // so a failed (DISCARD/ERROR) call leaves the host's buffers untouched.
    std::vector<double> y_scratch_;
    std::vector<double> x_scratch_;
    std::vector<double> xdot_scratch_;
    std::string message_;
    long derivative_calls_ = 0;
    // What the state holds since the last successful load: its t, x and clamped u (loaded_
    // false when unknown: none yet, a failed realize, a projection or mutable access since).
    bool loaded_ = false;
    double loaded_t_ = 0;
    std::vector<double> loaded_x_;
    std::vector<double> loaded_u_;
    Plant::DirectScratch direct_;
    // xdot_scratch_ and the muscle workspace hold the direct evaluation of the loaded state
    // (plants with direct dynamics); cleared whenever load() sets anything.
    bool direct_current_ = false;
    // The direct evaluation of the loaded state, unless it is current. Throws as
    // Plant::direct_derivatives.
    void evaluate_direct();
};

}  // namespace sinew
