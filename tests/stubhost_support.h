// Helpers for the stub host's tests (test_stubhost_*.cpp): the S-function modules the build
// made, a probe into the C ABI library a module links, and a one-call diagram run.
#pragma once
#include <dlfcn.h>

#include <memory>
#include <string>
#include <vector>

#include "blocks.h"
#include "description.h"
#include "diagram.h"
#include "host_error.h"
#include "sfunction_block.h"
#include "test_support.h"

namespace sinew::stubtest {

// sinew_sfun.c over the stand-in library (one test ODE); always built.
inline std::string fake_module() {
    return SINEW_STUB_FAKE_SFUNCTION;
}

// sinew_sfun.c over the real libsinew; "" when the build had no libsinew target.
inline std::string real_module() {
#ifdef SINEW_STUB_SFUNCTION
    return SINEW_STUB_SFUNCTION;
#else
    return "";
#endif
}

// The C ABI of the library a module links, found through the module's own dependencies.
class AbiProbe {
  public:
    explicit AbiProbe(const std::string &module) {
        handle_ = dlopen(module.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
        if (handle_ == nullptr) return;
        load_ = reinterpret_cast<LoadFn>(dlsym(handle_, "sinew_model_load_ex"));
        free_ = reinterpret_cast<FreeFn>(dlsym(handle_, "sinew_model_free"));
        inputs_ = reinterpret_cast<CountFn>(dlsym(handle_, "sinew_num_inputs"));
        states_ = reinterpret_cast<CountFn>(dlsym(handle_, "sinew_num_states"));
    }
    ~AbiProbe() {
        if (handle_) dlclose(handle_);
    }
    bool ok() const { return load_ && free_ && inputs_ && states_; }
    // The load message for a file (empty if it loads).
    std::string load_error(const std::string &path) const {
        void *m = nullptr;
        char err[4096] = {0};
        int status = load_(path.c_str(), nullptr, &m, err, sizeof err);
        if (m) free_(m);
        return status >= 3 ? std::string(err) : std::string();
    }
    // Number of inputs (-1 if the model does not load) and of states.
    int num_inputs(const std::string &path) const { return count(path, inputs_); }
    int num_states(const std::string &path) const { return count(path, states_); }

  private:
    using LoadFn = int (*)(const char *, const char *, void **, char *, size_t);
    using FreeFn = void (*)(void *);
    using CountFn = int (*)(const void *);
    int count(const std::string &path, CountFn fn) const {
        void *m = nullptr;
        char err[4096] = {0};
        if (load_(path.c_str(), nullptr, &m, err, sizeof err) >= 3 || m == nullptr) return -1;
        int n = fn(m);
        free_(m);
        return n;
    }
    void *handle_ = nullptr;
    LoadFn load_ = nullptr;
    FreeFn free_ = nullptr;
    CountFn inputs_ = nullptr, states_ = nullptr;
};

struct RunOutcome {
    bool ok = false;
    std::string error;
    stub::RunResult result;
    std::vector<stub::SfunctionCall> calls;  // of the block named "plant"
    std::vector<std::string> warnings;       // ssWarning texts of the block named "plant"
    std::vector<std::vector<double>> log_rows;
    std::vector<double> log_times;
    std::vector<std::string> log_labels;
};

// Builds and runs a description (relative paths against dir); records the calls of every
// S-function; collects the calls of the S-function block `plant` and the rows of the logger
// `log` (the preset arm26-open-loop names them "arm" and "states").
inline RunOutcome run_text(const std::string &text, const std::string &dir,
                           const std::string &module, const char *plant = "plant",
                           const char *log = "log") {
    RunOutcome r;
    stub::Description d = stub::parse_description(text, "test.diagram", dir);
    stub::Diagram diagram(d.name);
    stub::BuildOptions options;
    options.default_sfunction = module;
    options.record_calls = true;
    stub::build_diagram(d, diagram, options);
    try {
        r.result = diagram.run(d.t0, d.tf, d.solver);
        r.ok = true;
    } catch (const stub::HostError &e) {
        r.error = e.what();
    }
    if (auto *s = dynamic_cast<stub::SfunctionBlock *>(diagram.find(plant))) {
        r.calls = s->calls();
        r.warnings = s->warnings();
    }
    if (auto *l = dynamic_cast<stub::LoggerBlock *>(diagram.find(log))) {
        r.log_rows = l->rows();
        r.log_times = l->times();
        r.log_labels = l->labels();
    }
    return r;
}

}  // namespace sinew::stubtest
