// A sweep: one spec file (JSON, docs/sweeps.md) naming the kind of run, the values to vary and
// the metrics to keep, expanded into a numbered list of runs. Everything a run needs is checked
// here, before any run starts, so that a typo fails at once naming the parameter, value or
// metric.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sinew::sweep {

enum class RunKind { Pole, Forward, Diagram };

// A parameter's value: a number, or a word (a solver's or integrator's name, on/off, a path).
struct Value {
    bool is_text = false;
    double number = 0;
    std::string text;
};
// As the table writes it: a number in the shortest form that reads back bit for bit.
std::string value_text(const Value &v);

// One varied parameter: its values, or a seeded random draw per sample.
struct Variation {
    std::string name;
    std::vector<Value> values;  // list, range, grid
    enum class Draw { None, Uniform, Integers, Normal } draw = Draw::None;
    double a = 0, b = 0;  // uniform [a, b], integers [a, b], normal mean a, sd b
};

struct Spec {
    std::string path;  // the spec file
    std::string base_dir;
    RunKind kind = RunKind::Pole;
    std::string model;                                 // resolved against base_dir
    std::string diagram;                               // the description file (diagram kind)
    std::string reference;                             // a .sto for rms: metrics
    std::vector<std::pair<std::string, Value>> fixed;  // every run's values
    std::vector<Variation> vary;                       // in the spec's order
    long samples = 1;  // random draws per combination of the listed values
    std::uint64_t random_seed = 1;
    std::vector<std::string> metrics;
    std::string output;   // the CSV table
    std::string sto_dir;  // "" : no per-run .sto files
};

// One run: its number and every parameter's value (fixed ones first, then the varied ones).
struct RunValues {
    long index = 0;
    std::vector<std::pair<std::string, Value>> values;
};

// Reads and checks a spec file. Throws sinew::Error naming the file and the key.
Spec read_spec(const std::string &path);
// Parses spec text as if it were the file `path`.
Spec parse_spec(const std::string &text, const std::string &path);

// The number of runs: the product of the listed values' counts, times samples.
long run_count(const Spec &spec);
// The values of run `index` (0-based). Random draws depend on the spec's seed, the run's sample
// number and the parameter's name only, so a run is the same whatever order runs are made in.
RunValues run_values(const Spec &spec, long index);

// The table's columns: run, the varied parameters, the metrics, status, message.
std::vector<std::string> table_header(const Spec &spec);

const char *run_kind_name(RunKind kind);

}  // namespace sinew::sweep
