#include "tools/viewer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "io/io_text.h"
#include "io/model_reader.h"
#include "io/osim_geometry.h"
#include "io/storage.h"
#include "io/vtp_reader.h"
#include "model/error.h"
#include "plant/plant.h"
#include "plant/spec_geometry.h"
#include "tools/viewer_page.h"

namespace sinew {

namespace fs = std::filesystem;

namespace {

constexpr const char *kDebianThreeJs = "/usr/share/javascript/three/three.min.js";
constexpr int kArcSamples = 8;          // points drawn inside each wrap arc
constexpr double kShapeRadius = 0.012;  // m, the simple shape of a body without a mesh

// JSON text, built by appending; numbers with 6 significant digits (1 micrometre on a metre).
class Json {
  public:
    Json &raw(const std::string &s) {
        out_ += s;
        return *this;
    }
    Json &num(double v) {
        if (!std::isfinite(v)) return raw("null");
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", v);
        return raw(buf);
    }
    Json &str(const std::string &s) {
        out_ += '"';
        for (char c : s) {
            if (c == '"' || c == '\\') {
                out_ += '\\';
                out_ += c;
            } else if (c == '<') {
                out_ += "\\u003c";  // no "</script>" inside the page's data block
            } else if (static_cast<unsigned char>(c) < 0x20) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", c);
                out_ += buf;
            } else {
                out_ += c;
            }
        }
        out_ += '"';
        return *this;
    }
    Json &key(const char *k) {
        comma();
        str(k);
        out_ += ':';
        fresh_ = true;
        return *this;
    }
    Json &open(char c) {
        comma();
        out_ += c;
        fresh_ = true;
        return *this;
    }
    Json &close(char c) {
        out_ += c;
        fresh_ = false;
        return *this;
    }
    // An element of the current array (numbers and strings).
    Json &item(double v) {
        comma();
        fresh_ = false;
        return num(v);
    }
    Json &item(const std::string &s) {
        comma();
        fresh_ = false;
        return str(s);
    }
    Json &vec3(const SimTK::Vec3 &v) {
        open('[');
        for (int k = 0; k < 3; ++k) item(v[k]);
        return close(']');
    }
    Json &value(double v) {
        fresh_ = false;
        return num(v);
    }
    Json &value(const std::string &s) {
        fresh_ = false;
        return str(s);
    }
    const std::string &text() const { return out_; }

