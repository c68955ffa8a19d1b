// libFuzzer target: the .osim reader on arbitrary bytes, then the plant built from what it
// accepts and one derivative evaluation at the initial state. Any input may be rejected with an
// exception (a sinew::Error, or Simbody's for what it refuses); nothing may crash, leak or hang.
// Debian's Simbody keeps its assertions on, so a Simbody precondition the model violates aborts
// the process, which libFuzzer reports as a crash (its -handle_abrt is on by default).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "io/osim_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/plant.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string text(reinterpret_cast<const char *>(data), size);
    sinew::ModelSpec spec;
    try {
        spec = sinew::read_osim_string(text, "fuzz.osim");
    } catch (const sinew::Error &) {
        return 0;
    }
    try {
        sinew::LoadOptions options;
        auto plant = sinew::Plant::build(spec, options);
        sinew::Instance instance(plant);
        std::vector<double> x(plant->num_states()), xdot(plant->num_states());
        std::vector<double> u(plant->num_inputs(), 0.1);
        if (instance.initial_states(0.0, x.data()) == sinew::Status::Ok)
            instance.derivatives(0.0, x.data(), u.data(), xdot.data());
    } catch (const std::exception &) {
    }
    return 0;
}
