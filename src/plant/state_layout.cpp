#include "plant/state_layout.h"

namespace sinew {

StateLayout::StateLayout(const ModelSpec &spec, const std::vector<int> &coordinate_q,
                         const std::vector<int> &coordinate_u, int nq)
    : num_coordinates_(static_cast<int>(spec.coordinates.size())) {
    auto path = [&](int c, const char *leaf) {
        return "/jointset/" + spec.joints[spec.coordinates[c].joint].name + "/" +
               spec.coordinates[c].name + "/" + leaf;
    };
    for (int c = 0; c < num_coordinates_; ++c) {
        names_.push_back(spec.coordinates[c].name);
        path_names_.push_back(path(c, "value"));
        x_to_y_.push_back(coordinate_q[c]);
    }
    for (int c = 0; c < num_coordinates_; ++c) {
        names_.push_back(spec.coordinates[c].name + "_u");
        path_names_.push_back(path(c, "speed"));
        x_to_y_.push_back(nq + coordinate_u[c]);
    }
}

void StateLayout::add_muscle_state(const std::string &muscle, const std::string &suffix, int y) {
    names_.push_back(muscle + "." + suffix);
    path_names_.push_back("/forceset/" + muscle + "/" + suffix);
    x_to_y_.push_back(y);
}

int StateLayout::index(const std::string &name) const {
    for (int i = 0; i < size(); ++i)
        if (names_[i] == name || path_names_[i] == name) return i;
    return -1;
}

// The state's Y is one contiguous vector; its elements are written through a pointer because
// each Vector element access is an out-of-line call.
void StateLayout::x_to_state(const double *x, SimTK::State &s) const {
    SimTK::Vector &y = s.updY();
    if (!y.hasContiguousData() || y.size() == 0) {
        for (size_t i = 0; i < x_to_y_.size(); ++i) y[x_to_y_[i]] = x[i];
        return;
    }
    double *yp = &y[0];
    for (size_t i = 0; i < x_to_y_.size(); ++i) yp[x_to_y_[i]] = x[i];
}

void StateLayout::x_tail_to_state(const double *x, int first, SimTK::State &s) const {
    const int nx = size(), nc = num_coordinates_, nq = s.getNQ(), nu = s.getNU();
    if (first <= nc && nu > 0) {
        SimTK::Vector &u = s.updU();  // invalidates Velocity
        for (int i = nc; i < 2 * nc; ++i) u[x_to_y_[i] - nq] = x[i];
    }
    if (nx > 2 * nc) {
        SimTK::Vector &z = s.updZ();  // invalidates Dynamics
        double *zp = z.hasContiguousData() ? &z[0] : nullptr;
        for (int i = 2 * nc; i < nx; ++i) {
            const int k = x_to_y_[i] - nq - nu;
            if (zp)
                zp[k] = x[i];
            else
                z[k] = x[i];
        }
    }
}

void StateLayout::state_to_x(const SimTK::State &s, double *x) const {
    const SimTK::Vector &y = s.getY();
    for (size_t i = 0; i < x_to_y_.size(); ++i) x[i] = y[x_to_y_[i]];
}

void StateLayout::ydot_to_xdot(const SimTK::State &s, double *xdot) const {
    const SimTK::Vector &ydot = s.getYDot();
    if (!ydot.hasContiguousData() || ydot.size() == 0) {
        for (size_t i = 0; i < x_to_y_.size(); ++i) xdot[i] = ydot[x_to_y_[i]];
        return;
    }
    const double *yp = &ydot[0];
    for (size_t i = 0; i < x_to_y_.size(); ++i) xdot[i] = yp[x_to_y_[i]];
}

}  // namespace sinew
