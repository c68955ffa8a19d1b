#include "sweep/sweep_runner.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "io/compare.h"
#include "io/model_reader.h"
#include "model/error.h"
#include "plant/load_options.h"
#include "plant/plant.h"
#include "sweep/sweep_kinds.h"

namespace sinew::sweep {

namespace {

const char kModelPrefix[] = "set:";

std::string joined(const std::vector<std::string> &items) {
    std::string out;
    for (const auto &i : items) out += (out.empty() ? "" : ", ") + i;
    return out;
}

// The shortest text that reads back to the same double.
std::string metric_text(double v) {
    char buf[40];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::string(buf, end);
}

// One line: the table holds one row per run.
std::string one_line(std::string s) {
    for (char &c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

}  // namespace

// ---- shared helpers ----------------------------------------------------------------------

void spec_error(const Spec &spec, const std::string &message) {
    throw Error(spec.path + ": " + message);
}

MetricRef parse_metric(const std::string &name) {
    MetricRef m;
    m.name = name;
    m.kind = name;
    const auto colon = name.find(':');
    if (colon != std::string::npos) {
        m.kind = name.substr(0, colon);
        m.column = name.substr(colon + 1);
    }
    return m;
}

double checked_number(const Spec &spec, const std::string &name, const Value &v,
                      const NumberRule &rule) {
    const std::string what = "parameter '" + name + "' value '" + value_text(v) + "'";
    if (v.is_text) spec_error(spec, what + ": expected a number");
    const double x = v.number;
    const bool above = rule.lo_exclusive ? x > rule.lo : x >= rule.lo;
    if (!above || x > rule.hi || (rule.whole && x != std::floor(x))) {
        std::string allowed = rule.whole ? "a whole number" : "a number";
        if (rule.lo > -1e300)
            allowed += std::string(rule.lo_exclusive ? " > " : " >= ") + metric_text(rule.lo);
        if (rule.hi < 1e300) allowed += " and <= " + metric_text(rule.hi);
        spec_error(spec, what + " is out of range (allowed: " + allowed + ")");
    }
    return x;
}

std::string checked_word(const Spec &spec, const std::string &name, const Value &v,
                         const std::vector<std::string> &words) {
    if (!v.is_text || std::find(words.begin(), words.end(), v.text) == words.end())
        spec_error(spec, "parameter '" + name + "' value '" + value_text(v) + "' is not one of " +
                             joined(words));
    return v.text;
}

bool is_model_parameter(const std::string &name) {
    return name.rfind(kModelPrefix, 0) == 0;
}

std::string model_overrides(const RunValues &values) {
    std::string out;
    for (const auto &[name, value] : values.values)
        if (is_model_parameter(name))
            out += (out.empty() ? "" : ";") + std::string("set=") +
                   name.substr(sizeof kModelPrefix - 1) + "=" + value_text(value);
    return out;
}

std::vector<Value> values_taken(const Spec &spec, const std::string &name) {
    for (const auto &f : spec.fixed)
        if (f.first == name) return {f.second};
    std::vector<Value> out;
    for (const auto &v : spec.vary) {
        if (v.name != name) continue;
        if (v.draw == Variation::Draw::None) return v.values;
        // Every draw: sample s of run s (the first combination) is sample s of every run.
        for (long s = 0; s < spec.samples; ++s)
            for (const auto &[n, x] : run_values(spec, s).values)
                if (n == name) out.push_back(x);
    }
    return out;
}

void check_model_parameters(const Spec &spec, const std::string &model,
                            const std::string &base_options) {
    std::vector<std::string> names;
    for (const auto &f : spec.fixed) names.push_back(f.first);
    for (const auto &v : spec.vary) names.push_back(v.name);
    ModelSpec model_spec;
    bool read = false;
    for (const auto &name : names) {
        if (!is_model_parameter(name)) continue;
        if (!read) model_spec = read_model_file(model);
        read = true;
        std::vector<Value> values = values_taken(spec, name);
        if (values.empty()) continue;
        // A random draw: its smallest and largest value stand for the rest.
        bool drawn = false;
        for (const auto &v : spec.vary) drawn |= v.name == name && v.draw != Variation::Draw::None;
        if (drawn) {
            auto [lo, hi] = std::minmax_element(
                values.begin(), values.end(), [](auto &a, auto &b) { return a.number < b.number; });
            values = {*lo, *hi};
        }
        for (const Value &v : values) {
            const std::string option =
                "set=" + name.substr(sizeof kModelPrefix - 1) + "=" + value_text(v);
            try {
                LoadOptions o =
                    parse_load_options(base_options.empty() ? option : base_options + ";" + option);
                Plant::build(model_spec, o);
            } catch (const std::exception &e) {
                spec_error(spec,
                           "parameter '" + name + "' value '" + value_text(v) + "': " + e.what());
            }
        }
    }
}

void check_metrics(const Spec &spec, const std::vector<std::string> &plain,
                   const std::vector<std::string> &columns, const Storage *reference) {
    const std::vector<std::string> tables{"final", "max_abs", "rms"};
    for (const auto &name : spec.metrics) {
        const MetricRef m = parse_metric(name);
        if (m.column.empty()) {
            if (std::find(plain.begin(), plain.end(), m.kind) != plain.end()) continue;
            spec_error(spec, "unknown metric '" + name + "' (known: " + joined(plain) +
                                 ", final:COLUMN, max_abs:COLUMN, rms:COLUMN)");
        }
        if (std::find(tables.begin(), tables.end(), m.kind) == tables.end())
            spec_error(spec, "unknown metric '" + name +
                                 "' (table metrics are final:, max_abs: and rms:)");
        if (std::find(columns.begin(), columns.end(), m.column) == columns.end())
            spec_error(spec, "metric '" + name + "': a run's table has no column '" + m.column +
                                 "' (columns: " + joined(columns) + ")");
        if (m.kind != "rms") continue;
        if (!reference)
            spec_error(spec, "metric '" + name + "' needs a \"reference\" table (.sto)");
        if (reference->column(m.column) < 0)
            spec_error(spec, "metric '" + name + "': the reference " + spec.reference +
                                 " has no column '" + m.column + "'");
    }
}

std::shared_ptr<const Storage> reference_table(const Spec &spec) {
    if (spec.reference.empty()) return nullptr;
    try {
        return std::make_shared<const Storage>(read_storage(spec.reference));
    } catch (const std::exception &e) {
        spec_error(spec, std::string("reference: ") + e.what());
    }
}

double table_metric(const MetricRef &m, const Storage &table, const Storage *reference) {
    const int c = table.column(m.column);
    if (c < 0 || table.rows.empty())
        throw Error("metric " + m.name + ": the run's table has no column or no rows");
    if (m.kind == "final") return table.rows.back()[static_cast<std::size_t>(c)];
    if (m.kind == "max_abs") {
        double top = 0;
        for (const auto &row : table.rows)
            top = std::max(top, std::fabs(row[static_cast<std::size_t>(c)]));
        return top;
    }
    // rms: this column alone against the reference's, interpolated at the run's times.
    Storage mine;
    mine.labels = {"time", m.column};
    mine.in_degrees = table.in_degrees;
    for (const auto &row : table.rows)
        mine.rows.push_back({row[0], row[static_cast<std::size_t>(c)]});
    const StorageComparison cmp = compare_storages(mine, *reference);
    const ColumnDifference *d = cmp.find(m.column);
    if (d == nullptr || cmp.rows == 0)
        throw Error("metric " + m.name + ": nothing compared (no common time span)");
    return d->rms;
}

std::string run_name(long index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "run_%06ld", index);
    return buf;
}

std::vector<std::string> known_metrics(RunKind kind) {
    switch (kind) {
        case RunKind::Pole:
            return {"max_pole_angle", "max_hand_excursion", "max_line_drift",
                    "fall_time",      "evaluations",        "steps",
                    "rejected",       "wall_time"};
        case RunKind::Forward:
            return {"evaluations", "steps", "wall_time"};
        case RunKind::Diagram:
            return {"evaluations", "steps", "rejected", "t_end", "wall_time"};
    }
    return {};
}

std::vector<std::string> known_parameters(RunKind kind) {
    switch (kind) {
        case RunKind::Pole:
            return pole_parameter_names();
        case RunKind::Forward:
            return forward_parameter_names();
        case RunKind::Diagram:
            return {"NAME of each ${NAME} in the diagram"};
    }
    return {};
}

// ---- Runner --------------------------------------------------------------------------------

struct Runner::Impl {
    Spec spec;
    std::unique_ptr<KindRunner> kind;
};

Runner::Runner(const Spec &spec) : impl_(std::make_unique<Impl>()) {
    impl_->spec = spec;
    switch (spec.kind) {
        case RunKind::Pole:
            impl_->kind = make_pole_runner(impl_->spec);
            break;
        case RunKind::Forward:
            impl_->kind = make_forward_runner(impl_->spec);
            break;
        case RunKind::Diagram:
            impl_->kind = make_diagram_runner(impl_->spec);
            break;
    }
}

Runner::~Runner() = default;

const Spec &Runner::spec() const {
    return impl_->spec;
}

long Runner::size() const {
    return run_count(impl_->spec);
}

std::vector<std::string> Runner::run(long index) const {
    const Spec &spec = impl_->spec;
    const RunValues values = run_values(spec, index);
    Outcome out;
    try {
        out = impl_->kind->run(values);
    } catch (const std::exception &e) {
        out = Outcome{};
        out.status = "failed";
        out.message = e.what();
    } catch (...) {
        out = Outcome{};
        out.status = "failed";
        out.message = "unknown error";
    }
    std::vector<std::string> cells{std::to_string(index)};
    for (const auto &v : spec.vary)
        for (const auto &[name, value] : values.values)
            if (name == v.name) cells.push_back(value_text(value));
    for (std::size_t m = 0; m < spec.metrics.size(); ++m)
        cells.push_back(m < out.metrics.size() ? metric_text(out.metrics[m]) : std::string());
    cells.push_back(out.status);
    cells.push_back(one_line(out.message));
    return cells;
}

}  // namespace sinew::sweep
