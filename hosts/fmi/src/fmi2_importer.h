// A small FMI 2.0 Model Exchange importer: unpacks an FMU (stored zip entries), reads its
// modelDescription.xml, loads binaries/linux64/<id>.so with dlopen, and integrates it with an
// embedded Dormand-Prince 5(4) method with error control, setting the inputs from a ControlSet
// (or their start values). It is written against the FMI standard only: it knows nothing of
// Sinew's internals beyond what modelDescription.xml says.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(SINEW_FMI2_STANDARD_HEADERS)
#include "fmi2FunctionTypes.h"  // the standard's own, when the build found them
#else
#include "fmi2_types.h"  // the importer's own, from the standard
#endif

namespace fmihost {

// Thrown for every failure; the message names the file, the call and the FMU's own message.
struct ImportError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Extracts every entry of a zip archive (stored, i.e. uncompressed, entries; CRC-checked) into
// dir, creating folders. Rejects absolute names and "..".
void unzip_stored(const std::string &zip_path, const std::string &dir);

struct Variable {
    std::string name;
    fmi2ValueReference vr = 0;
    std::string causality;  // parameter, input, output, local, ...
    bool has_start = false;
    double start = 0;
    int derivative_of = 0;  // 1-based index of the state this is the derivative of, 0 if none
};

struct Description {
    std::string fmi_version, model_name, guid, model_identifier;
    std::vector<Variable> variables;  // in file order (index i+1)
    std::vector<int> states;          // indices into variables, in continuous-state order
    std::vector<int> derivatives;     // indices into variables, same order
    std::vector<int> inputs;
    std::vector<int> outputs;
    int number_of_event_indicators = 0;
};

Description read_description(const std::string &path);

// The loaded binary and its functions.
struct Binary {
    void *handle = nullptr;
    fmi2InstantiateTYPE *instantiate = nullptr;
    fmi2FreeInstanceTYPE *free_instance = nullptr;
    fmi2SetDebugLoggingTYPE *set_debug_logging = nullptr;
    fmi2SetupExperimentTYPE *setup_experiment = nullptr;
    fmi2EnterInitializationModeTYPE *enter_initialization_mode = nullptr;
    fmi2ExitInitializationModeTYPE *exit_initialization_mode = nullptr;
    fmi2TerminateTYPE *terminate = nullptr;
    fmi2GetRealTYPE *get_real = nullptr;
    fmi2SetRealTYPE *set_real = nullptr;
    fmi2EnterEventModeTYPE *enter_event_mode = nullptr;
    fmi2NewDiscreteStatesTYPE *new_discrete_states = nullptr;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous_time_mode = nullptr;
    fmi2CompletedIntegratorStepTYPE *completed_integrator_step = nullptr;
    fmi2SetTimeTYPE *set_time = nullptr;
    fmi2SetContinuousStatesTYPE *set_continuous_states = nullptr;
    fmi2GetContinuousStatesTYPE *get_continuous_states = nullptr;
    fmi2GetDerivativesTYPE *get_derivatives = nullptr;
    fmi2GetEventIndicatorsTYPE *get_event_indicators = nullptr;
    fmi2GetVersionTYPE *get_version = nullptr;
    fmi2GetTypesPlatformTYPE *get_types_platform = nullptr;

    explicit Binary(const std::string &so_path);
    ~Binary();
    Binary(const Binary &) = delete;
    Binary &operator=(const Binary &) = delete;
};

struct RunOptions {
    double start = 0, stop = 1;
    double tolerance = 1e-10;       // relative and absolute
    double report_interval = 0.01;  // rows of the result at these times (and at start, stop)
    double max_step = 0;            // 0: none
    double initial_step = 1e-6;
    long max_steps = 10000000;
    bool logging = false;      // the FMU's debug logging
    std::string resource_uri;  // empty: file://<unpacked>/resources
    // Inputs as functions of time by input name; inputs not given keep their start values.
    std::function<bool(const std::string &name, std::function<double(double)> &u)> input_source;
};

struct RunResult {
    std::vector<std::string> state_names;
    std::vector<std::vector<double>> rows;  // time, then the states
    long steps = 0, rejected = 0, discarded = 0, evaluations = 0, warnings = 0;
};

// Instantiates the FMU unpacked in dir (its description already read) and integrates it.
// Throws ImportError with the FMU's logged message when a call fails.
RunResult run(const std::string &dir, const Description &d, const RunOptions &o);

}  // namespace fmihost
