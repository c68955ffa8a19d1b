/* The FMU's state machine from the outside: an unpacked FMU's binary is dlopened and driven
 * through calls out of order, null pointers and wrong sizes; each must return fmi2Error (or
 * NULL for fmi2Instantiate) and send a message naming the function to the logger. Then a normal
 * Model Exchange sequence must still run (OK at every call, finite derivatives, states moving).
 * Compiled at test time by tests/script_fmu_calls.sh, against the FMI standard's own
 * fmi2FunctionTypes.h when the reference collection has it, else against Sinew's fmi2_api.h.
 * Usage: fmi2_call_order UNPACKED_DIR MODEL_IDENTIFIER GUID NUMBER_OF_STATES */
#if defined(SINEW_OWN_FMI2_HEADER)
#include "fmi2_api.h"
#else
#include "fmi2FunctionTypes.h"
#endif

#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct {
    int messages;
    char last[2048];
} sink;

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    (void)instance;
    (void)status;
    (void)category;
    va_start(args, message);
    vsnprintf(sink.last, sizeof sink.last, message, args);
    va_end(args);
    ++sink.messages;
}

static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2SetupExperimentTYPE *setup_experiment;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2EnterEventModeTYPE *enter_event;
    fmi2NewDiscreteStatesTYPE *new_discrete_states;
    fmi2EnterContinuousTimeModeTYPE *enter_continuous;
    fmi2CompletedIntegratorStepTYPE *completed_step;
    fmi2SetTimeTYPE *set_time;
    fmi2SetContinuousStatesTYPE *set_states;
    fmi2GetContinuousStatesTYPE *get_states;
    fmi2GetDerivativesTYPE *get_derivatives;
    fmi2GetEventIndicatorsTYPE *get_event_indicators;
    fmi2GetNominalsOfContinuousStatesTYPE *get_nominals;
} fmu;

static const char *guid, *resources;
static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
static int checks, failures;
enum { kMaxStates = 256 };
static size_t nx; /* number of continuous states, from modelDescription.xml */

static void *symbol(void *lib, const char *name) {
    void *f = dlsym(lib, name);
    if (!f) {
        fprintf(stderr, "FAILED: the binary lacks %s\n", name);
        exit(1);
    }
    return f;
}

static void load(const char *so) {
    void *lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "FAILED: dlopen %s: %s\n", so, dlerror());
        exit(1);
    }
#define LOAD(field, name) *(void **)(&fmu.field) = symbol(lib, name)
    LOAD(instantiate, "fmi2Instantiate");
    LOAD(free_instance, "fmi2FreeInstance");
    LOAD(set_debug_logging, "fmi2SetDebugLogging");
    LOAD(setup_experiment, "fmi2SetupExperiment");
    LOAD(enter_init, "fmi2EnterInitializationMode");
    LOAD(exit_init, "fmi2ExitInitializationMode");
    LOAD(terminate, "fmi2Terminate");
    LOAD(reset, "fmi2Reset");
    LOAD(get_real, "fmi2GetReal");
    LOAD(set_real, "fmi2SetReal");
    LOAD(get_integer, "fmi2GetInteger");
    LOAD(enter_event, "fmi2EnterEventMode");
    LOAD(new_discrete_states, "fmi2NewDiscreteStates");
    LOAD(enter_continuous, "fmi2EnterContinuousTimeMode");
    LOAD(completed_step, "fmi2CompletedIntegratorStep");
    LOAD(set_time, "fmi2SetTime");
    LOAD(set_states, "fmi2SetContinuousStates");
    LOAD(get_states, "fmi2GetContinuousStates");
    LOAD(get_derivatives, "fmi2GetDerivatives");
    LOAD(get_event_indicators, "fmi2GetEventIndicators");
    LOAD(get_nominals, "fmi2GetNominalsOfContinuousStates");
#undef LOAD
}

static fmi2Component fresh(void) {
    fmi2Component c = fmu.instantiate("calls", fmi2ModelExchange, guid, resources, &callbacks,
                                      fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "FAILED: fmi2Instantiate: %s\n", sink.last);
        exit(1);
    }
    return c;
}

/* Brings a fresh instance to `mode`: 0 instantiated, 1 initialization, 2 event, 3 continuous,
 * 4 terminated. */
static fmi2Component in_mode(int mode) {
    fmi2EventInfo info;
    fmi2Component c = fresh();
    int ok = 1;
    if (mode >= 1) ok &= fmu.enter_init(c) == fmi2OK;
    if (mode >= 2) ok &= fmu.exit_init(c) == fmi2OK && fmu.new_discrete_states(c, &info) == fmi2OK;
    if (mode >= 3) ok &= fmu.enter_continuous(c) == fmi2OK;
    if (mode >= 4) ok &= fmu.terminate(c) == fmi2OK;
    if (!ok) {
        fprintf(stderr, "FAILED: could not reach mode %d: %s\n", mode, sink.last);
        exit(1);
    }
    return c;
}

