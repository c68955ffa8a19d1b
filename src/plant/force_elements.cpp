#include "plant/force_elements.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "io/io_text.h"
#include "model/error.h"
#include "plant/spec_geometry.h"

namespace sinew {

using SimTK::Real;
using SimTK::Transform;
using SimTK::Vec3;

namespace {

std::string who(const ForceSpec &fs) {
    return where_text(fs.where) + fs.type + " '" + fs.name + "'";
}

std::string fmt(double v) {
    std::ostringstream o;
    o.precision(10);
    o << v;
    return o.str();
}

// Property readers over ForceSpec::properties (text), with OpenSim's class defaults.
const std::string *find_property(const ForceSpec &fs, const std::string &key) {
    auto it = fs.properties.find(key);
    return it == fs.properties.end() ? nullptr : &it->second;
}

double number(const ForceSpec &fs, const std::string &key, double fallback) {
    const std::string *t = find_property(fs, key);
    if (!t || t->empty()) return fallback;
    double v = 0;
    if (!iotext::parse_double(*t, v) || std::isnan(v))
        throw Error(who(fs) + ": " + key + " must be a number, got '" + *t + "'");
    return v;
}

double finite_number(const ForceSpec &fs, const std::string &key, double fallback) {
    const double v = number(fs, key, fallback);
    if (!std::isfinite(v)) throw Error(who(fs) + ": " + key + " must be finite, got " + fmt(v));
    return v;
}

Vec3 vec3(const ForceSpec &fs, const std::string &key, const Vec3 &fallback) {
    const std::string *t = find_property(fs, key);
    if (!t || t->empty()) return fallback;
    std::istringstream in(*t);
    Vec3 v;
    std::string extra;
    for (int i = 0; i < 3; ++i) {
        std::string w;
        if (!(in >> w) || !iotext::parse_double(w, v[i]) || !std::isfinite(v[i]))
            throw Error(who(fs) + ": " + key + " must be three finite numbers, got '" + *t + "'");
    }
    if (in >> extra) throw Error(who(fs) + ": " + key + " must be three numbers, got '" + *t + "'");
    return v;
}

bool boolean(const ForceSpec &fs, const std::string &key, bool fallback) {
    const std::string *t = find_property(fs, key);
    if (!t || t->empty()) return fallback;
    if (*t == "true" || *t == "1") return true;
    if (*t == "false" || *t == "0") return false;
    throw Error(who(fs) + ": " + key + " must be true or false, got '" + *t + "'");
}

std::string text(const ForceSpec &fs, const std::string &key) {
    const std::string *t = find_property(fs, key);
    return t ? *t : std::string();
}

int coordinate_of(const ForceSpec &fs, const ForceBuildContext &ctx) {
    std::string name = text(fs, "coordinate");
    if (name.empty()) name = text(fs, "socket_coordinate");
    const auto slash = name.find_last_of('/');
    if (slash != std::string::npos) name = name.substr(slash + 1);
    const int c = ctx.spec.find_coordinate(name);
    if (c < 0)
        throw Error(who(fs) + ": coordinate '" + name + "' is not a coordinate of the model");
    return c;
}

const ForceAttachmentSpec *find_attachment(const ForceSpec &fs, const char *socket) {
    for (const auto &a : fs.attachments)
        if (a.socket == socket) return &a;
    return nullptr;
}

const ForceAttachmentSpec &attachment(const ForceSpec &fs, const char *socket) {
    const ForceAttachmentSpec *a = find_attachment(fs, socket);
    if (!a || a->body < 0) throw Error(who(fs) + ": " + socket + " names no body");
    return *a;
}

const SimTK::MobilizedBody &mobod(const ForceBuildContext &ctx, int body) {
    return ctx.matter.getMobilizedBody(ctx.body_mobod[body]);
}

void read_controls(const ForceSpec &fs, double &lo, double &hi) {
    lo = number(fs, "min_control", -SimTK::Infinity);
    hi = number(fs, "max_control", SimTK::Infinity);
    if (lo > hi)
        throw Error(who(fs) + ": min_control " + fmt(lo) + " exceeds max_control " + fmt(hi));
}

// ---- actuators ------------------------------------------------------------------------------

// Generalized force optimal_force * control on one coordinate.
class CoordinateActuatorModel : public Actuator {
  public:
    CoordinateActuatorModel(const ForceSpec &fs, const ForceBuildContext &ctx) {
        name_ = fs.name;
        type_ = fs.type;
        optimal_force_ = finite_number(fs, "optimal_force", 1.0);
        read_controls(fs, min_control_, max_control_);
        u_ = ctx.coordinate_u[coordinate_of(fs, ctx)];
    }
    void apply(const Transform *, double control, SimTK::Vector_<SimTK::SpatialVec> &,
               SimTK::Vector &mobility_forces) const override {
        mobility_forces[u_] += optimal_force_ * control;
    }

