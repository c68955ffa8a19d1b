// Forward-difference state Jacobian with muscle columns grouped; see jacobian.h.
#include "plant/jacobian.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinew {

namespace {

const double kSqrtEps = std::sqrt(std::numeric_limits<double>::epsilon());

Status worse(Status a, Status b) {
    return static_cast<int>(b) > static_cast<int>(a) ? b : a;
}

}  // namespace

void StateJacobian::prepare(const Plant &plant) {
    nx_ = plant.num_states();
    nq_ = plant.num_coordinates();
    const size_t n = static_cast<size_t>(nx_);
    xp_.assign(n, 0.0);
    f0_.assign(n, 0.0);
    f1_.assign(n, 0.0);
    step_.assign(n, 0.0);
    // Typical sizes: 1 for coordinates and speeds (rad, m, and per second), a muscle state's
    // default value (activation, fiber length in m) for the muscles, so a short fiber gets a
    // step in proportion.
    typical_.assign(n, 1.0);
    owner_.assign(n, -1);
    const auto &muscles = plant.muscles();
    slots_ = 0;
    std::vector<double> defaults;
    for (size_t m = 0; m < muscles.size(); ++m) {
        const int ns = muscles[m].model->num_states();
        slots_ = std::max(slots_, ns);
        defaults.assign(static_cast<size_t>(ns), 0.0);
        muscles[m].model->default_states(defaults.data());
        for (int k = 0; k < ns; ++k) {
            const size_t j = static_cast<size_t>(muscles[m].first_state + k);
            owner_[j] = static_cast<int>(m);
            if (std::fabs(defaults[k]) > 0) typical_[j] = std::fabs(defaults[k]);
        }
    }
    force0_.assign(muscles.size(), 0.0);
    force1_.assign(muscles.size(), 0.0);
    moved_.reserve(muscles.size());
    slot_one_by_one_.assign(static_cast<size_t>(slots_), 0);
}

double StateJacobian::step_for(int j, double xj) const {
    double h = kSqrtEps * std::max(std::fabs(xj), typical_[j]);
    // A step that is exactly representable at x_j, so the difference divides by what was added.
    const double moved = xj + h;
    return moved - xj;
}

Status StateJacobian::eval(Instance &instance, double t, const double *u, double *f) {
    ++evaluations_;
    const Status s = instance.derivatives(t, xp_.data(), u, f);
    worst_ = worse(worst_, s);
    return s;
}

void StateJacobian::read_forces(const Instance &instance, double *forces) const {
    const Plant &plant = instance.plant();
    const SimTK::State &state = instance.state();
    for (int m = 0; m < plant.num_muscles(); ++m)
        forces[m] = plant.muscle_outputs(state, m).tendon_force;
}

// Column j alone: every row from one evaluation.
Status StateJacobian::column(Instance &instance, double t, const double *x, const double *u, int j,
                             double *dfdx) {
    const double h = step_for(j, x[j]);
    xp_[j] = x[j] + h;
    const Status s = eval(instance, t, u, f1_.data());
    xp_[j] = x[j];
    if (static_cast<int>(s) >= static_cast<int>(Status::Discard)) return s;
    for (int i = 0; i < nx_; ++i) dfdx[i * nx_ + j] = (f1_[i] - f0_[i]) / h;
    return Status::Ok;
}

// State `slot` of every muscle that has one, in one evaluation (see jacobian.h).
Status StateJacobian::muscle_slot(Instance &instance, double t, const double *x, const double *u,
                                  int slot, double *dfdx) {
    const auto &muscles = instance.plant().muscles();
    auto state_of = [&](size_t m) { return muscles[m].first_state + slot; };
    auto has_slot = [&](size_t m) { return slot < muscles[m].model->num_states(); };
    if (slot_one_by_one_[slot]) {
        int forces_moved = 0;
        for (size_t m = 0; m < muscles.size(); ++m) {
            if (!has_slot(m)) continue;
            const Status s = column(instance, t, x, u, state_of(m), dfdx);
            if (s != Status::Ok) return s;
            const auto &now =
                instance.plant().muscle_outputs(instance.state(), static_cast<int>(m));
            if (now.tendon_force != force0_[m]) ++forces_moved;
        }
        // Back to the grouped evaluation once at most one force moves.
        if (forces_moved <= 1) slot_one_by_one_[slot] = 0;
        return Status::Ok;
    }
    for (size_t m = 0; m < muscles.size(); ++m) {
        if (!has_slot(m)) continue;
        const int j = state_of(m);
        step_[j] = step_for(j, x[j]);
        xp_[j] = x[j] + step_[j];
    }
    const Status s = eval(instance, t, u, f1_.data());
    if (static_cast<int>(s) < static_cast<int>(Status::Discard))
        read_forces(instance, force1_.data());
    for (size_t m = 0; m < muscles.size(); ++m)
        if (has_slot(m)) xp_[state_of(m)] = x[state_of(m)];
    if (static_cast<int>(s) >= static_cast<int>(Status::Discard)) return s;

    moved_.clear();
    for (size_t m = 0; m < muscles.size(); ++m) {
        if (!has_slot(m)) continue;
        const int j = state_of(m);
        const int first = muscles[m].first_state;
        const int last = first + muscles[m].model->num_states();
        for (int i = first; i < last; ++i) dfdx[i * nx_ + j] = (f1_[i] - f0_[i]) / step_[j];
        if (force1_[m] != force0_[m]) moved_.push_back(static_cast<int>(m));
    }
    if (moved_.size() == 1) {
        const int j = state_of(static_cast<size_t>(moved_[0]));
        for (int i = nq_; i < 2 * nq_; ++i) dfdx[i * nx_ + j] = (f1_[i] - f0_[i]) / step_[j];
    } else if (moved_.size() > 1) {
        slot_one_by_one_[slot] = 1;
        for (int m : moved_) {
            const Status c = column(instance, t, x, u, state_of(static_cast<size_t>(m)), dfdx);
            if (c != Status::Ok) return c;
        }
    }
    return Status::Ok;
}

Status StateJacobian::evaluate(Instance &instance, double t, const double *x, const double *u,
                               double *dfdx) {
    const Plant &plant = instance.plant();
    if (plant.num_states() != nx_) prepare(plant);
    evaluations_ = 0;
    worst_ = Status::Ok;
    std::copy(x, x + nx_, xp_.begin());
    std::fill(dfdx, dfdx + static_cast<size_t>(nx_) * static_cast<size_t>(nx_), 0.0);
    Status s = eval(instance, t, u, f0_.data());
    if (static_cast<int>(s) >= static_cast<int>(Status::Discard)) return s;
    read_forces(instance, force0_.data());
    // The muscle columns first, at the base evaluation's coordinates: wrapped paths start their
    // search from the last solution, so after a moved coordinate a path (and its tendon force)
    // could differ from the base one in the last bits and look like a moved force.
    for (int slot = 0; slot < slots_; ++slot) {
        s = muscle_slot(instance, t, x, u, slot, dfdx);
        if (s != Status::Ok) return s;
    }
    for (int j = 0; j < nx_; ++j) {
        if (owner_[j] >= 0) continue;
        s = column(instance, t, x, u, j, dfdx);
        if (s != Status::Ok) return s;
    }
    return worst_;
}

}  // namespace sinew
