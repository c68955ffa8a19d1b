// The .osim reader: constraints. See osim_reader_impl.h.
#include <cmath>
#include <utility>

#include "io/osim_reader_impl.h"
#include "io/rotations.h"

namespace sinew::osim {

void Reader::read_constraints(const Element *model, bool new_layout) {
    const Element *objs = objects_of(model->FirstChildElement("ConstraintSet"));
    if (!objs) return;
    for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
        ConstraintSpec cs;
        cs.name = attr_name(c);
        cs.where = location(c);
        cs.enabled = opt_bool(c, "isEnforced", true) && !opt_bool(c, "isDisabled", false);
        const std::string type = c->Name();
        const std::string path = "/constraintset/" + cs.name;
        auto attach = [&](const char *new_tag, const char *old_tag, const char *loc_tag, int &body,
                          Vec3d &point) {
            const ResolvedFrame f = attachment(c, new_layout, new_tag, old_tag, path);
            body = f.body;
            point = transform_point(f.placement, opt_vec3(c, loc_tag, {0, 0, 0}));
            return f;
        };
        if (type == "PointOnLineConstraint") {
            cs.type = ConstraintType::PointOnLine;
            const ResolvedFrame lf =
                attach("socket_line_body", "line_body", "point_on_line", cs.body1, cs.point1);
            attach("socket_follower_body", "follower_body", "point_on_follower", cs.body2,
                   cs.point2);
            cs.line_direction =
                rotations::rotate(rotations::from_body_xyz(lf.placement.xyz_body_rotation),
                                  opt_vec3(c, "line_direction_vec", {1, 0, 0}));
            const auto &d = cs.line_direction;
            if (!(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 0))
                fail(c, "line_direction_vec must be nonzero");
        } else if (type == "PointConstraint" || type == "ConstantDistanceConstraint") {
            cs.type = type == "PointConstraint" ? ConstraintType::Point
                                                : ConstraintType::ConstantDistance;
            attach("socket_body_1", "body_1", "location_body_1", cs.body1, cs.point1);
            attach("socket_body_2", "body_2", "location_body_2", cs.body2, cs.point2);
            if (cs.type == ConstraintType::ConstantDistance) {
                cs.distance = opt_number(c, "constant_distance", 0.0);
                if (cs.distance < 0)
                    fail(c, "constant_distance must be >= 0, got " + fmt(cs.distance));
            }
        } else if (type == "WeldConstraint") {
            cs.type = ConstraintType::Weld;
            if (new_layout && c->FirstChildElement("socket_frame1")) {
                const ResolvedFrame f1 = socket_frame(c, "socket_frame1", path);
                const ResolvedFrame f2 = socket_frame(c, "socket_frame2", path);
                cs.body1 = f1.body;
                cs.frame1 = f1.placement;
                cs.body2 = f2.body;
                cs.frame2 = f2.placement;
            } else {
                const ResolvedFrame f1 = attachment(c, new_layout, "socket_body_1", "body_1", path);
                const ResolvedFrame f2 = attachment(c, new_layout, "socket_body_2", "body_2", path);
                Placement p1, p2;
                p1.translation = opt_vec3(c, "location_body_1", {0, 0, 0});
                p1.xyz_body_rotation = opt_vec3(c, "orientation_body_1", {0, 0, 0});
                p2.translation = opt_vec3(c, "location_body_2", {0, 0, 0});
                p2.xyz_body_rotation = opt_vec3(c, "orientation_body_2", {0, 0, 0});
                cs.body1 = f1.body;
                cs.frame1 = compose(f1.placement, p1);
                cs.body2 = f2.body;
                cs.frame2 = compose(f2.placement, p2);
            }
        } else if (type == "CoordinateCouplerConstraint") {
            cs.type = ConstraintType::CoordinateCoupler;
            const Element *fe = function_child(c, "coupled_coordinates_function");
            if (!fe) fail(c, "coupled_coordinates_function is missing");
            cs.coupler_function = function(fe);
            const double scale = opt_number(c, "scale_factor", 1.0);
            if (scale != 1.0) cs.coupler_function = make_multiplier(cs.coupler_function, scale);
            const auto names = split_words(opt_text(c, "independent_coordinate_names", ""));
            if (names.size() != 1)
                fail(c, "needs exactly one independent coordinate, got '" +
                            opt_text(c, "independent_coordinate_names", "") + "'");
            for (const auto &n : names)
                cs.independent_coordinates.push_back(
                    coordinate_by_reference(c, "independent_coordinate_names", n));
            cs.dependent_coordinate = coordinate_by_reference(
                c, "dependent_coordinate_name", opt_text(c, "dependent_coordinate_name", ""));
        } else {
            fail(c, "unsupported constraint type '" + type + "'");
        }
        if ((cs.body1 >= 0 || cs.body2 >= 0) && cs.body1 == cs.body2)
            fail(c, "both sides are on the same body");
        spec_.constraints.push_back(std::move(cs));
    }
}

}  // namespace sinew::osim