  private:
    int u_ = -1;
};

// A force along a fixed direction (in the body or in ground) at a point (fixed in the body,
// or fixed in ground and re-expressed in the body at every evaluation).
class PointActuatorModel : public Actuator {
  public:
    PointActuatorModel(const ForceSpec &fs, const ForceBuildContext &ctx) {
        name_ = fs.name;
        type_ = fs.type;
        optimal_force_ = finite_number(fs, "optimal_force", 1.0);
        read_controls(fs, min_control_, max_control_);
        const ForceAttachmentSpec &a = attachment(fs, "body");
        body_ = a.body;
        mobod_ = ctx.body_mobod[a.body];
        const Transform X_BF = to_transform(a.placement);
        point_ = vec3(fs, "point", Vec3(0));
        direction_ = vec3(fs, "direction", Vec3(0));
        if (direction_.norm() == 0) throw Error(who(fs) + ": direction must be nonzero");
        direction_ = direction_ / direction_.norm();
        point_global_ = boolean(fs, "point_is_global", false);
        force_global_ = boolean(fs, "force_is_global", false);
        // A 4.0 body frame with an offset: point and direction are given in that frame.
        if (!point_global_) point_ = X_BF * point_;
        if (!force_global_) direction_ = X_BF.R() * direction_;
    }
    void apply(const Transform *X_GB, double control,
               SimTK::Vector_<SimTK::SpatialVec> &body_forces, SimTK::Vector &) const override {
        const Transform &X = X_GB[body_];
        Vec3 force = optimal_force_ * control * direction_;
        if (!force_global_) force = X.R() * force;
        const Vec3 station = point_global_ ? ~X * point_ : point_;
        // As MobilizedBody::applyForceToBodyPoint: the force at the station, moved to B's origin.
        body_forces[mobod_] += SimTK::SpatialVec((X.R() * station) % force, force);
    }

  private:
    int body_ = 0;  // ModelSpec body
    SimTK::MobilizedBodyIndex mobod_;
    Vec3 point_, direction_;
    bool point_global_ = false, force_global_ = false;
};

// A torque about a fixed axis (in ground, or in body A) on body A, and its opposite on B.
class TorqueActuatorModel : public Actuator {
  public:
    TorqueActuatorModel(const ForceSpec &fs, const ForceBuildContext &ctx) {
        name_ = fs.name;
        type_ = fs.type;
        optimal_force_ = finite_number(fs, "optimal_force", 1.0);
        read_controls(fs, min_control_, max_control_);
        const ForceAttachmentSpec &a = attachment(fs, "bodyA");
        body_a_ = a.body;
        mobod_a_ = ctx.body_mobod[a.body];
        if (const ForceAttachmentSpec *b = find_attachment(fs, "bodyB")) {
            if (b->body < 0) throw Error(who(fs) + ": bodyB names no body");
            mobod_b_ = ctx.body_mobod[b->body];
        }
        axis_ = vec3(fs, "axis", Vec3(0, 0, 1));
        if (axis_.norm() == 0) throw Error(who(fs) + ": axis must be nonzero");
        axis_ = axis_ / axis_.norm();
        global_ = boolean(fs, "torque_is_global", true);
        if (!global_) axis_ = to_transform(a.placement).R() * axis_;
    }
    void apply(const Transform *X_GB, double control,
               SimTK::Vector_<SimTK::SpatialVec> &body_forces, SimTK::Vector &) const override {
        Vec3 torque = optimal_force_ * control * axis_;
        if (!global_) torque = X_GB[body_a_].R() * torque;
        body_forces[mobod_a_][0] += torque;
        if (mobod_b_.isValid()) body_forces[mobod_b_][0] -= torque;
    }