/* The call returned fmi2Error and logged a message that names `function` (and `detail`). */
static void expect_error(fmi2Status status, int messages_before, const char *function,
                         const char *detail, const char *what) {
    ++checks;
    if (status != fmi2Error || sink.messages == messages_before || !strstr(sink.last, function) ||
        (detail && !strstr(sink.last, detail))) {
        ++failures;
        printf(
            "FAILED: %s: status %d, %d new messages, last '%s' (wanted fmi2Error and '%s'%s%s)\n",
            what, (int)status, sink.messages - messages_before, sink.last, function,
            detail ? " with " : "", detail ? detail : "");
    } else {
        printf("ok: %s -> fmi2Error: %s\n", what, sink.last);
    }
}

#define EXPECT_ERROR(mode, call, function, detail, what)      \
    do {                                                      \
        fmi2Component c = in_mode(mode);                      \
        int before = sink.messages;                           \
        expect_error((call), before, function, detail, what); \
        fmu.free_instance(c);                                 \
    } while (0)

static void out_of_order(void) {
    double x[kMaxStates];
    fmi2EventInfo info;
    fmi2Boolean enter, stop;
    const char *order = "not allowed in state";
    EXPECT_ERROR(0, fmu.get_derivatives(c, x, nx), "fmi2GetDerivatives", order,
                 "fmi2GetDerivatives before fmi2EnterInitializationMode");
    EXPECT_ERROR(1, fmu.get_derivatives(c, x, nx), "fmi2GetDerivatives", "initialization mode",
                 "fmi2GetDerivatives before fmi2ExitInitializationMode");
    EXPECT_ERROR(1, fmu.set_states(c, x, nx), "fmi2SetContinuousStates", order,
                 "fmi2SetContinuousStates in initialization mode");
    EXPECT_ERROR(4, fmu.set_states(c, x, nx), "fmi2SetContinuousStates", "terminated",
                 "fmi2SetContinuousStates after fmi2Terminate");
    EXPECT_ERROR(4, fmu.set_time(c, 0.5), "fmi2SetTime", "terminated",
                 "fmi2SetTime after fmi2Terminate");
    EXPECT_ERROR(0, fmu.exit_init(c), "fmi2ExitInitializationMode", order,
                 "fmi2ExitInitializationMode without entering it");
    EXPECT_ERROR(1, fmu.enter_init(c), "fmi2EnterInitializationMode", order,
                 "fmi2EnterInitializationMode twice");
    EXPECT_ERROR(1, fmu.setup_experiment(c, fmi2False, 0, 0, fmi2False, 1), "fmi2SetupExperiment",
                 order, "fmi2SetupExperiment in initialization mode");
    EXPECT_ERROR(0, fmu.terminate(c), "fmi2Terminate", order,
                 "fmi2Terminate before initialization");
    EXPECT_ERROR(0, fmu.set_time(c, 0.1), "fmi2SetTime", order, "fmi2SetTime when instantiated");
    EXPECT_ERROR(1, fmu.enter_continuous(c), "fmi2EnterContinuousTimeMode", order,
                 "fmi2EnterContinuousTimeMode in initialization mode");
    EXPECT_ERROR(2, fmu.completed_step(c, fmi2True, &enter, &stop), "fmi2CompletedIntegratorStep",
                 "event mode", "fmi2CompletedIntegratorStep in event mode");
    EXPECT_ERROR(3, fmu.new_discrete_states(c, &info), "fmi2NewDiscreteStates",
                 "continuous-time mode", "fmi2NewDiscreteStates in continuous-time mode");
    EXPECT_ERROR(0, fmu.enter_event(c), "fmi2EnterEventMode", order,
                 "fmi2EnterEventMode when instantiated");
    EXPECT_ERROR(4, fmu.enter_event(c), "fmi2EnterEventMode", order,
                 "fmi2EnterEventMode after fmi2Terminate");
    EXPECT_ERROR(4, fmu.terminate(c), "fmi2Terminate", order, "fmi2Terminate twice");
    EXPECT_ERROR(0, fmu.get_states(c, x, nx), "fmi2GetContinuousStates", order,
                 "fmi2GetContinuousStates when instantiated");
}

