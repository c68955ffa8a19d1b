// State names across OpenSim versions: the one canonical spelling storage columns and model
// states are matched by.
#pragma once
#include <string>

namespace sinew {

// The OpenSim 2.x/3.x state name for a label, so files of different OpenSim versions line up:
//   /jointset/r_elbow/r_elbow_flex/value   -> r_elbow_flex
//   /jointset/r_elbow/r_elbow_flex/speed   -> r_elbow_flex_u
//   /forceset/BIClong/activation           -> BIClong.activation
//   /forceset/BIClong/fiber_length         -> BIClong.fiber_length
//   any other /.../owner/variable          -> owner.variable
//   3.x names r_elbow_flex_speed           -> r_elbow_flex_u
//             BIClong_activation           -> BIClong.activation
//             BIClong_fiber_length         -> BIClong.fiber_length
// Anything else is returned unchanged (surrounding whitespace removed).
std::string canonical_state_name(const std::string &label);

}  // namespace sinew
