// Parsing of the load-option string of sinew_model_load_ex ("muscles=off;thelen=deprecated").
#pragma once
#include <string>

#include "model/model_spec.h"

namespace sinew {

// Throws sinew::Error naming the unknown key or bad value.
LoadOptions parse_load_options(const std::string &text);

// Applies options.overrides (set=ELEMENT.PROPERTY=VALUE) to the spec, in order: force
// properties by name (nested curve properties as CURVE.PROPERTY), coordinate default_value,
// default_speed, range_min, range_max, clamped, locked, body mass. Throws sinew::Error naming
// the option, the element and the value when an element or property is unknown or a value is
// not a finite number (true/false for flags); the build then checks what the value means.
void apply_property_overrides(ModelSpec &spec, const LoadOptions &options);

}  // namespace sinew
