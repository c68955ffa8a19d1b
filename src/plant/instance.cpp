#include "plant/instance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "model/error.h"
#include "plant/spec_geometry.h"

namespace sinew {

Instance::Instance(std::shared_ptr<const Plant> plant)
    : plant_(std::move(plant)),
      state_(plant_->default_state()),
      u_clamped_(plant_->num_inputs(), 0.0),
      y_scratch_(plant_->outputs().size(), 0.0),
      x_scratch_(plant_->num_states(), 0.0),
      xdot_scratch_(plant_->num_states(), 0.0),
      loaded_x_(plant_->num_states(), 0.0),
      loaded_u_(plant_->num_inputs(), 0.0) {
    message_.reserve(512);
    plant_->make_direct_scratch(direct_);
}

Status Instance::fail(Status status, const std::string &message) {
    message_ = message;
    return status;
}

Status Instance::load(double t, const double *x, const double *u, SimTK::Stage stage) {
    const int nx = plant_->num_states(), nu = plant_->num_inputs();
    if (!std::isfinite(t)) throw Error("time is not finite: " + std::to_string(t));
    for (int i = 0; i < nx; ++i)
        if (!std::isfinite(x[i]))
            throw Error("state " + std::to_string(i) + " '" + plant_->state_names()[i] +
                        "' is not finite: " + std::to_string(x[i]));
    Status status = Status::Ok;
    int clamped = 0;
    for (int i = 0; i < nu; ++i) {
        double v = u ? u[i] : 0.0;
        if (!std::isfinite(v))
            throw Error("input " + std::to_string(i) + " '" + plant_->input_names()[i] +
                        "' is not finite: " + std::to_string(v));
        if (plant_->input_is_excitation(i) && (v < 0.0 || v > 1.0)) {
            ++clamped;
            v = v < 0.0 ? 0.0 : 1.0;
        }
        u_clamped_[i] = v;
    }
    if (clamped > 0) {
        status = Status::Warning;
        message_ = std::to_string(clamped) +
                   " excitation(s) outside [0, 1] clamped at t = " + std::to_string(t);
    }
    // Sinew's own kinematics evaluate straight from the loaded values: a load to Instance stage
    // (all they need) leaves the State's variables behind until a later load needs the State.
    const bool defer = stage <= SimTK::Stage::Instance && plant_->has_own_kinematics();
    if (!defer) sync_state();
    // A host evaluates the outputs and then the derivatives at the same t and x (Simulink's
    // minor steps), often with the same u too: what is bitwise unchanged since the last load is
    // not set again, so the stages already realized for it stay valid (Simbody invalidates them
    // on any set, even of an equal value). The results are those of a fresh load, bit for bit.
    const bool same_state = loaded_ && t == loaded_t_ &&
                            (nx == 0 || std::memcmp(x, loaded_x_.data(), nx * sizeof(double)) == 0);
    if (!same_state) {
        direct_current_ = false;
        // Only what changed is set, so the stages before it stay realized: a difference-quotient
        // Jacobian's columns for speeds and muscle states keep the Position (and Velocity) stage.
        const int nc = plant_->num_coordinates();
        auto same = [&](int from, int to) {
            return std::memcmp(x + from, loaded_x_.data() + from, (to - from) * sizeof(double)) ==
                   0;
        };
        int &kinematics = direct_.tree.current;  // Sinew's own kinematics, as the stages
        if (loaded_ && t == loaded_t_ && same(0, nc)) {
            const bool same_speeds = same(nc, 2 * nc);
            if (!defer) plant_->x_tail_to_state(x, same_speeds ? 2 * nc : nc, state_);
            if (!same_speeds) kinematics = std::min(kinematics, 1);
        } else {
            if (!defer) {
                state_.setTime(t);
                plant_->x_to_state(x, state_);
            }
            loaded_t_ = t;
            kinematics = 0;
        }
        std::copy(x, x + nx, loaded_x_.begin());
        if (defer) state_synced_ = false;
    }
    if (nu > 0 && !(same_state &&
                    std::memcmp(u_clamped_.data(), loaded_u_.data(), nu * sizeof(double)) == 0)) {
        direct_current_ = false;
        if (defer)
            state_synced_ = false;
        else
            plant_->set_excitations(state_, u_clamped_.data());
        std::copy(u_clamped_.begin(), u_clamped_.end(), loaded_u_.begin());
    }
    if (defer) {
        // The evaluation keeps its muscle results in the State's workspace (Instance stage).
        if (state_.getSystemStage() < SimTK::Stage::Instance)
            plant_->system().realize(state_, SimTK::Stage::Instance);
        loaded_ = true;
        return status;
    }
    loaded_ = false;  // until the state is realized: a throw leaves it unknown
    plant_->system().realize(state_, stage);
    loaded_ = true;
    return status;
}

void Instance::sync_state() const {
    if (state_synced_) return;
    state_synced_ = true;
    if (!loaded_) return;
    state_.setTime(loaded_t_);
    plant_->x_to_state(loaded_x_.data(), state_);
    if (plant_->num_inputs() > 0) plant_->set_excitations(state_, loaded_u_.data());
}

Status Instance::initial_states(double t0, double *x0) {
    try {
        loaded_ = false;
        state_synced_ = true;
        state_ = plant_->default_state();
        state_.setTime(t0);
        plant_->system().realize(state_, SimTK::Stage::Instance);
        plant_->state_to_x(state_, x0);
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
        Status status = load(t, x, excitation.data(), SimTK::Stage::Velocity);
        // Solved into a copy: x changes only if every muscle's equilibrium succeeds.
        std::copy(x, x + plant_->num_states(), x_scratch_.begin());
        for (int m = 0; m < nm; ++m) {
            const auto &entry = plant_->muscles()[m];
            double length = 0, speed = 0;
            plant_->path_length_and_speed(state_, m, length, speed);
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
    const std::string &notice = plant_->path_notice(state_);
    if (notice.empty() || status != Status::Ok) return status;
    message_ = notice;
    return Status::Warning;
}

void Instance::evaluate_direct() {
    if (loaded_ && direct_current_) return;
    if (plant_->has_own_kinematics())
        plant_->own_derivatives(state_, loaded_t_, loaded_x_.data(), loaded_u_.data(), direct_,
                                xdot_scratch_.data());
    else
        plant_->direct_derivatives(state_, direct_, xdot_scratch_.data());
    direct_current_ = true;
}

Status Instance::derivatives(double t, const double *x, const double *u, double *xdot) {
    ++derivative_calls_;
    try {
        Status status = Status::Ok;
        if (plant_->has_direct_dynamics()) {
            status = load(t, x, u, plant_->direct_stage());
            evaluate_direct();
            status = note_path_warning(status);
        } else {
            status = note_path_warning(load(t, x, u, SimTK::Stage::Acceleration));
            plant_->ydot_to_xdot(state_, xdot_scratch_.data());
        }
        const int nx = plant_->num_states();
        for (int i = 0; i < nx; ++i) {
            // A singular mass matrix (a massless, inertia-free body on a moving joint) or NaN
            // geometry gives non-finite rates without any exception: this x cannot be used.
            if (!std::isfinite(xdot_scratch_[i]))
                throw DiscardError("the derivative of state " + std::to_string(i) + " '" +
                                   plant_->state_names()[i] + "' is not finite (" +
                                   (std::isnan(xdot_scratch_[i]) ? "nan" : "inf") +
                                   ") at t = " + std::to_string(t) +
                                   ": the model cannot be evaluated here (singular mass "
                                   "matrix, e.g. a massless body without inertia on a moving "
                                   "joint, or a degenerate muscle path)");
        }
        std::copy(xdot_scratch_.begin(), xdot_scratch_.end(), xdot);
        return status;
    } catch (const DiscardError &e) {
        return fail(Status::Discard, e.what());
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

Status Instance::outputs(double t, const double *x, const double *u, double *y) {
    try {
        const auto &outs = plant_->outputs();
        SimTK::Stage needed = SimTK::Stage::Instance;
        bool accelerations = false;
        for (const auto &o : outs) {
            if (o.kind == OutputKind::MuscleQuantity && needed < SimTK::Stage::Dynamics)
                needed = SimTK::Stage::Dynamics;
            if (o.kind == OutputKind::CoordinateAccel) accelerations = true;
            if (o.kind == OutputKind::MarkerPosition && needed < SimTK::Stage::Position)
                needed = SimTK::Stage::Position;
        }
        // Muscle quantities and accelerations as the derivatives compute them: y and xdot agree
        // bit for bit, and a host's derivatives at the same arguments (Simulink's minor steps)
        // reuse the evaluation instead of repeating the muscles.
        const bool direct =
            plant_->has_direct_dynamics() && (accelerations || needed >= SimTK::Stage::Dynamics);
        if (direct) needed = std::max(needed, plant_->direct_stage());
        if (accelerations && !direct) needed = SimTK::Stage::Acceleration;
        Status status = load(t, x, u, needed);
        if (direct) evaluate_direct();
        if (needed >= SimTK::Stage::Dynamics || direct) status = note_path_warning(status);
        double *out = y_scratch_.data();  // copied to y only when every output succeeded
        for (size_t i = 0; i < outs.size(); ++i) {
            const OutputSpec &o = outs[i];
            switch (o.kind) {
                case OutputKind::State:
                    out[i] = x[o.index];
                    break;
                case OutputKind::Excitation:
                    out[i] = u_clamped_[o.index];
                    break;
                case OutputKind::CoordinateAccel:
                    // x holds the coordinates, then their speeds, in model order.
                    out[i] = direct ? xdot_scratch_[plant_->num_coordinates() + o.index]
                                    : state_.getUDot()[plant_->coordinate_u_index(o.index)];
                    break;
                case OutputKind::MarkerPosition: {
                    const MarkerSpec &mk = plant_->spec().markers[o.index];
                    const auto &mobod =
                        plant_->matter().getMobilizedBody(plant_->body_mobod(mk.body));
                    SimTK::Vec3 p = mobod.findStationLocationInGround(state_, to_vec3(mk.location));
                    out[i] = p[o.field];
                    break;
                }
                case OutputKind::MuscleQuantity: {
                    const auto &mo = plant_->muscle_outputs(state_, o.index);
                    switch (static_cast<MuscleField>(o.field)) {
                        case MuscleField::TendonForce:
                            out[i] = mo.tendon_force;
                            break;
                        case MuscleField::Activation:
                            out[i] = mo.activation;
                            break;
                        case MuscleField::FiberLength:
                            out[i] = mo.fiber_length;
                            break;
                        case MuscleField::FiberVelocity:
                            out[i] = mo.fiber_velocity;
                            break;
                        case MuscleField::NormalizedFiberLength:
                            out[i] = mo.normalized_fiber_length;
                            break;
                        case MuscleField::PennationAngle:
                            out[i] = mo.pennation_angle;
                            break;
                        case MuscleField::TendonLength:
                            out[i] = mo.tendon_length;
                            break;
                        case MuscleField::ActiveFiberForce:
                            out[i] = mo.active_fiber_force;
                            break;
                        case MuscleField::PassiveFiberForce:
                            out[i] = mo.passive_fiber_force;
                            break;
                        case MuscleField::Length:
                            out[i] = plant_->muscle_path_length(state_, o.index);
                            break;
                        case MuscleField::LengtheningSpeed:
                            out[i] = plant_->muscle_path_speed(state_, o.index);
                            break;
                    }
                    break;
                }
            }
        }
        std::copy(y_scratch_.begin(), y_scratch_.end(), y);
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
        load(t, x, u_clamped_.data(), SimTK::Stage::Time);
        sync_state();     // own dynamics: a load to Time stage leaves the State behind
        loaded_ = false;  // the projection moves the state away from x (which it holds)
        plant_->system().projectQ(state_, position_tolerance);
        plant_->system().realize(state_, SimTK::Stage::Position);
        plant_->system().projectU(state_, velocity_tolerance);
        plant_->state_to_x(state_, x);
        return Status::Ok;
    } catch (const std::exception &e) {
        return fail(Status::Error, e.what());
    }
}

}  // namespace sinew
