// The FMI 2.0 Model Exchange functions over the C ABI (include/sinew/sinew.h): one fmi2Component
// is one sinew_instance of the model found in the FMU's resources, loaded with
// sinew_model_load_ex (so its messages are the ABI's). Built as the module sinew_fmu.so, which
// `sinew export-fmu` copies into every FMU as binaries/linux64/<modelIdentifier>.so.
//
// Value references follow fmu_layout() (src/io/fmu_format.h): x, der(x), u, other outputs.
// Derivatives and outputs are evaluated lazily and cached until time, states or inputs change.
// Statuses: SINEW_WARNING -> fmi2Warning, DISCARD -> fmi2Discard (the state cannot be evaluated:
// the importer should retry with a smaller step), ERROR -> fmi2Error, FATAL -> fmi2Fatal; each
// with its message sent to the logger (errors always, warnings and discards when logging is on).
// Every function first checks the call against the state machine (fmu2_states.h): a call out of
// order is answered with fmi2Error and a logged message, and fmi2Error or fmi2Fatal moves the
// instance into the standard's Error or Fatal state.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fmu/fmi2_api.h"
#include "fmu/fmu2_states.h"
#include "io/fmu_format.h"
#include "sinew/sinew.h"

#define SINEW_FMI_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using sinew::FmuVariableKind;
using sinew::fmu2::CallRule;
namespace rules = sinew::fmu2::rules;

struct Component {
    std::string name;
    fmi2CallbackFunctions callbacks{};
    bool logging = false;
    unsigned mode = sinew::fmu2::kInstantiated;  // one of fmu2::Mode
    sinew_model *model = nullptr;
    sinew_instance *instance = nullptr;
    bool constrained = false;  // sinew_project has work to do
    sinew::FmuLayout layout;
    double time = 0;
    std::vector<double> x, u, xdot, y;
    std::vector<double> x_before;  // for the projection check of constrained models
    bool xdot_valid = false, y_valid = false;
    bool project_pending = false;  // x changed by a projection: tell the importer at the event

    Component() = default;
    Component(const Component &) = delete;
    Component &operator=(const Component &) = delete;
    ~Component() {
        sinew_instance_free(instance);
        sinew_model_free(model);
    }
};

void log(const Component *c, fmi2Status status, const char *category, const std::string &text) {
    if (!c || !c->callbacks.logger) return;
    const bool always = status == fmi2Error || status == fmi2Fatal;
    if (!always && !c->logging) return;
    c->callbacks.logger(c->callbacks.componentEnvironment, c->name.c_str(), status, category, "%s",
                        text.c_str());
}

// Logs and returns an error; the instance enters the standard's Error (or Fatal) state.
fmi2Status fail(Component *c, fmi2Status status, const std::string &text) {
    log(c, status, status == fmi2Fatal ? "logStatusFatal" : "logStatusError", text);
    if (c && status == fmi2Fatal) c->mode = sinew::fmu2::kFatal;
    if (c && status == fmi2Error && c->mode != sinew::fmu2::kFatal) c->mode = sinew::fmu2::kError;
    return status;
}

// The status of a core call, logged when it is not OK.
fmi2Status report(Component *c, sinew_status s, const char *call) {
    if (s == SINEW_OK) return fmi2OK;  // the hot path builds no message
    const std::string text = std::string(call) + ": " + sinew_last_error(c->instance);
    switch (s) {
        case SINEW_OK:
            return fmi2OK;
        case SINEW_WARNING:
            if (c->logging) log(c, fmi2Warning, "logStatusWarning", text);
            return fmi2Warning;
        case SINEW_DISCARD:
            if (c->logging) log(c, fmi2Discard, "logStatusDiscard", text);
            return fmi2Discard;
        case SINEW_ERROR:
            return fail(c, fmi2Error, text);
        case SINEW_FATAL:
            return fail(c, fmi2Fatal, text);
    }
    return fail(c, fmi2Error, text);
}

// The worst of two statuses (OK < Warning < Discard < Error < Fatal).
fmi2Status worst(fmi2Status a, fmi2Status b) {
    return a > b ? a : b;
}

