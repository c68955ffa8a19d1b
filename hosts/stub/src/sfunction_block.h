// An S-function block: loads a compiled Level-2 S-function (built against the stub's
// simstruc.h) with dlopen, owns its SimStruct, and calls its mdl* methods in Simulink's order.
// Every call can be recorded (method, time, major/minor) for tests.
#pragma once
#include <simstruc.h>

#include <string>
#include <vector>

#include "diagram.h"

namespace sinew::stub {

struct SfunctionCall {
    std::string method;  // "mdlInitializeSizes", "mdlOutputs", ...
    double t = 0;
    bool major = false;
};

class SfunctionBlock : public Block {
  public:
    // module: path of the shared object; params: the dialog parameters, as strings.
    SfunctionBlock(std::string name, const std::string &module, std::vector<std::string> params);
    ~SfunctionBlock() override;

    const char *type() const override { return "sfunction"; }
    int num_input_ports() const override;
    int num_output_ports() const override;
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &widths) override;
    bool feedthrough(int port) const override;
    int num_states() const override { return S_.num_cont_states; }
    void configure(double t0, double tf) override;
    void start() override;
    void initial_states(double t0, double *x) override;
    void outputs(double t, const double *x, bool major) override;
    bool take_state_reset(double *x) override;
    void update(double t, const double *x) override;
    void derivatives(double t, const double *x, double *dx) override;
    std::string output_label(int port, int i) const override;
    void terminate() override;

    void set_recording(bool on) { recording_ = on; }
    const std::vector<SfunctionCall> &calls() const { return calls_; }
    const std::vector<std::string> &warnings() const { return warnings_; }
    const std::string &module_path() const { return module_; }
    const std::string &method_table_name() const { return sfunction_name_; }

    // For sinew_sfun modules: the model's input and output names through the C ABI of the
    // library the module itself links (found in the module's dependencies with dlsym).
    // Empty when the module has no such library or the model cannot be loaded.
    std::vector<std::string> model_input_names() const;
    std::vector<std::string> model_output_names() const;

  private:
    void call(const char *method, void (*fn)(SimStruct *));
    void check(const char *method);
    void record(const char *method);
    // Both name lists, once the block is sized: from the model the S-function keeps.
    void read_model_names() const;
    static void on_warning(void *host, const char *path, const char *msg);

    std::string module_;
    std::string path_;  // "diagram/block"
    std::string sfunction_name_;
    void *handle_ = nullptr;
    const ss_stub_methods *methods_ = nullptr;
    std::vector<std::string> param_text_;
    std::vector<mxArray> params_;
    std::vector<const mxArray *> param_ptrs_;
    SimStruct S_{};
    std::vector<double> x_, dx_;
    std::vector<double> rwork_;
    std::vector<int_T> iwork_, modes_;
    std::vector<void *> pwork_;
    bool sized_ = false, started_ = false, terminated_ = false;
    bool recording_ = false;
    std::vector<SfunctionCall> calls_;
    std::vector<std::string> warnings_;
    mutable std::vector<std::string> input_names_, output_names_;
    mutable bool names_read_ = false;
};

}  // namespace sinew::stub
