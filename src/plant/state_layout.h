// The state vector x of a plant: each entry's name (as OpenSim 3 writes it, and as OpenSim 4's
// state path) and where it lives in Simbody's Y (q, then u, then z). In x the coordinate values
// come first (ModelSpec coordinate order), then their speeds (same order), then each muscle's
// states. Built once by the Plant; immutable after.
#pragma once
#include <Simbody.h>

#include <string>
#include <vector>

#include "model/model_spec.h"

namespace sinew {

class StateLayout {
  public:
    StateLayout() = default;
    // The coordinates' values and speeds, at Simbody Q index coordinate_q[c] and U index
    // coordinate_u[c] (nq: the State's number of q).
    StateLayout(const ModelSpec &spec, const std::vector<int> &coordinate_q,
                const std::vector<int> &coordinate_u, int nq);
    // Appends the muscle state `suffix` of muscle `muscle` (activation, fiber_length) at Y index y.
    void add_muscle_state(const std::string &muscle, const std::string &suffix, int y);

    int size() const { return static_cast<int>(names_.size()); }
    int num_coordinates() const { return num_coordinates_; }
    const std::vector<std::string> &names() const { return names_; }
    // The same states as OpenSim 4 names them (/jointset/J/C/value, /forceset/M/activation).
    const std::vector<std::string> &path_names() const { return path_names_; }
    // Index of a state by either name; -1 if absent.
    int index(const std::string &name) const;
    int y_index(int i) const { return x_to_y_[i]; }

    void x_to_state(const double *x, SimTK::State &s) const;
    // Writes only x[first..]: first = num_coordinates() sets the speeds and muscle states (the
    // Position stage stays valid), 2 num_coordinates() the muscle states alone (Velocity stays
    // valid). x's other entries must already be in s.
    void x_tail_to_state(const double *x, int first, SimTK::State &s) const;
    void state_to_x(const SimTK::State &s, double *x) const;
    void ydot_to_xdot(const SimTK::State &s, double *xdot) const;

  private:
    int num_coordinates_ = 0;
    std::vector<std::string> names_, path_names_;
    std::vector<int> x_to_y_;  // x index -> Simbody Y index
};

}  // namespace sinew
