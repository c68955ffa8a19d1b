// The pole demo as a kind of sweep run: run_pole_demo with the spec's values.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>

#include "bundled_files.h"
#include "host_error.h"
#include "model/error.h"
#include "pole_demo.h"
#include "solvers.h"
#include "sweep/sweep_kinds.h"
#include "sweep/sweep_runner.h"

namespace sinew::sweep {

namespace {

using stub::PoleDemoOptions;

struct PoleParameter {
    const char *name;
    NumberRule rule;                 // numbers
    std::vector<std::string> words;  // or one of these words (on/off, the solvers)
    std::function<void(PoleDemoOptions &, double, const std::string &)> apply;
};

NumberRule positive() {
    NumberRule r;
    r.lo = 0;
    r.lo_exclusive = true;
    return r;
}
NumberRule at_least_zero() {
    NumberRule r;
    r.lo = 0;
    return r;
}
NumberRule any() {
    return NumberRule{};
}
NumberRule seed_rule() {
    NumberRule r;
    r.lo = 0;
    r.hi = 9007199254740992.0;  // 2^53: every whole double below is exact
    r.whole = true;
    return r;
}
NumberRule reltol_rule() {
    NumberRule r;
    r.lo = 0;
    r.lo_exclusive = true;
    r.hi = 1;
    return r;
}

// A controller gain (PoleGains, pole_demo.h).
PoleParameter gain(const char *name, double stub::PoleGains::*field, NumberRule rule) {
    return {name, rule, {}, [field](PoleDemoOptions &o, double x, const std::string &) {
                o.gains.*field = x;
            }};
}

const std::vector<PoleParameter> &pole_parameters() {
    static const std::vector<PoleParameter> p = {
        {"duration", positive(), {}, [](PoleDemoOptions &o, double x, auto &) { o.duration = x; }},
        {"seed",
         seed_rule(),
         {},
         [](PoleDemoOptions &o, double x, auto &) { o.seed = static_cast<std::uint64_t>(x); }},
        {"amplitude",
         at_least_zero(),
         {},
         [](PoleDemoOptions &o, double x, auto &) { o.amplitude = x; }},
        {"period", positive(), {}, [](PoleDemoOptions &o, double x, auto &) { o.period = x; }},
        {"controller",
         {},
         {"pid", "lqr", "off", "on"},
         [](PoleDemoOptions &o, double, auto &w) {
             o.controller =
                 w == "on" ? PoleDemoOptions().controller : stub::parse_pole_controller(w);
         }},
        {"hand_loop",
         {},
         {"on", "off"},
         [](PoleDemoOptions &o, double, auto &w) { o.hand_loop = w == "on"; }},
        {"solver",
         {},
         {"ode45", "ode4", "ode15s", "ode113", "ode23s", "ode23tb"},
         [](PoleDemoOptions &o, double, auto &w) { o.solver.kind = stub::parse_solver_kind(w); }},
        {"reltol",
         reltol_rule(),
         {},
         [](PoleDemoOptions &o, double x, auto &) { o.solver.reltol = x; }},
        {"stop_angle",
         at_least_zero(),
         {},
         [](PoleDemoOptions &o, double x, auto &) { o.stop_angle_deg = x; }},
        {"cocontraction",
         at_least_zero(),
         {},
         [](PoleDemoOptions &o, double x, auto &) { o.baseline_floor = x; }},
        gain("kp", &stub::PoleGains::kp, any()),
        gain("ki", &stub::PoleGains::ki, any()),
        gain("kd", &stub::PoleGains::kd, any()),
        gain("n", &stub::PoleGains::n, positive()),
        gain("hand_kp", &stub::PoleGains::hand_kp, any()),
        gain("hand_ki", &stub::PoleGains::hand_ki, any()),
        gain("hand_kd", &stub::PoleGains::hand_kd, any()),
        gain("hand_n", &stub::PoleGains::hand_n, positive()),
        gain("reach_d", &stub::PoleGains::reach_d, at_least_zero()),
        gain("reach_kp", &stub::PoleGains::reach_kp, any()),
        gain("reach_kd", &stub::PoleGains::reach_kd, any()),
        gain("reach_n", &stub::PoleGains::reach_n, positive()),
    };
    return p;
}

const PoleParameter *find_parameter(const std::string &name) {
    for (const auto &p : pole_parameters())
        if (name == p.name) return &p;
    return nullptr;
}

// Removes a run's scratch tables (PREFIX_states.sto ...) when it goes out of scope, whether
// the run ended or threw; a failed run's .partial.sto files stay, as its message names them.
class RunFiles {
  public:
    explicit RunFiles(std::string prefix) : prefix_(std::move(prefix)) {}
    RunFiles(const RunFiles &) = delete;
    RunFiles &operator=(const RunFiles &) = delete;
    ~RunFiles() {
        if (prefix_.empty()) return;
        for (const char *what : {"_states.sto", "_signals.sto", "_excitations.sto"}) {
            std::error_code ec;
            std::filesystem::remove(prefix_ + what, ec);
        }
    }

  private:
    std::string prefix_;
};

const std::vector<std::string> kSignals = {"pole_angle_from_vertical", "hand_x_from_start",
                                           "disturbance_force_x", "hand_force_command"};

class PoleRunner : public KindRunner {
  public:
    explicit PoleRunner(const Spec &spec) : spec_(spec) {
        model_ = spec.model.empty() ? stub::bundled_file("models/arm26_pole.osim") : spec.model;
        for (const auto &f : spec.fixed) check_name(f.first);
        for (const auto &v : spec.vary) check_name(v.name);
        for (long i = 0; i < run_count(spec); ++i) options(run_values(spec, i));  // values
        prepare_setups();
        reference_ = reference_table(spec);
        std::vector<std::string> columns = setups_.begin()->second->state_names;
        columns.insert(columns.end(), kSignals.begin(), kSignals.end());
        check_metrics(spec, known_metrics(RunKind::Pole), columns, reference_.get());
        for (const auto &m : spec.metrics) {
            metrics_.push_back(parse_metric(m));
            needs_tables_ |= !metrics_.back().column.empty();
        }
        check_model_parameters(spec, model_, setups_.begin()->second->model_options);
        if (needs_tables_ || !spec.sto_dir.empty()) make_work_dir();
    }

