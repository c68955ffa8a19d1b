// The .osim reader: forces and their paths, markers, controllers and contact geometry. See
// osim_reader_impl.h.
#include <set>
#include <utility>

#include "io/osim_known_names.h"
#include "io/osim_reader_impl.h"
#include "model/error.h"

namespace sinew::osim {

namespace {

const std::set<std::string> &contact_geometry_types() {
    static const std::set<std::string> names = {
        "ContactHalfSpace", "ContactSphere", "ContactMesh",  "ContactEllipsoid",
        "ContactCylinder",  "ContactTorus",  "ContactBrick", "ContactGeometry"};
    return names;
}

}  // namespace

void Reader::read_controllers(const Element *objs) {
    for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
        ControllerSpec cs;
        cs.type = c->Name();
        cs.name = attr_name(c);
        cs.where = location(c);
        cs.enabled = opt_bool(c, "enabled", true) && !opt_bool(c, "isDisabled", false);
        const char *list_tag =
            c->FirstChildElement("socket_actuators") ? "socket_actuators" : "actuator_list";
        for (const std::string &a : split_words(opt_text(c, list_tag, "")))
            cs.actuators.push_back(last_path_component(a));
        if (cs.actuators.size() == 1 && lower(cs.actuators[0]) == "all") {
            cs.actuators.clear();
            for (const ForceSpec &f : spec_.forces)
                if (f.is_muscle || f.type.find("Actuator") != std::string::npos)
                    cs.actuators.push_back(f.name);
        }
        if (cs.type == "PrescribedController") {
            if (!opt_text(c, "controls_file", "").empty())
                fail(c,
                     "controls_file is unsupported (give the controls through the "
                     "setup's controls file instead)");
            const Element *set = c->FirstChildElement("FunctionSet");
            if (!set) set = c->FirstChildElement("ControlFunctions");
            if (set && set->FirstChildElement("FunctionSet"))
                set = set->FirstChildElement("FunctionSet");
            if (const Element *fobjs = objects_of(set))
                for (const Element *f = fobjs->FirstChildElement(); f; f = f->NextSiblingElement())
                    cs.functions.push_back(function(f));
            if (cs.functions.size() != cs.actuators.size())
                fail(c, "has " + std::to_string(cs.functions.size()) + " control functions for " +
                            std::to_string(cs.actuators.size()) + " actuators");
            for (const std::string &a : cs.actuators)
                if (spec_.find_force(a) < 0)
                    fail(c, "actuator '" + a + "' is not in the model's ForceSet");
        }
        spec_.controllers.push_back(std::move(cs));
    }
}

void Reader::read_markers(const Element *model, bool new_layout) {
    const Element *objs = objects_of(model->FirstChildElement("MarkerSet"));
    if (!objs) return;
    for (const Element *m = objs->FirstChildElement("Marker"); m;
         m = m->NextSiblingElement("Marker")) {
        MarkerSpec ms;
        ms.name = attr_name(m);
        const ResolvedFrame f =
            attachment(m, new_layout, "socket_parent_frame", "body", "/markerset/" + ms.name);
        ms.body = f.body;
        ms.location = transform_point(f.placement, opt_vec3(m, "location", {0, 0, 0}));
        spec_.markers.push_back(ms);
    }
}

