// The .osim reader: socket paths, placements and the frames sockets name. See osim_reader_impl.h.
#include <cmath>
#include <sstream>

#include "io/osim_known_names.h"
#include "io/osim_reader_impl.h"
#include "io/rotations.h"

namespace sinew::osim {

std::string last_path_component(const std::string &path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string resolve_path(const std::string &context, const std::string &path) {
    std::vector<std::string> parts;
    auto push = [&parts](const std::string &p) {
        std::string part;
        std::istringstream in(p);
        while (std::getline(in, part, '/')) {
            if (part.empty() || part == ".") continue;
            if (part == "..") {
                if (!parts.empty()) parts.pop_back();
            } else {
                parts.push_back(part);
            }
        }
    };
    if (path.empty() || path[0] != '/') push(context);
    push(path);
    std::string out;
    for (const auto &p : parts) out += "/" + p;
    return out.empty() ? "/" : out;
}

bool is_identity(const Placement &p) {
    for (int i = 0; i < 3; ++i)
        if (p.translation[i] != 0 || p.xyz_body_rotation[i] != 0) return false;
    return true;
}

Placement compose(const Placement &outer, const Placement &inner) {
    if (is_identity(outer)) return inner;
    if (is_identity(inner)) return outer;
    return rotations::to_placement(
        rotations::compose(rotations::from_placement(outer), rotations::from_placement(inner)));
}

Vec3d transform_point(const Placement &p, const Vec3d &v) {
    return rotations::transform_point(rotations::from_placement(p), v);
}

void Reader::register_offset_frame(const Element *f, const std::string &owner_path) {
    if (std::string(f->Name()) != "PhysicalOffsetFrame")
        fail(f, "unsupported frame type '" + std::string(f->Name()) + "'");
    FrameEntry fe;
    fe.element = f;
    const std::string path = owner_path + "/" + attr_name(f);
    fe.owner_path = path;
    const Element *sp = f->FirstChildElement("socket_parent");
    if (!sp) fail(f, "has no socket_parent");
    fe.parent_socket = text_of(sp);
    fe.offset.translation = opt_vec3(f, "translation", {0, 0, 0});
    fe.offset.xyz_body_rotation = opt_vec3(f, "orientation", {0, 0, 0});
    frames_[path] = fe;
}

void Reader::register_frames_in(const Element *holder, const char *list, const std::string &path) {
    const Element *fl = holder->FirstChildElement(list);
    if (!fl) return;
    for (const Element *f = fl->FirstChildElement(); f; f = f->NextSiblingElement()) {
        if (osimnames::is_visual_element(f->Name())) continue;
        register_offset_frame(f, path);
    }
}

ResolvedFrame Reader::resolve_frame(const Element *user, const char *socket_tag,
                                    const std::string &socket, const std::string &context,
                                    int depth) const {
    if (depth > 32) fail(user, std::string(socket_tag) + " '" + socket + "': frame cycle");
    std::string full = resolve_path(context, socket);
    auto it = frames_.find(full);
    // Lenient fallback for relative names: look next to each ancestor of the context too
    // (a sibling frame named without its "../").
    for (std::string up = context;
         it == frames_.end() && !socket.empty() && socket[0] != '/' && up.size() > 1;) {
        up = resolve_path(up, "..");
        it = frames_.find(resolve_path(up, socket));
    }
    if (it == frames_.end() && socket.find('/') == std::string::npos) {
        // A bare body name.
        const int b = spec_.find_body(socket);
        if (b >= 0) return {b, Placement{}};
    }
    if (it == frames_.end()) {
        const std::string last = last_path_component(socket);
        const int b = spec_.find_body(last);
        const bool body_path = b >= 0 && (full == "/bodyset/" + last || full == "/" + last);
        if (body_path) return {b, Placement{}};
        fail(user, std::string(socket_tag) + " '" + socket + "' names no body or frame");
    }
    const FrameEntry &fe = it->second;
    if (fe.body >= 0) return {fe.body, Placement{}};
    ResolvedFrame parent =
        resolve_frame(fe.element, "socket_parent", fe.parent_socket, fe.owner_path, depth + 1);
    parent.placement = compose(parent.placement, fe.offset);
    return parent;
}

ResolvedFrame Reader::socket_frame(const Element *user, const char *tag, const std::string &context,
                                   bool required) const {
    const Element *s = user->FirstChildElement(tag);
    if (!s || text_of(s).empty()) {
        if (required) fail(user, std::string(tag) + " is missing");
        return {};
    }
    return resolve_frame(user, tag, text_of(s), context);
}

}  // namespace sinew::osim