    Outcome run(const RunValues &values) const override {
        PoleDemoOptions o = options(values);
        const stub::PoleSetup &nominal = *setups_.at(o.baseline_floor);
        const std::string overrides = model_overrides(values);
        // A run with model parameters set keeps the nominal controller design (baseline,
        // gains) and loads the simulated arm with its options.
        stub::PoleSetup varied;
        if (!overrides.empty()) {
            varied = nominal;
            varied.model_options += ";" + overrides;
        }
        const stub::PoleSetup &setup = overrides.empty() ? nominal : varied;
        const bool files = needs_tables_ || !spec_.sto_dir.empty();
        if (files) {
            o.out_dir = spec_.sto_dir.empty() ? work_dir_ : spec_.sto_dir;
            o.name = run_name(values.index);
        }
        const RunFiles cleanup(files && spec_.sto_dir.empty() ? o.out_dir + "/" + o.name : "");
        Outcome out;
        const stub::PoleDemoResult r = run_pole_demo(o, setup);
        if (r.stopped) {
            out.status = "stopped";
            out.message = r.message;
        }
        Storage states, signals;
        if (needs_tables_) {
            const std::string prefix = o.out_dir + "/" + o.name;
            states = read_storage(prefix + "_states.sto");
            signals = read_storage(prefix + "_signals.sto");
        }
        for (const MetricRef &m : metrics_) out.metrics.push_back(metric(m, r, states, signals));
        return out;
    }

  private:
    void check_name(const std::string &name) const {
        if (find_parameter(name) || is_model_parameter(name)) return;
        spec_error(
            spec_, "unknown parameter '" + name + "' for kind pole (known: " + [] {
                std::string s;
                for (const auto &p : known_parameters(RunKind::Pole))
                    s += (s.empty() ? "" : ", ") + p;
                return s;
            }() + ")");
    }

    PoleDemoOptions options(const RunValues &values) const {
        PoleDemoOptions o;
        for (const auto &[name, value] : values.values) {
            const PoleParameter *p = find_parameter(name);
            if (!p) continue;  // set: parameters go to the model options
            if (p->words.empty())
                p->apply(o, checked_number(spec_, name, value, p->rule), "");
            else
                p->apply(o, 0, checked_word(spec_, name, value, p->words));
        }
        return o;
    }

    // One static optimisation and muscle-gain design per co-contraction value.
    void prepare_setups() {
        std::vector<double> floors{stub::kDefaultBaselineFloor};
        const std::vector<Value> given = values_taken(spec_, "cocontraction");
        if (!given.empty()) floors.clear();
        for (const Value &v : given) floors.push_back(v.number);
        if (floors.size() > 1000)
            spec_error(spec_,
                       "parameter 'cocontraction' takes more than 1000 values (each needs "
                       "its own static optimisation)");
        for (double f : floors) {
            if (setups_.count(f)) continue;
            auto s = std::make_unique<stub::PoleSetup>();
            try {
                stub::prepare_pole_setup(*s, model_, "", f);
            } catch (const std::exception &e) {
                spec_error(spec_, "the pole demo's setup (model " + model_ + ", cocontraction " +
                                      value_text(Value{false, f, ""}) + "): " + e.what());
            }
            setups_.emplace(f, std::move(s));
        }
    }

    void make_work_dir() {
        std::error_code ec;
        work_dir_ = spec_.output + ".work";
        const std::string dir = spec_.sto_dir.empty() ? work_dir_ : spec_.sto_dir;
        std::filesystem::create_directories(dir, ec);
        if (ec) spec_error(spec_, "cannot create " + dir + ": " + ec.message());
    }

    double metric(const MetricRef &m, const stub::PoleDemoResult &r, const Storage &states,
                  const Storage &signals) const {
        if (m.kind == "max_pole_angle") return r.max_pole_angle_deg;
        if (m.kind == "max_hand_excursion") return r.max_hand_excursion;
        if (m.kind == "max_line_drift") return r.max_line_drift;
        if (m.kind == "fall_time") return r.fall_time;
        if (m.kind == "evaluations") return static_cast<double>(r.run.stats.derivative_evals);
        if (m.kind == "steps") return static_cast<double>(r.run.stats.steps);
        if (m.kind == "rejected") return static_cast<double>(r.run.stats.rejected);
        if (m.kind == "wall_time") return r.wall_seconds;
        const Storage &table = signals.column(m.column) >= 0 ? signals : states;
        return table_metric(m, table, reference_.get());
    }

    const Spec &spec_;
    std::string model_;
    std::map<double, std::unique_ptr<stub::PoleSetup>> setups_;
    std::shared_ptr<const Storage> reference_;
    std::vector<MetricRef> metrics_;
    bool needs_tables_ = false;
    std::string work_dir_;
};

}  // namespace

std::unique_ptr<KindRunner> make_pole_runner(const Spec &spec) {
    return std::make_unique<PoleRunner>(spec);
}

std::vector<std::string> pole_parameter_names() {
    std::vector<std::string> names;
    for (const auto &p : pole_parameters()) names.push_back(p.name);
    names.push_back("set:ELEMENT.PROPERTY");
    return names;
}

}  // namespace sinew::sweep
