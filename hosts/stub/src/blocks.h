// The stub host's blocks besides the S-function: sources (constant, step, table, ControlSet,
// random force), math (gain, matrix gain, sum, saturation, PID) and a logger that writes a .sto
// file.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "diagram.h"
#include "io/control_set.h"

namespace sinew::stub {

class ConstantBlock : public Block {
  public:
    ConstantBlock(std::string name, std::vector<double> value);
    const char *type() const override { return "constant"; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &) override;
    void outputs(double t, const double *x, bool major) override;

  private:
    std::vector<double> value_;
};

// before for t < time, after from time on; the switch happens at a major step at exactly
// `time` (a breakpoint), and minor steps keep the value of the last major step.
class StepBlock : public Block {
  public:
    StepBlock(std::string name, double time, std::vector<double> before, std::vector<double> after);
    const char *type() const override { return "step"; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &) override;
    void outputs(double t, const double *x, bool major) override;
    double next_breakpoint(double t) const override;

  private:
    double time_;
    std::vector<double> before_, after_;
    bool switched_ = false;
};

// Named curves (a ControlSet, a .sto table, or inline points), linear interpolation.
class CurveSourceBlock : public Block {
  public:
    // The controls reader's curve (src/io/control_set.h), so a file's controls are evaluated
    // here as in every other host.
    using Curve = sinew::ControlCurve;
    CurveSourceBlock(std::string name, const char *type, std::vector<Curve> curves);
    const char *type() const override { return type_; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &) override;
    void outputs(double t, const double *x, bool major) override;
    std::string output_label(int port, int i) const override;

    // A ControlSet XML (or .sto), columns chosen by name; missing names give 0 (and are
    // listed in missing()). names empty: every control in file order.
    static std::unique_ptr<CurveSourceBlock> from_controls(std::string name,
                                                           const std::string &path,
                                                           const std::vector<std::string> &names);
    // A .sto table, the given columns (all when empty).
    static std::unique_ptr<CurveSourceBlock> from_storage(std::string name, const std::string &path,
                                                          const std::vector<std::string> &columns);
    // Orders the curves for an S-function's model inputs (ControlSet names "<name>.excitation"
    // or paths are matched on the actuator name).
    void reorder(const std::vector<std::string> &names);
    const std::vector<std::string> &missing() const { return missing_; }
    void set_for_block(std::string block) { for_block_ = std::move(block); }
    // strict: inputs without a control are an error when resolved against a model's inputs
    // (else they get 0, with one warning naming them; docs/controls.md).
    void set_strict(bool strict) { strict_ = strict; }
    // Warns once naming missing() (or throws when strict); reorder() leaves that to its caller.
    void report_missing() const;
    void resolve(Diagram &diagram) override;

  private:
    const char *type_;
    std::vector<Curve> curves_;
    std::vector<std::string> missing_;
    std::string for_block_;
    bool strict_ = false;
    bool resolved_ = false;  // resolve() has ordered the curves for for_block_
};

class GainBlock : public Block {
  public:
    GainBlock(std::string name, std::vector<double> k);
    const char *type() const override { return "gain"; }
    int num_input_ports() const override { return 1; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    void outputs(double t, const double *x, bool major) override;

  private:
    std::vector<double> k_;
};

// A matrix gain: y = K u, K given row by row (rows x columns, columns = the input width).
class MatrixGainBlock : public Block {
  public:
    MatrixGainBlock(std::string name, int rows, std::vector<double> k);
    const char *type() const override { return "matrix"; }
    int num_input_ports() const override { return 1; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    void outputs(double t, const double *x, bool major) override;

  private:
    int rows_, cols_ = 0;
    std::vector<double> k_;
};

// Sum of its inputs with signs ("+-" : in1 - in2); width-1 inputs expand.
class SumBlock : public Block {
  public:
    SumBlock(std::string name, std::string signs);
    const char *type() const override { return "sum"; }
    int num_input_ports() const override { return static_cast<int>(signs_.size()); }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    void outputs(double t, const double *x, bool major) override;

