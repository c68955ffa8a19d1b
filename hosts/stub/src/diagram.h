// A small block diagram, evaluated as Simulink evaluates one: blocks with output ports and
// input ports wired to (parts of) other blocks' outputs, sorted so that every block whose
// output depends directly on an input runs after the block feeding it, continuous states of
// all blocks integrated together by one solver.
#pragma once
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solvers.h"

namespace sinew::stub {

class Diagram;

// A block. The diagram owns the output buffers (out) and the input pointer arrays (in); a block
// reads in[port][element] and writes out[port][element].
class Block {
  public:
    explicit Block(std::string name) : name_(std::move(name)) {}
    virtual ~Block() = default;
    Block(const Block &) = delete;
    Block &operator=(const Block &) = delete;

    const std::string &name() const { return name_; }
    virtual const char *type() const = 0;

    virtual int num_input_ports() const { return 0; }
    virtual int num_output_ports() const { return 1; }

    // Links to other blocks by name (e.g. a ControlSet source ordered for an S-function).
    virtual void resolve(Diagram &diagram) { (void)diagram; }
    // Declares the output widths known without inputs (-1 = depends on the inputs).
    virtual std::vector<int> declare() = 0;
    // All input widths are known: returns the output widths (all >= 0 now).
    virtual std::vector<int> set_input_widths(const std::vector<int> &widths) = 0;
    // Whether the outputs depend directly on input port p (for the evaluation order).
    virtual bool feedthrough(int port) const {
        (void)port;
        return true;
    }
    virtual int num_states() const { return 0; }
    // Sample times, work widths (every block, before any start).
    virtual void configure(double t0, double tf) {
        (void)t0;
        (void)tf;
    }
    virtual void start() {}
    virtual void initial_states(double t0, double *x) {
        (void)t0;
        (void)x;
    }
    virtual void outputs(double t, const double *x, bool major) = 0;
    // After the major outputs: a block that moved its own states writes them into x and
    // returns true (the solver then restarts).
    virtual bool take_state_reset(double *x) {
        (void)x;
        return false;
    }
    virtual void update(double t, const double *x) {
        (void)t;
        (void)x;
    }
    virtual void derivatives(double t, const double *x, double *dx) {
        (void)t;
        (void)x;
        (void)dx;
    }
    virtual double next_breakpoint(double t) const {
        (void)t;
        return std::numeric_limits<double>::infinity();
    }
    // Label of output element i of port p (for loggers).
    virtual std::string output_label(int port, int i) const;
    // After the run (also after a failed one): e.g. a logger writes its file.
    virtual void finish() {}
    // Releases what start made; called once, also after errors.
    virtual void terminate() {}

    std::vector<std::vector<const double *>> in;
    std::vector<std::vector<double>> out;

  private:
    std::string name_;
};

// One source of an input: elements [first, first + count) of a block's output port
// (count < 0: to the end).
struct SignalRef {
    std::string block;
    int port = 0;
    int first = 0;
    int count = -1;
};

struct RunResult {
    SolveStats stats;
    std::vector<double> final_states;
    double t_end = 0;
    double solve_seconds = 0;  // wall time of the integration (major steps and logging included)
};

class Diagram {
  public:
    explicit Diagram(std::string name = "diagram") : name_(std::move(name)) {}
    ~Diagram();
    Diagram(const Diagram &) = delete;
    Diagram &operator=(const Diagram &) = delete;

    const std::string &name() const { return name_; }
    // Adds a block; names must be unique. Returns the block.
    Block &add(std::unique_ptr<Block> block);
    template <class T, class... Args>
    T &emplace(Args &&...args) {
        auto block = std::make_unique<T>(std::forward<Args>(args)...);
        T &ref = *block;
        add(std::move(block));
        return ref;
    }
    // Input port dst_port of dst takes the concatenation of the sources.
    void connect(const std::string &dst, int dst_port, const std::vector<SignalRef> &sources);
    Block *find(const std::string &name) const;
    const std::vector<std::unique_ptr<Block>> &blocks() const { return blocks_; }
    // The sources wired into a block's input port (empty if none).
    std::vector<SignalRef> sources_of(const std::string &block, int port) const;

    // Initializes (Simulink's order), integrates from t0 to tf, finishes and terminates every
    // block. Throws HostError with the first error; blocks are terminated before it propagates.
    RunResult run(double t0, double tf, const SolverOptions &options);
    // False while finishing a run that failed (loggers then keep their rows as partial files).
    bool completed() const { return completed_; }

  private:
    class System;
    void initialize(double t0, double tf);
    bool input_widths(const Block &b, std::map<Block *, std::vector<int>> &widths,
                      std::vector<int> &in_widths) const;
    std::map<Block *, std::vector<int>> propagate_widths();
    void allocate_signals(const std::map<Block *, std::vector<int>> &widths);
    void order_evaluation();
    void shutdown();

    std::string name_;
    std::vector<std::unique_ptr<Block>> blocks_;
    std::map<std::string, std::vector<std::vector<SignalRef>>> wiring_;  // block -> port -> sources
    std::vector<Block *> order_;
    std::vector<int> state_offset_;  // per block in blocks_
    int num_states_ = 0;
    std::vector<double> zeros_;  // grounded (unconnected) inputs read this
    bool terminated_ = true;
    bool completed_ = false;
    std::vector<double> x0_;
};

}  // namespace sinew::stub