  private:
    void comma() {
        if (!fresh_ && !out_.empty()) out_ += ',';
        fresh_ = false;
    }
    std::string out_;
    bool fresh_ = true;
};

std::string read_file(const std::string &path, const char *what) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot read " + what);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// A column of the result or of an extra file, at the result's times.
struct Columns {
    std::vector<std::string> labels;          // without "time"
    std::vector<std::vector<double>> values;  // by label, one value per frame
    int find(const std::string &label) const {
        for (std::size_t i = 0; i < labels.size(); ++i)
            if (labels[i] == label) return static_cast<int>(i);
        return -1;
    }
};

Columns gather_columns(const Storage &results, const std::vector<std::string> &extra_files) {
    Columns c;
    for (int k = 1; k < results.num_columns(); ++k) {
        c.labels.push_back(results.labels[k]);
        std::vector<double> v;
        for (const auto &row : results.rows) v.push_back(row[k]);
        c.values.push_back(std::move(v));
    }
    for (const auto &file : extra_files) {
        Storage extra = read_storage(file);
        if (!times_nondecreasing(extra)) throw Error(file + ": times decrease");
        for (int k = 1; k < extra.num_columns(); ++k) {
            if (c.find(extra.labels[k]) >= 0) continue;  // the result's own column wins
            c.labels.push_back(extra.labels[k]);
            std::vector<double> v;
            for (int r = 0; r < results.num_rows(); ++r)
                v.push_back(interpolate(extra, k, results.time(r)));
            c.values.push_back(std::move(v));
        }
    }
    return c;
}

// The state at each row: columns matched to states by name (3.x names or 4.x paths), the
// model's defaults for the rest; rotational coordinates converted from degrees.
struct RowStates {
    std::vector<std::vector<double>> x;
    std::vector<bool> has_activation;  // by muscle
};

RowStates row_states(const Plant &plant, Storage results) {
    const int nc = plant.num_coordinates();
    if (results.in_degrees) {
        convert_to_radians(results, [&](const std::string &label) {
            int i = plant.state_index(label);
            if (i < 0 || i >= 2 * nc) return false;
            return plant.spec().coordinates[i % nc].motion != MotionType::Translational;
        });
    }
    std::vector<int> state_of_column(results.num_columns(), -1);
    int matched = 0;
    for (int k = 1; k < results.num_columns(); ++k) {
        state_of_column[k] = plant.state_index(results.labels[k]);
        if (state_of_column[k] >= 0 && state_of_column[k] < nc) ++matched;
    }
    if (matched == 0 && nc > 0)
        throw Error("the results file has no column naming a coordinate of " +
                    plant.spec().source_file + " (e.g. '" + plant.spec().coordinates[0].name +
                    "')");
    RowStates out;
    for (const auto &m : plant.muscles()) {
        bool found = false;
        for (int k = 1; k < results.num_columns(); ++k)
            found = found || (state_of_column[k] == m.first_state &&
                              std::string(m.model->state_suffix(0)) == "activation");
        out.has_activation.push_back(found);
    }
    std::vector<double> x0(plant.num_states());
    plant.state_to_x(plant.default_state(), x0.data());
    for (const auto &row : results.rows) {
        std::vector<double> x = x0;
        for (int k = 1; k < results.num_columns(); ++k)
            if (state_of_column[k] >= 0) x[state_of_column[k]] = row[k];
        for (int i = 0; i < nc; ++i)
            if (!std::isfinite(x[i]))
                throw Error("the results file has a non-finite " + plant.state_names()[i] +
                            " at t = " + std::to_string(row[0]));
        out.x.push_back(std::move(x));
    }
    return out;
}

// A point of a wrap arc projected onto the wrap surface (frame W), for drawing only.
SimTK::Vec3 onto_surface(const WrapObjectSpec &w, SimTK::Vec3 p) {
    switch (w.type) {
        case WrapType::Sphere: {
            double n = p.norm();
            return n > 0 ? p * (w.radius / n) : p;
        }
        case WrapType::Cylinder: {
            double n = std::hypot(p[0], p[1]);
            return n > 0 ? SimTK::Vec3(p[0] * w.radius / n, p[1] * w.radius / n, p[2]) : p;
        }
        case WrapType::Ellipsoid: {
            const auto &d = w.dimensions;
            double s = std::sqrt(std::pow(p[0] / d[0], 2) + std::pow(p[1] / d[1], 2) +
                                 std::pow(p[2] / d[2], 2));
            return s > 0 ? p / s : p;
        }
        case WrapType::Torus:
            return p;
    }
    return p;
}

// The drawn polyline of a path: its nodes, with each wrap arc sampled on its surface.
void path_polyline(const ModelSpec &spec, const path::GeometryPath &gp, const path::PathResult &r,
                   const std::vector<SimTK::Transform> &X_GB, std::vector<SimTK::Vec3> &out) {
    out.clear();
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
        const path::PathNode &n = r.nodes[i];
        out.push_back(n.position);
        if (!n.arc_to_next || i + 1 >= r.nodes.size() || n.wrap < 0) continue;
        const WrapObjectSpec &w = spec.wrap_objects[gp.spec().wraps[n.wrap].wrap_object];
        const SimTK::Transform X_GW = X_GB[w.body] * to_transform(w.placement);
        const SimTK::Vec3 a = ~X_GW * n.position, b = ~X_GW * r.nodes[i + 1].position;
        for (int k = 1; k <= kArcSamples; ++k) {
            double f = static_cast<double>(k) / (kArcSamples + 1);
            out.push_back(X_GW * onto_surface(w, a + f * (b - a)));
        }
    }
}

