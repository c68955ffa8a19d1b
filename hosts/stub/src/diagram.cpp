// The diagram engine; see diagram.h.
#include "diagram.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>

#include "host_error.h"

namespace sinew::stub {

std::string Block::output_label(int port, int i) const {
    std::string label = name_;
    if (num_output_ports() > 1) label += "_" + std::to_string(port + 1);
    if (port < static_cast<int>(out.size()) && out[port].size() > 1)
        label += "_" + std::to_string(i + 1);
    return label;
}

Diagram::~Diagram() {
    shutdown();
}

Block &Diagram::add(std::unique_ptr<Block> block) {
    if (!block) throw HostError("diagram: null block");
    if (find(block->name()) != nullptr)
        throw HostError("diagram: two blocks are named '" + block->name() + "'");
    blocks_.push_back(std::move(block));
    return *blocks_.back();
}

Block *Diagram::find(const std::string &name) const {
    for (const auto &b : blocks_)
        if (b->name() == name) return b.get();
    return nullptr;
}

void Diagram::connect(const std::string &dst, int dst_port, const std::vector<SignalRef> &sources) {
    Block *d = find(dst);
    if (d == nullptr) throw HostError("connect: no block named '" + dst + "'");
    if (dst_port < 0 || dst_port >= d->num_input_ports())
        throw HostError("connect: block '" + dst + "' (" + d->type() + ") has " +
                        std::to_string(d->num_input_ports()) + " input port(s), not port " +
                        std::to_string(dst_port + 1));
    for (const auto &s : sources) {
        Block *b = find(s.block);
        if (b == nullptr) throw HostError("connect: no block named '" + s.block + "'");
        if (s.port < 0 || s.port >= b->num_output_ports())
            throw HostError("connect: block '" + s.block + "' has no output port " +
                            std::to_string(s.port + 1));
    }
    auto &ports = wiring_[dst];
    ports.resize(static_cast<size_t>(d->num_input_ports()));
    if (!ports[dst_port].empty())
        throw HostError("connect: input port " + std::to_string(dst_port + 1) + " of '" + dst +
                        "' is already connected");
    ports[dst_port] = sources;
}

std::vector<SignalRef> Diagram::sources_of(const std::string &block, int port) const {
    auto it = wiring_.find(block);
    if (it == wiring_.end() || port < 0 || port >= static_cast<int>(it->second.size())) return {};
    return it->second[port];
}

namespace {

int ref_width(const SignalRef &s, int port_width) {
    int count = s.count < 0 ? port_width - s.first : s.count;
    return count;
}

}  // namespace

// The width of every input port of b from its sources' output widths; false while a source's
// width is not known yet.
bool Diagram::input_widths(const Block &b, std::map<Block *, std::vector<int>> &widths,
                           std::vector<int> &in_widths) const {
    in_widths.assign(static_cast<size_t>(b.num_input_ports()), 0);
    for (int p = 0; p < b.num_input_ports(); ++p) {
        int total = 0;
        for (const auto &s : sources_of(b.name(), p)) {
            const std::vector<int> &src_widths = widths[find(s.block)];
            if (s.port >= static_cast<int>(src_widths.size()))
                throw HostError("connect: block '" + s.block + "' has " +
                                std::to_string(src_widths.size()) + " output port(s), not port " +
                                std::to_string(s.port + 1));
            int w = src_widths[static_cast<size_t>(s.port)];
            if (w < 0) return false;
            int n = ref_width(s, w);
            if (s.first < 0 || n < 0 || s.first + n > w)
                throw HostError("connect: '" + s.block + "' output " + std::to_string(s.port + 1) +
                                " has " + std::to_string(w) + " elements; elements " +
                                std::to_string(s.first) + ".." + std::to_string(s.first + n - 1) +
                                " do not exist");
            total += n;
        }
        in_widths[static_cast<size_t>(p)] = total;
    }
    return true;
}

// Sizes: declared widths first (mdlInitializeSizes), then propagate through the wiring until
// every port has a width (Simulink's dimension propagation). Returns each block's output widths.
std::map<Block *, std::vector<int>> Diagram::propagate_widths() {
    std::map<Block *, std::vector<int>> widths;
    std::set<Block *> sized;
    for (auto &b : blocks_) widths[b.get()] = b->declare();
    // References between blocks after the declarations (a ControlSet source orders its curves
    // by the inputs of the S-function it feeds, which has its model once it is sized).
    for (auto &b : blocks_) b->resolve(*this);
    bool progress = true;
    std::vector<int> in_widths;
    while (sized.size() < blocks_.size() && progress) {
        progress = false;
        for (auto &b : blocks_) {
            if (sized.count(b.get()) || !input_widths(*b, widths, in_widths)) continue;
            widths[b.get()] = b->set_input_widths(in_widths);
            sized.insert(b.get());
            progress = true;
        }
    }
    if (sized.size() < blocks_.size()) {
        std::string names;
        for (auto &b : blocks_)
            if (!sized.count(b.get())) names += (names.empty() ? "" : ", ") + b->name();
        throw HostError("diagram: cannot determine the signal widths of: " + names +
                        " (a loop through blocks whose output width follows their input?)");
    }
    return widths;
}

// Buffers, then the input pointers into them.
void Diagram::allocate_signals(const std::map<Block *, std::vector<int>> &widths) {
    for (auto &b : blocks_) {
        const auto &w = widths.at(b.get());
        b->out.assign(w.size(), {});
        for (size_t p = 0; p < w.size(); ++p) b->out[p].assign(static_cast<size_t>(w[p]), 0.0);
    }
    size_t widest = 1;
    for (auto &b : blocks_)
        for (auto &o : b->out) widest = std::max(widest, o.size());
    zeros_.assign(widest, 0.0);
    for (auto &b : blocks_) {
        b->in.assign(static_cast<size_t>(b->num_input_ports()), {});
        for (int p = 0; p < b->num_input_ports(); ++p) {
            auto sources = sources_of(b->name(), p);
            for (const auto &s : sources) {
                Block *src = find(s.block);
                auto &buf = src->out[static_cast<size_t>(s.port)];
                int n = ref_width(s, static_cast<int>(buf.size()));
                for (int i = 0; i < n; ++i)
                    b->in[p].push_back(&buf[static_cast<size_t>(s.first + i)]);
            }
        }
    }
}

// Evaluation order: a feedthrough input's sources come first.
void Diagram::order_evaluation() {
    std::map<Block *, std::set<Block *>> deps;
    for (auto &b : blocks_) {
        for (int p = 0; p < b->num_input_ports(); ++p) {
            if (!b->feedthrough(p)) continue;
            for (const auto &s : sources_of(b->name(), p)) deps[b.get()].insert(find(s.block));
        }
    }
    order_.clear();
    std::set<Block *> placed;
    while (order_.size() < blocks_.size()) {
        bool moved = false;
        for (auto &b : blocks_) {
            if (placed.count(b.get())) continue;
            bool ready = true;
            for (Block *d : deps[b.get()])
                if (d != b.get() && !placed.count(d)) ready = false;
            if (deps[b.get()].count(b.get())) ready = false;
            if (ready) {
                order_.push_back(b.get());
                placed.insert(b.get());
                moved = true;
            }
        }
        if (!moved) {
            std::string names;
            for (auto &b : blocks_)
                if (!placed.count(b.get())) names += (names.empty() ? "" : ", ") + b->name();
            throw HostError("diagram: algebraic loop through " + names +
                            " (every block in the loop has direct feedthrough)");
        }
    }
}

void Diagram::initialize(double t0, double tf) {
    terminated_ = false;
    allocate_signals(propagate_widths());
    order_evaluation();
    // States.
    state_offset_.assign(blocks_.size(), 0);
    num_states_ = 0;
    for (size_t i = 0; i < blocks_.size(); ++i) {
        state_offset_[i] = num_states_;
        num_states_ += blocks_[i]->num_states();
    }
    for (auto &b : blocks_) b->configure(t0, tf);
    for (auto &b : blocks_) b->start();
    x0_.assign(static_cast<size_t>(num_states_), 0.0);
    for (size_t i = 0; i < blocks_.size(); ++i)
        blocks_[i]->initial_states(t0, x0_.data() + state_offset_[i]);
}

// The diagram as the solver sees it.
class Diagram::System : public OdeSystem {
  public:
    explicit System(Diagram &d) : d_(d) {
        std::map<const Block *, int> offset;
        for (size_t i = 0; i < d.blocks_.size(); ++i)
            offset[d.blocks_[i].get()] = d.state_offset_[i];
        for (Block *b : d.order_) {
            order_offset_.push_back(offset.at(b));
            if (b->num_states() > 0) stateful_.push_back({b, offset.at(b)});
        }
    }
    int size() const override { return d_.num_states_; }

