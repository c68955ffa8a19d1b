// The .osim reader: documents, the two layouts' dispatch, scalar properties and messages. The
// element readers are in the osim_*.cpp files beside it; see osim_reader_impl.h.
#include "io/osim_reader.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "io/osim_known_names.h"
#include "io/osim_reader_impl.h"
#include "model/error.h"

namespace sinew {

namespace osim {

ModelSpec Reader::read_sets(const Element *holder, ModelSpec spec) {
    spec_ = std::move(spec);
    FrameEntry gf;
    gf.body = 0;
    frames_["/ground"] = gf;
    frames_["/world"] = gf;
    for (const char *set : {"WrapObjectSet", "ForceSet", "MarkerSet"})
        if (const Element *e = holder->FirstChildElement(set)) report_unknown_children(e);
    if (!spec_.bodies.empty()) frames_["/" + spec_.bodies[0].name] = gf;
    if (spec_.find_body("world") < 0) frames_["/bodyset/world"] = gf;
    for (std::size_t b = 1; b < spec_.bodies.size(); ++b) {
        FrameEntry bf;
        bf.body = static_cast<int>(b);
        frames_["/bodyset/" + spec_.bodies[b].name] = bf;
    }
    if (const Element *objs = objects_of(holder->FirstChildElement("WrapObjectSet"))) {
        for (const Element *w = objs->FirstChildElement(); w; w = w->NextSiblingElement()) {
            const ResolvedFrame f =
                socket_frame(w, "socket_frame", "/wrapobjectset/" + attr_name(w));
            WrapObjectSpec ws = wrap_object(w, f.body);
            ws.placement = compose(f.placement, ws.placement);
            for (const auto &other : spec_.wrap_objects)
                if (other.name == ws.name) fail(w, "wrap object name is used twice");
            spec_.wrap_objects.push_back(ws);
        }
    }
    read_forces(holder, true);
    read_markers(holder, true);
    return std::move(spec_);
}

ModelSpec Reader::read(const std::string &xml) {
    tinyxml2::XMLDocument doc;
    const tinyxml2::XMLError rc = doc.Parse(xml.data(), xml.size());
    if (rc != tinyxml2::XML_SUCCESS) {
        std::ostringstream msg;
        msg << file_ << ":" << doc.ErrorLineNum() << ": not a readable XML document ("
            << tinyxml2::XMLDocument::ErrorIDToName(rc);
        const char *detail = doc.ErrorStr();
        if (detail && *detail) msg << ": " << detail;
        msg << ")";
        throw Error(msg.str());
    }
    const Element *root = doc.RootElement();
    if (!root || std::string(root->Name()) != "OpenSimDocument") {
        throw Error(file_ + ":" + std::to_string(root ? root->GetLineNum() : 1) +
                    ": root element must be OpenSimDocument, got '" + (root ? root->Name() : "") +
                    "'");
    }
    const char *version_text = root->Attribute("Version");
    int version = 0;
    if (!version_text || !iotext::parse_int(version_text, version))
        fail(root, std::string("missing or non-numeric Version attribute '") +
                       (version_text ? version_text : "") + "'");
    const bool new_layout = version >= kFirstNewVersion;
    if (!new_layout && (version < kFirstOldVersion || version > kLastOldVersion)) {
        fail(root, "unsupported document version " + std::to_string(version) + " (supported: " +
                       std::to_string(kFirstOldVersion) + ".." + std::to_string(kLastOldVersion) +
                       " and >= " + std::to_string(kFirstNewVersion) + ")");
    }
    const Element *model = root->FirstChildElement("Model");
    if (!model) fail(root, "has no Model element");

    spec_.source_file = file_;
    spec_.file_version = version;
    spec_.name = attr_name(model);
    report_unknown_children(model);
    try {
        if (const Element *g = model->FirstChildElement("gravity")) spec_.gravity = vec3(model, g);
        if (new_layout) {
            read_new(model);
        } else {
            read_old(model);
        }
        read_common_sets(model, new_layout);
    } catch (const Error &e) {
        throw Error(with_unknown_elements(e.what()));
    }
    return std::move(spec_);
}

void Reader::report_unknown_children(const Element *e) {
    std::vector<std::string> unknown;
    osimnames::find_unknown_children(e, file_, unknown);
    if (unknown.empty()) return;
    if (strict_) {
        std::string msg = unknown.front() + " (strict: an error, not a warning)";
        for (std::size_t i = 1; i < unknown.size(); ++i) msg += "\n" + unknown[i];
        throw Error(msg);
    }
    for (const std::string &u : unknown) {
        spec_.warnings.push_back(u);
        unknown_elements_.push_back(u);
    }
}

std::string Reader::with_unknown_elements(const std::string &what) const {
    std::string msg = what;
    for (const std::string &u : unknown_elements_) msg += "\n  (" + u + ")";
    return msg;
}

std::string Reader::attr_name(const Element *e) {
    const char *n = e->Attribute("name");
    return n ? n : "";
}

std::string Reader::where(const Element *e) const {
    return file_ + ":" + std::to_string(e->GetLineNum());
}

void Reader::fail(const Element *e, const std::string &what) const {
    std::string msg = where(e) + ": " + e->Name();
    const std::string name = attr_name(e);
    if (!name.empty()) msg += " '" + name + "'";
    throw Error(msg + ": " + what);
}

std::string Reader::text_of(const Element *e) {
    const char *t = e->GetText();
    return t ? std::string(iotext::trim(t)) : std::string();
}

std::vector<double> Reader::numbers(const Element *owner, const Element *e) const {
    std::vector<double> out;
    for (const auto &w : split_words(text_of(e))) {
        double v = 0;
        if (!iotext::parse_double(w, v))
            fail(owner, std::string(e->Name()) + " must be numeric, got '" + w + "'");
        if (!std::isfinite(v))
            fail(owner, std::string(e->Name()) + " must be finite, got '" + w + "'");
        out.push_back(v);
    }
    return out;
}

std::vector<double> Reader::numbers(const Element *owner, const Element *e,
                                    std::size_t count) const {
    std::vector<double> v = numbers(owner, e);
    if (v.size() != count) {
        fail(owner, std::string(e->Name()) + " must have " + std::to_string(count) +
                        " numbers, got " + std::to_string(v.size()) + " ('" + text_of(e) + "')");
    }
    return v;
}

Vec3d Reader::vec3(const Element *owner, const Element *e) const {
    const auto v = numbers(owner, e, 3);
    return {v[0], v[1], v[2]};
}

double Reader::opt_number(const Element *owner, const char *tag, double fallback) const {
    const Element *e = owner->FirstChildElement(tag);
    return e ? number(owner, e) : fallback;
}

Vec3d Reader::opt_vec3(const Element *owner, const char *tag, const Vec3d &fallback) const {
    const Element *e = owner->FirstChildElement(tag);
    return e ? vec3(owner, e) : fallback;
}

bool Reader::opt_bool(const Element *owner, const char *tag, bool fallback) const {
    const Element *e = owner->FirstChildElement(tag);
    if (!e) return fallback;
    const std::string t = lower(text_of(e));
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    fail(owner, std::string(tag) + " must be true or false, got '" + text_of(e) + "'");
}

std::string Reader::opt_text(const Element *owner, const char *tag,
                             const std::string &fallback) const {
    const Element *e = owner->FirstChildElement(tag);
    return e ? text_of(e) : fallback;
}

const Element *Reader::objects_of(const Element *set) {
    return set ? set->FirstChildElement("objects") : nullptr;
}

std::string Reader::fmt(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

int Reader::coordinate_by_reference(const Element *user, const char *tag,
                                    const std::string &ref) const {
    const int c = spec_.find_coordinate(last_path_component(ref));
    if (c < 0) fail(user, std::string(tag) + " '" + ref + "' names no coordinate");
    return c;
}

ResolvedFrame Reader::attachment(const Element *e, bool new_layout, const char *new_tag,
                                 const char *old_tag, const std::string &context) const {
    if (new_layout && e->FirstChildElement(new_tag)) return socket_frame(e, new_tag, context);
    const Element *b = e->FirstChildElement(old_tag);
    if (!b) fail(e, std::string(new_layout ? new_tag : old_tag) + " is missing");
    const std::string name = text_of(b);
    if (new_layout) return resolve_frame(e, old_tag, name, context);
    const int bi = spec_.find_body(name);
    if (bi < 0) fail(e, std::string(old_tag) + " '" + name + "' names no body");
    return {bi, Placement{}};
}

void Reader::read_common_sets(const Element *model, bool new_layout) {
    read_constraints(model, new_layout);
    read_forces(model, new_layout);
    read_markers(model, new_layout);
    if (const Element *objs = objects_of(model->FirstChildElement("ContactGeometrySet")))
        read_contact_geometry(objs, new_layout);
    if (const Element *objs = objects_of(model->FirstChildElement("ControllerSet")))
        read_controllers(objs);
    // Probes only report (metabolic power, ...); they change no dynamics.
    if (const Element *objs = objects_of(model->FirstChildElement("ProbeSet")))
        for (const Element *p = objs->FirstChildElement(); p; p = p->NextSiblingElement())
            spec_.warnings.push_back(where(p) + ": " + p->Name() + " '" + attr_name(p) +
                                     "': ignored (probes are not computed)");
}

}  // namespace osim

ModelSpec read_osim_component_sets(const tinyxml2::XMLElement *holder, const std::string &file,
                                   ModelSpec spec) {
    osim::Reader reader(file, false);
    return reader.read_sets(holder, std::move(spec));
}

ModelSpec read_osim_string(const std::string &xml, const std::string &name_for_messages,
                           bool strict) {
    osim::Reader reader(name_for_messages, strict);
    return reader.read(xml);
}

ModelSpec read_osim_file(const std::string &path, bool strict) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open model file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw Error(path + ": cannot read model file");
    return read_osim_string(text.str(), path, strict);
}

}  // namespace sinew
