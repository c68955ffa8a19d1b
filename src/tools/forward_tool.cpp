#include "tools/forward_tool.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <sstream>
#include <system_error>

#include "io/control_set.h"
#include "io/forward_setup.h"
#include "io/io_text.h"
#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"
#include "tools/forward_run.h"

namespace sinew {

namespace {

using forward::Clock;
using forward::first_names;
using forward::Progress;
using forward::Run;

// The most rows a --report-interval may ask for (every row is kept in memory for the result).
constexpr double kMaxReportRows = 1e6;

// A controls file as read, before it is matched to a plant's inputs: a ControlSet XML, or a
// controls table (.sto/.mot, columns named after the inputs). Needs no model, so run_forward
// reads it while the model loads.
struct ControlSource {
    bool from_table = false;
    ControlSet set;
    Storage table;
};

ControlSource read_control_source(const std::string &path) {
    ControlSource source;
    const std::string ext = std::filesystem::path(path).extension().string();
    source.from_table = ext == ".sto" || ext == ".mot";
    if (!source.from_table) {
        source.set = read_control_set(path);
        return source;
    }
    Storage &table = source.table;
    table = read_storage(path);
    if (table.num_rows() == 0) throw Error(path + ": the controls table has no rows");
    if (!times_nondecreasing(table))
        throw Error(path + ": the controls table's times must not decrease");
    for (const auto &row : table.rows)
        for (double v : row)
            if (!std::isfinite(v))
                throw Error(path +
                            ": the controls table has a value that is not "
                            "finite at t = " +
                            std::to_string(row[0]));
    return source;
}

// The controls file read on a second thread. Anything but a regular file (a missing path, a
// pipe) is read in this thread when used, as it is when no thread can be started: a failing
// model load then never waits for that read to end.
std::future<ControlSource> read_in_background(const std::string &path) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) {
        try {
            return std::async(std::launch::async, read_control_source, path);
        } catch (const std::system_error &) {
        }
    }
    return std::async(std::launch::deferred, read_control_source, path);
}

// Excitations as functions of time, one per input, from a controls file (ControlSource).
// Inputs without a control get 0. Excitations outside [0, 1] are clamped; which inputs were
// clamped is remembered for one warning.
class ControlExcitations : public ExcitationProvider {
  public:
    ControlExcitations(const std::string &path, ControlSource source, const Plant &plant)
        : from_table_(source.from_table),
          set_(std::move(source.set)),
          table_(std::move(source.table)) {
        std::vector<std::string> names;
        if (from_table_)
            for (int c = 1; c < table_.num_columns(); ++c) names.push_back(table_.labels[c]);
        else
            for (const auto &c : set_.controls) names.push_back(c.name);
        for (const auto &n : names)
            if (plant.input_index(target_name(n)) < 0)
                throw Error(path + ": control '" + n + "' names no actuator of the model " +
                            plant.spec().source_file);
        for (int i = 0; i < plant.num_inputs(); ++i) {
            index_.push_back(find(plant.input_names()[i]));
            is_excitation_.push_back(plant.input_is_excitation(i) ? 1 : 0);
        }
        clamped_.assign(index_.size(), 0);
    }
    void excitations(double t, double *u) const override {
        for (size_t i = 0; i < index_.size(); ++i) {
            double v = 0.0;
            if (index_[i] >= 0)
                v = from_table_ ? interpolate(table_, index_[i], t) : set_.value(index_[i], t);
            if (is_excitation_[i] && (v < 0.0 || v > 1.0)) {
                v = v < 0.0 ? 0.0 : 1.0;
                clamped_[i] = 1;
            }
            u[i] = v;
        }
    }
    // Names of the inputs without a control, and of those whose excitation was clamped.
    std::vector<std::string> missing(const Plant &plant) const { return select(plant, index_, -1); }
    std::vector<std::string> clamped(const Plant &plant) const {
        std::vector<std::string> out;
        for (size_t i = 0; i < clamped_.size(); ++i)
            if (clamped_[i]) out.push_back(plant.input_names()[i]);
        return out;
    }

