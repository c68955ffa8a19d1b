// What the C ABI's implementation shares with in-tree code that compiles it in (tests): not part
// of include/sinew/sinew.h.
#pragma once
#include <string>

#include "sinew/sinew.h"

namespace sinew {
class Instance;
class StateJacobian;
enum class Status;
}  // namespace sinew

namespace sinew::abi {

// Marks the instance unusable: every later call on it returns SINEW_FATAL, and
// sinew_last_error keeps `message`, the first fatal failure's. Returns SINEW_FATAL.
sinew_status latch_fatal(sinew_instance *s, const std::string &message);

// An evaluation call of another file of the ABI (sinew_jacobian): the checks of
// sinew_derivatives (live, initialized, x and out non-null, u non-null for a model with inputs,
// `name` in the messages), then `call` on the instance and its Jacobian workspace, with its
// status and message kept as every instance call keeps them. No exception escapes.
using EvaluationCall = sinew::Status (*)(sinew::Instance &instance, sinew::StateJacobian &jacobian,
                                         void *context);
sinew_status evaluation_call(sinew_instance *s, const double *x, const double *u, const void *out,
                             const char *name, EvaluationCall call, void *context);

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
