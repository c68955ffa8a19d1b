#include "tools/forward_tool.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <unistd.h>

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
#include "numerics/small_cvode.h"
#include "plant/instance.h"
#include "tools/rk_merson.h"

namespace sinew {

namespace {

using Clock = std::chrono::steady_clock;

std::string first_names(const std::vector<std::string> &names, size_t most) {
    std::string out;
    for (size_t i = 0; i < names.size() && i < most; ++i) out += (i ? ", " : "") + names[i];
    if (names.size() > most) out += ", ... (" + std::to_string(names.size()) + " in all)";
    return out;
}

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

// The controls file read on a second thread; in this thread, when used, if none can be started.
std::future<ControlSource> read_in_background(const std::string &path) {
    try {
        return std::async(std::launch::async, read_control_source, path);
    } catch (const std::system_error &) {
        return std::async(std::launch::deferred, read_control_source, path);
    }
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

// After 2 s of wall time, shows simulated time, rate and time left on a terminal, at most four
// times a second.
class Progress {
  public:
    Progress(bool enabled, double t0, double tf)
        : enabled_(enabled && isatty(fileno(stderr))),
          t0_(t0),
          tf_(tf),
          start_(Clock::now()),
          last_(start_) {}
    void update(double t) {
        if (!enabled_) return;
        auto now = Clock::now();
        const double wall = std::chrono::duration<double>(now - start_).count();
        if (wall < 2.0 || std::chrono::duration<double>(now - last_).count() < 0.25) return;
        last_ = now;
        shown_ = true;
        const double rate = (t - t0_) / wall;  // simulated seconds per wall second
        const double left = rate > 0 ? (tf_ - t) / rate : 0.0;
        std::fprintf(stderr, "\r  t = %.4f of %.4g s (%3.0f%%)  %.3g s/s  %.0f s left   ", t, tf_,
                     100 * (t - t0_) / (tf_ - t0_), rate, left);
        std::fflush(stderr);
    }
    void finish() {
        if (shown_) std::fprintf(stderr, "\n");
    }

  private:
    bool enabled_;
    bool shown_ = false;
    double t0_, tf_;
    Clock::time_point start_, last_;
};

// The few states that changed most (relative to their size) between the last two rows: where
// to look when a run stalls.
std::string fastest_states(const Plant &plant, const std::vector<std::vector<double>> &rows) {
    if (rows.size() < 2) return "";
    const auto &a = rows[rows.size() - 2], &b = rows.back();
    const double dt = b[0] - a[0];
    if (!(dt > 0)) return "";
    std::vector<std::pair<double, int>> rate;
    for (int i = 0; i < plant.num_states(); ++i)
        rate.emplace_back(std::fabs(b[i + 1] - a[i + 1]) / dt / (1 + std::fabs(b[i + 1])), i);
    std::sort(rate.rbegin(), rate.rend());
    std::vector<std::string> names;
    for (size_t k = 0; k < rate.size() && k < 3; ++k)
        names.push_back(plant.state_names()[rate[k].second]);
    return first_names(names, 3);
}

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

// Per-state absolute tolerances as the stub host's ode15s keeps them with abstol "auto"
// (Simulink's rule): reltol * 1e-3 at first (1e-6 above reltol 1e-3), growing to reltol times
// the largest |x_i| reached.
class AutoTolerances {
  public:
    AutoTolerances(double reltol, const std::vector<double> &x0)
        : reltol_(reltol), atol_(x0.size(), reltol <= 1e-3 ? reltol * 1e-3 : 1e-6) {
        observe(x0.data());
    }
    void observe(const double *x) {
        for (size_t i = 0; i < atol_.size(); ++i)
            atol_[i] = std::max(atol_[i], reltol_ * std::fabs(x[i]));
    }
    double reltol() const { return reltol_; }
    const std::vector<double> &atol() const { return atol_; }

  private:
    double reltol_;
    std::vector<double> atol_;
};

struct CvodeData {
    Instance *instance;
    const ControlExcitations *controls;
    std::vector<double> u;  // the inputs at the current t (zeros without controls)
    std::string failure;
    const AutoTolerances *tolerances = nullptr;
};

// CVODE's error weights from the live tolerances: sqrt(n) / (reltol |y_i| + atol_i). The
// sqrt(n) turns CVODE's weighted RMS norm into the Euclidean norm of the scaled errors, so no
// state may exceed its own tolerance (as the stub host's ode15s, hosts/stub/src/solvers.cpp);
// a weight function because the auto tolerances grow between steps.
int cvode_error_weights(N_Vector y, N_Vector ewt, void *user) {
    const auto &tol = *static_cast<CvodeData *>(user)->tolerances;
    const double *yv = N_VGetArrayPointer(y);
    double *w = N_VGetArrayPointer(ewt);
    const auto &atol = tol.atol();
    const double scale = std::sqrt(static_cast<double>(atol.size()));
    for (size_t i = 0; i < atol.size(); ++i) {
        const double denom = tol.reltol() * std::fabs(yv[i]) + atol[i];
        if (!(denom > 0)) return -1;
        w[i] = scale / denom;
    }
    return 0;
}

// Newton's corrector in CVODE BDF converges, by CVODE's default, until its error estimate is
// below 0.1 of the local error tolerance; that error is not in CVODE's local error test and
// builds up over the run. Converging to 3e-7 of the states (or the default's 0.1 of the
// tolerance, when tighter) takes fewer steps and lands several times closer to a 1e-10
// reference on arm26 from 1e-3 to 1e-6 (docs/design_notes.md).
constexpr double kCorrectorRelativeError = 3e-7;

int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    auto *d = static_cast<CvodeData *>(user);
    if (d->controls) d->controls->excitations(t, d->u.data());
    Status st =
        d->instance->derivatives(t, N_VGetArrayPointer(y), d->u.data(), N_VGetArrayPointer(ydot));
    if (st == Status::Ok || st == Status::Warning) return 0;
    d->failure = d->instance->message();
    return st == Status::Discard ? 1 : -1;  // positive: CVODE retries with a smaller step
}

// CVODE's own messages go into the failure text rather than straight to stderr.
void cvode_error(int, const char *, const char *, char *message, void *user) {
    auto *d = static_cast<CvodeData *>(user);
    if (d->failure.empty()) d->failure = message;
}

std::string range_error(const char *property, const char *flag, double value, const char *rule) {
    std::ostringstream o;
    o << property << " (" << flag << ") = " << value << ": must be " << rule;
    return o.str();
}

// What the integrator loops share: the plant, the rows written, the reporting schedule.
struct Run {
    const ForwardOptions &options;
    const Plant &plant;
    ForwardResult &result;
    StorageWriter &writer;
    Progress &progress;
    std::vector<double> row;
    int report_index = 0;