struct Bounds {
    SimTK::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    void add(const SimTK::Vec3 &p) {
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    bool empty() const { return lo[0] > hi[0]; }
};

void write_camera(const ModelSpec &spec, const Bounds &b, Json &j) {
    SimTK::Vec3 target(0), half(0.5);
    if (!b.empty()) target = (b.lo + b.hi) / 2, half = (b.hi - b.lo) / 2;
    const double radius = std::max(half.norm(), 0.1);
    const double fov = 40;  // vertical, degrees
    const double distance = 1.05 * radius / std::sin(fov / 2 * SimTK::Pi / 180);
    // Up against gravity; seen from +z (OpenSim's models: x forward, y up, z to the right).
    SimTK::Vec3 up(0, 1, 0);
    SimTK::Vec3 g(spec.gravity[0], spec.gravity[1], spec.gravity[2]);
    if (g.norm() > 0 && std::fabs(g[2]) < 0.9 * g.norm()) up = -g / g.norm();
    j.key("camera").open('{');
    j.key("position").vec3(target + SimTK::Vec3(0, 0, distance));
    j.key("target").vec3(target);
    j.key("up").vec3(up);
    j.key("fov").value(fov);
    j.key("near").value(distance / 100);
    j.key("far").value(distance * 100);
    j.close('}');
}

// The mesh folders searched, in order: --geometry, then the Geometry folder beside the model
// and the model's own folder (as OpenSim looks).
std::vector<fs::path> mesh_folders(const ViewerOptions &o) {
    std::vector<fs::path> dirs;
    if (!o.geometry_dir.empty()) dirs.push_back(o.geometry_dir);
    fs::path model_dir = fs::path(o.model_file).parent_path();
    dirs.push_back(model_dir / "Geometry");
    dirs.push_back(model_dir.empty() ? fs::path(".") : model_dir);
    return dirs;
}

struct MeshTable {
    std::map<std::string, int> index;  // file name -> index in meshes (-1: missing)
    std::vector<std::string> names;
    std::vector<TriangleMesh> meshes;
};

int find_mesh(const std::string &file, const std::vector<fs::path> &dirs, MeshTable &t,
              ViewerResult &result) {
    auto it = t.index.find(file);
    if (it != t.index.end()) return it->second;
    int found = -1;
    for (const auto &d : dirs) {
        fs::path p = d / file;
        std::error_code ec;
        if (!fs::is_regular_file(p, ec)) continue;
        if (p.extension() != ".vtp") break;  // .stl, .obj: not read; drawn as a shape
        t.meshes.push_back(read_vtp(p.string()));
        t.names.push_back(file);
        found = static_cast<int>(t.meshes.size()) - 1;
        break;
    }
    if (found < 0) result.missing_meshes.push_back(file);
    t.index[file] = found;
    return found;
}

void write_placement(const Placement &p, Json &j) {
    const SimTK::Transform X = to_transform(p);
    const SimTK::Quaternion q = X.R().convertRotationToQuaternion();
    j.key("pos").vec3(X.p());
    j.key("quat").open('[');  // three.js order: x, y, z, w
    j.item(q[1]).item(q[2]).item(q[3]).item(q[0]);
    j.close(']');
}

// The parts drawn for each body: its meshes and shapes, or a simple shape.
// The corners of a mesh's bounding box, placed and scaled in its body (for the camera).
void add_mesh_corners(const TriangleMesh &mesh, const GeometryItem &item,
                      std::vector<SimTK::Vec3> &corners) {
    if (mesh.points.empty()) return;
    SimTK::Vec3 lo(1e30), hi(-1e30);
    for (int i = 0; i < mesh.num_points(); ++i)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], double(mesh.points[3 * i + k]) * item.scale[k]);
            hi[k] = std::max(hi[k], double(mesh.points[3 * i + k]) * item.scale[k]);
        }
    const SimTK::Transform X = to_transform(item.placement);
    for (int c = 0; c < 8; ++c)
        corners.push_back(
            X * SimTK::Vec3(c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]));
}