void Reader::read_forces(const Element *model, bool new_layout) {
    const Element *objs = objects_of(model->FirstChildElement("ForceSet"));
    if (!objs) return;
    for (const Element *f = objs->FirstChildElement(); f; f = f->NextSiblingElement()) {
        ForceSpec fs;
        fs.type = f->Name();
        fs.name = attr_name(f);
        fs.where = location(f);
        fs.is_muscle = fs.type.find("Muscle") != std::string::npos;
        fs.applies_force = opt_bool(f, "appliesForce", true) && !opt_bool(f, "isDisabled", false);
        if (spec_.find_force(fs.name) >= 0 && !fs.name.empty()) fail(f, "force name is used twice");
        const std::string force_path = "/forceset/" + fs.name;
        // Offset frames a force owns (4.0 BushingForce <frames>), for its sockets.
        if (new_layout) register_frames_in(f, "frames", force_path);
        for (const Element *c = f->FirstChildElement(); c; c = c->NextSiblingElement()) {
            const std::string n = c->Name();
            if (n == "appliesForce" || n == "isDisabled" || n == "frames") continue;
            if (n == "GeometryPath") {
                fs.has_path = true;
                fs.path = geometry_path(c, new_layout, force_path);
                continue;
            }
            if (n == "contact_parameters") {  // 3.x: <contact_parameters><...Set>
                read_contact_parameters(c, fs);
                continue;
            }
            if (is_contact_parameters_set(c)) {  // 4.x: <...Set name="contact_parameters">
                read_contact_parameter_objects(c, fs);
                continue;
            }
            if (read_function_property(c, fs)) continue;
            flatten(c, "", fs.properties);
        }
        read_force_attachments(f, new_layout, force_path, fs);
        spec_.forces.push_back(std::move(fs));
    }
}

void Reader::read_force_attachments(const Element *f, bool new_layout, const std::string &path,
                                    ForceSpec &fs) const {
    struct Socket {
        const char *type, *name, *old_name;
    };
    static const Socket sockets[] = {
        {"PointToPointSpring", "body1", "body1"}, {"PointToPointSpring", "body2", "body2"},
        {"TorqueActuator", "bodyA", "bodyA"},     {"TorqueActuator", "bodyB", "bodyB"},
        {"PointActuator", "body", "body"},        {"BushingForce", "frame1", "body_1"},
        {"BushingForce", "frame2", "body_2"}};
    for (const Socket &sk : sockets) {
        if (fs.type != sk.type) continue;
        const std::string new_tag = std::string("socket_") + sk.name;
        const Element *named = f->FirstChildElement(new_tag.c_str());
        if (!named) named = f->FirstChildElement(sk.old_name);
        // An absent optional body (TorqueActuator bodyB) is left out; the plant checks.
        if (!named || text_of(named).empty()) continue;
        ForceAttachmentSpec a;
        a.socket = sk.name;
        const ResolvedFrame r = attachment(f, new_layout, new_tag.c_str(), sk.old_name, path);
        a.body = r.body;
        a.placement = r.placement;
        if (fs.type == "BushingForce" && !f->FirstChildElement(new_tag.c_str())) {
            // 3.x: the bushing frames are offsets given beside the body names.
            const std::string k = sk.name[5] == '1' ? "1" : "2";
            Placement offset;
            offset.translation = opt_vec3(f, ("location_body_" + k).c_str(), {0, 0, 0});
            offset.xyz_body_rotation = opt_vec3(f, ("orientation_body_" + k).c_str(), {0, 0, 0});
            a.placement = compose(a.placement, offset);
        }
        fs.attachments.push_back(a);
    }
}