// fmi2OK when the state machine allows the call in c's state; otherwise the logged answer:
// fmi2Error for a call out of order, fmi2Fatal for every call after a fatal error.
fmi2Status admit(Component *c, const CallRule &rule) {
    if (!c) return fmi2Error;  // no instance, so no logger either
    if (c->mode & rule.allowed) return fmi2OK;
    if (c->mode == sinew::fmu2::kFatal)
        return fail(c, fmi2Fatal,
                    std::string(rule.function) +
                        ": the instance failed fatally earlier; only fmi2FreeInstance is allowed");
    return fail(c, fmi2Error,
                std::string(rule.function) + ": not allowed in state '" +
                    sinew::fmu2::mode_name(c->mode) +
                    "' (allowed in: " + sinew::fmu2::mode_list(rule.allowed) + ")");
}

void invalidate(Component *c) {
    c->xdot_valid = c->y_valid = false;
}

fmi2Status ensure_derivatives(Component *c) {
    if (c->xdot_valid) return fmi2OK;
    fmi2Status st =
        report(c, sinew_derivatives(c->instance, c->time, c->x.data(), c->u.data(), c->xdot.data()),
               "fmi2GetDerivatives");
    c->xdot_valid = st <= fmi2Warning;
    return st;
}

fmi2Status ensure_outputs(Component *c) {
    if (c->y_valid || c->layout.num_outputs == 0) return fmi2OK;
    fmi2Status st =
        report(c, sinew_outputs(c->instance, c->time, c->x.data(), c->u.data(), c->y.data()),
               "fmi2GetReal(outputs)");
    c->y_valid = st <= fmi2Warning;
    return st;
}

// Path of a file:// URI (file:///p, file://localhost/p, file:/p) or a plain path, decoded.
std::string path_of_uri(const std::string &uri) {
    std::string p = uri;
    if (p.compare(0, 16, "file://localhost") == 0) {
        p = p.substr(16);
    } else if (p.compare(0, 7, "file://") == 0) {
        p = p.substr(7);
    } else if (p.compare(0, 5, "file:") == 0) {
        p = p.substr(5);
    }
    std::string out;
    for (size_t i = 0; i < p.size(); ++i) {
        if (p[i] == '%' && i + 2 < p.size() &&
            std::isxdigit(static_cast<unsigned char>(p[i + 1])) &&
            std::isxdigit(static_cast<unsigned char>(p[i + 2]))) {
            out += static_cast<char>(std::stoi(p.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += p[i];
        }
    }
    while (out.size() > 1 && out.back() == '/') out.pop_back();
    return out;
}

std::string file_bytes(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path + ": cannot open file");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// The names fmu_layout needs, from the ABI: an output is a state when a state has its name.
sinew::FmuModelNames model_names(const sinew_model *m) {
    sinew::FmuModelNames names;
    for (int i = 0; i < sinew_num_states(m); ++i) names.states.push_back(sinew_state_name(m, i));
    for (int i = 0; i < sinew_num_inputs(m); ++i) names.inputs.push_back(sinew_input_name(m, i));
    for (int k = 0; k < sinew_num_outputs(m); ++k) {
        names.outputs.push_back(sinew_output_name(m, k));
        names.output_state.push_back(sinew_state_index(m, names.outputs.back().c_str()));
    }
    names.output_feedthrough = sinew_output_feedthrough(m) == 1;
    return names;
}

bool check_count(Component *c, size_t given, size_t expected, const char *call) {
    if (given == expected) return true;
    fail(c, fmi2Error,
         std::string(call) + ": " + std::to_string(given) + " values given, the " + "model has " +
             std::to_string(expected));
    return false;
}

fmi2Status no_variables_of_type(fmi2Component comp, size_t nvr, const CallRule &rule,
                                const char *type) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rule); st != fmi2OK) return st;
    if (nvr == 0) return fmi2OK;
    return fail(c, fmi2Error,
                std::string(rule.function) + ": this FMU has no " + type + " variables");
}

fmi2Status unsupported(fmi2Component comp, const CallRule &rule) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rule); st != fmi2OK) return st;
    return fail(c, fmi2Error, std::string(rule.function) + " is not supported by this FMU");
}

// The log categories of modelDescription.xml, which fmi2SetDebugLogging may name.
bool known_category(const char *name) {
    for (const char *known :
         {"logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal", "logAll"})
        if (name && std::strcmp(name, known) == 0) return true;
    return false;
}

}  // namespace

// ---- common functions ------------------------------------------------------------------

SINEW_FMI_EXPORT const char *fmi2GetTypesPlatform(void) {
    return fmi2TypesPlatform;
}
SINEW_FMI_EXPORT const char *fmi2GetVersion(void) {
    return fmi2Version;
}

