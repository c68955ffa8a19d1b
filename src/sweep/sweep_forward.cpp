// The forward tool as a kind of sweep run: run_forward with the spec's values.
#include <filesystem>
#include <functional>

#include "io/model_reader.h"
#include "model/error.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sweep/sweep_kinds.h"
#include "sweep/sweep_runner.h"
#include "tools/forward_tool.h"

namespace sinew::sweep {

namespace {

struct ForwardParameter {
    const char *name;
    bool word;  // a text value (a name or a path) rather than a number
    std::function<void(ForwardOptions &, const Value &)> apply;
};

const std::vector<ForwardParameter> &forward_parameters() {
    static const std::vector<ForwardParameter> p = {
        {"initial_time", false,
         [](ForwardOptions &o, const Value &v) { o.initial_time = v.number; }},
        {"final_time", false, [](ForwardOptions &o, const Value &v) { o.final_time = v.number; }},
        {"tolerance", false, [](ForwardOptions &o, const Value &v) { o.tolerance = v.number; }},
        {"max_step", false, [](ForwardOptions &o, const Value &v) { o.max_step = v.number; }},
        {"min_step", false, [](ForwardOptions &o, const Value &v) { o.min_step = v.number; }},
        {"max_steps", false,
         [](ForwardOptions &o, const Value &v) { o.max_steps = static_cast<int>(v.number); }},
        {"report_interval", false,
         [](ForwardOptions &o, const Value &v) { o.report_interval = v.number; }},
        {"integrator", true, [](ForwardOptions &o, const Value &v) { o.integrator = v.text; }},
        {"equilibrate", true,
         [](ForwardOptions &o, const Value &v) { o.equilibrate = v.text == "on"; }},
        {"controls", true, [](ForwardOptions &o, const Value &v) { o.controls_file = v.text; }},
        {"states", true, [](ForwardOptions &o, const Value &v) { o.states_file = v.text; }},
    };
    return p;
}

NumberRule step_limit() {
    NumberRule r;
    r.lo = 1;
    r.hi = 2e9;
    r.whole = true;
    return r;
}

const ForwardParameter *find_parameter(const std::string &name) {
    for (const auto &p : forward_parameters())
        if (name == p.name) return &p;
    return nullptr;
}

class ForwardRunner : public KindRunner {
  public:
    explicit ForwardRunner(const Spec &spec) : spec_(spec) {
        if (spec.model.empty()) spec_error(spec, "kind forward needs a \"model\"");
        for (const auto &f : spec.fixed) check_name(f.first);
        for (const auto &v : spec.vary) check_name(v.name);
        for (long i = 0; i < run_count(spec); ++i) check_options(run_values(spec, i));
        check_model_parameters(spec, spec.model, "");
        reference_ = reference_table(spec);
        std::vector<std::string> columns;
        try {
            columns = Plant::build(read_model_file(spec.model), LoadOptions{})->state_names();
        } catch (const std::exception &e) {
            spec_error(spec, std::string("model: ") + e.what());
        }
        check_metrics(spec, known_metrics(RunKind::Forward), columns, reference_.get());
        for (const auto &m : spec.metrics) metrics_.push_back(parse_metric(m));
        work_dir_ = spec.sto_dir.empty() ? spec.output + ".work" : spec.sto_dir;
        std::error_code ec;
        std::filesystem::create_directories(work_dir_, ec);
        if (ec) spec_error(spec, "cannot create " + work_dir_ + ": " + ec.message());
    }

    Outcome run(const RunValues &values) const override {
        ForwardOptions o = options(values);
        o.results_directory = work_dir_;
        o.name = run_name(values.index);
        o.quiet = true;
        const ForwardResult r = run_forward(o);
        if (spec_.sto_dir.empty()) {
            std::error_code ec;
            std::filesystem::remove(r.states_path, ec);  // a failed run's partial file stays
        }
        Outcome out;
        if (!r.ok) {
            out.status = "failed";
            out.message = r.message;
            return out;
        }
        for (const MetricRef &m : metrics_) {
            if (m.kind == "evaluations")
                out.metrics.push_back(static_cast<double>(r.derivative_evaluations));
            else if (m.kind == "steps")
                out.metrics.push_back(r.steps);
            else if (m.kind == "wall_time")
                out.metrics.push_back(r.wall_seconds);
            else
                out.metrics.push_back(table_metric(m, r.states, reference_.get()));
        }
        return out;
    }

  private:
    void check_name(const std::string &name) const {
        if (find_parameter(name) || is_model_parameter(name)) return;
        std::string known;
        for (const auto &p : forward_parameters())
            known += std::string(known.empty() ? "" : ", ") + p.name;
        spec_error(spec_, "unknown parameter '" + name + "' for kind forward (known: " + known +
                              ", set:ELEMENT.PROPERTY)");
    }

    ForwardOptions options(const RunValues &values) const {
        ForwardOptions o;
        o.model_file = spec_.model;
        o.equilibrate = true;  // as `sinew forward --model`
        for (const auto &[name, value] : values.values) {
            const ForwardParameter *p = find_parameter(name);
            if (!p) continue;
            if (p->word != value.is_text)
                spec_error(spec_, "parameter '" + name + "' value '" + value_text(value) +
                                      "': expected " + (p->word ? "a string" : "a number"));
            // Ranges are validate_forward_options'; the step limit must fit an int first.
            if (name == "max_steps") checked_number(spec_, name, value, step_limit());
            Value v = value;
            if (p->word && (name == "controls" || name == "states") &&
                !std::filesystem::path(v.text).is_absolute())
                v.text = (std::filesystem::path(spec_.base_dir) / v.text).string();
            p->apply(o, v);
        }
        o.load = parse_load_options(model_overrides(values));
        return o;
    }

    void check_options(const RunValues &values) const {
        ForwardOptions o = options(values);
        for (const auto &[name, value] : values.values)
            if (name == "equilibrate") checked_word(spec_, name, value, {"on", "off"});
        for (const std::string *file : {&o.controls_file, &o.states_file})
            if (!file->empty() && !std::filesystem::exists(*file))
                spec_error(spec_, "run " + std::to_string(values.index) + ": no file " + *file);
        try {
            validate_forward_options(o);
        } catch (const std::exception &e) {
            spec_error(spec_, "run " + std::to_string(values.index) + ": " + e.what());
        }
    }

    const Spec &spec_;
    std::shared_ptr<const Storage> reference_;
    std::vector<MetricRef> metrics_;
    std::string work_dir_;
};

}  // namespace

std::unique_ptr<KindRunner> make_forward_runner(const Spec &spec) {
    return std::make_unique<ForwardRunner>(spec);
}

std::vector<std::string> forward_parameter_names() {
    std::vector<std::string> names;
    for (const auto &p : forward_parameters()) names.push_back(p.name);
    names.push_back("set:ELEMENT.PROPERTY");
    return names;
}

}  // namespace sinew::sweep