  private:
    // "BIClong.excitation" and "/forceset/BIClong" both control the input "BIClong".
    static std::string target_name(const std::string &name) {
        std::string n = name.substr(name.rfind('/') == std::string::npos ? 0 : name.rfind('/') + 1);
        const std::string suffix = ".excitation";
        if (n.size() > suffix.size() &&
            n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
            n.resize(n.size() - suffix.size());
        return n;
    }
    int find(const std::string &input) const {
        if (!from_table_) return set_.find(input);
        for (int c = 1; c < table_.num_columns(); ++c)
            if (target_name(table_.labels[c]) == input) return c;
        return -1;
    }
    static std::vector<std::string> select(const Plant &plant, const std::vector<int> &index,
                                           int value) {
        std::vector<std::string> out;
        for (size_t i = 0; i < index.size(); ++i)
            if (index[i] == value) out.push_back(plant.input_names()[i]);
        return out;
    }
    bool from_table_ = false;
    ControlSet set_;
    Storage table_;
    std::vector<int> index_;
    std::vector<char> is_excitation_;
    mutable std::vector<char> clamped_;
};

// Keeps a warning in the result (the caller reports them).
void warn(ForwardResult &result, const std::string &text) {
    result.warnings.push_back(text);
}

// "column 'r_elbw_flex' names no state of the model (closest: r_elbow_flex, ...)"
std::string unknown_column_message(const std::string &label, const Plant &plant) {
    const auto near = iotext::closest_names(label, plant.state_names(), 3);
    std::string msg = "column '" + label + "' names no state of the model";
    if (near.empty()) return msg;
    msg += " (closest:";
    for (std::size_t i = 0; i < near.size(); ++i) msg += (i ? ", " : " ") + near[i];
    return msg + ")";
}

// Initial states: model defaults, overridden by the states file's values at t0 (by name).
// Columns naming no state are warned of (an error with `strict`).
void apply_states_file(const std::string &path, const Plant &plant, double t0, double *x,
                       bool strict, ForwardResult &result) {
    Storage s = read_storage(path);
    if (s.num_rows() == 0) throw Error(path + ": no rows in the initial states file");
    if (s.in_degrees) convert_to_radians(s);
    int matched = 0;
    std::vector<std::string> unknown;
    for (int c = 1; c < s.num_columns(); ++c) {
        int i = plant.state_index(s.labels[c]);
        if (i < 0) {
            unknown.push_back(path + ": " + unknown_column_message(s.labels[c], plant));
            continue;
        }
        x[i] = interpolate(s, c, t0);
        ++matched;
    }
    if (matched == 0)
        throw Error(path + ": none of its columns names a state of the model (e.g. " +
                    plant.state_names().front() + ")");
    if (strict && !unknown.empty())
        throw Error(unknown.front() + " (strict: an error, not a warning)");
    for (const std::string &u : unknown) warn(result, u);
}

std::string range_error(const char *property, const char *flag, double value, const char *rule) {
    std::ostringstream o;
    o << property << " (" << flag << ") = " << value << ": must be " << rule;
    return o.str();
}

// Warnings about the controls, one per kind, naming the inputs; --strict turns the missing
// controls into an error.
void check_missing_controls(const ForwardOptions &options, const ControlExcitations &controls,
                            const Plant &plant, std::vector<std::string> &warnings) {
    std::vector<std::string> missing = controls.missing(plant);
    if (missing.empty()) return;
    const std::string text = options.controls_file + ": no control for " +
                             std::to_string(missing.size()) +
                             " input(s), held at 0: " + first_names(missing, 6);
    if (options.strict) throw Error(text + " (--strict)");
    warnings.push_back(text);
}

void warn_of_clamped_controls(const ForwardOptions &options, const ControlExcitations &controls,
                              const Plant &plant, std::vector<std::string> &warnings) {
    std::vector<std::string> clamped = controls.clamped(plant);
    if (!clamped.empty())
        warnings.push_back(options.controls_file + ": excitations outside [0, 1] " +
                           "clamped for " + first_names(clamped, 6));
}

}  // namespace

const std::vector<std::string> &forward_integrators() {
    static const std::vector<std::string> names{"rk-merson", "rk-feldberg", "rk3",
                                                "cvode-bdf", "cvode-adams", "simbody-rk-merson"};
    return names;
}

