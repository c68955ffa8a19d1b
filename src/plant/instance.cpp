#include "plant/instance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "model/error.h"

namespace sinew {

Instance::Instance(std::shared_ptr<const Plant> plant)
    : plant_(std::move(plant)), evaluation_(*plant_), x_scratch_(plant_->num_states(), 0.0) {
    message_.reserve(512);
}

Status Instance::fail(Status status, const std::string &message) {
    message_ = message;
    return status;
}

Status Instance::load_point(double t, const double *x, const double *u) {
    const int bounded = evaluation_.load(t, x, u);
    if (bounded == 0) return Status::Ok;
    message_ = std::to_string(bounded) +
               " excitation(s) outside [0, 1] clamped at t = " + std::to_string(t);
    return Status::Warning;
}

Status Instance::load(double t, const double *x, const double *u, SimTK::Stage stage) {
    const Status status = load_point(t, x, u);
    evaluation_.realized_state(stage);
    return status;
}

Status Instance::initial_states(double t0, double *x0) {
    try {
        evaluation_.reset(t0);
        plant_->state_to_x(evaluation_.state(), x0);
        plant_->apply_coordinate_motions(t0, x0);
        return Status::Ok;
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

Status Instance::equilibrate(double t, double *x, const double *u) {
    try {
        const int nm = plant_->num_muscles();
        std::vector<double> excitation(plant_->num_inputs(), 0.0);
        if (u) std::copy(u, u + plant_->num_inputs(), excitation.begin());
        for (int m = 0; m < nm; ++m) {
            const auto &entry = plant_->muscles()[m];
            // Without u, a muscle's excitation is its activation (its first state).
            if (!u) excitation[entry.input] = x[entry.first_state];
        }
        Status status = load_point(t, x, excitation.data());
        const SimTK::State &state = evaluation_.realized_state(SimTK::Stage::Velocity);
        // Solved into a copy: x changes only if every muscle's equilibrium succeeds.
        std::copy(x, x + plant_->num_states(), x_scratch_.begin());
        for (int m = 0; m < nm; ++m) {
            const auto &entry = plant_->muscles()[m];
            double length = 0, speed = 0;
            plant_->path_length_and_speed(state, m, length, speed);
            entry.model->equilibrate(&x_scratch_[entry.first_state], excitation[entry.input],
                                     length, speed);
        }
        std::copy(x_scratch_.begin(), x_scratch_.end(), x);
        return status;
    } catch (const DiscardError &e) {
        return fail(Status::Discard, e.what());
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

Status Instance::note_path_warning(Status status) {
    const std::string &notice = plant_->path_notice(evaluation_.workspace_state());
    if (notice.empty() || status != Status::Ok) return status;
    message_ = notice;
    return Status::Warning;
}

Status Instance::derivatives(double t, const double *x, const double *u, double *xdot) {
    ++derivative_calls_;
    try {
        Status status = load_point(t, x, u);
        evaluation_.run(Stage::Accelerations);
        status = note_path_warning(status);
        const std::vector<double> &rates = evaluation_.xdot();
        const int nx = plant_->num_states();
        for (int i = 0; i < nx; ++i) {
            // A singular mass matrix (a massless, inertia-free body on a moving joint) or NaN
            // geometry gives non-finite rates without any exception: this x cannot be used.
            if (!std::isfinite(rates[i]))
                throw DiscardError("the derivative of state " + std::to_string(i) + " '" +
                                   plant_->state_names()[i] + "' is not finite (" +
                                   (std::isnan(rates[i]) ? "nan" : "inf") +
                                   ") at t = " + std::to_string(t) +
                                   ": the model cannot be evaluated here (singular mass "
                                   "matrix, e.g. a massless body without inertia on a moving "
                                   "joint, or a degenerate muscle path)");
        }
        std::copy(rates.begin(), rates.end(), xdot);
        return status;
    } catch (const DiscardError &e) {
        return fail(Status::Discard, e.what());
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

// Muscle quantities and accelerations as the derivatives compute them: y and xdot agree bit for
// bit, and a host's derivatives at the same arguments (Simulink's minor steps) reuse the
// evaluation instead of repeating the muscles.
Status Instance::outputs(double t, const double *x, const double *u, double *y) {
    try {
        Status status = load_point(t, x, u);
        evaluation_.run(Stage::Outputs);
        if (evaluation_.output_prerequisite() >= Stage::MusclesAndPaths)
            status = note_path_warning(status);
        const std::vector<double> &values = evaluation_.outputs();
        std::copy(values.begin(), values.end(), y);
        return status;
    } catch (const DiscardError &e) {
        return fail(Status::Discard, e.what());
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

Status Instance::project(double t, double *x, double position_tolerance,
                         double velocity_tolerance) {
    try {
        for (double tol : {position_tolerance, velocity_tolerance})
            if (!(tol > 0) || !std::isfinite(tol)) {
                char text[32];
                std::snprintf(text, sizeof text, "%g", tol);
                throw Error(std::string("projection tolerance must be positive and finite, got ") +
                            text);
            }
        if (plant_->num_constraints() == 0) return Status::Ok;
        load_point(t, x, evaluation_.inputs());
        SimTK::State &state = evaluation_.realized_state(SimTK::Stage::Time);
        evaluation_.forget();  // the projection moves the state away from x (which it holds)
        plant_->system().projectQ(state, position_tolerance);
        plant_->system().realize(state, SimTK::Stage::Position);
        plant_->system().projectU(state, velocity_tolerance);
        plant_->state_to_x(state, x);
        return Status::Ok;
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

}  // namespace sinew