bool Reader::is_contact_parameters_set(const Element *e) {
    const std::string n = e->Name();
    const std::string suffix = "::ContactParametersSet";
    return n.size() > suffix.size() &&
           n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool Reader::read_function_property(const Element *c, ForceSpec &fs) const {
    if (is_function_type(c->Name()) && !attr_name(c).empty()) {
        fs.functions[attr_name(c)] = function(c);
        return true;
    }
    const Element *inner = c->FirstChildElement();
    if (inner && !inner->NextSiblingElement() && is_function_type(inner->Name())) {
        fs.functions[c->Name()] = function(inner);
        return true;
    }
    return false;
}

void Reader::read_contact_parameters(const Element *holder, ForceSpec &fs) const {
    for (const Element *set = holder->FirstChildElement(); set; set = set->NextSiblingElement())
        read_contact_parameter_objects(set, fs);
}

void Reader::read_contact_parameter_objects(const Element *set, ForceSpec &fs) const {
    const Element *objs = objects_of(set);
    if (!objs) return;
    for (const Element *p = objs->FirstChildElement(); p; p = p->NextSiblingElement()) {
        ContactParametersSpec cp;
        cp.geometry = split_words(opt_text(p, "geometry", ""));
        cp.stiffness = opt_number(p, "stiffness", 0.0);
        cp.dissipation = opt_number(p, "dissipation", 0.0);
        cp.static_friction = opt_number(p, "static_friction", 0.0);
        cp.dynamic_friction = opt_number(p, "dynamic_friction", 0.0);
        cp.viscous_friction = opt_number(p, "viscous_friction", 0.0);
        fs.contact_parameters.push_back(std::move(cp));
    }
}

void Reader::read_contact_geometry(const Element *objs, bool new_layout) {
    for (const Element *c = objs->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (!contact_geometry_types().count(c->Name()))
            fail(c, "unsupported contact geometry type '" + std::string(c->Name()) + "'");
        ContactGeometrySpec g;
        g.name = attr_name(c);
        g.type_name = c->Name();
        g.where = location(c);
        g.type = g.type_name == "ContactSphere"      ? ContactGeometryType::Sphere
                 : g.type_name == "ContactHalfSpace" ? ContactGeometryType::HalfSpace
                 : g.type_name == "ContactMesh"      ? ContactGeometryType::Mesh
                                                     : ContactGeometryType::Other;
        const std::string path = "/contactgeometryset/" + g.name;
        const ResolvedFrame r = attachment(c, new_layout, "socket_frame", "body_name", path);
        Placement local;
        local.translation = opt_vec3(c, "location", {0, 0, 0});
        local.xyz_body_rotation = opt_vec3(c, "orientation", {0, 0, 0});
        g.body = r.body;
        g.placement = compose(r.placement, local);
        if (g.type == ContactGeometryType::Sphere) {
            g.radius = opt_number(c, "radius", 0.0);
            if (!(g.radius > 0)) fail(c, "radius must be > 0, got " + fmt(g.radius));
        }
        if (g.type == ContactGeometryType::Mesh) {
            // Relative to the model file's folder, as OpenSim looks first. (A mesh no force
            // uses may lack one; the plant checks the ones it builds.)
            g.mesh_file = opt_text(c, "filename", "");
            const auto slash = file_.find_last_of('/');
            if (!g.mesh_file.empty() && g.mesh_file[0] != '/' && slash != std::string::npos)
                g.mesh_file = file_.substr(0, slash + 1) + g.mesh_file;
        }
        spec_.contact_geometry.push_back(std::move(g));
    }
}

void Reader::flatten(const Element *e, const std::string &prefix,
                     std::map<std::string, std::string> &out) {
    const std::string n = e->Name();
    if (osimnames::is_visual_element(n)) return;
    const std::string key = prefix.empty() ? n : prefix + "." + n;
    if (!e->FirstChildElement()) {
        out[key] = squeeze(e->GetText() ? e->GetText() : "");
        return;
    }
    for (const Element *c = e->FirstChildElement(); c; c = c->NextSiblingElement())
        flatten(c, key, out);
}

GeometryPathSpec Reader::geometry_path(const Element *gp, bool new_layout,
                                       const std::string &owner) {
    GeometryPathSpec path;
    const std::string context = owner + "/" + attr_name(gp);
    const Element *pts = objects_of(gp->FirstChildElement("PathPointSet"));
    if (pts) {
        for (const Element *p = pts->FirstChildElement(); p; p = p->NextSiblingElement())
            path.points.push_back(path_point(p, new_layout, context));
    }
    if (path.points.size() < 2)
        fail(gp, "a path needs at least 2 points, got " + std::to_string(path.points.size()));
    const Element *wraps = objects_of(gp->FirstChildElement("PathWrapSet"));
    if (wraps) {
        for (const Element *w = wraps->FirstChildElement(); w; w = w->NextSiblingElement()) {
            if (std::string(w->Name()) != "PathWrap") fail(w, "unexpected in PathWrapSet");
            PathWrapSpec ws;
            const std::string obj = opt_text(w, "wrap_object", "");
            for (std::size_t i = 0; i < spec_.wrap_objects.size(); ++i)
                if (spec_.wrap_objects[i].name == obj) ws.wrap_object = static_cast<int>(i);
            if (ws.wrap_object < 0) fail(w, "wrap_object '" + obj + "' names no wrap object");
            const std::string method = lower(opt_text(w, "method", "hybrid"));
            if (method == "hybrid") {
                ws.method = WrapMethod::Hybrid;
            } else if (method == "midpoint") {
                ws.method = WrapMethod::Midpoint;
            } else if (method == "axial") {
                ws.method = WrapMethod::Axial;
            } else {
                fail(w, "method must be hybrid, midpoint or axial, got '" +
                            opt_text(w, "method", "") + "'");
            }
            if (const Element *r = w->FirstChildElement("range")) {
                const auto v = numbers(w, r, 2);
                int a = static_cast<int>(v[0]), b = static_cast<int>(v[1]);
                if (a != v[0] || b != v[1])
                    fail(w, "range must be whole numbers, got '" + text_of(r) + "'");
                const int n = static_cast<int>(path.points.size());
                const bool all = a == -1 && b == -1;
                if (!all && (a < 1 || b < 1 || a > n || b > n || a > b))
                    fail(w, "range '" + text_of(r) +
                                "' must be -1 -1 or 1-based point "
                                "indices within 1.." +
                                std::to_string(n));
                ws.range_begin = a;
                ws.range_end = b;
            }
            path.wraps.push_back(ws);
        }
    }
    return path;
}

PathPointSpec Reader::path_point(const Element *p, bool new_layout, const std::string &context) {
    PathPointSpec pp;
    pp.name = attr_name(p);
    pp.where = location(p);
    const std::string type = p->Name();
    if (type == "PathPoint") {
        pp.type = PathPointType::Fixed;
    } else if (type == "ConditionalPathPoint") {
        pp.type = PathPointType::Conditional;
    } else if (type == "MovingPathPoint") {
        pp.type = PathPointType::Moving;
    } else {
        fail(p, "unsupported path point type '" + type + "'");
    }
    const std::string own = context + "/" + pp.name;
    const ResolvedFrame f = attachment(p, new_layout, "socket_parent_frame", "body", own);
    pp.body = f.body;
    pp.location = opt_vec3(p, "location", {0, 0, 0});
    if (pp.type == PathPointType::Conditional) {
        const char *tag = new_layout && p->FirstChildElement("socket_coordinate")
                              ? "socket_coordinate"
                              : "coordinate";
        pp.coordinate = coordinate_by_reference(p, tag, opt_text(p, tag, ""));
        const Element *r = p->FirstChildElement("range");
        if (!r) fail(p, "range is missing");
        const auto v = numbers(p, r, 2);
        pp.range_min = v[0];
        pp.range_max = v[1];
    } else if (pp.type == PathPointType::Moving) {
        static const char *loc_tags[3] = {"x_location", "y_location", "z_location"};
        static const char *new_tags[3] = {"socket_x_coordinate", "socket_y_coordinate",
                                          "socket_z_coordinate"};
        static const char *old_tags[3] = {"x_coordinate", "y_coordinate", "z_coordinate"};
        for (int i = 0; i < 3; ++i) {
            const Element *fe = function_child(p, loc_tags[i]);
            if (!fe) continue;
            pp.moving_functions[i] = function(fe);
            const char *tag =
                new_layout && p->FirstChildElement(new_tags[i]) ? new_tags[i] : old_tags[i];
            pp.moving_coordinates[i] = coordinate_by_reference(p, tag, opt_text(p, tag, ""));
        }
        if (!is_identity(f.placement))
            fail(p, "moving path points on offset frames are unsupported");
    }
    pp.location = transform_point(f.placement, pp.location);
    return pp;
}

}  // namespace sinew::osim