// corners[b]: points of body b's meshes (bounding-box corners) and shapes, in its frame.
// X_default[b]: body b's pose in the model's default state, which places the simple shapes.
void write_bodies(const ViewerOptions &o, const ModelSpec &spec,
                  const std::vector<SimTK::Transform> &X_default, Json &j, MeshTable &meshes,
                  ViewerResult &result, std::vector<std::vector<SimTK::Vec3>> &corners) {
    corners.assign(spec.bodies.size(), {});
    std::vector<BodyGeometry> geometry = read_osim_geometry(o.model_file);
    const std::vector<fs::path> dirs = mesh_folders(o);
    j.key("bodies").open('[');
    for (std::size_t b = 0; b < spec.bodies.size(); ++b) {
        const BodySpec &body = spec.bodies[b];
        j.open('{').key("name").value(body.name).key("parts").open('[');
        int drawn = 0;
        for (const auto &g : geometry) {
            if (g.body != body.name) continue;
            for (const auto &item : g.items) {
                int mesh = -1;
                if (item.shape == GeometryShape::Mesh) {
                    mesh = find_mesh(item.mesh_file, dirs, meshes, result);
                    if (mesh < 0) continue;
                    add_mesh_corners(meshes.meshes[mesh], item, corners[b]);
                }
                static const char *kShapes[] = {"mesh", "sphere", "cylinder", "brick", "ellipsoid"};
                j.open('{').key("shape").value(kShapes[static_cast<int>(item.shape)]);
                if (mesh >= 0) j.key("mesh").value(mesh);
                j.key("size").vec3(SimTK::Vec3(item.size[0], item.size[1], item.size[2]));
                j.key("scale").vec3(SimTK::Vec3(item.scale[0], item.scale[1], item.scale[2]));
                j.key("color").vec3(SimTK::Vec3(item.color[0], item.color[1], item.color[2]));
                j.key("opacity").value(item.opacity);
                write_placement(item.placement, j);
                j.close('}');
                ++drawn;
            }
        }
        if (drawn == 0 && b > 0) {
            // A capsule from the body's origin to each child body's origin (where the default
            // pose puts it: a CustomJoint may translate it with its coordinates), else along
            // the mass centre.
            std::vector<SimTK::Vec3> ends;
            for (const auto &joint : spec.joints) {
                if (joint.parent_body != static_cast<int>(b)) continue;
                const SimTK::Vec3 e = (~X_default[b] * X_default[joint.child_body]).p();
                if (e.norm() > 1e-6) ends.push_back(e);
            }
            const SimTK::Vec3 com = to_vec3(body.mass_center);
            if (ends.empty() && com.norm() > 1e-6) ends.push_back(2 * com);
            for (const auto &e : ends) {
                corners[b].push_back(e);  // in the camera's view too
                j.open('{').key("shape").value("capsule").key("from").vec3(SimTK::Vec3(0));
                j.key("to").vec3(e).key("radius").value(kShapeRadius).close('}');
                ++drawn;
            }
            if (drawn == 0 && body.mass > 0) {
                j.open('{').key("shape").value("sphere").key("size");
                j.vec3(SimTK::Vec3(1.5 * kShapeRadius, 0, 0)).close('}');
                ++drawn;
            }
            if (drawn > 0) result.shape_bodies.push_back(body.name);
        }
        j.close(']').close('}');
    }
    j.close(']');
}

void write_static_features(const ModelSpec &spec, Json &j) {
    j.key("joints").open('[');
    for (const auto &joint : spec.joints) {
        j.open('{').key("name").value(joint.name).key("body").value(joint.child_body);
        j.key("pos").vec3(to_vec3(joint.child_frame.translation)).close('}');
    }
    j.close(']');
    j.key("markers").open('[');
    for (const auto &m : spec.markers) {
        j.open('{').key("name").value(m.name).key("body").value(m.body);
        j.key("pos").vec3(to_vec3(m.location)).close('}');
    }
    j.close(']');
    static const char *kWrapTypes[] = {"cylinder", "ellipsoid", "sphere", "torus"};
    j.key("wraps").open('[');
    for (const auto &w : spec.wrap_objects) {
        j.open('{').key("name").value(w.name).key("body").value(w.body);
        j.key("type").value(kWrapTypes[static_cast<int>(w.type)]);
        j.key("radius").value(w.radius).key("length").value(w.length);
        j.key("dimensions").vec3(to_vec3(w.dimensions));
        write_placement(w.placement, j);
        j.close('}');
    }
    j.close(']');
}

void write_meshes(const MeshTable &t, Json &j) {
    j.key("meshes").open('[');
    for (std::size_t m = 0; m < t.meshes.size(); ++m) {
        j.open('{').key("name").value(t.names[m]).key("points").open('[');
        for (float p : t.meshes[m].points) j.item(p);
        j.close(']').key("triangles").open('[');
        for (auto i : t.meshes[m].triangles) j.item(static_cast<double>(i));
        j.close(']').close('}');
    }
    j.close(']');
}

std::string substitute(std::string page, const std::string &marker, const std::string &text) {
    auto at = page.find(marker);
    if (at == std::string::npos) throw Error("internal: viewer page lacks " + marker);
    return page.replace(at, marker.size(), text);
}