SINEW_FMI_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn,
                                                size_t nCategories, const fmi2String categories[]) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kSetDebugLogging); st != fmi2OK) return st;
    if (nCategories > 0 && !categories)
        return fail(c, fmi2Error, "fmi2SetDebugLogging: null categories");
    for (size_t i = 0; i < nCategories; ++i)
        if (!known_category(categories[i]))
            return fail(c, fmi2Error,
                        std::string("fmi2SetDebugLogging: unknown log category '") +
                            (categories[i] ? categories[i] : "(null)") + "'");
    c->logging = loggingOn != fmi2False;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                               fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                               const fmi2CallbackFunctions *functions, fmi2Boolean,
                                               fmi2Boolean loggingOn) {
    std::unique_ptr<Component> c;
    try {
        c = std::make_unique<Component>();
        c->name = instanceName ? instanceName : "";
        if (functions) c->callbacks = *functions;
        c->logging = loggingOn != fmi2False;
        if (fmuType != fmi2ModelExchange) {
            log(c.get(), fmi2Error, "logStatusError",
                "fmi2Instantiate: this FMU supports Model Exchange only, not Co-Simulation");
            return nullptr;
        }
        if (!fmuResourceLocation || !*fmuResourceLocation) {
            log(c.get(), fmi2Error, "logStatusError",
                "fmi2Instantiate: no resource location given (the FMU's resources folder)");
            return nullptr;
        }
        const std::string resources = path_of_uri(fmuResourceLocation);
        const sinew::FmuConfig config =
            sinew::read_fmu_config(resources + "/" + sinew::kFmuConfigFile);
        const std::string model_path = resources + "/" + config.model_file;
        char err[4096] = "";
        if (sinew_model_load_ex(model_path.c_str(), config.load_options.c_str(), &c->model, err,
                                sizeof err) != SINEW_OK) {
            log(c.get(), fmi2Error, "logStatusError", err);
            return nullptr;
        }
        const std::string guid = sinew::fmu_guid(file_bytes(model_path), config.load_options);
        if (!fmuGUID || guid != fmuGUID) {
            log(c.get(), fmi2Error, "logStatusError",
                std::string("fmi2Instantiate: GUID mismatch: the importer gives ") +
                    (fmuGUID ? fmuGUID : "(null)") + ", the model in " + resources + " gives " +
                    guid + " (modelDescription.xml and resources/ do not belong together)");
            return nullptr;
        }
        c->layout = sinew::fmu_layout(model_names(c->model));
        c->constrained = sinew_num_constraints(c->model) > 0;
        if (sinew_instance_new(c->model, &c->instance) != SINEW_OK) {
            log(c.get(), fmi2Error, "logStatusError", "fmi2Instantiate: no instance of the model");
            return nullptr;
        }
        c->x.assign(c->layout.num_states, 0.0);
        c->xdot.assign(c->layout.num_states, 0.0);
        c->x_before.assign(c->layout.num_states, 0.0);
        c->u.assign(c->layout.num_inputs, 0.0);  // the inputs' start values
        c->y.assign(c->layout.num_outputs, 0.0);
        if (sinew_initial_states(c->instance, 0.0, c->x.data()) != SINEW_OK) {
            log(c.get(), fmi2Error, "logStatusError",
                std::string("fmi2Instantiate: initial states: ") + sinew_last_error(c->instance));
            return nullptr;
        }
        return c.release();
    } catch (const std::exception &e) {
        log(c.get(), fmi2Error, "logStatusError", e.what());
        return nullptr;
    } catch (...) {
        log(c.get(), fmi2Error, "logStatusError", "fmi2Instantiate: unknown error");
        return nullptr;
    }
}

SINEW_FMI_EXPORT void fmi2FreeInstance(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (admit(c, rules::kFreeInstance) == fmi2OK) delete c;
}

