// Internal to src/sweep: what each kind of run implements, and the helpers they share.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "io/storage.h"
#include "sweep/sweep_spec.h"

namespace sinew::sweep {

// A metric as named in the spec: "max_pole_angle", or a table metric "final:COLUMN",
// "max_abs:COLUMN", "rms:COLUMN".
struct MetricRef {
    std::string name;    // as given
    std::string kind;    // "final", "max_abs", "rms", or the plain name
    std::string column;  // for table metrics
};
MetricRef parse_metric(const std::string &name);

struct Outcome {
    std::string status = "ok";  // ok, stopped, failed
    std::string message;
    std::vector<double> metrics;  // in the spec's order (empty when failed)
};

class KindRunner {
  public:
    virtual ~KindRunner() = default;
    virtual Outcome run(const RunValues &values) const = 0;
};

// Each throws sinew::Error naming the spec and the parameter, value or metric that no run
// could use.
std::unique_ptr<KindRunner> make_pole_runner(const Spec &spec);
std::unique_ptr<KindRunner> make_forward_runner(const Spec &spec);
std::unique_ptr<KindRunner> make_diagram_runner(const Spec &spec);
std::vector<std::string> pole_parameter_names();
std::vector<std::string> forward_parameter_names();

// ---- shared helpers ----------------------------------------------------------------------

[[noreturn]] void spec_error(const Spec &spec, const std::string &message);

// The allowed range of a numeric parameter, checked with a message naming it and the value.
struct NumberRule {
    double lo = -1e300, hi = 1e300;
    bool lo_exclusive = false, whole = false;
};
double checked_number(const Spec &spec, const std::string &name, const Value &v,
                      const NumberRule &rule);
// One of the words (e.g. on, off).
std::string checked_word(const Spec &spec, const std::string &name, const Value &v,
                         const std::vector<std::string> &words);

// "set=PATH=VALUE;..." of a run's set:PATH parameters ("" when none).
std::string model_overrides(const RunValues &values);
bool is_model_parameter(const std::string &name);
// Builds the model once for every listed value of each set: parameter (and the smallest and
// largest draw of a random one), with base_options, so that a bad element, property or value
// fails before any run. Throws naming the parameter and the value.
void check_model_parameters(const Spec &spec, const std::string &model,
                            const std::string &base_options);

// Every value each parameter takes over the sweep: the listed ones, or the draws.
std::vector<Value> values_taken(const Spec &spec, const std::string &name);

// Checks each metric's name against the kind's plain metrics and, for table metrics, the
// columns a run's table has (and the reference's, for rms:).
void check_metrics(const Spec &spec, const std::vector<std::string> &plain,
                   const std::vector<std::string> &columns, const Storage *reference);
// A table metric of `table` (final value, largest |value|, RMS against the reference
// interpolated at the table's times).
double table_metric(const MetricRef &m, const Storage &table, const Storage *reference);
// Reads spec.reference when a metric needs it (else an empty pointer).
std::shared_ptr<const Storage> reference_table(const Spec &spec);

// The run's file prefix: run_000012.
std::string run_name(long index);

}  // namespace sinew::sweep
