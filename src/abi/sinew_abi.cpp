// The flat C ABI over the core. Every entry point checks that its handle is live (the handle
// registry), its arguments and the instance's lifecycle, catches every exception, and reports
// through a status and a message. A FATAL status is latched on the instance.
#include <atomic>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

#include "abi/abi_internal.h"
#include "abi/handle_registry.h"
#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/jacobian.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sinew/sinew.h"

namespace {

void copy_message(const std::string &text, char *err, size_t n) {
    if (!err || n == 0) return;
    size_t len = text.size() < n - 1 ? text.size() : n - 1;
    std::memcpy(err, text.data(), len);
    err[len] = '\0';
}

sinew_status to_c(sinew::Status s) {
    return static_cast<sinew_status>(static_cast<int>(s));
}

}  // namespace

struct sinew_model {
    std::shared_ptr<const sinew::Plant> plant;
    // Whether an instance is using `plant` (the model itself only reads it: names and sizes).
    // Shared with that instance, so either may be freed first.
    std::shared_ptr<std::atomic<bool>> plant_in_use = std::make_shared<std::atomic<bool>>(false);
};

struct sinew_instance {
    std::unique_ptr<sinew::Instance> instance;
    // Set when the instance runs on its model's own plant: handed back when it is freed.
    std::shared_ptr<std::atomic<bool>> borrowed_plant;
    ~sinew_instance() {
        instance.reset();
        if (borrowed_plant) borrowed_plant->store(false, std::memory_order_release);
    }
    std::string message;  // used for lifecycle errors before/without an Instance
    bool initialized = false;
    bool fatal = false;  // latched: every later call returns SINEW_FATAL, message kept
    // sinew_jacobian's workspace.
    sinew::StateJacobian jacobian;
};

namespace {

using sinew::abi::live_instances;
using sinew::abi::live_models;

bool valid(const sinew_model *m) {
    return live_models().live(m);
}
bool valid(const sinew_instance *s) {
    return live_instances().live(s);
}

// Whether an instance call may go on: the handle is live and no FATAL is latched on it.
bool usable(const sinew_instance *s) {
    return valid(s) && !s->fatal;
}

sinew_status instance_error(sinew_instance *s, sinew_status status, const std::string &text) {
    s->message = text;
    return status;
}

// Common checks for the evaluation calls.
sinew_status check_ready(sinew_instance *s, const void *x, const void *out, const char *call) {
    if (!usable(s)) return SINEW_FATAL;
    if (!x || !out)
        return instance_error(s, SINEW_ERROR, std::string(call) + ": null vector argument");
    if (!s->initialized)
        return instance_error(s, SINEW_ERROR,
                              std::string(call) + " called before sinew_initial_states");
    return SINEW_OK;
}

// Runs an instance call, keeping the instance's message in sinew_instance::message.
template <typename F>
sinew_status run(sinew_instance *s, F &&call) {
    try {
        s->message.clear();
        sinew::Status st = call();
        if (st == sinew::Status::Fatal) return sinew::abi::latch_fatal(s, s->instance->message());
        if (st != sinew::Status::Ok) s->message = s->instance->message();
        return to_c(st);
    } catch (const std::exception &e) {
        s->message = e.what();
        return SINEW_ERROR;
    } catch (...) {
        return sinew::abi::latch_fatal(s, "unknown error");
    }
}

// sinew_project and sinew_project_ex; `call` names the one the host made.
sinew_status project(sinew_instance *s, double t, double *x, double position_tolerance,
                     double velocity_tolerance, const char *call) {
    sinew_status ready = check_ready(s, x, x, call);
    if (ready != SINEW_OK) return ready;
    return run(s,
               [&] { return s->instance->project(t, x, position_tolerance, velocity_tolerance); });
}
}  // namespace

namespace sinew::abi {
sinew_status latch_fatal(sinew_instance *s, const std::string &message) {
    s->fatal = true;
    s->message = message;
    return SINEW_FATAL;
}

sinew_status evaluation_call(sinew_instance *s, const double *x, const double *u, const void *out,
                             const char *name, EvaluationCall call, void *context) {
    sinew_status ready = check_ready(s, x, out, name);
    if (ready != SINEW_OK) return ready;
    if (!u && s->instance->plant().num_inputs() > 0)
        return instance_error(s, SINEW_ERROR,
                              std::string(name) + ": null u for a model with inputs");
    return run(s, [&] { return call(*s->instance, s->jacobian, context); });
}
}  // namespace sinew::abi