  private:
    int body_a_ = 0;  // ModelSpec body
    SimTK::MobilizedBodyIndex mobod_a_, mobod_b_;
    Vec3 axis_;
    bool global_ = true;
};

// ---- passive generalized forces -------------------------------------------------------------

// One coordinate's passive generalized force: a linear spring-damper
// (SpringGeneralizedForce), a limit (CoordinateLimitForce) or an expression in q and qdot
// (ExpressionBasedCoordinateForce). qdot is the coordinate's speed (its Simbody u).
class CoordinateForceImpl : public SimTK::Force::Custom::Implementation {
  public:
    enum class Kind { Spring, Limit, Expression };
    CoordinateForceImpl(Kind kind, int q, int u) : kind_(kind), q_(q), u_(u) {}

    double generalized_force(const SimTK::State &s) const {
        const double q = s.getQ()[q_], qdot = s.getU()[u_];
        switch (kind_) {
            case Kind::Spring:
                return -stiffness * (q - rest) - viscosity * qdot;
            case Kind::Limit:
                return limit.force(q, qdot);
            case Kind::Expression: {
                const double values[2] = {q, qdot};
                return expression->evaluate(values);
            }
        }
        return 0;
    }
    void calcForce(const SimTK::State &s, SimTK::Vector_<SimTK::SpatialVec> &,
                   SimTK::Vector_<Vec3> &, SimTK::Vector &mobility_forces) const override {
        mobility_forces[u_] += generalized_force(s);
    }
    Real calcPotentialEnergy(const SimTK::State &s) const override {
        const double q = s.getQ()[q_];
        switch (kind_) {
            case Kind::Spring:
                return 0.5 * stiffness * (q - rest) * (q - rest);
            case Kind::Limit:
                return limit.potential_energy(q);
            case Kind::Expression:
                return 0;  // not known for an arbitrary expression
        }
        return 0;
    }
    bool dependsOnlyOnPositions() const override { return false; }

    double stiffness = 0, rest = 0, viscosity = 0;
    CoordinateLimit limit;
    std::shared_ptr<const Expression> expression;

