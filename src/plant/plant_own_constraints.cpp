// The plant's side of Sinew's own dynamics for constrained models (OwnConstraints): which
// models it covers, the equations from the spec, and the two steps around the tree's
// accelerations. Internal to src/plant.
#include <algorithm>

#include "plant/plant.h"
#include "plant/spec_geometry.h"

namespace sinew {

namespace {

// Joints whose mobilizer has one q per coordinate with qdot = u (what a coupler's or a single
// prescribed coordinate's equation assumes of its coordinates).
bool qdot_is_u(JointType type) {
    return type == JointType::Pin || type == JointType::Slider || type == JointType::Custom ||
           type == JointType::Universal || type == JointType::Planar;
}

}  // namespace

bool Plant::build_own_constraints() {
    auto own = std::make_unique<OwnConstraints>();
    auto plain_coordinate = [&](int c) {
        return c >= 0 && c < num_coordinates() &&
               qdot_is_u(spec_.joints[spec_.coordinates[c].joint].type);
    };
    // Locked or prescribed coordinates that share their joint with free ones: one equation each.
    for (int c = 0; c < num_coordinates(); ++c) {
        if (!coordinate_motion_[c]) continue;
        if (std::find(motion_coordinates_.begin(), motion_coordinates_.end(), c) !=
            motion_coordinates_.end())
            continue;  // a Motion on its mobilizer: the tree's prescribed udot
        if (!plain_coordinate(c)) return false;
        own->add_prescribed(coordinate_motion_[c], coordinate_u_[c]);
    }
    for (const ConstraintSpec &c : spec_.constraints) {
        if (!c.enabled) continue;
        const int body1 = c.body1 >= 0 ? static_cast<int>(body_mobod_[c.body1]) : -1;
        const int body2 = c.body2 >= 0 ? static_cast<int>(body_mobod_[c.body2]) : -1;
        switch (c.type) {
            case ConstraintType::PointOnLine:
                own->add_point_on_line(body1, to_vec3(c.line_direction), to_vec3(c.point1), body2,
                                       to_vec3(c.point2));
                break;
            case ConstraintType::Point:
                own->add_point(body1, to_vec3(c.point1), body2, to_vec3(c.point2));
                break;
            case ConstraintType::ConstantDistance:
                own->add_distance(body1, to_vec3(c.point1), body2, to_vec3(c.point2));
                break;
            case ConstraintType::CoordinateCoupler: {
                const int independent = c.independent_coordinates[0];
                const int dependent = c.dependent_coordinate;
                if (!plain_coordinate(independent) || !plain_coordinate(dependent)) return false;
                own->add_coupler(c.coupler_function, coordinate_q_[independent],
                                 coordinate_u_[independent], coordinate_u_[dependent]);
                break;
            }
            case ConstraintType::Weld:
                return false;  // Simbody's path
        }
    }
    if (!own->empty()) own_constraints_ = std::move(own);
    return true;
}

void Plant::set_prescribed_accelerations(double t, DirectScratch &w) const {
    for (int c : motion_coordinates_)
        w.tree.prescribed_udot[coordinate_u_[c]] = coordinate_motion_[c]->derivative(t, 2);
}

void Plant::constrain_accelerations(double t, const double *q, const double *u,
                                    DirectScratch &w) const {
    if (own_constraints_)
        own_constraints_->solve(*tree_, w.tree, t, q, u, w.constraints, w.udot.data());
}

}  // namespace sinew
