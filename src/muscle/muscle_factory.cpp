// Building muscle models from ForceSpec properties, and failure messages.
#include <cmath>
#include <sstream>

#include "io/io_text.h"
#include "model/error.h"
#include "muscle/degroote2016_muscle.h"
#include "muscle/millard2012_muscle.h"
#include "muscle/muscle_model.h"
#include "muscle/schutte1993_muscle.h"
#include "muscle/thelen2003_muscle.h"

namespace sinew::muscle {

namespace {

// Reads a ForceSpec's text properties, with errors naming file, line, class, muscle and key.
class PropertyReader {
  public:
    PropertyReader(const ForceSpec &spec, std::string type) : spec_(spec), type_(std::move(type)) {}

    std::string context() const {
        std::ostringstream s;
        if (!spec_.where.file.empty()) {
            s << spec_.where.file;
            if (spec_.where.line > 0) s << ":" << spec_.where.line;
            s << ": ";
        }
        s << type_ << " '" << spec_.name << "'";
        return s.str();
    }

    [[noreturn]] void fail(const std::string &message) const {
        throw Error(context() + ": " + message);
    }

    // The property as a number, or `fallback` when absent.
    double number(const std::string &key, double fallback) const {
        auto it = spec_.properties.find(key);
        if (it == spec_.properties.end()) return fallback;
        const std::string text = trim(it->second);
        if (text.empty()) fail(key + ": expected a number, got an empty value");
        double v = 0;
        if (!iotext::parse_double(text, v)) fail(key + ": expected a number, got '" + text + "'");
        if (!std::isfinite(v)) fail(key + ": value '" + text + "' is not a finite number");
        return v;
    }

    // An optional property: false if absent or empty (OpenSim's unset optional value).
    bool optional_number(const std::string &key, double &value) const {
        auto it = spec_.properties.find(key);
        if (it == spec_.properties.end() || trim(it->second).empty()) return false;
        value = number(key, value);
        return true;
    }

    std::string text(const std::string &key, const std::string &fallback) const {
        auto it = spec_.properties.find(key);
        if (it == spec_.properties.end()) return fallback;
        return trim(it->second);
    }

    bool flag(const std::string &key, bool fallback) const {
        auto it = spec_.properties.find(key);
        if (it == spec_.properties.end()) return fallback;
        const std::string text = trim(it->second);
        if (text == "true" || text == "1") return true;
        if (text == "false" || text == "0") return false;
        fail(key + ": expected true or false, got '" + text + "'");
    }

  private:
    static std::string trim(const std::string &s) { return std::string(iotext::trim(s)); }