    bool major_step(double t, double *x) override {
        bool reset = false;
        for (size_t i = 0; i < d_.order_.size(); ++i) {
            double *xb = x + order_offset_[i];
            d_.order_[i]->outputs(t, xb, true);
            if (d_.order_[i]->take_state_reset(xb)) reset = true;
        }
        for (size_t i = 0; i < d_.order_.size(); ++i) d_.order_[i]->update(t, x + order_offset_[i]);
        return reset;
    }

    int derivatives(double t, const double *x, double *dx, bool outputs_current) override {
        if (!outputs_current)
            for (size_t i = 0; i < d_.order_.size(); ++i)
                d_.order_[i]->outputs(t, x + order_offset_[i], false);
        for (const Stateful &s : stateful_) s.block->derivatives(t, x + s.offset, dx + s.offset);
        for (int i = 0; i < d_.num_states_; ++i)
            if (!std::isfinite(dx[i])) return 1;  // a DISCARD (or a fault): retry smaller
        return 0;
    }

    double next_breakpoint(double t) const override {
        double next = std::numeric_limits<double>::infinity();
        for (Block *b : d_.order_) next = std::min(next, b->next_breakpoint(t));
        return next;
    }

  private:
    struct Stateful {
        Block *block;
        int offset;
    };
    Diagram &d_;
    // Flat, in evaluation order: the hot path looks no block up.
    std::vector<int> order_offset_;  // each block's first state in x
    std::vector<Stateful> stateful_;
};

void Diagram::shutdown() {
    if (terminated_) return;
    terminated_ = true;
    for (auto &b : blocks_) {
        try {
            b->finish();
        } catch (...) {
        }
    }
    for (auto &b : blocks_) {
        try {
            b->terminate();
        } catch (...) {
        }
    }
}

RunResult Diagram::run(double t0, double tf, const SolverOptions &options) {
    RunResult result;
    completed_ = false;
    try {
        initialize(t0, tf);
        System system(*this);
        std::vector<double> x = x0_;
        const auto start = std::chrono::steady_clock::now();
        result.stats = solve(system, t0, tf, x, options);
        result.solve_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        result.final_states = x;
        result.t_end = result.stats.t_end;
    } catch (...) {
        shutdown();
        throw;
    }
    // finish() may throw (e.g. a logger cannot write): report it after terminating.
    terminated_ = true;
    completed_ = true;
    std::string error;
    for (auto &b : blocks_) {
        try {
            b->finish();
        } catch (const std::exception &e) {
            if (error.empty()) error = e.what();
        }
    }
    for (auto &b : blocks_) b->terminate();
    if (!error.empty()) throw HostError(error);
    return result;
}

}  // namespace sinew::stub
