// A stub-host diagram as a kind of sweep run: the description file with each ${NAME} replaced
// by the run's value of NAME (${run} by the run's number, ${sto_dir} by the spec's sto_dir).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "blocks.h"
#include "description.h"
#include "diagram.h"
#include "host_error.h"
#include "model/error.h"
#include "sweep/sweep_kinds.h"
#include "sweep/sweep_runner.h"

namespace sinew::sweep {

namespace {

// The NAMEs of every ${NAME} in the text.
std::set<std::string> placeholders(const Spec &spec, const std::string &text) {
    std::set<std::string> names;
    for (auto at = text.find("${"); at != std::string::npos; at = text.find("${", at + 2)) {
        const auto end = text.find('}', at);
        if (end == std::string::npos) spec_error(spec, spec.diagram + ": an unclosed ${");
        names.insert(text.substr(at + 2, end - at - 2));
    }
    return names;
}

class DiagramRunner : public KindRunner {
  public:
    explicit DiagramRunner(const Spec &spec) : spec_(spec) {
        if (spec.diagram.empty()) spec_error(spec, "kind diagram needs a \"diagram\" file");
        std::ifstream in(spec.diagram);
        if (!in) spec_error(spec, "diagram: cannot read " + spec.diagram);
        std::stringstream text;
        text << in.rdbuf();
        text_ = text.str();
        base_dir_ = std::filesystem::path(spec.diagram).parent_path().string();
        const std::set<std::string> used = placeholders(spec, text_);
        std::set<std::string> given{"run", "sto_dir"};
        for (const auto &f : spec.fixed) given.insert(f.first);
        for (const auto &v : spec.vary) given.insert(v.name);
        for (const auto &name : given)
            if (!used.count(name) && name != "run" && name != "sto_dir")
                spec_error(spec, "unknown parameter '" + name + "': " + spec.diagram +
                                     " has no ${" + name + "}");
        for (const auto &name : used)
            if (!given.count(name))
                spec_error(spec, spec.diagram + " uses ${" + name +
                                     "}, which the spec does not "
                                     "give (fixed or vary)");
        if (!spec.sto_dir.empty()) {
            std::error_code ec;
            std::filesystem::create_directories(spec.sto_dir, ec);
        }
        // Each run's text must parse (solver settings, block lines) before any run.
        for (long i = 0; i < run_count(spec); ++i) {
            try {
                description(run_values(spec, i));
            } catch (const std::exception &e) {
                spec_error(spec, "run " + std::to_string(i) + ": " + e.what());
            }
        }
        std::vector<std::string> logs;
        for (const auto &b : description(run_values(spec, 0)).blocks)
            if (b.type == "log") logs.push_back(b.name);
        for (const auto &m : spec.metrics) {
            metrics_.push_back(parse_metric(m));
            const MetricRef &r = metrics_.back();
            if (r.column.empty() || r.kind == "rms") continue;
            const std::string log = r.column.substr(0, r.column.find('.'));
            bool found = false;
            for (const auto &l : logs) found |= l == log;
            if (!found || r.column.find('.') == std::string::npos)
                spec_error(spec, "metric '" + m +
                                     "': expected LOG.COLUMN with LOG a log block of " +
                                     spec.diagram);
        }
        for (const auto &m : metrics_) {
            if (!m.column.empty() && m.kind != "final" && m.kind != "max_abs")
                spec_error(spec, "unknown metric '" + m.name +
                                     "' for kind diagram (table metrics: final:LOG.COLUMN, "
                                     "max_abs:LOG.COLUMN)");
            if (m.column.empty()) check_metrics_plain(m);
        }
    }

    Outcome run(const RunValues &values) const override {
        const stub::Description d = description(values);
        stub::Diagram diagram(d.name);
        stub::BuildOptions b;
        b.default_sfunction = stub::default_sfunction_module();
        stub::build_diagram(d, diagram, b);
        const auto start = std::chrono::steady_clock::now();
        const stub::RunResult r = diagram.run(d.t0, d.tf, d.solver);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        Outcome out;
        for (const MetricRef &m : metrics_) {
            if (m.kind == "evaluations")
                out.metrics.push_back(static_cast<double>(r.stats.derivative_evals));
            else if (m.kind == "steps")
                out.metrics.push_back(static_cast<double>(r.stats.steps));
            else if (m.kind == "rejected")
                out.metrics.push_back(static_cast<double>(r.stats.rejected));
            else if (m.kind == "t_end")
                out.metrics.push_back(r.t_end);
            else if (m.kind == "wall_time")
                out.metrics.push_back(wall);
            else
                out.metrics.push_back(log_metric(diagram, m));
        }
        return out;
    }

  private:
    void check_metrics_plain(const MetricRef &m) const {
        const std::vector<std::string> known = known_metrics(RunKind::Diagram);
        if (std::find(known.begin(), known.end(), m.kind) != known.end()) return;
        std::string list;
        for (const auto &k : known) list += k + ", ";
        spec_error(spec_, "unknown metric '" + m.name + "' (known: " + list +
                              "final:LOG.COLUMN, max_abs:LOG.COLUMN)");
    }

    std::string substituted(const RunValues &values) const {
        std::string text = text_;
        auto replace = [&](const std::string &name, const std::string &value) {
            const std::string key = "${" + name + "}";
            for (auto at = text.find(key); at != std::string::npos;
                 at = text.find(key, at + value.size()))
                text.replace(at, key.size(), value);
        };
        for (const auto &[name, value] : values.values) replace(name, value_text(value));
        replace("run", std::to_string(values.index));
        replace("sto_dir", spec_.sto_dir.empty() ? "." : spec_.sto_dir);
        return text;
    }

    stub::Description description(const RunValues &values) const {
        return stub::parse_description(substituted(values), spec_.diagram, base_dir_);
    }

    // The final value or the largest |value| of a log block's column, from its rows.
    static double log_metric(const stub::Diagram &diagram, const MetricRef &m) {
        const auto dot = m.column.find('.');
        const auto *log =
            dynamic_cast<const stub::LoggerBlock *>(diagram.find(m.column.substr(0, dot)));
        if (log == nullptr) throw Error("metric " + m.name + ": no log block");
        Storage table;
        table.labels = {"time"};
        table.labels.insert(table.labels.end(), log->labels().begin(), log->labels().end());
        for (std::size_t i = 0; i < log->rows().size(); ++i) {
            std::vector<double> row{log->times()[i]};
            row.insert(row.end(), log->rows()[i].begin(), log->rows()[i].end());
            table.rows.push_back(row);
        }
        MetricRef column = m;
        column.column = m.column.substr(dot + 1);
        return table_metric(column, table, nullptr);
    }

    const Spec &spec_;
    std::string text_, base_dir_;
    std::vector<MetricRef> metrics_;
};

}  // namespace

std::unique_ptr<KindRunner> make_diagram_runner(const Spec &spec) {
    return std::make_unique<DiagramRunner>(spec);
}

}  // namespace sinew::sweep