static void bad_arguments(void) {
    double x[kMaxStates];
    fmi2ValueReference vr = 0, unknown = 1000000;
    fmi2Integer i;
    fmi2Boolean enter;
    const fmi2String no_such[] = {"logNoSuchCategory"};
    EXPECT_ERROR(3, fmu.get_real(c, NULL, 1, x), "fmi2GetReal", "null", "fmi2GetReal, null vr");
    EXPECT_ERROR(3, fmu.get_real(c, &vr, 1, NULL), "fmi2GetReal", "null",
                 "fmi2GetReal, null values");
    EXPECT_ERROR(3, fmu.set_real(c, &vr, 1, NULL), "fmi2SetReal", "null",
                 "fmi2SetReal, null values");
    EXPECT_ERROR(3, fmu.get_real(c, &unknown, 1, x), "fmi2GetReal", "1000000",
                 "fmi2GetReal, unknown value reference");
    EXPECT_ERROR(3, fmu.set_real(c, &vr, 1, x), "fmi2SetReal", "cannot be set",
                 "fmi2SetReal of a state in continuous-time mode");
    EXPECT_ERROR(3, fmu.get_integer(c, &vr, 1, &i), "fmi2GetInteger", "Integer",
                 "fmi2GetInteger of an FMU without integers");
    EXPECT_ERROR(3, fmu.get_states(c, NULL, nx), "fmi2GetContinuousStates", "null",
                 "fmi2GetContinuousStates, null x");
    EXPECT_ERROR(3, fmu.set_states(c, NULL, nx), "fmi2SetContinuousStates", "null",
                 "fmi2SetContinuousStates, null x");
    EXPECT_ERROR(3, fmu.get_derivatives(c, NULL, nx), "fmi2GetDerivatives", "null",
                 "fmi2GetDerivatives, null xdot");
    EXPECT_ERROR(3, fmu.get_derivatives(c, x, nx - 1), "fmi2GetDerivatives", "values given",
                 "fmi2GetDerivatives, nx one short");
    EXPECT_ERROR(3, fmu.set_states(c, x, nx + 1), "fmi2SetContinuousStates", "values given",
                 "fmi2SetContinuousStates, nx one too many");
    EXPECT_ERROR(3, fmu.get_states(c, x, 0), "fmi2GetContinuousStates", "values given",
                 "fmi2GetContinuousStates, nx 0");
    EXPECT_ERROR(3, fmu.get_event_indicators(c, x, 1), "fmi2GetEventIndicators", "values given",
                 "fmi2GetEventIndicators, ni 1 of 0");
    EXPECT_ERROR(2, fmu.new_discrete_states(c, NULL), "fmi2NewDiscreteStates", "null",
                 "fmi2NewDiscreteStates, null event info");
    EXPECT_ERROR(3, fmu.completed_step(c, fmi2True, &enter, NULL), "fmi2CompletedIntegratorStep",
                 "null", "fmi2CompletedIntegratorStep, null terminateSimulation");
    EXPECT_ERROR(0, fmu.set_debug_logging(c, fmi2True, 1, NULL), "fmi2SetDebugLogging", "null",
                 "fmi2SetDebugLogging, null categories");
    EXPECT_ERROR(0, fmu.set_debug_logging(c, fmi2True, 1, no_such), "fmi2SetDebugLogging",
                 "logNoSuchCategory", "fmi2SetDebugLogging, unknown category");
    EXPECT_ERROR(0, fmu.setup_experiment(c, fmi2False, 0, NAN, fmi2False, 1), "fmi2SetupExperiment",
                 "finite", "fmi2SetupExperiment, NaN start time");
}

static void check(int ok, const char *what) {
    ++checks;
    if (!ok) {
        ++failures;
        printf("FAILED: %s (last message '%s')\n", what, sink.last);
    } else {
        printf("ok: %s\n", what);
    }
}

/* After an error the instance is in the Error state: only reads, fmi2Reset and fmi2FreeInstance
 * are allowed; fmi2Reset brings it back to a usable instance. */
static void error_state(void) {
    double x[kMaxStates];
    fmi2Component c = in_mode(3);
    int before = sink.messages;
    check(fmu.get_derivatives(c, x, nx + 1) == fmi2Error, "a wrong nx puts the instance in error");
    check(fmu.get_states(c, x, nx) == fmi2OK, "fmi2GetContinuousStates is allowed in error");
    before = sink.messages;
    expect_error(fmu.set_time(c, 0.1), before, "fmi2SetTime", "'error'",
                 "fmi2SetTime in the error state");
    check(fmu.reset(c) == fmi2OK, "fmi2Reset from error");
    check(fmu.enter_init(c) == fmi2OK && fmu.exit_init(c) == fmi2OK,
          "initialization again after fmi2Reset");
    fmu.free_instance(c);
}