SINEW_FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean, fmi2Real,
                                                fmi2Real startTime, fmi2Boolean, fmi2Real) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kSetupExperiment); st != fmi2OK) return st;
    if (!std::isfinite(startTime))
        return fail(c, fmi2Error, "fmi2SetupExperiment: start time is not finite");
    c->time = startTime;
    invalidate(c);
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kEnterInitializationMode); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kInitialization;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kExitInitializationMode); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kEvent;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2Terminate(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kTerminate); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kTerminated;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2Reset(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kReset); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kInstantiated;
    c->time = 0;
    std::fill(c->u.begin(), c->u.end(), 0.0);
    invalidate(c);
    c->project_pending = false;
    if (sinew_initial_states(c->instance, 0.0, c->x.data()) != SINEW_OK)
        return fail(c, fmi2Error,
                    std::string("fmi2Reset: initial states: ") + sinew_last_error(c->instance));
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[],
                                        size_t nvr, fmi2Real value[]) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kGetReal); st != fmi2OK) return st;
    if (nvr > 0 && (!vr || !value)) return fail(c, fmi2Error, "fmi2GetReal: null argument");
    fmi2Status status = fmi2OK;
    const auto &vars = c->layout.variables;
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= vars.size())
            return fail(c, fmi2Error,
                        "fmi2GetReal: unknown value reference " + std::to_string(vr[i]));
        const sinew::FmuVariable &v = vars[vr[i]];
        switch (v.kind) {
            case FmuVariableKind::State:
                value[i] = c->x[v.index];
                break;
            case FmuVariableKind::Input:
                value[i] = c->u[v.index];
                break;
            case FmuVariableKind::Derivative:
                status = worst(status, ensure_derivatives(c));
                if (status > fmi2Warning) return status;
                value[i] = c->xdot[v.index];
                break;
            case FmuVariableKind::Output:
                status = worst(status, ensure_outputs(c));
                if (status > fmi2Warning) return status;
                value[i] = c->y[v.index];
                break;
        }
    }
    return status;
}

SINEW_FMI_EXPORT fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Real value[]) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kSetReal); st != fmi2OK) return st;
    if (nvr > 0 && (!vr || !value)) return fail(c, fmi2Error, "fmi2SetReal: null argument");
    const auto &vars = c->layout.variables;
    const bool before_init = c->mode & (sinew::fmu2::kInstantiated | sinew::fmu2::kInitialization);
    for (size_t i = 0; i < nvr; ++i) {
        if (vr[i] >= vars.size())
            return fail(c, fmi2Error,
                        "fmi2SetReal: unknown value reference " + std::to_string(vr[i]));
        const sinew::FmuVariable &v = vars[vr[i]];
        if (v.kind == FmuVariableKind::Input) {
            c->u[v.index] = value[i];
        } else if (v.kind == FmuVariableKind::State && before_init) {
            c->x[v.index] = value[i];  // a start value (initial="exact")
        } else {
            return fail(c, fmi2Error,
                        "fmi2SetReal: '" + v.name +
                            "' cannot be set here (only inputs, and state start "
                            "values before initialization ends)");
        }
    }
    if (nvr > 0) invalidate(c);
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetInteger(fmi2Component comp, const fmi2ValueReference[],
                                           size_t nvr, fmi2Integer[]) {
    return no_variables_of_type(comp, nvr, rules::kGetInteger, "Integer");
}
SINEW_FMI_EXPORT fmi2Status fmi2GetBoolean(fmi2Component comp, const fmi2ValueReference[],
                                           size_t nvr, fmi2Boolean[]) {
    return no_variables_of_type(comp, nvr, rules::kGetBoolean, "Boolean");
}
SINEW_FMI_EXPORT fmi2Status fmi2GetString(fmi2Component comp, const fmi2ValueReference[],
                                          size_t nvr, fmi2String[]) {
    return no_variables_of_type(comp, nvr, rules::kGetString, "String");
}
SINEW_FMI_EXPORT fmi2Status fmi2SetInteger(fmi2Component comp, const fmi2ValueReference[],
                                           size_t nvr, const fmi2Integer[]) {
    return no_variables_of_type(comp, nvr, rules::kSetInteger, "Integer");
}
SINEW_FMI_EXPORT fmi2Status fmi2SetBoolean(fmi2Component comp, const fmi2ValueReference[],
                                           size_t nvr, const fmi2Boolean[]) {
    return no_variables_of_type(comp, nvr, rules::kSetBoolean, "Boolean");
}
SINEW_FMI_EXPORT fmi2Status fmi2SetString(fmi2Component comp, const fmi2ValueReference[],
                                          size_t nvr, const fmi2String[]) {
    return no_variables_of_type(comp, nvr, rules::kSetString, "String");
}

