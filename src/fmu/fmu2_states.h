// The FMI 2.0 Model Exchange state machine of one fmi2Component: its states, and for each
// fmi2* function the states it may be called in (FMI 2.0.5, section 3.2.3, the table beside
// the state-machine figure). A call in any other state is answered with fmi2Error and a logged
// message. Every function that returns fmi2Error puts the instance in Error, fmi2Fatal in Fatal
// (FMI 2.0.5, section 2.1.3).
#pragma once
#include <string>

namespace sinew::fmu2 {

enum Mode : unsigned {
    kInstantiated = 1u << 0,
    kInitialization = 1u << 1,
    kEvent = 1u << 2,
    kContinuous = 1u << 3,
    kTerminated = 1u << 4,
    kError = 1u << 5,
    kFatal = 1u << 6,
};

// One row of the table: a function and the states (a set of Mode bits) it is allowed in.
struct CallRule {
    const char *function;
    unsigned allowed;
};

namespace rules {
constexpr unsigned kLive =
    kInstantiated | kInitialization | kEvent | kContinuous | kTerminated | kError;
constexpr unsigned kReadable = kInitialization | kEvent | kContinuous | kTerminated | kError;
constexpr unsigned kWritable = kInstantiated | kInitialization | kEvent | kContinuous;

constexpr CallRule kSetDebugLogging{"fmi2SetDebugLogging", kLive};
// The standard allows no call after fmi2Fatal; freeing is still accepted so nothing leaks.
constexpr CallRule kFreeInstance{"fmi2FreeInstance", kLive | kFatal};
constexpr CallRule kSetupExperiment{"fmi2SetupExperiment", kInstantiated};
constexpr CallRule kEnterInitializationMode{"fmi2EnterInitializationMode", kInstantiated};
constexpr CallRule kExitInitializationMode{"fmi2ExitInitializationMode", kInitialization};
constexpr CallRule kTerminate{"fmi2Terminate", kEvent | kContinuous};
constexpr CallRule kReset{"fmi2Reset", kLive};
constexpr CallRule kGetReal{"fmi2GetReal", kReadable};
constexpr CallRule kGetInteger{"fmi2GetInteger", kReadable};
constexpr CallRule kGetBoolean{"fmi2GetBoolean", kReadable};
constexpr CallRule kGetString{"fmi2GetString", kReadable};
constexpr CallRule kSetReal{"fmi2SetReal", kWritable};
constexpr CallRule kSetInteger{"fmi2SetInteger", kWritable};
constexpr CallRule kSetBoolean{"fmi2SetBoolean", kWritable};
constexpr CallRule kSetString{"fmi2SetString", kWritable};
constexpr CallRule kGetFMUstate{"fmi2GetFMUstate", kLive};
constexpr CallRule kSetFMUstate{"fmi2SetFMUstate", kLive};
constexpr CallRule kFreeFMUstate{"fmi2FreeFMUstate", kLive};
constexpr CallRule kSerializedFMUstateSize{"fmi2SerializedFMUstateSize", kLive};
constexpr CallRule kSerializeFMUstate{"fmi2SerializeFMUstate", kLive};
constexpr CallRule kDeSerializeFMUstate{"fmi2DeSerializeFMUstate", kLive};
constexpr CallRule kGetDirectionalDerivative{"fmi2GetDirectionalDerivative", kReadable};
constexpr CallRule kEnterEventMode{"fmi2EnterEventMode", kEvent | kContinuous};
constexpr CallRule kNewDiscreteStates{"fmi2NewDiscreteStates", kEvent};
constexpr CallRule kEnterContinuousTimeMode{"fmi2EnterContinuousTimeMode", kEvent};
constexpr CallRule kCompletedIntegratorStep{"fmi2CompletedIntegratorStep", kContinuous};
constexpr CallRule kSetTime{"fmi2SetTime", kEvent | kContinuous};
constexpr CallRule kSetContinuousStates{"fmi2SetContinuousStates", kContinuous};
constexpr CallRule kGetEventIndicators{"fmi2GetEventIndicators", kReadable};
constexpr CallRule kGetContinuousStates{"fmi2GetContinuousStates", kReadable};
constexpr CallRule kGetDerivatives{"fmi2GetDerivatives",
                                   kEvent | kContinuous | kTerminated | kError};
constexpr CallRule kGetNominalsOfContinuousStates{
    "fmi2GetNominalsOfContinuousStates",
    kInstantiated | kEvent | kContinuous | kTerminated | kError};
}  // namespace rules

inline const char *mode_name(unsigned mode) {
    switch (mode) {
        case kInstantiated:
            return "instantiated";
        case kInitialization:
            return "initialization mode";
        case kEvent:
            return "event mode";
        case kContinuous:
            return "continuous-time mode";
        case kTerminated:
            return "terminated";
        case kError:
            return "error";
        case kFatal:
            return "fatal";
    }
    return "unknown";
}

// "event mode, continuous-time mode": the states of a set, for messages.
inline std::string mode_list(unsigned modes) {
    std::string list;
    for (unsigned bit = kInstantiated; bit <= kFatal; bit <<= 1)
        if (modes & bit) list += (list.empty() ? "" : ", ") + std::string(mode_name(bit));
    return list;
}

}  // namespace sinew::fmu2