static void null_instance(void) {
    double x[1];
    fmi2EventInfo info;
    check(fmu.enter_init(NULL) == fmi2Error && fmu.get_derivatives(NULL, x, 1) == fmi2Error &&
              fmu.set_time(NULL, 0) == fmi2Error &&
              fmu.new_discrete_states(NULL, &info) == fmi2Error &&
              fmu.terminate(NULL) == fmi2Error && fmu.reset(NULL) == fmi2Error,
          "every call on a null instance returns fmi2Error");
    fmu.free_instance(NULL);
}

static void bad_instantiation(void) {
    int before = sink.messages;
    fmi2Component c = fmu.instantiate("calls", fmi2CoSimulation, guid, resources, &callbacks,
                                      fmi2False, fmi2False);
    check(!c && sink.messages > before && strstr(sink.last, "Model Exchange"),
          "fmi2Instantiate for Co-Simulation: NULL, logged");
    before = sink.messages;
    c = fmu.instantiate("calls", fmi2ModelExchange, "{not-the-guid}", resources, &callbacks,
                        fmi2False, fmi2False);
    check(!c && sink.messages > before && strstr(sink.last, "GUID"),
          "fmi2Instantiate with another GUID: NULL, logged");
}

/* The normal sequence: explicit Euler, 100 steps of 10 us (the fibres are stiff), every call OK. */
static void normal_sequence(void) {
    double x[kMaxStates], x0[kMaxStates], xdot[kMaxStates];
    fmi2EventInfo info;
    fmi2Boolean enter = fmi2False, stop = fmi2False;
    fmi2Component c = fresh();
    int ok = fmu.setup_experiment(c, fmi2False, 0, 0, fmi2True, 1) == fmi2OK &&
             fmu.enter_init(c) == fmi2OK && fmu.exit_init(c) == fmi2OK &&
             fmu.new_discrete_states(c, &info) == fmi2OK && fmu.enter_continuous(c) == fmi2OK &&
             fmu.get_states(c, x, nx) == fmi2OK;
    size_t k, step;
    double moved = 0;
    memcpy(x0, x, nx * sizeof x[0]);
    for (step = 1; ok && step <= 100; ++step) {
        fmi2Status sd = fmu.get_derivatives(c, xdot, nx);
        if (sd > fmi2Warning) printf("step %zu status %d\n", step, (int)sd);
        ok = sd <= fmi2Warning;
        for (k = 0; ok && k < nx; ++k) {
            ok = isfinite(xdot[k]);
            x[k] += 1e-5 * xdot[k];
        }
        ok = ok && fmu.set_time(c, 1e-5 * (double)step) == fmi2OK &&
             fmu.set_states(c, x, nx) == fmi2OK &&
             fmu.completed_step(c, fmi2True, &enter, &stop) == fmi2OK && !stop;
        if (ok && enter)
            ok = fmu.enter_event(c) == fmi2OK && fmu.new_discrete_states(c, &info) == fmi2OK &&
                 fmu.enter_continuous(c) == fmi2OK && fmu.get_states(c, x, nx) == fmi2OK;
    }
    for (k = 0; k < nx; ++k) moved += fabs(x[k] - x0[k]);
    check(ok, "a normal sequence: 100 Euler steps of 10 us, every call OK, finite derivatives");
    check(moved > 0, "the states moved");
    check(fmu.terminate(c) == fmi2OK, "fmi2Terminate in continuous-time mode");
    check(fmu.get_derivatives(c, xdot, nx) == fmi2OK, "fmi2GetDerivatives after fmi2Terminate");
    fmu.free_instance(c);
}

int main(int argc, char **argv) {
    char so[4096], uri[4096];
    double nominals[kMaxStates];
    fmi2Component c;
    if (argc != 5 || atoi(argv[4]) < 2 || atoi(argv[4]) >= kMaxStates) {
        fprintf(stderr, "usage: %s UNPACKED_DIR MODEL_IDENTIFIER GUID NUMBER_OF_STATES (2..%d)\n",
                argv[0], kMaxStates - 1);
        return 2;
    }
    nx = (size_t)atoi(argv[4]);
    snprintf(so, sizeof so, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    guid = argv[3];
    resources = uri;
    load(so);
    c = fresh();
    check(fmu.get_nominals(c, nominals, nx) == fmi2OK && nominals[0] == 1.0,
          "fmi2GetNominalsOfContinuousStates when instantiated");
    fmu.free_instance(c);
    out_of_order();
    bad_arguments();
    error_state();
    null_instance();
    bad_instantiation();
    normal_sequence();
    printf("%d checks, %d failed\n", checks, failures);
    return failures == 0 && checks > 0 ? 0 : 1;
}
