// The tree stages' part for constrained models (OwnConstraints): which models they cover, the
// equations from the plant's spec, and the two steps around the tree's accelerations. Internal
// to src/plant.
#include <algorithm>

#include "plant/plant.h"
#include "plant/spec_geometry.h"
#include "plant/tree_stages.h"

namespace sinew {

namespace {

// Joints whose mobilizer has one q per coordinate with qdot = u (what a coupler's or a single
// prescribed coordinate's equation assumes of its coordinates).
bool qdot_is_u(JointType type) {
    return type == JointType::Pin || type == JointType::Slider || type == JointType::Custom ||
           type == JointType::Universal || type == JointType::Planar;
}

// A locked or prescribed coordinate that shares its joint with free ones: one equation. False
// if it is one the equations do not cover.
bool add_coordinate_motions(const Plant &plant, OwnConstraints &own) {
    const ModelSpec &spec = plant.spec();
    const std::vector<int> &on_motions = plant.motion_coordinates();
    for (int c = 0; c < plant.num_coordinates(); ++c) {
        if (!plant.coordinate_motion(c)) continue;
        if (std::find(on_motions.begin(), on_motions.end(), c) != on_motions.end())
            continue;  // a Motion on its mobilizer: the tree's prescribed udot
        if (!qdot_is_u(spec.joints[spec.coordinates[c].joint].type)) return false;
        own.add_prescribed(plant.coordinate_motion(c), plant.coordinate_u_index(c));
    }
    return true;
}

// The constraint's equations into own; false if it is one they do not cover.
bool add_constraint(const Plant &plant, const ConstraintSpec &c, OwnConstraints &own) {
    const ModelSpec &spec = plant.spec();
    auto plain_coordinate = [&](int k) {
        return k >= 0 && k < plant.num_coordinates() &&
               qdot_is_u(spec.joints[spec.coordinates[k].joint].type);
    };
    const int body1 = c.body1 >= 0 ? static_cast<int>(plant.body_mobod(c.body1)) : -1;
    const int body2 = c.body2 >= 0 ? static_cast<int>(plant.body_mobod(c.body2)) : -1;
    switch (c.type) {
        case ConstraintType::PointOnLine:
            own.add_point_on_line(body1, to_vec3(c.line_direction), to_vec3(c.point1), body2,
                                  to_vec3(c.point2));
            return true;
        case ConstraintType::Point:
            own.add_point(body1, to_vec3(c.point1), body2, to_vec3(c.point2));
            return true;
        case ConstraintType::ConstantDistance:
            own.add_distance(body1, to_vec3(c.point1), body2, to_vec3(c.point2));
            return true;
        case ConstraintType::CoordinateCoupler: {
            const int independent = c.independent_coordinates[0];
            const int dependent = c.dependent_coordinate;
            if (!plain_coordinate(independent) || !plain_coordinate(dependent)) return false;
            own.add_coupler(c.coupler_function, plant.coordinate_q_index(independent),
                            plant.coordinate_u_index(independent),
                            plant.coordinate_u_index(dependent));
            return true;
        }
        case ConstraintType::Weld:
            return false;  // Simbody's path
    }
    return false;
}

}  // namespace

bool make_own_constraints(const Plant &plant, std::unique_ptr<const OwnConstraints> &constraints) {
    auto own = std::make_unique<OwnConstraints>();
    if (!add_coordinate_motions(plant, *own)) return false;
    for (const ConstraintSpec &c : plant.spec().constraints)
        if (c.enabled && !add_constraint(plant, c, *own)) return false;
    constraints.reset();
    if (!own->empty()) constraints = std::move(own);
    return true;
}

void TreeStages::prescribe_accelerations(double t, StageData &d) const {
    for (int c : plant_.motion_coordinates())
        d.tree.prescribed_udot[plant_.coordinate_u_index(c)] =
            plant_.coordinate_motion(c)->derivative(t, 2);
}

void TreeStages::constrain_accelerations(double t, const double *q, const double *u,
                                         StageData &d) const {
    if (constraints_) constraints_->solve(*tree_, d.tree, t, q, u, d.constraints, d.udot.data());
}

}  // namespace sinew