// Script text that can sit inside <script>...</script>.
std::string script_safe(std::string js) {
    for (std::size_t at = 0; (at = js.find("</script", at)) != std::string::npos; at += 2)
        js.replace(at, 2, "<\\/");
    return js;
}

}  // namespace

std::string find_three_js(const std::string &explicit_path) {
    std::vector<std::string> tried;
    if (!explicit_path.empty()) {
        if (fs::is_regular_file(explicit_path)) return explicit_path;
        throw Error("--three " + explicit_path + ": no such file");
    }
    if (const char *env = std::getenv("SINEW_THREE_JS"); env && *env) {
        if (fs::is_regular_file(env)) return env;
        throw Error(std::string("SINEW_THREE_JS=") + env + ": no such file");
    }
    if (fs::is_regular_file(kDebianThreeJs)) return kDebianThreeJs;
    throw Error(std::string("three.js not found at ") + kDebianThreeJs +
                ": install Debian's libjs-three (apt-get install libjs-three), or give "
                "--three PATH or SINEW_THREE_JS");
}

ViewerArrow parse_viewer_arrow(const std::string &text) {
    ViewerArrow a;
    const auto at = text.find('@'), eq = text.find('=');
    if (at == std::string::npos || eq == std::string::npos || eq < at)
        throw Error("--arrow '" + text + "': expected BODY@x,y,z=COLX,COLY,COLZ");
    a.body = text.substr(0, at);
    if (a.body.empty()) throw Error("--arrow '" + text + "': no body before '@'");
    std::stringstream point(text.substr(at + 1, eq - at - 1)), cols(text.substr(eq + 1));
    std::string item;
    int k = 0;
    while (std::getline(point, item, ',')) {
        double v = 0;
        if (k >= 3 || !iotext::parse_double(item, v) || !std::isfinite(v))
            throw Error("--arrow '" + text + "': the point needs three numbers x,y,z");
        a.point[k++] = v;
    }
    if (k != 3) throw Error("--arrow '" + text + "': the point needs three numbers x,y,z");
    k = 0;
    while (std::getline(cols, item, ',')) {
        if (k >= 3) throw Error("--arrow '" + text + "': at most three force columns");
        a.columns[k++] = item;
    }
    a.name = a.body + " force";
    return a;
}

