// The state Jacobian df/dx of an instance by forward differences, with columns grouped by the
// structure the plant knows: a muscle's states enter only its own equations and, through its
// tendon force, the speeds' equations. State k of every muscle is perturbed in one evaluation;
// each muscle's own rows are disjoint from the others', and the speed rows belong to the one
// muscle whose tendon force moved (a force that did not move leaves the speeds untouched; when
// several moved, those columns are evaluated one at a time). Coordinates, speeds and any other
// state take one evaluation each. No allocation after the first call on a plant of one size.
#pragma once
#include <vector>

#include "plant/instance.h"

namespace sinew {

class StateJacobian {
  public:
    // Writes df/dx at (t, x, u) into dfdx (num_states x num_states, row-major: dfdx[i * n + j]
    // is d f_i / d x_j). Returns the worst status of the evaluations (Warning when excitations
    // were clamped); Discard or Error stop at once, with the instance's message, and leave
    // dfdx partly written.
    Status evaluate(Instance &instance, double t, const double *x, const double *u, double *dfdx);
    // Derivative evaluations the last call made.
    int last_evaluations() const { return evaluations_; }

  private:
    void prepare(const Plant &plant);
    double step_for(int j, double xj) const;
    Status eval(Instance &instance, double t, const double *u, double *f);
    Status column(Instance &instance, double t, const double *x, const double *u, int j,
                  double *dfdx);
    Status muscle_slot(Instance &instance, double t, const double *x, const double *u, int slot,
                       double *dfdx);
    void read_forces(const Instance &instance, double *forces) const;

    int nx_ = -1, nq_ = 0, slots_ = 0;
    std::vector<double> xp_, f0_, f1_, typical_, force0_, force1_, step_;
    std::vector<int> owner_;             // by state: its muscle, or -1
    std::vector<int> moved_;             // muscles of one slot whose tendon force moved
    std::vector<char> slot_one_by_one_;  // by slot: several forces moved in the last call
    int evaluations_ = 0;
    Status worst_ = Status::Ok;
};

}  // namespace sinew
