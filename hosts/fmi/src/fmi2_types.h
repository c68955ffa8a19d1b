// The part of the FMI 2.0 C interface this importer calls, declared from the standard
// (Modelica Association, FMI 2.0, sections 2.1.2-2.1.4 and 3.2), for builds without the
// standard's own headers. It is the importer's own, so a mistake in the FMU binary's header
// (src/fmu/fmi2_api.h) shows as a failed call here instead of hiding behind a shared typo. When
// the standard's headers are found, the build uses them instead (fmi2FunctionTypes.h).
#pragma once
#include <cstddef>

extern "C" {
// Platform types of the "default" platform.
typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Boolean;
typedef const char *fmi2String;
}
constexpr fmi2Boolean fmi2True = 1;
constexpr fmi2Boolean fmi2False = 0;

extern "C" {
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;

// The callbacks an importer hands to fmi2Instantiate, in the standard's member order.
typedef struct {
    void (*logger)(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...);
    void *(*allocateMemory)(std::size_t count, std::size_t size);
    void (*freeMemory)(void *object);
    void (*stepFinished)(fmi2ComponentEnvironment env, fmi2Status status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

// What fmi2NewDiscreteStates reports, in the standard's member order.
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;
}

// The function types the importer looks up with dlsym, by the standard's names.
using fmi2GetVersionTYPE = const char *();
using fmi2GetTypesPlatformTYPE = const char *();
using fmi2InstantiateTYPE = fmi2Component(fmi2String instance, fmi2Type kind, fmi2String guid,
                                          fmi2String resource_uri,
                                          const fmi2CallbackFunctions *callbacks,
                                          fmi2Boolean visible, fmi2Boolean logging_on);
using fmi2FreeInstanceTYPE = void(fmi2Component);
using fmi2SetDebugLoggingTYPE = fmi2Status(fmi2Component, fmi2Boolean logging_on,
                                           std::size_t num_categories,
                                           const fmi2String categories[]);
using fmi2SetupExperimentTYPE = fmi2Status(fmi2Component, fmi2Boolean tolerance_defined,
                                           fmi2Real tolerance, fmi2Real start,
                                           fmi2Boolean stop_defined, fmi2Real stop);
using fmi2EnterInitializationModeTYPE = fmi2Status(fmi2Component);
using fmi2ExitInitializationModeTYPE = fmi2Status(fmi2Component);
using fmi2TerminateTYPE = fmi2Status(fmi2Component);
using fmi2GetRealTYPE = fmi2Status(fmi2Component, const fmi2ValueReference refs[],
                                   std::size_t count, fmi2Real values[]);
using fmi2SetRealTYPE = fmi2Status(fmi2Component, const fmi2ValueReference refs[],
                                   std::size_t count, const fmi2Real values[]);
// Model Exchange.
using fmi2EnterEventModeTYPE = fmi2Status(fmi2Component);
using fmi2NewDiscreteStatesTYPE = fmi2Status(fmi2Component, fmi2EventInfo *info);
using fmi2EnterContinuousTimeModeTYPE = fmi2Status(fmi2Component);
using fmi2CompletedIntegratorStepTYPE = fmi2Status(fmi2Component, fmi2Boolean no_set_state_prior,
                                                   fmi2Boolean *enter_event_mode,
                                                   fmi2Boolean *terminate_simulation);
using fmi2SetTimeTYPE = fmi2Status(fmi2Component, fmi2Real time);
using fmi2SetContinuousStatesTYPE = fmi2Status(fmi2Component, const fmi2Real x[], std::size_t n);
using fmi2GetDerivativesTYPE = fmi2Status(fmi2Component, fmi2Real derivatives[], std::size_t n);
using fmi2GetEventIndicatorsTYPE = fmi2Status(fmi2Component, fmi2Real indicators[],
                                              std::size_t n);
using fmi2GetContinuousStatesTYPE = fmi2Status(fmi2Component, fmi2Real x[], std::size_t n);
