// The load-time choices that change what is built, and the parsing of the load-option string of
// sinew_model_load_ex ("muscles=off;thelen=deprecated"; every key is documented in sinew.h).
#pragma once
#include <string>
#include <vector>

#include "model/model_spec.h"

namespace sinew {

// One `set=ELEMENT.PROPERTY=VALUE` load option: a property of a force, coordinate or body
// replaced before the build (apply_property_overrides in plant/load_options.h).
struct PropertyOverride {
    std::string path;   // ELEMENT.PROPERTY as given
    std::string value;  // as given
};

struct LoadOptions {
    bool muscles = true;  // false: muscles are left out entirely
    // The model file's controllers: all built (unsupported types are an error), none
    // (controllers=off), or PrescribedControllers only (controllers=prescribed); what is left
    // out is named in the plant's warnings.
    enum class Controllers { On, Off, PrescribedOnly };
    Controllers controllers = Controllers::On;
    bool thelen_deprecated = false;  // treat Thelen2003Muscle as Thelen2003Muscle_Deprecated
    bool override_gravity = false;
    Vec3d gravity{0, 0, 0};
    std::string outputs = "states";                // output selection, comma separated
    std::vector<ExternalLoadSpec> external_loads;  // inputs after the actuators'
    bool cylinder_geodesic = false;   // exact cylinder geodesics instead of OpenSim's tangents
    bool ellipsoid_geodesic = false;  // ellipsoid geodesics instead of OpenSim's planar path
    // Unconstrained trees: derivatives by Sinew's own articulated-body pass (tree_dynamics.h)
    // rather than Simbody's realize(Acceleration); the two agree to rounding.
    bool direct_dynamics = true;
    // With direct dynamics, on trees of pins, sliders and welds: Sinew's own poses, velocities
    // and articulated inertias rather than Simbody's Position and Velocity stages.
    bool own_kinematics = true;
    // Unknown elements in the model file (and, in the forward tool, in the setup and states
    // files) are errors rather than warnings.
    bool strict = false;
    std::vector<PropertyOverride> overrides;  // set=..., in the order given
};

// Throws sinew::Error naming the unknown key or bad value.
LoadOptions parse_load_options(const std::string &text);

// Applies options.overrides (set=ELEMENT.PROPERTY=VALUE) to the spec, in order: force
// properties by name (nested curve properties as CURVE.PROPERTY), coordinate default_value,
// default_speed, range_min, range_max, clamped, locked, body mass. Throws sinew::Error naming
// the option, the element and the value when an element or property is unknown or a value is
// not a finite number (true/false for flags); the build then checks what the value means.
void apply_property_overrides(ModelSpec &spec, const LoadOptions &options);

}  // namespace sinew
