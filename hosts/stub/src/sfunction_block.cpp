// The S-function block; see sfunction_block.h.
#include "sfunction_block.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "host_error.h"

namespace sinew::stub {

namespace {

// The slice of the C ABI the host uses for labels, resolved in the module's own dependencies.
using CountFn = int (*)(const void *);
using NameFn = const char *(*)(const void *, int);

}  // namespace

SfunctionBlock::SfunctionBlock(std::string name, const std::string &module,
                               std::vector<std::string> params)
    : Block(std::move(name)), module_(module), param_text_(std::move(params)) {
    path_ = "stub/" + this->name();
    // RTLD_LOCAL: each module binds to the library it was linked with; RTLD_NODELETE: the
    // library's static data (Simbody's) is never unloaded under a live process.
    handle_ = dlopen(module_.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (handle_ == nullptr) {
        const char *why = dlerror();
        throw HostError("sfunction '" + this->name() + "': cannot load module '" + module_ +
                        "': " + (why ? why : "unknown error"));
    }
    auto get = reinterpret_cast<ss_stub_get_methods_fn>(dlsym(handle_, SS_STUB_ENTRY_POINT));
    if (get == nullptr)
        throw HostError("sfunction '" + this->name() + "': module '" + module_ + "' exports no " +
                        SS_STUB_ENTRY_POINT +
                        " (was it compiled against the stub host's simstruc.h with "
                        "-DMATLAB_MEX_FILE?)");
    methods_ = get();
    if (methods_ == nullptr || methods_->version != SS_STUB_METHODS_VERSION)
        throw HostError("sfunction '" + this->name() + "': module '" + module_ +
                        "' has a method table of another stub host version");
    sfunction_name_ = methods_->name ? methods_->name : "";

    params_.resize(param_text_.size());
    for (size_t i = 0; i < param_text_.size(); ++i) {
        mxArray &a = params_[i];
        a.class_id = mxCHAR_CLASS;
        a.m = param_text_[i].empty() ? 0 : 1;
        a.n = param_text_[i].empty() ? 0 : param_text_[i].size();
        a.chars = param_text_[i].data();
        a.pr = nullptr;
    }
    for (auto &a : params_) param_ptrs_.push_back(&a);

    S_.path = path_.c_str();
    S_.model_name = "stub";
    S_.sfcn_params_count = static_cast<int_T>(params_.size());
    S_.sfcn_params = param_ptrs_.empty() ? nullptr : param_ptrs_.data();
    S_.host = this;
    S_.warning_hook = &SfunctionBlock::on_warning;
}

SfunctionBlock::~SfunctionBlock() {
    try {
        terminate();
    } catch (...) {
    }
    // The handle is opened with RTLD_NODELETE; dlclose only drops the reference.
    if (handle_ != nullptr) dlclose(handle_);
}

void SfunctionBlock::on_warning(void *host, const char *path, const char *msg) {
    auto *self = static_cast<SfunctionBlock *>(host);
    self->warnings_.push_back(msg ? msg : "");
    std::fprintf(stderr, "Warning: %s: %s\n", path ? path : "", msg ? msg : "");
}

void SfunctionBlock::record(const char *method) {
    if (recording_) calls_.push_back({method, S_.t, S_.major_time_step != 0});
}

void SfunctionBlock::check(const char *method) {
    if (S_.error_status != nullptr) {
        std::string message = S_.error_status;
        S_.error_status = nullptr;
        if (recording_)
            calls_.push_back({std::string("error in ") + method, S_.t, S_.major_time_step != 0});
        throw HostError(message);
    }
}

void SfunctionBlock::call(const char *method, void (*fn)(SimStruct *)) {
    record(method);
    fn(&S_);
    check(method);
}

int SfunctionBlock::num_input_ports() const {
    // Known only after mdlInitializeSizes; the wiring is checked again then. Before it, allow
    // any port a description names (the dialog decides the real count).
    return sized_ ? S_.num_input_ports : SS_STUB_MAX_PORTS;
}

int SfunctionBlock::num_output_ports() const {
    return sized_ ? S_.num_output_ports : SS_STUB_MAX_PORTS;
}

std::vector<int> SfunctionBlock::declare() {
    S_.major_time_step = 1;
    record("mdlInitializeSizes");
    methods_->mdlInitializeSizes(&S_);
    check("mdlInitializeSizes");
    sized_ = true;
    if (S_.num_sfcn_params != S_.sfcn_params_count)
        throw HostError(path_ + ": the S-function expects " + std::to_string(S_.num_sfcn_params) +
                        " parameters, the block has " + std::to_string(S_.sfcn_params_count));
    std::vector<int> widths;
    for (int p = 0; p < S_.num_output_ports; ++p)
        widths.push_back(S_.outputs[p].width == DYNAMICALLY_SIZED ? -1 : S_.outputs[p].width);
    return widths;
}

std::vector<int> SfunctionBlock::set_input_widths(const std::vector<int> &widths) {
    if (static_cast<int>(widths.size()) < S_.num_input_ports)
        throw HostError(path_ + ": wiring has fewer input ports than the S-function's " +
                        std::to_string(S_.num_input_ports));
    for (size_t p = static_cast<size_t>(S_.num_input_ports); p < widths.size(); ++p)
        if (widths[p] > 0)
            throw HostError(path_ + ": input port " + std::to_string(p + 1) +
                            " is connected, but the S-function has " +
                            std::to_string(S_.num_input_ports) + " input port(s)");
    for (int p = 0; p < S_.num_input_ports; ++p) {
        int connected = widths[static_cast<size_t>(p)];
        int declared = S_.inputs[p].width;
        if (declared == DYNAMICALLY_SIZED) {
            if (connected == 0) {
                if (methods_->mdlSetDefaultPortDimensionInfo) {
                    record("mdlSetDefaultPortDimensionInfo");
                    methods_->mdlSetDefaultPortDimensionInfo(&S_);
                    check("mdlSetDefaultPortDimensionInfo");
                }
            } else if (methods_->mdlSetInputPortWidth) {
                record("mdlSetInputPortWidth");
                methods_->mdlSetInputPortWidth(&S_, p, connected);
                check("mdlSetInputPortWidth");
            } else {
                S_.inputs[p].width = connected;
            }
            if (S_.inputs[p].width == DYNAMICALLY_SIZED)
                throw HostError(path_ + ": input port " + std::to_string(p + 1) +
                                " has no width (unconnected and no default)");
            if (connected != 0 && S_.inputs[p].width != connected)
                throw HostError(path_ + ": input port " + std::to_string(p + 1) +
                                " did not accept width " + std::to_string(connected));
        } else if (connected != 0 && connected != declared) {
            throw HostError("Error in port widths or dimensions: input port " +
                            std::to_string(p + 1) + " of '" + path_ + "' expects " +
                            std::to_string(declared) + " elements, the connected signal has " +
                            std::to_string(connected));
        }
    }
    std::vector<int> out;
    for (int p = 0; p < S_.num_output_ports; ++p) {
        if (S_.outputs[p].width == DYNAMICALLY_SIZED)
            throw HostError(path_ + ": dynamically sized output ports are not supported");
        out.push_back(S_.outputs[p].width);
    }
    return out;
}

bool SfunctionBlock::feedthrough(int port) const {
    if (!sized_ || port >= S_.num_input_ports) return true;
    return S_.inputs[port].direct_feedthrough != 0;
}

void SfunctionBlock::configure(double t0, double tf) {
    S_.t_start = t0;
    S_.t_final = tf;
    S_.t = t0;
    S_.major_time_step = 1;
    call("mdlInitializeSampleTimes", methods_->mdlInitializeSampleTimes);
    if (S_.num_sample_times < 1)
        throw HostError(path_ + ": the S-function registered no sample time");
    for (int i = 0; i < S_.num_sample_times && i < SS_STUB_MAX_SAMPLE_TIMES; ++i) {
        double st = S_.sample_times[i];
        if (st != CONTINUOUS_SAMPLE_TIME && st != INHERITED_SAMPLE_TIME)
            throw HostError(path_ + ": sample time " + std::to_string(st) +
                            " (the stub host runs continuous sample times only)");
    }
    if (methods_->mdlSetWorkWidths) call("mdlSetWorkWidths", methods_->mdlSetWorkWidths);

    const size_t n = static_cast<size_t>(std::max(0, S_.num_cont_states));
    x_.assign(n, 0.0);
    dx_.assign(n, 0.0);
    rwork_.assign(static_cast<size_t>(std::max(0, S_.num_rwork)), 0.0);
    iwork_.assign(static_cast<size_t>(std::max(0, S_.num_iwork)), 0);
    pwork_.assign(static_cast<size_t>(std::max(0, S_.num_pwork)), nullptr);
    modes_.assign(static_cast<size_t>(std::max(0, S_.num_modes)), 0);
    S_.cont_states = x_.empty() ? nullptr : x_.data();
    S_.dx = dx_.empty() ? nullptr : dx_.data();
    S_.rwork = rwork_.empty() ? nullptr : rwork_.data();
    S_.iwork = iwork_.empty() ? nullptr : iwork_.data();
    S_.pwork = pwork_.empty() ? nullptr : pwork_.data();
    S_.modes = modes_.empty() ? nullptr : modes_.data();

    // Inputs: unconnected elements read zeros (Simulink grounds them).
    static const double zero = 0.0;
    for (int p = 0; p < S_.num_input_ports; ++p) {
        auto &ptrs = in[static_cast<size_t>(p)];
        if (ptrs.empty() && S_.inputs[p].width > 0) {
            ptrs.assign(static_cast<size_t>(S_.inputs[p].width), &zero);
            std::fprintf(stderr, "Warning: %s: input port %d is unconnected (reads 0)\n",
                         path_.c_str(), p + 1);
        }
        S_.inputs[p].signal_ptrs = ptrs.data();
    }
    for (int p = 0; p < S_.num_output_ports; ++p)
        S_.outputs[p].signal = out[static_cast<size_t>(p)].data();
}

void SfunctionBlock::start() {
    started_ = true;  // mdlTerminate runs even if mdlStart fails
    S_.major_time_step = 1;
    if (methods_->mdlStart) call("mdlStart", methods_->mdlStart);
}

void SfunctionBlock::initial_states(double t0, double *x) {
    S_.t = t0;
    S_.major_time_step = 1;
    if (methods_->mdlInitializeConditions)
        call("mdlInitializeConditions", methods_->mdlInitializeConditions);
    std::copy(x_.begin(), x_.end(), x);
}

void SfunctionBlock::outputs(double t, const double *x, bool major) {
    std::copy(x, x + x_.size(), x_.begin());
    S_.t = t;
    S_.major_time_step = major ? 1 : 0;
    if (major) S_.solver_needs_reset = 0;
    record("mdlOutputs");
    methods_->mdlOutputs(&S_, 0);
    check("mdlOutputs");
}

bool SfunctionBlock::take_state_reset(double *x) {
    if (!S_.solver_needs_reset) return false;
    std::copy(x_.begin(), x_.end(), x);
    return true;
}

void SfunctionBlock::update(double t, const double *x) {
    if (!methods_->mdlUpdate) return;
    std::copy(x, x + x_.size(), x_.begin());
    S_.t = t;
    S_.major_time_step = 1;
    record("mdlUpdate");
    methods_->mdlUpdate(&S_, 0);
    check("mdlUpdate");
}

void SfunctionBlock::derivatives(double t, const double *x, double *dx) {
    std::copy(x, x + x_.size(), x_.begin());
    std::fill(dx_.begin(), dx_.end(), 0.0);
    S_.t = t;
    S_.major_time_step = 0;
    if (methods_->mdlDerivatives) call("mdlDerivatives", methods_->mdlDerivatives);
    std::copy(dx_.begin(), dx_.end(), dx);
}

void SfunctionBlock::terminate() {
    if (terminated_ || !sized_) return;
    if (!started_ && !(S_.options & SS_OPTION_CALL_TERMINATE_ON_EXIT)) return;
    terminated_ = true;
    record("mdlTerminate");
    methods_->mdlTerminate(&S_);
    S_.error_status = nullptr;
}

void SfunctionBlock::read_model_names() const {
    // From the model the block loaded in mdlInitializeSizes (the engine resolves names only
    // after sizing), through the S-function's export for hosts.
    if (names_read_ || !sized_) return;
    names_read_ = true;
    if (sfunction_name_ != "sinew_sfun") return;
    using ModelOfFn = const void *(*)(SimStruct *);
    auto model_of = reinterpret_cast<ModelOfFn>(dlsym(handle_, "sinew_sfun_model"));
    auto num_inputs = reinterpret_cast<CountFn>(dlsym(handle_, "sinew_num_inputs"));
    auto num_outputs = reinterpret_cast<CountFn>(dlsym(handle_, "sinew_num_outputs"));
    auto input_name = reinterpret_cast<NameFn>(dlsym(handle_, "sinew_input_name"));
    auto output_name = reinterpret_cast<NameFn>(dlsym(handle_, "sinew_output_name"));
    if (!model_of || !num_inputs || !num_outputs || !input_name || !output_name) return;
    const void *model = model_of(const_cast<SimStruct *>(&S_));
    if (model == nullptr) return;
    auto read = [&](CountFn count, NameFn name, std::vector<std::string> &names) {
        const int n = count(model);
        for (int i = 0; i < n; ++i) {
            const char *text = name(model, i);
            names.push_back(text ? text : "");
        }
    };
    read(num_inputs, input_name, input_names_);
    read(num_outputs, output_name, output_names_);
}

std::vector<std::string> SfunctionBlock::model_input_names() const {
    read_model_names();
    return input_names_;
}
std::vector<std::string> SfunctionBlock::model_output_names() const {
    read_model_names();
    return output_names_;
}

std::string SfunctionBlock::output_label(int port, int i) const {
    if (port == 0) {
        read_model_names();
        if (i < static_cast<int>(output_names_.size()))
            return output_names_[static_cast<size_t>(i)];
    }
    return Block::output_label(port, i);
}

}  // namespace sinew::stub