    bool fixed_interval() const { return options.report_interval > 0; }
    // Rows go out at every internal step, or with report_interval > 0 at t0 + k * interval
    // (the integrators interpolate there) and at the final time.
    double next_report_time() const {
        const double tf = options.final_time;
        double t = options.initial_time + (report_index + 1) * options.report_interval;
        return t > tf - 1e-12 * (1 + std::fabs(tf)) ? tf : t;
    }
    void record(double t, const double *xs) {
        const int n = plant.num_states();
        row[0] = t;
        for (int i = 0; i < n; ++i) row[i + 1] = xs[i];
        writer.write_row(row.data());
        result.states.rows.push_back(row);
        progress.update(t);
    }
    double last_time() const { return result.states.rows.back()[0]; }
    // A short failure message: where, why, where the rows are, the states to look at, and
    // what to try.
    void fail(double t, const std::string &why, bool step_limit) {
        result.ok = false;
        char when[96];
        std::snprintf(when, sizeof when, "at t = %.6g s (of %g s)", t, options.final_time);
        char last[64];
        std::snprintf(last, sizeof last, "%.6g", last_time());
        result.message = "integration failed " + std::string(when) + ": " + why +
                         "; last good state (t = " + last + ") kept with every row before it in " +
                         result.partial_path;
        std::string fastest = fastest_states(plant, result.states.rows);
        if (!fastest.empty()) result.message += "; fastest-changing states: " + fastest;
        if (step_limit)
            result.message += std::string("; try ") +
                              (options.equilibrate ? ""
                                                   : "--equilibrate on (muscle states far from "
                                                     "equilibrium make the start stiff) or ") +
                              "a larger --max-steps";
    }
};

// The projection tolerance: the option, or a tenth of the accuracy (as Simbody defaults it).
double constraint_tolerance_of(const ForwardOptions &options) {
    return options.constraint_tolerance > 0 ? options.constraint_tolerance : options.tolerance / 10;
}

void integrate_simbody(Run &run, SimTK::State &state) {
    const ForwardOptions &options = run.options;
    const Plant &plant = run.plant;
    const std::string &method = options.integrator;
    std::unique_ptr<SimTK::Integrator> integ;
    if (method == "simbody-rk-merson")
        integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(plant.system());
    else if (method == "rk-feldberg")
        integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(plant.system());
    else
        integ = std::make_unique<SimTK::RungeKutta3Integrator>(plant.system());
    integ->setAccuracy(options.tolerance);
    integ->setConstraintTolerance(constraint_tolerance_of(options));
    integ->setMaximumStepSize(options.max_step);
    integ->setMinimumStepSize(options.min_step);
    integ->setInternalStepLimit(options.max_steps);
    integ->setReturnEveryInternalStep(!run.fixed_interval());
    integ->setFinalTime(options.final_time);
    const int n = plant.num_states();
    std::vector<double> xs(n);
    try {
        integ->initialize(state);
        while (true) {
            double target = run.fixed_interval() ? run.next_report_time() : options.final_time;
            auto status = integ->stepTo(target);
            if (status == SimTK::Integrator::StartOfContinuousInterval) continue;
            const SimTK::State &s = integ->getState();
            plant.state_to_x(s, xs.data());
            run.result.steps = integ->getNumStepsTaken();
            // Simbody's error control accepts a step whose result is NaN (every comparison
            // with NaN is false): stop there rather than write it.
            for (int i = 0; i < n; ++i)
                if (!std::isfinite(xs[i]))
                    throw Error("the step to t = " + std::to_string(s.getTime()) +
                                " gave a non-finite " + plant.state_names()[i] +
                                " (singular mass matrix or NaN geometry?)");
            if (run.fixed_interval()) {
                if (s.getTime() < target) continue;  // an event or internal return
                ++run.report_index;
            }
            run.record(s.getTime(), xs.data());
            if (status == SimTK::Integrator::EndOfSimulation || s.getTime() >= options.final_time)
                break;
            if (run.result.steps >= options.max_steps) {
                run.fail(s.getTime(),
                         "reached maximum_number_of_integrator_steps (" +
                             std::to_string(options.max_steps) + ")",
                         true);
                break;
            }
        }
        if (run.result.message.empty()) run.result.ok = true;
    } catch (const std::exception &e) {
        // The last good state is the last row written (the integrator's current state may be
        // the one that failed).
        run.fail(integ->getState().getTime(), e.what(), false);
    }
    run.result.derivative_evaluations = integ->getNumRealizations();
}

// The plant's derivative on Sinew's evaluation pipeline, with the controls at t, for the own
// integrators; projection onto the constraints as the hosts' sinew_project does.
class PipelineOde : public OdeFunction {
  public:
    PipelineOde(Instance &instance, const ControlExcitations *controls, double constraint_tolerance)
        : instance_(instance),
          controls_(controls),
          u_(instance.plant().num_inputs(), 0.0),
          constraint_tolerance_(constraint_tolerance),
          constrained_(instance.plant().num_constraints() > 0) {}
    bool derivatives(double t, const double *x, double *xdot) override {
        if (controls_) controls_->excitations(t, u_.data());
        return usable(instance_.derivatives(t, x, u_.data(), xdot));
    }
    bool project(double t, double *x) override {
        return usable(instance_.project(t, x, constraint_tolerance_));
    }
    bool has_constraints() const override { return constrained_; }
    const std::string &message() const override { return instance_.message(); }