void validate_forward_options(const ForwardOptions &o) {
    auto fail = [](const std::string &text) { throw Error("forward: " + text); };
    if (o.model_file.empty()) fail("no model (give a setup file with <model_file> or --model)");
    if (!std::isfinite(o.initial_time))
        fail(range_error("initial_time", "--initial-time", o.initial_time, "a finite number"));
    if (!std::isfinite(o.final_time) || !(o.final_time > o.initial_time))
        fail(range_error("final_time", "--final-time", o.final_time,
                         ("after initial_time (" + std::to_string(o.initial_time) + ")").c_str()));
    if (!std::isfinite(o.tolerance) || !(o.tolerance > 0) || o.tolerance > 1)
        fail(range_error("integrator_error_tolerance", "--tolerance", o.tolerance,
                         "> 0 and at most 1"));
    if (!std::isfinite(o.max_step) || !(o.max_step > 0))
        fail(range_error("maximum_integrator_step_size", "--max-step", o.max_step,
                         "> 0 and finite"));
    if (!std::isfinite(o.min_step) || !(o.min_step > 0))
        fail(range_error("minimum_integrator_step_size", "--min-step", o.min_step, "> 0"));
    if (o.min_step > o.max_step)
        fail(
            "minimum_integrator_step_size (--min-step) = " + iotext::format_general(o.min_step, 6) +
            " is above maximum_integrator_step_size (--max-step) = " +
            iotext::format_general(o.max_step, 6));
    if (o.max_steps < 1)
        fail(range_error("maximum_number_of_integrator_steps", "--max-steps", o.max_steps, ">= 1"));
    if (o.precision != kRoundTripPrecision && (o.precision < 1 || o.precision > 20))
        fail(range_error("output_precision", "--precision", o.precision, "from 1 to 20"));
    // At most kMaxReportRows rows, each well above the spacing of doubles at these times.
    const double shortest_interval =
        std::max((o.final_time - o.initial_time) / kMaxReportRows,
                 1e-12 * std::max(std::abs(o.initial_time), std::abs(o.final_time)));
    if (!std::isfinite(o.report_interval) || o.report_interval < 0 ||
        (o.report_interval > 0 && o.report_interval < shortest_interval))
        fail(range_error(
            "report interval", "--report-interval", o.report_interval,
            ("0 (every step) or at least " + iotext::format_general(shortest_interval, 6) +
             " (at most " + iotext::format_general(kMaxReportRows, 6) + " rows)")
                .c_str()));
    const auto &known = forward_integrators();
    if (std::find(known.begin(), known.end(), o.integrator) == known.end()) {
        std::string list;
        for (const auto &k : known) list += (list.empty() ? "" : ", ") + k;
        if (o.integrator == "cpodes")
            fail(
                "integrator 'cpodes' is unavailable with this Simbody build (Simbody 3.7's "
                "CPodes aborts on an internal assertion when built without NDEBUG, as "
                "Debian's is); use cvode-bdf or cvode-adams");
        fail("unknown integrator '" + o.integrator + "' (--integrator: " + list + ")");
    }
}