    const ForceSpec &spec_;
    std::string type_;
};

void reject_unsupported_flags(const PropertyReader &r) {
    if (r.flag("ignore_tendon_compliance", false))
        r.fail("ignore_tendon_compliance = true is not supported for this muscle type");
    if (r.flag("ignore_activation_dynamics", false))
        r.fail("ignore_activation_dynamics = true is not supported for this muscle type");
}

// The force, lengths and pennation every Hill-type muscle has.
template <class Params>
void read_hill_geometry(const PropertyReader &r, Params &p) {
    p.max_isometric_force = r.number("max_isometric_force", p.max_isometric_force);
    p.optimal_fiber_length = r.number("optimal_fiber_length", p.optimal_fiber_length);
    p.tendon_slack_length = r.number("tendon_slack_length", p.tendon_slack_length);
    p.pennation_angle_at_optimal =
        r.number("pennation_angle_at_optimal", p.pennation_angle_at_optimal);
}

template <class Params>
void read_time_constants(const PropertyReader &r, Params &p) {
    p.activation_time_constant = r.number("activation_time_constant", p.activation_time_constant);
    p.deactivation_time_constant =
        r.number("deactivation_time_constant", p.deactivation_time_constant);
}

// The excitation bounds and the default states, read last by the Thelen and Schutte models.
template <class Params>
void read_controls_and_defaults(const PropertyReader &r, Params &p) {
    p.min_control = r.number("min_control", p.min_control);
    p.max_control = r.number("max_control", p.max_control);
    p.default_activation = r.number("default_activation", p.default_activation);
    p.default_fiber_length = r.number("default_fiber_length", p.default_fiber_length);
}

// The curve shapes both Thelen forms have.
template <class Params>
void read_thelen_shapes(const PropertyReader &r, Params &p) {
    p.FmaxTendonStrain = r.number("FmaxTendonStrain", p.FmaxTendonStrain);
    p.FmaxMuscleStrain = r.number("FmaxMuscleStrain", p.FmaxMuscleStrain);
    p.KshapeActive = r.number("KshapeActive", p.KshapeActive);
    p.KshapePassive = r.number("KshapePassive", p.KshapePassive);
    p.Af = r.number("Af", p.Af);
    p.Flen = r.number("Flen", p.Flen);
}

// The model, once its parameters pass its validate().
template <class Model, class Params>
MusclePtr validated(const PropertyReader &r, const std::string &name, const Params &p) {
    const std::string problem = validate(p);
    if (!problem.empty()) r.fail(problem);
    return std::make_shared<Model>(name, p);
}

MusclePtr make_thelen(const ForceSpec &spec) {
    PropertyReader r(spec, "Thelen2003Muscle");
    reject_unsupported_flags(r);
    Thelen2003Params p;
    read_hill_geometry(r, p);
    p.max_contraction_velocity = r.number("max_contraction_velocity", p.max_contraction_velocity);
    read_thelen_shapes(r, p);
    p.fv_linear_extrap_threshold =
        r.number("fv_linear_extrap_threshold", p.fv_linear_extrap_threshold);
    p.maximum_pennation_angle = r.number("maximum_pennation_angle", p.maximum_pennation_angle);
    read_time_constants(r, p);
    p.minimum_activation = r.number("minimum_activation", p.minimum_activation);
    // OpenSim sets min_control from the class-default minimum activation (0.01) at
    // construction; a file's min_control overrides it, a file's minimum_activation does not.
    read_controls_and_defaults(r, p);
    return validated<Thelen2003Muscle>(r, spec.name, p);
}

MusclePtr make_thelen_deprecated(const ForceSpec &spec) {
    PropertyReader r(spec, spec.type == "Thelen2003Muscle"
                               ? "Thelen2003Muscle (as Thelen2003Muscle_Deprecated)"
                               : "Thelen2003Muscle_Deprecated");
    reject_unsupported_flags(r);
    Thelen2003DeprecatedParams p;
    read_hill_geometry(r, p);
    read_time_constants(r, p);
    // The 2.x model takes its velocity scale from Vmax / Vmax0, not max_contraction_velocity.
    p.Vmax = r.number("Vmax", p.Vmax);
    p.Vmax0 = r.number("Vmax0", p.Vmax0);
    read_thelen_shapes(r, p);
    p.damping = r.number("damping", p.damping);
    read_controls_and_defaults(r, p);
    return validated<Thelen2003MuscleDeprecated>(r, spec.name, p);
}

MusclePtr make_schutte(const ForceSpec &spec) {
    PropertyReader r(spec, "Schutte1993Muscle_Deprecated");
    Schutte1993Params p;
    read_hill_geometry(r, p);
    p.time_scale = r.number("time_scale", p.time_scale);
    p.activation1 = r.number("activation1", p.activation1);
    p.activation2 = r.number("activation2", p.activation2);
    p.damping = r.number("damping", p.damping);
    read_controls_and_defaults(r, p);
    auto curve = [&spec](const char *key) -> FunctionPtr {
        const auto it = spec.functions.find(key);
        return it == spec.functions.end() ? nullptr : it->second;
    };
    p.tendon_force_length = curve("tendon_force_length_curve");
    p.active_force_length = curve("active_force_length_curve");
    p.passive_force_length = curve("passive_force_length_curve");
    return validated<Schutte1993Muscle>(r, spec.name, p);
}

// Muscle base-class properties shared by the Millard and De Groote models.
template <class Params>
void read_muscle_basics(const PropertyReader &r, Params &p) {
    read_hill_geometry(r, p);
    p.max_contraction_velocity = r.number("max_contraction_velocity", p.max_contraction_velocity);
    p.ignore_tendon_compliance = r.flag("ignore_tendon_compliance", p.ignore_tendon_compliance);
    p.ignore_activation_dynamics =
        r.flag("ignore_activation_dynamics", p.ignore_activation_dynamics);
    p.min_control = r.number("min_control", p.min_control);
    p.max_control = r.number("max_control", p.max_control);
}

MusclePtr make_millard(const ForceSpec &spec, CurvePool *curves) {
    PropertyReader r(spec, "Millard2012EquilibriumMuscle");
    Millard2012Params p;
    read_muscle_basics(r, p);
    p.fiber_damping = r.number("fiber_damping", p.fiber_damping);
    p.default_activation = r.number("default_activation", p.default_activation);
    p.default_fiber_length = r.number("default_fiber_length", p.default_fiber_length);
    read_time_constants(r, p);
    p.minimum_activation = r.number("minimum_activation", p.minimum_activation);

    auto &afl = p.active_force_length;
    const std::string a = "ActiveForceLengthCurve.";
    afl.min_norm_active_fiber_length =
        r.number(a + "min_norm_active_fiber_length", afl.min_norm_active_fiber_length);
    afl.transition_norm_fiber_length =
        r.number(a + "transition_norm_fiber_length", afl.transition_norm_fiber_length);
    afl.max_norm_active_fiber_length =
        r.number(a + "max_norm_active_fiber_length", afl.max_norm_active_fiber_length);
    afl.shallow_ascending_slope =
        r.number(a + "shallow_ascending_slope", afl.shallow_ascending_slope);
    afl.minimum_value = r.number(a + "minimum_value", afl.minimum_value);

    auto &fv = p.force_velocity;
    const std::string v = "ForceVelocityCurve.";
    fv.concentric_slope_at_vmax =
        r.number(v + "concentric_slope_at_vmax", fv.concentric_slope_at_vmax);
    fv.concentric_slope_near_vmax =
        r.number(v + "concentric_slope_near_vmax", fv.concentric_slope_near_vmax);
    fv.isometric_slope = r.number(v + "isometric_slope", fv.isometric_slope);
    fv.eccentric_slope_at_vmax =
        r.number(v + "eccentric_slope_at_vmax", fv.eccentric_slope_at_vmax);
    fv.eccentric_slope_near_vmax =
        r.number(v + "eccentric_slope_near_vmax", fv.eccentric_slope_near_vmax);
    fv.max_eccentric_velocity_force_multiplier = r.number(
        v + "max_eccentric_velocity_force_multiplier", fv.max_eccentric_velocity_force_multiplier);
    fv.concentric_curviness = r.number(v + "concentric_curviness", fv.concentric_curviness);
    fv.eccentric_curviness = r.number(v + "eccentric_curviness", fv.eccentric_curviness);

    auto &fpe = p.fiber_force_length;
    const std::string f = "FiberForceLengthCurve.";
    fpe.strain_at_zero_force = r.number(f + "strain_at_zero_force", fpe.strain_at_zero_force);
    fpe.strain_at_one_norm_force =
        r.number(f + "strain_at_one_norm_force", fpe.strain_at_one_norm_force);
    {
        // OpenSim: the optional shape properties are given all together or not at all.
        const bool k_low =
            r.optional_number(f + "stiffness_at_low_force", fpe.stiffness_at_low_force);
        const bool k_iso =
            r.optional_number(f + "stiffness_at_one_norm_force", fpe.stiffness_at_one_norm_force);
        const bool c = r.optional_number(f + "curviness", fpe.curviness);
        if (k_low != k_iso || k_iso != c)
            r.fail(f +
                   "stiffness_at_low_force, stiffness_at_one_norm_force and curviness must "
                   "be given all together or not at all");
        fpe.optional_given = k_low;
    }

    auto &fse = p.tendon_force_length;
    const std::string t = "TendonForceLengthCurve.";
    fse.strain_at_one_norm_force =
        r.number(t + "strain_at_one_norm_force", fse.strain_at_one_norm_force);
    {
        const bool k_iso =
            r.optional_number(t + "stiffness_at_one_norm_force", fse.stiffness_at_one_norm_force);
        const bool toe = r.optional_number(t + "norm_force_at_toe_end", fse.norm_force_at_toe_end);
        const bool c = r.optional_number(t + "curviness", fse.curviness);
        if (k_iso != toe || toe != c)
            r.fail(t +
                   "stiffness_at_one_norm_force, norm_force_at_toe_end and curviness must "
                   "be given all together or not at all");
        fse.optional_given = k_iso;
    }

    const std::string problem = validate(p);
    if (!problem.empty()) r.fail(problem);
    try {
        return std::make_shared<Millard2012Muscle>(spec.name, p, curves);
    } catch (const Error &e) {
        r.fail(e.what());
    }
}

MusclePtr make_degroote(const ForceSpec &spec) {
    PropertyReader r(spec, "DeGrooteFregly2016Muscle");
    DeGroote2016Params p;
    read_muscle_basics(r, p);
    const double optimal_force = r.number("optimal_force", 1.0);
    if (optimal_force != 1.0)
        r.fail("optimal_force is ignored by this muscle (use max_isometric_force), got " +
               std::to_string(optimal_force));
    const std::string mode = r.text("tendon_compliance_dynamics_mode", "explicit");
    if (mode == "implicit" && !p.ignore_tendon_compliance)
        r.fail("tendon_compliance_dynamics_mode 'implicit' is not supported (use 'explicit')");
    if (mode != "explicit" && mode != "implicit")
        r.fail("tendon_compliance_dynamics_mode must be 'explicit' or 'implicit', got '" + mode +
               "'");
    read_time_constants(r, p);
    p.activation_dynamics_smoothing =
        r.number("activation_dynamics_smoothing", p.activation_dynamics_smoothing);
    p.default_activation = r.number("default_activation", p.default_activation);
    p.default_normalized_tendon_force =
        r.number("default_normalized_tendon_force", p.default_normalized_tendon_force);
    p.active_force_width_scale = r.number("active_force_width_scale", p.active_force_width_scale);
    p.fiber_damping = r.number("fiber_damping", p.fiber_damping);
    p.passive_fiber_strain_at_one_norm_force = r.number("passive_fiber_strain_at_one_norm_force",
                                                        p.passive_fiber_strain_at_one_norm_force);
    p.tendon_strain_at_one_norm_force =
        r.number("tendon_strain_at_one_norm_force", p.tendon_strain_at_one_norm_force);
    p.ignore_passive_fiber_force =
        r.flag("ignore_passive_fiber_force", p.ignore_passive_fiber_force);
    return validated<DeGroote2016Muscle>(r, spec.name, p);
}

}  // namespace

bool is_supported_muscle_type(const std::string &type) {
    return type == "Thelen2003Muscle" || type == "Thelen2003Muscle_Deprecated" ||
           type == "Millard2012EquilibriumMuscle" || type == "DeGrooteFregly2016Muscle" ||
           type == "Schutte1993Muscle_Deprecated";
}

MusclePtr make_muscle(const ForceSpec &spec, const MuscleBuildOptions &options, CurvePool *curves) {
    if (spec.type == "Thelen2003Muscle")
        return options.thelen_deprecated ? make_thelen_deprecated(spec) : make_thelen(spec);
    if (spec.type == "Thelen2003Muscle_Deprecated") return make_thelen_deprecated(spec);
    if (spec.type == "Millard2012EquilibriumMuscle") return make_millard(spec, curves);
    if (spec.type == "DeGrooteFregly2016Muscle") return make_degroote(spec);
    if (spec.type == "Schutte1993Muscle_Deprecated") return make_schutte(spec);
    std::ostringstream s;
    s << "unsupported muscle type '" << spec.type << "' for '" << spec.name << "'";
    if (!spec.where.file.empty()) {
        s << " (" << spec.where.file;
        if (spec.where.line > 0) s << ":" << spec.where.line;
        s << ")";
    }
    throw Error(s.str());
}

std::string MuscleModel::describe_failure(EvalStatus status, const double *z,
                                          double mt_length) const {
    std::ostringstream s;
    s.precision(10);
    s << type_name() << " '" << name_ << "': ";
    switch (status) {
        case EvalStatus::Ok:
            s << "no failure";
            return s.str();
        case EvalStatus::FiberTooShort:
            s << "fiber length is too short to evaluate";
            break;
        case EvalStatus::NotFinite:
            s << "the muscle state gives a non-finite force or derivative";
            break;
    }
    s << " (";
    for (int i = 0; i < num_states(); ++i) s << state_suffix(i) << " " << z[i] << ", ";
    s << "path length " << mt_length << " m)";
    return s.str();
}

}  // namespace sinew::muscle
