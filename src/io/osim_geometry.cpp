#include "io/osim_geometry.h"

#include <tinyxml2.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "io/io_text.h"
#include "model/error.h"

namespace sinew {

namespace {

using tinyxml2::XMLElement;

struct Reader {
    std::string path;

    [[noreturn]] void fail(const XMLElement *e, const std::string &what) const {
        throw Error(path + ":" + std::to_string(e->GetLineNum()) + ": <" + e->Name() +
                    ">: " + what);
    }

    std::vector<double> numbers(const XMLElement *e, std::size_t count) const {
        std::istringstream in(e->GetText() ? e->GetText() : "");
        std::vector<double> v;
        std::string word;
        while (in >> word) {
            double d;
            if (!iotext::parse_double(word, d) || !std::isfinite(d))
                fail(e, "'" + word + "' is not a number");
            v.push_back(d);
        }
        if (v.size() != count)
            fail(e, std::to_string(v.size()) + " values where " + std::to_string(count) +
                        " are needed");
        return v;
    }
    Vec3d vec3(const XMLElement *parent, const char *name, const Vec3d &fallback) const {
        const XMLElement *e = parent->FirstChildElement(name);
        if (e == nullptr) return fallback;
        auto v = numbers(e, 3);
        return {v[0], v[1], v[2]};
    }
    double number(const XMLElement *parent, const char *name, double fallback) const {
        const XMLElement *e = parent->FirstChildElement(name);
        return e == nullptr ? fallback : numbers(e, 1)[0];
    }
    std::string text(const XMLElement *parent, const char *name) const {
        const XMLElement *e = parent->FirstChildElement(name);
        return e && e->GetText() ? std::string(iotext::trim(e->GetText())) : std::string();
    }

    // One element of <attached_geometry> (4.x). False for kinds that draw nothing here.
    bool item_4x(const XMLElement *g, GeometryItem &item) const {
        const std::string kind = g->Name();
        item.scale = vec3(g, "scale_factors", {1, 1, 1});
        if (const XMLElement *a = g->FirstChildElement("Appearance")) {
            item.color = vec3(a, "color", item.color);
            item.opacity = number(a, "opacity", 1);
            if (const XMLElement *visible = a->FirstChildElement("visible"))
                if (visible->GetText() && std::strcmp(visible->GetText(), "false") == 0)
                    return false;
        }
        if (kind == "Mesh") {
            item.shape = GeometryShape::Mesh;
            item.mesh_file = text(g, "mesh_file");
            return !item.mesh_file.empty();
        }
        if (kind == "Sphere") {
            item.shape = GeometryShape::Sphere;
            item.size = {number(g, "radius", 1), 0, 0};
        } else if (kind == "Cylinder") {
            item.shape = GeometryShape::Cylinder;
            item.size = {number(g, "radius", 0.5), number(g, "half_height", 0.5), 0};
        } else if (kind == "Brick") {
            item.shape = GeometryShape::Brick;
            item.size = vec3(g, "half_lengths", {0.1, 0.1, 0.1});
        } else if (kind == "Ellipsoid") {
            item.shape = GeometryShape::Ellipsoid;
            item.size = vec3(g, "radii", {0.5, 0.5, 0.5});
        } else {
            return false;  // FrameGeometry, Arrow, Line, ...: axes and helpers
        }
        return true;
    }

    void attached_4x(const XMLElement *frame, const Placement &placement, BodyGeometry &out) const {
        const XMLElement *list = frame->FirstChildElement("attached_geometry");
        for (const XMLElement *g = list ? list->FirstChildElement() : nullptr; g;
             g = g->NextSiblingElement()) {
            GeometryItem item;
            item.placement = placement;
            if (item_4x(g, item)) out.items.push_back(item);
        }
    }

