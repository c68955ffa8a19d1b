// What the C ABI's implementation shares with in-tree code that compiles it in (tests): not part
// of include/sinew/sinew.h.
#pragma once
#include <string>

#include "sinew/sinew.h"

namespace sinew::abi {

// Marks the instance unusable: every later call on it returns SINEW_FATAL, and
// sinew_last_error keeps `message`, the first fatal failure's. Returns SINEW_FATAL.
sinew_status latch_fatal(sinew_instance *s, const std::string &message);

}  // namespace sinew::abi