  private:
    Kind kind_;
    int q_, u_;
};

void add_coordinate_force(const ForceSpec &fs, const ForceBuildContext &ctx) {
    const int c = coordinate_of(fs, ctx);
    const int q = ctx.coordinate_q[c], u = ctx.coordinate_u[c];
    CoordinateForceImpl *impl = nullptr;
    if (fs.type == "SpringGeneralizedForce") {
        impl = new CoordinateForceImpl(CoordinateForceImpl::Kind::Spring, q, u);
        impl->stiffness = finite_number(fs, "stiffness", 0.0);
        impl->rest = finite_number(fs, "rest_length", 0.0);
        impl->viscosity = finite_number(fs, "viscosity", 0.0);
    } else if (fs.type == "CoordinateLimitForce") {
        // Limits, transition, stiffness and damping of a rotational coordinate are in degrees
        // (stiffness per degree): convert to rad.
        const bool rotational = ctx.spec.coordinates[c].motion == MotionType::Rotational;
        const double w = rotational ? SimTK::Pi / 180.0 : 1.0;
        CoordinateLimit lim;
        lim.upper_limit = w * finite_number(fs, "upper_limit", 0.0);
        lim.lower_limit = w * finite_number(fs, "lower_limit", 0.0);
        lim.upper_stiffness = finite_number(fs, "upper_stiffness", 1.0) / w;
        lim.lower_stiffness = finite_number(fs, "lower_stiffness", 1.0) / w;
        lim.damping = finite_number(fs, "damping", 0.001) / w;
        lim.transition = w * finite_number(fs, "transition", 0.1);
        if (!(lim.transition > 0))
            throw Error(who(fs) + ": transition must be > 0, got " + fmt(lim.transition / w));
        if (lim.upper_stiffness < 0 || lim.lower_stiffness < 0 || lim.damping < 0)
            throw Error(who(fs) + ": stiffness and damping must be >= 0");
        impl = new CoordinateForceImpl(CoordinateForceImpl::Kind::Limit, q, u);
        impl->limit = lim;
    } else {  // ExpressionBasedCoordinateForce
        impl = new CoordinateForceImpl(CoordinateForceImpl::Kind::Expression, q, u);
        std::string e = text(fs, "expression");
        if (e.empty()) e = "0.0";
        try {
            impl->expression =
                std::make_shared<Expression>(e, std::vector<std::string>{"q", "qdot"});
        } catch (const Error &err) {
            delete impl;
            throw Error(who(fs) + ": expression: " + err.what());
        }
    }
    SimTK::Force::Custom(ctx.forces, impl);
}

void add_point_to_point_spring(const ForceSpec &fs, const ForceBuildContext &ctx) {
    const ForceAttachmentSpec &a1 = attachment(fs, "body1");
    const ForceAttachmentSpec &a2 = attachment(fs, "body2");
    if (a1.body == a2.body) throw Error(who(fs) + ": body1 and body2 are the same body");
    const Vec3 p1 = to_transform(a1.placement) * vec3(fs, "point1", Vec3(0));
    const Vec3 p2 = to_transform(a2.placement) * vec3(fs, "point2", Vec3(0));
    const double k = finite_number(fs, "stiffness", 1.0);
    const double rest = finite_number(fs, "rest_length", 0.0);
    if (rest < 0) throw Error(who(fs) + ": rest_length must be >= 0, got " + fmt(rest));
    SimTK::Force::TwoPointLinearSpring(ctx.forces, mobod(ctx, a1.body), p1, mobod(ctx, a2.body), p2,
                                       k, rest);
}

void add_bushing(const ForceSpec &fs, const ForceBuildContext &ctx) {
    const ForceAttachmentSpec &f1 = attachment(fs, "frame1");
    const ForceAttachmentSpec &f2 = attachment(fs, "frame2");
    if (f1.body == f2.body) throw Error(who(fs) + ": frame1 and frame2 are on the same body");
    const Vec3 kr = vec3(fs, "rotational_stiffness", Vec3(0));
    const Vec3 kt = vec3(fs, "translational_stiffness", Vec3(0));
    const Vec3 dr = vec3(fs, "rotational_damping", Vec3(0));
    const Vec3 dt = vec3(fs, "translational_damping", Vec3(0));
    for (int i = 0; i < 3; ++i)
        if (kr[i] < 0 || kt[i] < 0 || dr[i] < 0 || dt[i] < 0)
            throw Error(who(fs) + ": stiffness and damping must be >= 0");
    // Simbody's LinearBushing is OpenSim's BushingForce: the frame-to-frame deflection as
    // x-y-z body-fixed angles and a translation, each with linear stiffness and damping.
    SimTK::Force::LinearBushing(ctx.forces, mobod(ctx, f1.body), to_transform(f1.placement),
                                mobod(ctx, f2.body), to_transform(f2.placement),
                                SimTK::Vec6(kr[0], kr[1], kr[2], kt[0], kt[1], kt[2]),
                                SimTK::Vec6(dr[0], dr[1], dr[2], dt[0], dt[1], dt[2]));
}

// A triangle mesh from its file; Simbody's reader and mesh checks throw, named here.
SimTK::ContactGeometry::TriangleMesh load_mesh(const ForceSpec &fs, const ContactGeometrySpec &g) {
    if (g.mesh_file.empty())
        throw Error(who(fs) + ": ContactMesh '" + g.name + "' has no filename");
    try {
        SimTK::PolygonalMesh mesh;
        mesh.loadFile(g.mesh_file);
        if (mesh.getNumFaces() == 0) throw Error("no faces");
        return SimTK::ContactGeometry::TriangleMesh(mesh);
    } catch (const std::exception &e) {
        throw Error(who(fs) + ": ContactMesh '" + g.name + "': cannot use mesh file '" +
                    g.mesh_file + "': " + e.what());
    }
}

// HuntCrossleyForce (points of contact: spheres on spheres and half spaces) and
// ElasticFoundationForce (triangle meshes on half spaces, spheres and meshes), each over the
// geometry its contact parameters name, on Simbody's GeneralContactSubsystem.
void add_contact_force(const ForceSpec &fs, const ForceBuildContext &ctx) {
    const bool foundation = fs.type == "ElasticFoundationForce";
    if (fs.contact_parameters.empty())
        throw Error(who(fs) + ": no contact_parameters (no geometry to act on)");
    if (!ctx.system.hasContactSubsystem()) {
        SimTK::GeneralContactSubsystem adopt(ctx.system);  // the system owns it from here
    }
    SimTK::GeneralContactSubsystem &contacts = ctx.system.updContactSubsystem();
    const SimTK::ContactSetIndex set = contacts.createContactSet();
    const double vt = finite_number(fs, "transition_velocity", 0.01);
    if (!(vt > 0)) throw Error(who(fs) + ": transition_velocity must be > 0, got " + fmt(vt));
    int meshes = 0;
    std::unique_ptr<SimTK::HuntCrossleyForce> hunt;
    std::unique_ptr<SimTK::ElasticFoundationForce> elastic;
    if (foundation) {
        elastic = std::make_unique<SimTK::ElasticFoundationForce>(ctx.forces, contacts, set);
        elastic->setTransitionVelocity(vt);
    } else {
        hunt = std::make_unique<SimTK::HuntCrossleyForce>(ctx.forces, contacts, set);
        hunt->setTransitionVelocity(vt);
    }
    for (const ContactParametersSpec &p : fs.contact_parameters) {
        for (double v : {p.stiffness, p.dissipation, p.static_friction, p.dynamic_friction,
                         p.viscous_friction})
            if (!(v >= 0) || !std::isfinite(v))
                throw Error(who(fs) + ": contact parameters must be finite and >= 0, got " +
                            fmt(v));
        if (p.dynamic_friction > p.static_friction)
            throw Error(who(fs) + ": dynamic_friction " + fmt(p.dynamic_friction) +
                        " exceeds static_friction " + fmt(p.static_friction));
        for (const std::string &name : p.geometry) {
            const ContactGeometrySpec *g = nullptr;
            for (const auto &c : ctx.spec.contact_geometry)
                if (c.name == name) g = &c;
            if (!g)
                throw Error(who(fs) + ": geometry '" + name +
                            "' is not in the model's ContactGeometrySet");
            const Transform X_BG = to_transform(g->placement);
            if (g->type == ContactGeometryType::Sphere) {
                contacts.addBody(set, mobod(ctx, g->body),
                                 SimTK::ContactGeometry::Sphere(g->radius), X_BG);
            } else if (g->type == ContactGeometryType::HalfSpace) {
                // Both OpenSim and Simbody put the inside of a half space at x > 0 locally.
                contacts.addBody(set, mobod(ctx, g->body), SimTK::ContactGeometry::HalfSpace(),
                                 X_BG);
            } else if (g->type == ContactGeometryType::Mesh && foundation) {
                contacts.addBody(set, mobod(ctx, g->body), load_mesh(fs, *g), X_BG);
            } else {
                throw Error(who(fs) + ": geometry '" + name + "' is a " + g->type_name +
                            ", which is not supported here (" +
                            (foundation ? "ContactMesh, ContactSphere and ContactHalfSpace are"
                                        : "ContactSphere and ContactHalfSpace are; meshes take "
                                          "an ElasticFoundationForce") +
                            ")");
            }
            const SimTK::ContactSurfaceIndex surface(contacts.getNumBodies(set) - 1);
            // An elastic foundation lies on the meshes; the other surfaces take no parameters.
            if (elastic) {
                if (g->type == ContactGeometryType::Mesh) {
                    elastic->setBodyParameters(surface, p.stiffness, p.dissipation,
                                               p.static_friction, p.dynamic_friction,
                                               p.viscous_friction);
                    ++meshes;
                }
            } else {
                hunt->setBodyParameters(surface, p.stiffness, p.dissipation, p.static_friction,
                                        p.dynamic_friction, p.viscous_friction);
            }
        }
    }
    if (foundation && meshes == 0)
        throw Error(who(fs) + ": names no ContactMesh (an elastic foundation lies on a mesh)");
}

}  // namespace

// ---- CoordinateLimit ------------------------------------------------------------------------

namespace {
// Simbody's smooth step: 0 at x <= 0, 1 at x >= 1, 10x^3 - 15x^4 + 6x^5 between.
double quintic_step(double x) {
    if (x <= 0) return 0;
    if (x >= 1) return 1;
    return x * x * x * (10 + x * (-15 + 6 * x));
}
}  // namespace

double CoordinateLimit::force(double q, double qdot) const {
    // Fraction of the full stiffness beyond each limit (also the onset of damping there).
    const double up = quintic_step((q - upper_limit) / transition);
    const double lo = quintic_step((lower_limit - q) / transition);
    return -upper_stiffness * up * (q - upper_limit) + lower_stiffness * lo * (lower_limit - q) -
           damping * (up + lo) * qdot;
}

double CoordinateLimit::potential_energy(double q) const {
    double K = 0, d = 0;
    if (q > upper_limit) {
        K = upper_stiffness;
        d = q - upper_limit;
    } else if (q < lower_limit) {
        K = lower_stiffness;
        d = lower_limit - q;
    } else {
        return 0;
    }
    // Integral of K S(u / t) u du from 0 to d, S the quintic step: with x = d / t,
    // K t^2 (2 x^5 - 2.5 x^6 + 6/7 x^7) inside the transition, and K (d^2 / 2 - t^2 / 7) past it.
    const double t = transition;
    if (d >= t) return K * (0.5 * d * d - t * t / 7.0);
    const double x = d / t;
    return K * d * d * x * x * x * (2.0 - 2.5 * x + (6.0 / 7.0) * x * x);
}

// ---- Expression -----------------------------------------------------------------------------

namespace {

struct FunctionName {
    const char *name;
    Expression::Op op;
    int arity;
};
const FunctionName kFunctions[] = {
    {"sin", Expression::Op::Sin, 1},     {"cos", Expression::Op::Cos, 1},
    {"tan", Expression::Op::Tan, 1},     {"asin", Expression::Op::Asin, 1},
    {"acos", Expression::Op::Acos, 1},   {"atan", Expression::Op::Atan, 1},
    {"atan2", Expression::Op::Atan2, 2}, {"sinh", Expression::Op::Sinh, 1},
    {"cosh", Expression::Op::Cosh, 1},   {"tanh", Expression::Op::Tanh, 1},
    {"exp", Expression::Op::Exp, 1},     {"log", Expression::Op::Log, 1},
    {"sqrt", Expression::Op::Sqrt, 1},   {"abs", Expression::Op::Abs, 1},
    {"min", Expression::Op::Min, 2},     {"max", Expression::Op::Max, 2},
    {"pow", Expression::Op::Pow, 2},     {"square", Expression::Op::Square, 1},
    {"cube", Expression::Op::Cube, 1},   {"recip", Expression::Op::Recip, 1},
    {"step", Expression::Op::Step, 1},   {"floor", Expression::Op::Floor, 1},
    {"ceil", Expression::Op::Ceil, 1},   {"sec", Expression::Op::Sec, 1},
    {"csc", Expression::Op::Csc, 1},     {"cot", Expression::Op::Cot, 1}};

// Recursive-descent parser:
//   sum     := product (('+' | '-') product)*
//   product := unary (('*' | '/') unary)*
//   unary   := ('-' | '+') unary | power
//   power   := primary ('^' unary)?          (right associative; -q^2 is -(q^2))
//   primary := number | name | name '(' sum (',' sum)* ')' | '(' sum ')'
class Parser {
  public:
    Parser(const std::string &text, const std::vector<std::string> &variables,
           std::vector<Expression::Node> &nodes)
        : text_(text), variables_(variables), nodes_(nodes) {}