namespace {

// r111's OrbitControls, when the package ships it beside the library ("" if not).
std::string read_orbit_controls(const std::string &three_path) {
    for (const char *rel :
         {"examples/js/controls/OrbitControls.js", "../examples/js/controls/OrbitControls.js"}) {
        fs::path p = fs::path(three_path).parent_path() / rel;
        if (fs::is_regular_file(p)) return read_file(p.string(), "OrbitControls.js");
    }
    return "";
}

// An --arrow with its body and force columns found (-1: no column, a zero component).
struct ResolvedArrow {
    int body;
    std::array<int, 3> column;
};

std::vector<ResolvedArrow> resolve_arrows(const ViewerOptions &o, const ModelSpec &spec,
                                          const Columns &columns) {
    std::vector<ResolvedArrow> arrows;
    for (const auto &a : o.arrows) {
        ResolvedArrow r{spec.find_body(a.body), {-1, -1, -1}};
        if (r.body < 0) throw Error("--arrow: no body '" + a.body + "' in " + o.model_file);
        for (int k = 0; k < 3; ++k) {
            if (a.columns[k].empty() || a.columns[k] == "0") continue;
            r.column[k] = columns.find(a.columns[k]);
            if (r.column[k] < 0)
                throw Error("--arrow: no column '" + a.columns[k] + "' in " + o.results_file +
                            (o.extra_files.empty() ? "" : " or the extra files"));
        }
        arrows.push_back(r);
    }
    return arrows;
}

// Every body's pose in ground at state s.
void body_poses(const Plant &plant, SimTK::State &s, std::vector<SimTK::Transform> &X_GB) {
    plant.system().realize(s, SimTK::Stage::Position);
    for (std::size_t b = 0; b < X_GB.size(); ++b) {
        const auto mobod = plant.body_mobod(static_cast<int>(b));
        X_GB[b] = mobod.isValid() ? plant.matter().getMobilizedBody(mobod).getBodyTransform(s)
                                  : SimTK::Transform();
    }
}

void write_muscles_and_arrows(const ViewerOptions &o, const Plant &plant, const RowStates &states,
                              const std::vector<ResolvedArrow> &arrows, Json &j) {
    j.key("muscles").open('[');
    for (int m = 0; m < plant.num_muscles(); ++m) {
        j.open('{').key("name").value(plant.muscles()[m].model->name());
        j.key("has_activation").raw(states.has_activation[m] ? "true" : "false").close('}');
    }
    j.close(']');
    j.key("arrows").open('[');
    for (std::size_t a = 0; a < arrows.size(); ++a) {
        j.open('{').key("name").value(o.arrows[a].name).key("body").value(arrows[a].body);
        j.key("point").vec3(to_vec3(o.arrows[a].point)).close('}');
    }
    j.close(']');
}

// What one frame draws besides the poses: its muscles' polylines.
void write_frame_paths(const ViewerOptions &o, const Plant &plant, const Storage &results,
                       std::size_t r, const std::vector<double> &x,
                       const std::vector<SimTK::Transform> &X_GB,
                       std::vector<path::PathResult> &paths, Bounds &bounds, Json &j) {
    std::vector<SimTK::Vec3> line;
    for (int m = 0; m < plant.num_muscles(); ++m) {
        const auto &entry = plant.muscles()[m];
        try {
            entry.path.compute(X_GB.data(), x.data(), paths[m]);
        } catch (const std::exception &e) {
            throw Error(o.results_file + ": t = " + std::to_string(results.time(int(r))) +
                        ": the path of " + entry.model->name() +
                        " cannot be computed: " + e.what());
        }
        path_polyline(plant.spec(), entry.path, paths[m], X_GB, line);
        j.open('[');
        for (const auto &p : line) {
            bounds.add(p);
            for (int k = 0; k < 3; ++k) j.item(p[k]);
        }
        j.close(']');
    }
}

// The frames: poses (position, quaternion x y z w) of every body, path polylines, activations,
// arrow origins and forces. Leaves X_GB at the last frame's poses.
void write_frames(const ViewerOptions &o, const Plant &plant, const Storage &results,
                  const RowStates &states, const Columns &columns,
                  const std::vector<ResolvedArrow> &arrows, SimTK::State &s,
                  std::vector<SimTK::Transform> &X_GB, Bounds &bounds, Json &j) {
    std::vector<path::PathResult> paths;
    for (const auto &m : plant.muscles()) paths.push_back(m.path.make_result());
    j.key("frames").open('[');
    for (std::size_t r = 0; r < states.x.size(); ++r) {
        const std::vector<double> &x = states.x[r];
        s.setTime(results.time(static_cast<int>(r)));
        plant.x_to_state(x.data(), s);
        body_poses(plant, s, X_GB);
        j.open('{').key("poses").open('[');
        for (std::size_t b = 0; b < X_GB.size(); ++b) {
            bounds.add(X_GB[b].p());
            const SimTK::Quaternion q = X_GB[b].R().convertRotationToQuaternion();
            for (int k = 0; k < 3; ++k) j.item(X_GB[b].p()[k]);
            j.item(q[1]).item(q[2]).item(q[3]).item(q[0]);
        }
        j.close(']').key("paths").open('[');
        write_frame_paths(o, plant, results, r, x, X_GB, paths, bounds, j);
        j.close(']').key("activations").open('[');
        for (int m = 0; m < plant.num_muscles(); ++m)
            j.item(states.has_activation[m] ? x[plant.muscles()[m].first_state] : -1.0);
        j.close(']').key("arrows").open('[');
        for (std::size_t a = 0; a < arrows.size(); ++a) {
            const SimTK::Vec3 at = X_GB[arrows[a].body] * to_vec3(o.arrows[a].point);
            j.open('[');
            for (int k = 0; k < 3; ++k) j.item(at[k]);
            for (int k = 0; k < 3; ++k)
                j.item(arrows[a].column[k] < 0 ? 0.0 : columns.values[arrows[a].column[k]][r]);
            j.close(']');
        }
        j.close(']').close('}');
    }
    j.close(']');
}

// Muscles are coloured by activation over [0, the largest activation in the file].
double activation_scale(const Plant &plant, const RowStates &states) {
    double activation_max = 0;
    for (const auto &x : states.x)
        for (int m = 0; m < plant.num_muscles(); ++m)
            if (states.has_activation[m])
                activation_max = std::max(activation_max, x[plant.muscles()[m].first_state]);
    return activation_max > 1e-6 ? std::min(activation_max, 1.0) : 1.0;
}

void write_columns(const Columns &columns, Json &j) {
    j.key("columns").open('{').key("labels").open('[');
    for (const auto &l : columns.labels) j.item(l);
    j.close(']').key("values").open('[');
    for (const auto &v : columns.values) {
        j.open('[');
        for (double d : v) j.item(d);
        j.close(']');
    }
    j.close(']').close('}');
}

void write_page(const std::string &output, const std::string &three, const std::string &orbit,
                const Json &j) {
    std::string page = viewer_page_template();
    page = substitute(page, "/*SINEW_THREE_JS*/", script_safe(three));
    page = substitute(page, "/*SINEW_ORBIT_CONTROLS*/", script_safe(orbit));
    page = substitute(page, "/*SINEW_DATA*/", j.text());
    fs::path out(output);
    if (out.has_parent_path())
        create_results_folder(out.parent_path().string(), "viewer page's folder");
    std::ofstream f(output, std::ios::binary);
    if (!f) throw Error(output + ": cannot write the viewer");
    f << page;
    if (!f) throw Error(output + ": write failed");
}

std::string viewer_warning(const ViewerOptions &o, const ViewerResult &result) {
    std::string warning;
    if (!result.missing_meshes.empty()) {
        warning = "meshes not found (looked in";
        for (const auto &d : mesh_folders(o)) warning += " " + d.string();
        warning += "):";
        for (const auto &m : result.missing_meshes) warning += " " + m;
    }
    if (!result.shape_bodies.empty()) {
        if (!warning.empty()) warning += "; ";
        warning += "drawn as simple shapes:";
        for (const auto &b : result.shape_bodies) warning += " " + b;
    }
    return warning;
}

}  // namespace