  private:
    std::string signs_;
    int width_ = 0;
};

class SaturationBlock : public Block {
  public:
    SaturationBlock(std::string name, double lo, double hi);
    const char *type() const override { return "saturation"; }
    int num_input_ports() const override { return 1; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    void outputs(double t, const double *x, bool major) override;

  private:
    double lo_, hi_;
};

// Parallel PID on its input e (per element): kp e + ki * integral(e) + kd * D, with the
// derivative filtered, D = N s / (s + N) e. States per element: the integral and the filter.
class PidBlock : public Block {
  public:
    PidBlock(std::string name, double kp, double ki, double kd, double n);
    const char *type() const override { return "pid"; }
    int num_input_ports() const override { return 1; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    bool feedthrough(int) const override { return kp_ != 0 || kd_ != 0; }
    int num_states() const override { return 2 * width_; }
    void outputs(double t, const double *x, bool major) override;
    void derivatives(double t, const double *x, double *dx) override;

  private:
    double kp_, ki_, kd_, n_;
    int width_ = 0;
};

// Uniform random values in [lo, hi], a new one every period (from t0), seeded: the value of
// interval k is a hash of (seed, k, element), so runs repeat exactly.
class RandomBlock : public Block {
  public:
    RandomBlock(std::string name, double lo, double hi, double period, std::uint64_t seed,
                int width);
    const char *type() const override { return "random"; }
    std::vector<int> declare() override;
    std::vector<int> set_input_widths(const std::vector<int> &) override;
    void configure(double t0, double tf) override;
    void outputs(double t, const double *x, bool major) override;
    double next_breakpoint(double t) const override;
    double value(long interval, int element) const;

  private:
    long interval_at(double t) const;
    double lo_, hi_, period_;
    std::uint64_t seed_;
    int width_;
    double t0_ = 0;
    long interval_ = -1;
};

// Logs its input at every major step and writes a .sto (OpenSim storage, version 1) at the
// end. Labels: given, or from the sources (an S-function's model output names).
class LoggerBlock : public Block {
  public:
    LoggerBlock(std::string name, std::string path, std::vector<std::string> labels);
    const char *type() const override { return "log"; }
    int num_input_ports() const override { return 1; }
    int num_output_ports() const override { return 0; }
    std::vector<int> declare() override { return {}; }
    std::vector<int> set_input_widths(const std::vector<int> &w) override;
    void resolve(Diagram &diagram) override { diagram_ = &diagram; }
    void start() override;
    void outputs(double t, const double *x, bool major) override;
    void finish() override;

    const std::vector<double> &times() const { return times_; }
    const std::vector<std::vector<double>> &rows() const { return rows_; }
    const std::vector<std::string> &labels() const { return labels_; }
    // The file a failed run's rows went to (NAME.partial.sto), or "" when none was written.
    const std::string &partial_path() const { return partial_path_; }

  private:
    std::string path_;
    std::string partial_path_;
    std::vector<std::string> labels_;
    Diagram *diagram_ = nullptr;
    int width_ = 0;
    std::vector<double> times_;
    std::vector<std::vector<double>> rows_;
};

// Writes v as printf's "%.15g" does into buf (at least 32 characters); returns the end. Values
// from 1e-8 to 1e15 take an exact integer path, several times cheaper than std::to_chars;
// others, and the rare value within 1e-9 of a rounding tie, go through std::to_chars.
char *format_g15(double v, char *buf);

// Writes an OpenSim storage file (.sto, version 1, inDegrees=no) beside the target and renames it
// over the target, so an earlier file is replaced only by a complete one; throws HostError.
void write_sto(const std::string &path, const std::string &name,
               const std::vector<std::string> &labels, const std::vector<double> &times,
               const std::vector<std::vector<double>> &rows);

}  // namespace sinew::stub