    int parse() {
        const int root = sum(0);
        skip_space();
        if (pos_ < text_.size()) fail_at("unexpected '" + token_here() + "'");
        return root;
    }

  private:
    static constexpr int kMaxDepth = 200;

    [[noreturn]] void fail_at(const std::string &what) const {
        throw Error("'" + text_ + "': " + what + " at character " + std::to_string(pos_ + 1));
    }
    std::string token_here() const {
        if (pos_ >= text_.size()) return "end of text";
        size_t end = pos_ + 1;
        if (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_')
            while (end < text_.size() &&
                   (std::isalnum(static_cast<unsigned char>(text_[end])) || text_[end] == '_'))
                ++end;
        return text_.substr(pos_, end - pos_);
    }
    void skip_space() {
        while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    }
    bool accept(char c) {
        skip_space();
        if (pos_ < text_.size() && text_[pos_] == c) {
            ++pos_;
            return true;
        }
        return false;
    }
    int add(Expression::Op op, int a = -1, int b = -1) {
        Expression::Node n;
        n.op = op;
        n.a = a;
        n.b = b;
        nodes_.push_back(n);
        return static_cast<int>(nodes_.size()) - 1;
    }
    void check_depth(int depth) {
        if (depth > kMaxDepth) fail_at("expression nested too deeply");
    }
    int sum(int depth) {
        check_depth(depth);
        int left = product(depth + 1);
        for (;;) {
            if (accept('+')) {
                left = add(Expression::Op::Add, left, product(depth + 1));
            } else if (accept('-')) {
                left = add(Expression::Op::Sub, left, product(depth + 1));
            } else {
                return left;
            }
        }
    }
    int product(int depth) {
        check_depth(depth);
        int left = unary(depth + 1);
        for (;;) {
            if (accept('*')) {
                left = add(Expression::Op::Mul, left, unary(depth + 1));
            } else if (accept('/')) {
                left = add(Expression::Op::Div, left, unary(depth + 1));
            } else {
                return left;
            }
        }
    }
    int unary(int depth) {
        check_depth(depth);
        if (accept('-')) return add(Expression::Op::Neg, unary(depth + 1));
        if (accept('+')) return unary(depth + 1);
        return power(depth + 1);
    }
    int power(int depth) {
        check_depth(depth);
        const int base = primary(depth + 1);
        if (accept('^')) return add(Expression::Op::Pow, base, unary(depth + 1));
        return base;
    }
    int primary(int depth) {
        check_depth(depth);
        skip_space();
        if (pos_ >= text_.size()) fail_at("expected a value, got the end of the text");
        const char c = text_[pos_];
        if (c == '(') {
            ++pos_;
            const int inner = sum(depth + 1);
            if (!accept(')')) fail_at("expected ')', got '" + token_here() + "'");
            return inner;
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
            // from_chars: the C locale's decimal point whatever the process locale.
            const char *start = text_.c_str() + pos_;
            double v = 0;
            const auto parsed = std::from_chars(start, text_.c_str() + text_.size(), v);
            if (parsed.ec != std::errc() || parsed.ptr == start)
                fail_at("bad number '" + token_here() + "'");
            pos_ += static_cast<size_t>(parsed.ptr - start);
            const int n = add(Expression::Op::Number);
            nodes_[n].value = v;
            return n;
        }
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            const std::string name = token_here();
            const size_t name_at = pos_;
            pos_ += name.size();
            skip_space();
            if (pos_ < text_.size() && text_[pos_] == '(') {
                const FunctionName *f = nullptr;
                for (const auto &k : kFunctions)
                    if (name == k.name) f = &k;
                if (!f) {
                    pos_ = name_at;
                    fail_at("unsupported function '" + name + "'");
                }
                ++pos_;
                int args[2] = {-1, -1};
                for (int i = 0; i < f->arity; ++i) {
                    if (i > 0 && !accept(','))
                        fail_at(std::string(f->name) + " takes " + std::to_string(f->arity) +
                                " arguments");
                    args[i] = sum(depth + 1);
                }
                if (!accept(')'))
                    fail_at(std::string(f->name) + " takes " + std::to_string(f->arity) +
                            " argument(s); expected ')', got '" + token_here() + "'");
                return add(f->op, args[0], args[1]);
            }
            for (size_t i = 0; i < variables_.size(); ++i)
                if (variables_[i] == name) {
                    const int n = add(Expression::Op::Variable);
                    nodes_[n].variable = static_cast<int>(i);
                    return n;
                }
            pos_ = name_at;
            std::string known;
            for (const auto &v : variables_) known += (known.empty() ? "" : ", ") + v;
            fail_at("unknown variable '" + name + "' (known: " + known + ")");
        }
        fail_at("unsupported token '" + token_here() + "'");
    }