ViewerResult write_viewer(const ViewerOptions &o) {
    ViewerResult result;
    const std::string three_path = find_three_js(o.three_js);
    std::string three = read_file(three_path, "three.js");
    const std::string orbit = read_orbit_controls(three_path);

    auto plant = Plant::build(read_model_file(o.model_file, o.load.strict), o.load);
    const ModelSpec &spec = plant->spec();
    Storage results = read_storage(o.results_file);
    if (results.num_rows() == 0) throw Error(o.results_file + ": no rows");
    if (!times_nondecreasing(results)) throw Error(o.results_file + ": times decrease");
    const Columns columns = gather_columns(results, o.extra_files);
    const RowStates states = row_states(*plant, results);
    const std::vector<ResolvedArrow> arrows = resolve_arrows(o, spec, columns);

    Json j;
    j.open('{');
    std::string title =
        o.title.empty() ? spec.name + ": " + fs::path(o.results_file).filename().string() : o.title;
    j.key("title").value(title).key("model").value(spec.name);
    j.key("times").open('[');
    for (const auto &row : results.rows) j.item(row[0]);
    j.close(']');
    SimTK::State s = plant->default_state();
    std::vector<SimTK::Transform> X_GB(spec.bodies.size());
    body_poses(*plant, s, X_GB);
    MeshTable meshes;
    std::vector<std::vector<SimTK::Vec3>> mesh_corners;
    write_bodies(o, spec, X_GB, j, meshes, result, mesh_corners);
    write_meshes(meshes, j);
    write_static_features(spec, j);
    write_muscles_and_arrows(o, *plant, states, arrows, j);
    Bounds bounds;
    write_frames(o, *plant, results, states, columns, arrows, s, X_GB, bounds, j);
    j.key("activation_max").value(activation_scale(*plant, states));
    for (const auto &m : spec.markers) bounds.add(X_GB[m.body] * to_vec3(m.location));
    for (std::size_t b = 0; b < spec.bodies.size(); ++b)
        for (const auto &c : mesh_corners[b]) bounds.add(X_GB[b] * c);
    write_camera(spec, bounds, j);
    write_columns(columns, j);
    j.close('}');
    write_page(o.output, three, orbit, j);

    result.path = o.output;
    result.frames = results.num_rows();
    result.meshes_loaded = static_cast<int>(meshes.meshes.size());
    result.warning = viewer_warning(o, result);
    return result;
}

}  // namespace sinew