extern "C" {

const char *sinew_version(void) {
    return SINEW_VERSION_STRING;
}

int sinew_check_version(int major, int minor) {
    return major == SINEW_VERSION_MAJOR && minor >= 0 && minor <= SINEW_VERSION_MINOR ? 1 : 0;
}

const char *sinew_status_name(sinew_status status) {
    switch (status) {
        case SINEW_OK:
            return "OK";
        case SINEW_WARNING:
            return "WARNING";
        case SINEW_DISCARD:
            return "DISCARD";
        case SINEW_ERROR:
            return "ERROR";
        case SINEW_FATAL:
            return "FATAL";
    }
    return "UNKNOWN";
}

sinew_status sinew_model_load(const char *path, sinew_model **out, char *err, size_t n) {
    return sinew_model_load_ex(path, nullptr, out, err, n);
}

sinew_status sinew_model_load_ex(const char *path, const char *options, sinew_model **out,
                                 char *err, size_t n) {
    if (out) *out = nullptr;
    if (!path || !out) {
        copy_message("sinew_model_load: null path or output argument", err, n);
        return SINEW_ERROR;
    }
    try {
        sinew::LoadOptions opts = sinew::parse_load_options(options ? options : "");
        sinew::ModelSpec spec = sinew::read_model_file(path, opts.strict);
        auto model = std::make_unique<sinew_model>();  // freed if building throws
        model->plant = sinew::Plant::build(spec, opts);
        // A model that loads has status OK; err then holds what the load left out or
        // repaired (unknown elements, ignored probes, dropped controllers), one "WARNING: "
        // line each; sinew_model_warning gives them one by one.
        std::string warnings;
        for (const std::string &w : model->plant->warnings())
            warnings += (warnings.empty() ? "WARNING: " : "\nWARNING: ") + w;
        copy_message(warnings, err, n);
        live_models().add(model.get());
        *out = model.release();
        return SINEW_OK;
    } catch (const std::exception &e) {
        copy_message(e.what(), err, n);
        return SINEW_ERROR;
    } catch (...) {
        copy_message(std::string(path) + ": unknown error while loading", err, n);
        return SINEW_ERROR;
    }
}

void sinew_model_free(sinew_model *m) {
    if (live_models().remove(m)) delete m;  // a second free finds nothing to remove
}

int sinew_model_num_warnings(const sinew_model *m) {
    return valid(m) ? static_cast<int>(m->plant->warnings().size()) : -1;
}

const char *sinew_model_warning(const sinew_model *m, int i) {
    if (!valid(m) || i < 0 || i >= sinew_model_num_warnings(m)) return nullptr;
    return m->plant->warnings()[static_cast<std::size_t>(i)].c_str();
}

int sinew_num_states(const sinew_model *m) {
    return valid(m) ? m->plant->num_states() : -1;
}
int sinew_num_inputs(const sinew_model *m) {
    return valid(m) ? m->plant->num_inputs() : -1;
}
int sinew_num_outputs(const sinew_model *m) {
    return valid(m) ? static_cast<int>(m->plant->outputs().size()) : -1;
}
int sinew_num_available_outputs(const sinew_model *m) {
    return valid(m) ? static_cast<int>(m->plant->available_outputs().size()) : -1;
}
int sinew_num_constraints(const sinew_model *m) {
    return valid(m) ? m->plant->num_constraints() : -1;
}
int sinew_output_feedthrough(const sinew_model *m) {
    return valid(m) ? (m->plant->output_feedthrough() ? 1 : 0) : -1;
}

const char *sinew_state_name(const sinew_model *m, int i) {
    if (!valid(m) || i < 0 || i >= m->plant->num_states()) return nullptr;
    return m->plant->state_names()[i].c_str();
}
const char *sinew_input_name(const sinew_model *m, int i) {
    if (!valid(m) || i < 0 || i >= m->plant->num_inputs()) return nullptr;
    return m->plant->input_names()[i].c_str();
}
const char *sinew_output_name(const sinew_model *m, int i) {
    if (!valid(m) || i < 0 || i >= static_cast<int>(m->plant->outputs().size())) return nullptr;
    return m->plant->outputs()[i].name.c_str();
}
const char *sinew_available_output_name(const sinew_model *m, int i) {
    if (!valid(m) || i < 0 || i >= static_cast<int>(m->plant->available_outputs().size()))
        return nullptr;
    return m->plant->available_outputs()[i].name.c_str();
}

int sinew_state_index(const sinew_model *m, const char *name) {
    if (!valid(m) || !name) return -1;
    return m->plant->state_index(name);
}
int sinew_input_index(const sinew_model *m, const char *name) {
    if (!valid(m) || !name) return -1;
    return m->plant->input_index(name);
}
int sinew_output_index(const sinew_model *m, const char *name) {
    if (!valid(m) || !name) return -1;
    const auto &outs = m->plant->outputs();
    for (size_t i = 0; i < outs.size(); ++i)
        if (outs[i].name == name) return static_cast<int>(i);
    return -1;
}

sinew_status sinew_instance_new(const sinew_model *m, sinew_instance **out) {
    if (!out) return SINEW_ERROR;
    *out = nullptr;
    if (!valid(m)) return SINEW_ERROR;
    try {
        auto s = std::make_unique<sinew_instance>();  // freed if building throws
        // Each instance runs on a Simbody System of its own: Simbody 3.7's System is not safe
        // to realize from several threads even with one State each (under ThreadSanitizer,
        // tests/test_threads.cpp caught one thread's realize calling our force element with
        // another thread's State: Simbody keeps a pointer to the State being realized in the
        // shared System). The first instance at a time takes the model's own plant, which the
        // model never realizes; the others build theirs from the model's spec and options
        // (cheap next to reading the file).
        bool in_use = false;
        if (m->plant_in_use->compare_exchange_strong(in_use, true, std::memory_order_acq_rel)) {
            s->borrowed_plant = m->plant_in_use;
            s->instance = std::make_unique<sinew::Instance>(m->plant);
        } else {
            s->instance = std::make_unique<sinew::Instance>(
                sinew::Plant::build(m->plant->spec(), m->plant->options()));
        }
        live_instances().add(s.get());
        *out = s.release();
        return SINEW_OK;
    } catch (...) {
        return SINEW_FATAL;
    }
}

void sinew_instance_free(sinew_instance *s) {
    if (live_instances().remove(s)) delete s;  // a second free finds nothing to remove
}

const char *sinew_last_error(const sinew_instance *s) {
    if (!s) return "null instance";
    if (!valid(s)) return "invalid or freed instance";
    return s->message.c_str();
}

sinew_status sinew_initial_states(sinew_instance *s, double t0, double *x0) {
    if (!usable(s)) return SINEW_FATAL;
    if (!x0) return instance_error(s, SINEW_ERROR, "sinew_initial_states: null x0");
    sinew_status st = run(s, [&] { return s->instance->initial_states(t0, x0); });
    if (st == SINEW_OK) s->initialized = true;
    return st;
}

sinew_status sinew_equilibrate(sinew_instance *s, double t, double *x, const double *u) {
    sinew_status ready = check_ready(s, x, x, "sinew_equilibrate");
    if (ready != SINEW_OK) return ready;
    return run(s, [&] { return s->instance->equilibrate(t, x, u); });
}

sinew_status sinew_derivatives(sinew_instance *s, double t, const double *x, const double *u,
                               double *xdot) {
    sinew_status ready = check_ready(s, x, xdot, "sinew_derivatives");
    if (ready != SINEW_OK) return ready;
    if (!u && s->instance->plant().num_inputs() > 0)
        return instance_error(s, SINEW_ERROR, "sinew_derivatives: null u for a model with inputs");
    return run(s, [&] { return s->instance->derivatives(t, x, u, xdot); });
}

sinew_status sinew_outputs(sinew_instance *s, double t, const double *x, const double *u,
                           double *y) {
    sinew_status ready = check_ready(s, x, y, "sinew_outputs");
    if (ready != SINEW_OK) return ready;
    if (!u && s->instance->plant().num_inputs() > 0)
        return instance_error(s, SINEW_ERROR, "sinew_outputs: null u for a model with inputs");
    return run(s, [&] { return s->instance->outputs(t, x, u, y); });
}

sinew_status sinew_project(sinew_instance *s, double t, double *x, double tolerance) {
    return project(s, t, x, tolerance, tolerance, "sinew_project");
}

sinew_status sinew_project_ex(sinew_instance *s, double t, double *x, double position_tolerance,
                              double velocity_tolerance) {
    return project(s, t, x, position_tolerance, velocity_tolerance, "sinew_project_ex");
}

long sinew_num_derivative_calls(const sinew_instance *s) {
    return valid(s) ? s->instance->num_derivative_calls() : -1;
}

}  // extern "C"

namespace sinew::abi {
sinew::Instance *ready_instance(sinew_instance *s, const char *call, sinew_status *status) {
    *status = check_ready(s, s, s, call);
    return *status == SINEW_OK ? s->instance.get() : nullptr;
}
void set_message(sinew_instance *s, const std::string &text) {
    s->message = text;
}
}  // namespace sinew::abi