ForwardResult run_forward(const ForwardOptions &options) {
    validate_forward_options(options);
    ForwardResult result;
    auto start = Clock::now();
    if (options.load.strict && !options.setup_warnings.empty())
        throw Error(options.setup_warnings.front() + " (strict: an error, not a warning)");
    for (const std::string &w : options.setup_warnings) warn(result, w);
    // The controls file is read on a second thread while the model loads (it needs no model);
    // its errors surface where it is used, after the model's.
    std::future<ControlSource> control_source;
    if (!options.controls_file.empty()) control_source = read_in_background(options.controls_file);
    ModelSpec spec = read_model_file(options.model_file, options.load.strict);
    auto plant = Plant::build(spec, options.load);
    for (const std::string &w : plant->warnings()) warn(result, w);  // the reader's among them
    Instance instance(plant);
    const int n = plant->num_states();
    std::vector<double> x(n);
    const double t0 = options.initial_time;
    if (instance.initial_states(t0, x.data()) != Status::Ok) throw Error(instance.message());
    if (!options.states_file.empty())
        apply_states_file(options.states_file, *plant, t0, x.data(), options.load.strict, result);
    const std::string massless = plant->massless_motion(t0, x.data());
    if (!massless.empty()) throw Error("forward: " + options.model_file + ": " + massless);

    std::unique_ptr<ControlExcitations> controls;
    if (control_source.valid()) {
        controls = std::make_unique<ControlExcitations>(options.controls_file, control_source.get(),
                                                        *plant);
        check_missing_controls(options, *controls, *plant, result.warnings);
    }
    std::vector<double> u(plant->num_inputs(), 0.0);
    if (controls) controls->excitations(t0, u.data());
    if (options.equilibrate && plant->num_muscles() > 0) {
        if (instance.equilibrate(t0, x.data(), u.data()) != Status::Ok &&
            !instance.message().empty())
            throw Error("forward: muscle equilibrium failed: " + instance.message());
    }
    // Like OpenSim's assembly at initSystem: start on the constraint manifold (a model's
    // default pose may miss its own constraints slightly; leg6dof9musc's coupler by 2e-8 rad).
    const double constraint_tolerance = forward::constraint_tolerance_of(options);
    if (plant->num_constraints() > 0 &&
        instance.project(t0, x.data(), std::min(constraint_tolerance, 1e-10)) != Status::Ok)
        throw Error("forward: the initial state cannot be put on the constraints: " +
                    instance.message());

    // Rows stream into <name>_states.partial.sto, renamed to <name>_states.sto on success: a
    // failed run never replaces an earlier good result.
    create_results_folder(options.results_directory,
                          "results folder (--results-dir, <results_directory>)");
    std::string name = options.name.empty() ? spec.name : options.name;
    result.states_path = options.results_directory + "/" + name + "_states.sto";
    result.partial_path = options.results_directory + "/" + name + "_states.partial.sto";
    const std::string mot_stem = options.results_directory + "/" + name + "_coordinates";
    if (options.write_mot) result.mot_path = mot_stem + ".partial.mot";  // named by a failure
    std::vector<std::string> labels{"time"};
    const auto &state_labels =
        options.state_path_names ? plant->state_path_names() : plant->state_names();
    for (const auto &s : state_labels) labels.push_back(s);
    StorageWriter writer(result.partial_path, name, labels, false, options.precision, 50);
    result.states.name = name;
    result.states.labels = labels;
    Progress progress(!options.quiet, t0, options.final_time);
    Run run{options, *plant, result, writer, progress, std::vector<double>(n + 1)};

    // The state handed to the integrators: the instance's, with x loaded and controls attached.
    SimTK::State &state = instance.upd_state();
    state.setTime(t0);
    plant->x_to_state(x.data(), state);
    plant->set_excitations(state, u.data());
    if (controls) plant->set_excitation_provider(state, controls.get());
    run.record(t0, x.data());

    const auto integration_start = Clock::now();
    forward::integrate(run, instance, controls.get(), x, state);
    result.integration_seconds =
        std::chrono::duration<double>(Clock::now() - integration_start).count();
    writer.close();
    progress.finish();
    if (controls) warn_of_clamped_controls(options, *controls, *plant, result.warnings);
    if (result.ok) {
        std::error_code ec;
        std::filesystem::rename(result.partial_path, result.states_path, ec);
        if (ec)
            throw Error(result.partial_path + ": could not rename to " + result.states_path + ": " +
                        ec.message());
    }
    if (options.write_mot) {
        // After the states' rename, so that a good .mot never sits beside older states. A
        // failed run's motion goes beside its partial states, sparing an earlier .mot; a good
        // run removes a failed one's.
        result.mot_path = mot_stem + (result.ok ? ".mot" : ".partial.mot");
        if (result.ok) {
            std::error_code ignored;
            std::filesystem::remove(mot_stem + ".partial.mot", ignored);
        }
        write_storage(result.mot_path, coordinates_motion(*plant, result.states),
                      options.precision);
    }
    result.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
}

Storage coordinates_motion(const Plant &plant, const Storage &states) {
    Storage mot;
    mot.name = states.name;
    mot.in_degrees = true;
    mot.labels.push_back("time");
    const int nc = plant.num_coordinates();
    std::vector<int> column(nc, -1);
    for (int c = 0; c < nc; ++c) {
        for (int k = 1; k < states.num_columns(); ++k)
            if (plant.state_index(states.labels[k]) == c) column[c] = k;
        if (column[c] < 0)
            throw Error(states.name + ": no column for coordinate " +
                        plant.spec().coordinates[c].name);
        mot.labels.push_back(plant.spec().coordinates[c].name);
    }
    for (const auto &row : states.rows) {
        std::vector<double> out{row[0]};
        for (int c = 0; c < nc; ++c) {
            const bool rotational = plant.spec().coordinates[c].motion == MotionType::Rotational;
            out.push_back(row[column[c]] * (rotational ? 180.0 / SimTK::Pi : 1.0));
        }
        mot.rows.push_back(std::move(out));
    }
    return mot;
}

ForwardOptions forward_options_from_setup(const std::string &setup_path) {
    ForwardSetup setup = read_forward_setup(setup_path);
    ForwardOptions o;
    o.setup_warnings = setup.warnings;
    o.model_file = setup.model_file;
    o.name = setup.name;
    o.initial_time = setup.initial_time;
    o.final_time = setup.final_time;
    o.tolerance = setup.integrator_error_tolerance;
    o.max_step = setup.maximum_integrator_step_size;
    o.min_step = setup.minimum_integrator_step_size;
    o.max_steps = setup.maximum_number_of_integrator_steps;
    o.states_file = setup.states_file;
    o.controls_file = setup.controls_file();
    o.equilibrate = setup.solve_for_equilibrium_for_auxiliary_states;
    o.results_directory = setup.results_directory;
    o.precision = setup.output_precision;
    return o;
}

}  // namespace sinew
