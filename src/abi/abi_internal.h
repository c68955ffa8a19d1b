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

namespace sinew {
class Instance;
}

namespace sinew::abi {

// For entry points in other files of the ABI: the core instance behind s if s is live, not
// latched FATAL and past sinew_initial_states; else null with *status the answer (FATAL, or
// ERROR with the message naming `call`).
sinew::Instance *ready_instance(sinew_instance *s, const char *call, sinew_status *status);
// Sets the message sinew_last_error returns for s (a live handle).
void set_message(sinew_instance *s, const std::string &text);

}  // namespace sinew::abi