SINEW_FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *) {
    return unsupported(c, rules::kGetFMUstate);
}
SINEW_FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) {
    return unsupported(c, rules::kSetFMUstate);
}
SINEW_FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *) {
    return unsupported(c, rules::kFreeFMUstate);
}
SINEW_FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t *) {
    return unsupported(c, rules::kSerializedFMUstateSize);
}
SINEW_FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[],
                                                  size_t) {
    return unsupported(c, rules::kSerializeFMUstate);
}
SINEW_FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t,
                                                    fmi2FMUstate *) {
    return unsupported(c, rules::kDeSerializeFMUstate);
}
SINEW_FMI_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                         const fmi2ValueReference[], size_t,
                                                         const fmi2ValueReference[], size_t,
                                                         const fmi2Real[], fmi2Real[]) {
    return unsupported(c, rules::kGetDirectionalDerivative);
}

// ---- Model Exchange --------------------------------------------------------------------

SINEW_FMI_EXPORT fmi2Status fmi2EnterEventMode(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kEnterEventMode); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kEvent;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kNewDiscreteStates); st != fmi2OK) return st;
    if (!info) return fail(c, fmi2Error, "fmi2NewDiscreteStates: null event info");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = c->project_pending ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0;
    c->project_pending = false;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kEnterContinuousTimeMode); st != fmi2OK) return st;
    c->mode = sinew::fmu2::kContinuous;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean,
                                                        fmi2Boolean *enterEventMode,
                                                        fmi2Boolean *terminateSimulation) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kCompletedIntegratorStep); st != fmi2OK) return st;
    if (!enterEventMode || !terminateSimulation)
        return fail(c, fmi2Error, "fmi2CompletedIntegratorStep: null output argument");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    if (!c->constrained) return fmi2OK;
    // Constrained models: move x back onto the constraint manifold at each step; if that moved
    // it, ask for an event so the importer reads the states again.
    std::copy(c->x.begin(), c->x.end(), c->x_before.begin());
    fmi2Status st = report(c, sinew_project(c->instance, c->time, c->x.data(), 1e-10),
                           "fmi2CompletedIntegratorStep");
    if (st > fmi2Warning) return st;
    if (c->x_before != c->x) {
        invalidate(c);
        c->project_pending = true;
        *enterEventMode = fmi2True;
    }
    return st;
}

SINEW_FMI_EXPORT fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real time) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kSetTime); st != fmi2OK) return st;
    if (!std::isfinite(time)) return fail(c, fmi2Error, "fmi2SetTime: time is not finite");
    if (time != c->time) invalidate(c);
    c->time = time;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[],
                                                    size_t nx) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kSetContinuousStates); st != fmi2OK) return st;
    if (!check_count(c, nx, c->x.size(), "fmi2SetContinuousStates")) return fmi2Error;
    if (nx > 0 && !x) return fail(c, fmi2Error, "fmi2SetContinuousStates: null x");
    std::copy(x, x + nx, c->x.begin());
    invalidate(c);
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t nx) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kGetContinuousStates); st != fmi2OK) return st;
    if (!check_count(c, nx, c->x.size(), "fmi2GetContinuousStates")) return fmi2Error;
    if (nx > 0 && !x) return fail(c, fmi2Error, "fmi2GetContinuousStates: null x");
    std::copy(c->x.begin(), c->x.end(), x);
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real xdot[], size_t nx) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kGetDerivatives); st != fmi2OK) return st;
    if (!check_count(c, nx, c->x.size(), "fmi2GetDerivatives")) return fmi2Error;
    if (nx > 0 && !xdot) return fail(c, fmi2Error, "fmi2GetDerivatives: null xdot");
    fmi2Status st = ensure_derivatives(c);
    if (st <= fmi2Warning) std::copy(c->xdot.begin(), c->xdot.end(), xdot);
    return st;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real[], size_t ni) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kGetEventIndicators); st != fmi2OK) return st;
    if (!check_count(c, ni, 0, "fmi2GetEventIndicators")) return fmi2Error;
    return fmi2OK;
}

SINEW_FMI_EXPORT fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real x[],
                                                              size_t nx) {
    auto *c = static_cast<Component *>(comp);
    if (fmi2Status st = admit(c, rules::kGetNominalsOfContinuousStates); st != fmi2OK) return st;
    if (!check_count(c, nx, c->x.size(), "fmi2GetNominalsOfContinuousStates")) return fmi2Error;
    if (nx > 0 && !x) return fail(c, fmi2Error, "fmi2GetNominalsOfContinuousStates: null x");
    std::fill(x, x + nx, 1.0);
    return fmi2OK;
}