    // 2.x / 3.x: <VisibleObject> with <geometry_files> or a GeometrySet of DisplayGeometry.
    void visible_object(const XMLElement *body, BodyGeometry &out) const {
        const XMLElement *vo = body->FirstChildElement("VisibleObject");
        if (vo == nullptr) return;
        const Vec3d scale = vec3(vo, "scale_factors", {1, 1, 1});
        std::istringstream files(text(vo, "geometry_files"));
        std::string file;
        while (files >> file) {
            GeometryItem item;
            item.mesh_file = file;
            item.scale = scale;
            out.items.push_back(item);
        }
        const XMLElement *set = vo->FirstChildElement("GeometrySet");
        const XMLElement *objs = set ? set->FirstChildElement("objects") : nullptr;
        for (const XMLElement *g = objs ? objs->FirstChildElement("DisplayGeometry") : nullptr; g;
             g = g->NextSiblingElement("DisplayGeometry")) {
            GeometryItem item;
            item.mesh_file = text(g, "geometry_file");
            if (item.mesh_file.empty()) continue;
            const Vec3d s = vec3(g, "scale_factors", {1, 1, 1});
            for (int k = 0; k < 3; ++k) item.scale[k] = s[k] * scale[k];
            item.color = vec3(g, "color", item.color);
            item.opacity = number(g, "opacity", 1);
            if (const XMLElement *t = g->FirstChildElement("transform")) {
                auto v = numbers(t, 6);
                item.placement.xyz_body_rotation = {v[0], v[1], v[2]};
                item.placement.translation = {v[3], v[4], v[5]};
            }
            out.items.push_back(item);
        }
    }

    BodyGeometry body(const XMLElement *b) const {
        BodyGeometry out;
        out.body = b->Attribute("name") ? b->Attribute("name") : "";
        if (std::strcmp(b->Name(), "Ground") == 0) out.body = "ground";
        attached_4x(b, Placement{}, out);
        visible_object(b, out);
        // Offset frames among the body's components whose parent is the body itself.
        const XMLElement *components = b->FirstChildElement("components");
        for (const XMLElement *f = components ? components->FirstChildElement("PhysicalOffsetFrame")
                                              : nullptr;
             f; f = f->NextSiblingElement("PhysicalOffsetFrame")) {
            const std::string parent = text(f, "socket_parent");
            if (!parent.empty() && parent != ".." && parent != "/bodyset/" + out.body) continue;
            Placement p;
            p.translation = vec3(f, "translation", {0, 0, 0});
            p.xyz_body_rotation = vec3(f, "orientation", {0, 0, 0});
            attached_4x(f, p, out);
        }
        return out;
    }
};

void collect_bodies(const XMLElement *e, const Reader &r, std::vector<BodyGeometry> &out) {
    for (const XMLElement *c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
        if (std::strcmp(c->Name(), "Body") == 0 || std::strcmp(c->Name(), "Ground") == 0) {
            BodyGeometry g = r.body(c);
            if (!g.items.empty()) out.push_back(std::move(g));
        } else if (std::strcmp(c->Name(), "BodySet") == 0 ||
                   std::strcmp(c->Name(), "objects") == 0) {
            collect_bodies(c, r, out);
        }
    }
}

}  // namespace

std::vector<BodyGeometry> read_osim_geometry(const std::string &path) {
    std::vector<BodyGeometry> out;
    const std::string ext = path.size() >= 5 ? iotext::lower(path.substr(path.size() - 5)) : "";
    if (ext != ".osim") return out;
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS)
        throw Error(path + ":" + std::to_string(doc.ErrorLineNum()) + ": " + doc.ErrorStr());
    const XMLElement *root = doc.RootElement();
    const XMLElement *model = root && std::strcmp(root->Name(), "Model") == 0
                                  ? root
                                  : (root ? root->FirstChildElement("Model") : nullptr);
    if (model == nullptr) throw Error(path + ": no <Model> element");
    collect_bodies(model, Reader{path}, out);
    return out;
}

}  // namespace sinew