  private:
    static bool usable(Status st) { return st == Status::Ok || st == Status::Warning; }
    Instance &instance_;
    const ControlExcitations *controls_;
    std::vector<double> u_;
    double constraint_tolerance_;
    bool constrained_;
};

// Simbody's weighting of the plant's states: coordinates absolutely by their speed's unit
// weight, speeds and muscle states relatively by theirs, one RMS group each.
ErrorWeights simbody_error_weights(const Plant &plant) {
    const SimTK::State &s = plant.default_state();
    const SimTK::Vector &wu = s.getUWeights(), &wz = s.getZWeights();
    const int n = plant.num_states(), nc = plant.num_coordinates(), nqu = s.getNQ() + s.getNU();
    ErrorWeights w;
    w.num_groups = 3;
    for (int i = 0; i < n; ++i) {
        double weight = 1;
        int group = 2;
        if (i < 2 * nc) {
            weight = wu[plant.coordinate_u_index(i % nc)];
            group = i < nc ? 0 : 1;
        } else {
            const int z = plant.layout().y_index(i) - nqu;
            if (z >= 0 && z < wz.size()) weight = wz[z];
        }
        w.weight.push_back(weight);
        w.relative.push_back(i >= nc ? 1 : 0);
        w.group.push_back(group);
    }
    return w;
}

// The own RK-Merson on the pipeline: Simbody's method and step control without Simbody's
// realize. Rows as integrate_simbody writes them (every step, or interpolated at the report
// times).
void integrate_pipeline(Run &run, Instance &instance, const ControlExcitations *controls,
                        const std::vector<double> &x0) {
    const ForwardOptions &options = run.options;
    PipelineOde ode(instance, controls, constraint_tolerance_of(options));
    RkMersonSettings settings;
    settings.accuracy = options.tolerance;
    settings.initial_step = run.plant.system().getDefaultTimeScale() / 10;
    settings.min_step = options.min_step;
    settings.max_step = options.max_step;
    RkMerson rk(ode, simbody_error_weights(run.plant), settings);
    std::vector<double> xs(run.plant.num_states());
    const double tf = options.final_time;
    bool ok = rk.initialize(options.initial_time, x0.data());
    while (ok && rk.time() < tf) {
        if (rk.steps() >= options.max_steps) {
            run.fail(rk.time(),
                     "reached maximum_number_of_integrator_steps (" +
                         std::to_string(options.max_steps) + ")",
                     true);
            break;
        }
        ok = rk.step(tf);
        run.result.steps = rk.steps();
        if (!ok) break;
        if (!run.fixed_interval()) {
            run.record(rk.time(), rk.state().data());
            continue;
        }
        for (double t = run.next_report_time(); t <= rk.time(); t = run.next_report_time()) {
            if (!rk.interpolate(t, xs.data())) {
                ok = false;
                run.fail(
                    t, "the interpolated state cannot be put on the constraints: " + ode.message(),
                    false);
                break;
            }
            ++run.report_index;
            run.record(t, xs.data());
            if (t >= tf) break;
        }
    }
    if (!ok && run.result.message.empty()) run.fail(rk.time(), rk.failure(), false);
    if (run.result.message.empty()) run.result.ok = true;
    run.result.derivative_evaluations = rk.evaluations();
}

void integrate_cvode(Run &run, Instance &instance, const ControlExcitations *controls,
                     const std::vector<double> &x) {
    const ForwardOptions &options = run.options;
    const int n = run.plant.num_states();
    const double t0 = options.initial_time, tf = options.final_time;
    SUNContext ctx = nullptr;
    SUNContext_Create(nullptr, &ctx);
    N_Vector y = N_VNew_Serial(n, ctx);
    numerics::use_small_vector_ops(y);  // CVODE's vectors are clones of y: they inherit them
    for (int i = 0; i < n; ++i) NV_Ith_S(y, i) = x[i];
    const bool bdf = options.integrator == "cvode-bdf";
    void *mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    CvodeData data{&instance, controls, std::vector<double>(run.plant.num_inputs(), 0.0), ""};
    data.failure.reserve(512);
    AutoTolerances tolerances(options.tolerance, x);
    data.tolerances = &tolerances;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    SUNNonlinearSolver NLS = nullptr;
    numerics::DenseLu lu;
    const long calls_before = instance.num_derivative_calls();
    CVodeInit(mem, cvode_rhs, t0, y);
    CVodeSetUserData(mem, &data);
    CVodeWFtolerances(mem, cvode_error_weights);
    CVodeSetErrHandlerFn(mem, cvode_error, &data);
    CVodeSetMaxStep(mem, options.max_step);
    // CVODE fails outright when its error test fails at the minimum step, and its first steps
    // at tight tolerances are far below OpenSim's default 1e-8 (meant for Runge-Kutta): that
    // default is not imposed as a floor here; any other value is.
    if (options.min_step != kDefaultMinStep) CVodeSetMinStep(mem, options.min_step);
    CVodeSetMaxNumSteps(mem, options.max_steps);
    CVodeSetStopTime(mem, tf);
    if (bdf) {
        A = SUNDenseMatrix(n, n, ctx);
        numerics::use_small_matrix_ops(A);
        LS = numerics::make_dense_lu_solver(lu, n, ctx);
        CVodeSetLinearSolver(mem, LS, A);
        CVodeSetNonlinConvCoef(mem, std::min(0.1, kCorrectorRelativeError / options.tolerance));
    } else {
        NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
        CVodeSetNonlinearSolver(mem, NLS);
    }
    double t = t0;
    run.result.ok = true;
    while (t < tf) {
        double target = run.fixed_interval() ? run.next_report_time() : tf;
        int flag = CVode(mem, target, y, &t, run.fixed_interval() ? CV_NORMAL : CV_ONE_STEP);
        long steps = 0;
        CVodeGetNumSteps(mem, &steps);
        run.result.steps = static_cast<int>(steps);
        if (flag < 0) {
            const bool step_limit = flag == CV_TOO_MUCH_WORK;
            std::string why = step_limit ? "reached maximum_number_of_integrator_steps (" +
                                               std::to_string(options.max_steps) + ")"
                                         : "CVODE flag " + std::to_string(flag);
            if (!data.failure.empty() && !step_limit) why += ": " + data.failure;
            run.fail(t, why, step_limit);
            break;
        }
        if (run.fixed_interval()) ++run.report_index;
        run.record(t, N_VGetArrayPointer(y));
        tolerances.observe(N_VGetArrayPointer(y));
    }
    // All of them: CVODE's own count leaves out those of its difference-quotient Jacobian.
    run.result.derivative_evaluations = instance.num_derivative_calls() - calls_before;
    CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (NLS) SUNNonlinSolFree(NLS);
    N_VDestroy(y);
    SUNContext_Free(&ctx);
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

// The integrator the options name: CVODE and the own RK-Merson on the evaluation pipeline,
// Simbody's on its realize (the state holds x and the controls).
void integrate(Run &run, Instance &instance, const ControlExcitations *controls,
               const std::vector<double> &x, SimTK::State &state) {
    const std::string &method = run.options.integrator;
    if (method.rfind("cvode", 0) == 0)
        integrate_cvode(run, instance, controls, x);
    else if (method == "rk-merson")
        integrate_pipeline(run, instance, controls, x);
    else
        integrate_simbody(run, state);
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
    if (!std::isfinite(o.min_step) || !(o.min_step > 0) || o.min_step > o.max_step)
        fail(range_error("minimum_integrator_step_size", "--min-step", o.min_step,
                         "> 0 and at most the maximum step size"));
    if (o.max_steps < 1)
        fail(range_error("maximum_number_of_integrator_steps", "--max-steps", o.max_steps, ">= 1"));
    if (o.precision != kRoundTripPrecision && (o.precision < 1 || o.precision > 20))
        fail(range_error("output_precision", "--precision", o.precision, "from 1 to 20"));
    if (!std::isfinite(o.report_interval) || o.report_interval < 0)
        fail(range_error("report interval", "--report-interval", o.report_interval,
                         ">= 0 (0: every step)"));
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
    const double constraint_tolerance = constraint_tolerance_of(options);
    if (plant->num_constraints() > 0 &&
        instance.project(t0, x.data(), std::min(constraint_tolerance, 1e-10)) != Status::Ok)
        throw Error("forward: the initial state cannot be put on the constraints: " +
                    instance.message());

    // Rows stream into <name>_states.partial.sto, renamed to <name>_states.sto on success: a
    // failed run never replaces an earlier good result.
    std::filesystem::create_directories(options.results_directory);
    std::string name = options.name.empty() ? spec.name : options.name;
    result.states_path = options.results_directory + "/" + name + "_states.sto";
    result.partial_path = options.results_directory + "/" + name + "_states.partial.sto";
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
    integrate(run, instance, controls.get(), x, state);
    result.integration_seconds =
        std::chrono::duration<double>(Clock::now() - integration_start).count();
    writer.close();
    if (options.write_mot) {
        result.mot_path = options.results_directory + "/" + name + "_coordinates.mot";
        write_storage(result.mot_path, coordinates_motion(*plant, result.states),
                      options.precision);
    }
    progress.finish();
    if (controls) warn_of_clamped_controls(options, *controls, *plant, result.warnings);
    if (result.ok) {
        std::error_code ec;
        std::filesystem::rename(result.partial_path, result.states_path, ec);
        if (ec)
            throw Error(result.partial_path + ": could not rename to " + result.states_path + ": " +
                        ec.message());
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