    const std::string &text_;
    const std::vector<std::string> &variables_;
    std::vector<Expression::Node> &nodes_;
    size_t pos_ = 0;
};

}  // namespace

Expression::Expression(const std::string &text, const std::vector<std::string> &variables)
    : text_(text) {
    Parser parser(text_, variables, nodes_);
    root_ = parser.parse();
}

double Expression::evaluate(const double *values) const {
    return eval(root_, values);
}

double Expression::eval(int i, const double *v) const {
    const Node &n = nodes_[i];
    auto A = [&] { return eval(n.a, v); };
    auto B = [&] { return eval(n.b, v); };
    switch (n.op) {
        case Op::Number:
            return n.value;
        case Op::Variable:
            return v[n.variable];
        case Op::Add:
            return A() + B();
        case Op::Sub:
            return A() - B();
        case Op::Mul:
            return A() * B();
        case Op::Div:
            return A() / B();
        case Op::Pow:
            return std::pow(A(), B());
        case Op::Neg:
            return -A();
        case Op::Sin:
            return std::sin(A());
        case Op::Cos:
            return std::cos(A());
        case Op::Tan:
            return std::tan(A());
        case Op::Asin:
            return std::asin(A());
        case Op::Acos:
            return std::acos(A());
        case Op::Atan:
            return std::atan(A());
        case Op::Atan2:
            return std::atan2(A(), B());
        case Op::Sinh:
            return std::sinh(A());
        case Op::Cosh:
            return std::cosh(A());
        case Op::Tanh:
            return std::tanh(A());
        case Op::Exp:
            return std::exp(A());
        case Op::Log:
            return std::log(A());
        case Op::Sqrt:
            return std::sqrt(A());
        case Op::Abs:
            return std::fabs(A());
        case Op::Min:
            return std::fmin(A(), B());
        case Op::Max:
            return std::fmax(A(), B());
        case Op::Square: {
            const double a = A();
            return a * a;
        }
        case Op::Cube: {
            const double a = A();
            return a * a * a;
        }
        case Op::Recip:
            return 1.0 / A();
        case Op::Step:
            return A() >= 0 ? 1.0 : 0.0;
        case Op::Floor:
            return std::floor(A());
        case Op::Ceil:
            return std::ceil(A());
        case Op::Sec:
            return 1.0 / std::cos(A());
        case Op::Csc:
            return 1.0 / std::sin(A());
        case Op::Cot:
            return 1.0 / std::tan(A());
    }
    return 0;
}

// ---- factories ------------------------------------------------------------------------------

bool is_actuator_type(const std::string &type) {
    return type == "CoordinateActuator" || type == "PointActuator" || type == "TorqueActuator";
}

ActuatorPtr make_actuator(const ForceSpec &fs, const ForceBuildContext &ctx) {
    if (fs.type == "CoordinateActuator") return std::make_shared<CoordinateActuatorModel>(fs, ctx);
    if (fs.type == "PointActuator") return std::make_shared<PointActuatorModel>(fs, ctx);
    if (fs.type == "TorqueActuator") return std::make_shared<TorqueActuatorModel>(fs, ctx);
    throw Error(who(fs) + ": not an actuator type this plant builds");
}

bool is_path_force_type(const std::string &type) {
    return type == "PathActuator" || type == "PathSpring";
}

PathForceLaw make_path_force_law(const ForceSpec &fs) {
    if (!fs.has_path) throw Error(who(fs) + ": has no GeometryPath");
    PathForceLaw law;
    if (fs.type == "PathActuator") {
        law.kind = PathForceLaw::Kind::Actuator;
        law.optimal_force = finite_number(fs, "optimal_force", 1.0);
        read_controls(fs, law.min_control, law.max_control);
    } else if (fs.type == "PathSpring") {
        law.kind = PathForceLaw::Kind::Spring;
        // OpenSim's PathSpring has no class defaults worth keeping (NaN): each must be given.
        for (const char *key : {"stiffness", "resting_length", "dissipation"})
            if (!find_property(fs, key) || find_property(fs, key)->empty())
                throw Error(who(fs) + ": " + key + " is missing");
        law.stiffness = finite_number(fs, "stiffness", 0.0);
        law.resting_length = finite_number(fs, "resting_length", 0.0);
        law.dissipation = finite_number(fs, "dissipation", 0.0);
        if (law.stiffness < 0)
            throw Error(who(fs) + ": stiffness must be >= 0, got " + fmt(law.stiffness));
        if (law.resting_length < 0)
            throw Error(who(fs) + ": resting_length must be >= 0, got " + fmt(law.resting_length));
        if (law.dissipation < 0)
            throw Error(who(fs) + ": dissipation must be >= 0, got " + fmt(law.dissipation));
    } else {
        throw Error(who(fs) + ": not a path force type this plant builds");
    }
    return law;
}

bool is_passive_force_type(const std::string &type) {
    return type == "SpringGeneralizedForce" || type == "CoordinateLimitForce" ||
           type == "ExpressionBasedCoordinateForce" || type == "PointToPointSpring" ||
           type == "BushingForce" || type == "HuntCrossleyForce" ||
           type == "ElasticFoundationForce";
}

void add_passive_force(const ForceSpec &fs, const ForceBuildContext &ctx) {
    if (fs.type == "SpringGeneralizedForce" || fs.type == "CoordinateLimitForce" ||
        fs.type == "ExpressionBasedCoordinateForce") {
        add_coordinate_force(fs, ctx);
    } else if (fs.type == "PointToPointSpring") {
        add_point_to_point_spring(fs, ctx);
    } else if (fs.type == "BushingForce") {
        add_bushing(fs, ctx);
    } else if (fs.type == "HuntCrossleyForce" || fs.type == "ElasticFoundationForce") {
        add_contact_force(fs, ctx);
    } else {
        throw Error(who(fs) + ": not a passive force type this plant builds");
    }
}

}  // namespace sinew
