// The forward tool's integrators: the own RK-Merson and CVODE on the evaluation pipeline, and
// Simbody's integrators over Simbody's realize; see forward_run.h.
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "model/error.h"
#include "numerics/auto_tolerances.h"
#include "numerics/small_cvode.h"
#include "tools/forward_run.h"
#include "tools/rk_merson.h"

namespace sinew::forward {

namespace {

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

struct CvodeData {
    Instance *instance;
    const ExcitationProvider *controls;
    std::vector<double> u;  // the inputs at the current t (zeros without controls)
    // Since the last successful CVode call: the model's last refusal and CVODE's last message.
    std::string model_failure;
    std::string cvode_message;
    // Per-state absolute tolerances, the stub host's abstol "auto" (numerics/auto_tolerances.h):
    // reltol is the run's tolerance.
    double reltol;
    std::vector<double> atol;
};

// CVODE's error weights from the live tolerances (numerics::cvode_error_weights, as the stub
// host's ode15s). CVODE calls it at the start and after every accepted step: the auto
// tolerances grow there, from the state of each internal step, whatever rows are written.
int cvode_error_weights(N_Vector y, N_Vector ewt, void *user) {
    auto &d = *static_cast<CvodeData *>(user);
    const double *yv = N_VGetArrayPointer(y);
    numerics::grow_auto_abstol(d.reltol, yv, d.atol);
    return numerics::cvode_error_weights(d.reltol, d.atol, yv, N_VGetArrayPointer(ewt)) ? 0 : -1;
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
    d->model_failure = d->instance->message();
    return st == Status::Discard ? 1 : -1;  // positive: CVODE retries with a smaller step
}

// CVODE's own messages go into the failure text rather than straight to stderr.
void cvode_error(int, const char *, const char *, char *message, void *user) {
    auto *d = static_cast<CvodeData *>(user);
    d->cvode_message = message;
}

// CVODE's message for a failed CVode call, and the model's refusal where the model's
// evaluation is what failed.
std::string cvode_failure_reason(int flag, const CvodeData &data) {
    std::string why;
    if (!data.cvode_message.empty()) why += ": " + data.cvode_message;
    // CVODE BDF's difference-quotient Jacobian (CV_LSETUP_FAIL) evaluates the model too.
    const bool model_failed = flag == CV_RHSFUNC_FAIL || flag == CV_REPTD_RHSFUNC_ERR ||
                              flag == CV_UNREC_RHSFUNC_ERR || flag == CV_FIRST_RHSFUNC_ERR ||
                              flag == CV_CONV_FAILURE || flag == CV_LSETUP_FAIL;
    if (model_failed && !data.model_failure.empty())
        why += "; the model's last refusal: " + data.model_failure;
    return why;
}

// CVODE has no projection step. At each row the state is put back on the constraint manifold
// once it is farther off than the constraint tolerance (the speeds: ten times it), to a
// thousandth of that (as the S-function does at major steps); `moved` says whether y changed,
// and CVODE must then restart. A restart costs CVODE its order: with the speeds held to the
// constraint tolerance itself, arm26_pole took 3.1 times the steps it takes with the factor
// (docs/design_notes.md item 50).
constexpr double kSpeedTrigger = 10;
bool project_for_cvode(Instance &instance, double t, N_Vector y, double tolerance,
                       std::vector<double> &projected, bool &moved) {
    double *yv = N_VGetArrayPointer(y);
    const size_t n = projected.size();
    std::copy(yv, yv + n, projected.begin());
    if (instance.project(t, projected.data(), tolerance, kSpeedTrigger * tolerance) != Status::Ok)
        return false;
    moved = !std::equal(projected.begin(), projected.end(), yv);
    if (!moved) return true;
    if (instance.project(t, projected.data(), tolerance * 1e-3, kSpeedTrigger * tolerance * 1e-3) !=
        Status::Ok)
        return false;
    std::copy(projected.begin(), projected.end(), yv);
    return true;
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
            if (run.fixed_interval()) {
                // Simbody's limit counts per stepTo call: hand it what is left of the run's.
                const int left = options.max_steps - integ->getNumStepsTaken();
                if (left <= 0) {
                    run.fail_at_step_limit(integ->getState().getTime());
                    break;
                }
                integ->setInternalStepLimit(left);
            }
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
                run.fail_at_step_limit(s.getTime());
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
    PipelineOde(Instance &instance, const ExcitationProvider *controls, double constraint_tolerance)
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
    const ExcitationProvider *controls_;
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
void integrate_pipeline(Run &run, Instance &instance, const ExcitationProvider *controls,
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
            run.fail_at_step_limit(rk.time());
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

// What integrate_cvode allocates, freed in any case.
struct CvodeResources {
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    void *mem = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    SUNNonlinearSolver NLS = nullptr;
    numerics::DenseLu lu;
    CvodeResources() = default;
    CvodeResources(const CvodeResources &) = delete;
    CvodeResources &operator=(const CvodeResources &) = delete;
    ~CvodeResources() {
        if (mem) CVodeFree(&mem);
        if (LS) SUNLinSolFree(LS);
        if (A) SUNMatDestroy(A);
        if (NLS) SUNNonlinSolFree(NLS);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

// Throws sinew::Error naming the SUNDIALS call that failed (with CVODE's message, if any).
void require(bool ok, const char *call, const CvodeData &data) {
    if (ok) return;
    std::string why = std::string(call) + " failed";
    if (!data.cvode_message.empty()) why += ": " + data.cvode_message;
    throw Error(why);
}

// Creates CVODE for the run's options with its vectors, tolerances and solvers, from x at t0.
void setup_cvode(CvodeResources &r, CvodeData &data, const ForwardOptions &options, int n,
                 const std::vector<double> &x) {
    // SUNDIALS makes no 0 x 0 matrix, and CVODE's Adams corrector fails on an empty state.
    if (n == 0) throw Error("the model has no continuous states for CVODE (rk-merson runs it)");
    require(SUNContext_Create(nullptr, &r.ctx) == 0 && r.ctx, "SUNContext_Create", data);
    r.y = N_VNew_Serial(n, r.ctx);
    require(r.y != nullptr, "N_VNew_Serial", data);
    numerics::use_small_vector_ops(r.y);  // CVODE's vectors are clones of y: they inherit them
    for (int i = 0; i < n; ++i) NV_Ith_S(r.y, i) = x[i];
    const bool bdf = options.integrator == "cvode-bdf";
    r.mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, r.ctx);
    require(r.mem != nullptr, "CVodeCreate", data);
    require(CVodeSetErrHandlerFn(r.mem, cvode_error, &data) == CV_SUCCESS, "CVodeSetErrHandlerFn",
            data);
    require(CVodeInit(r.mem, cvode_rhs, options.initial_time, r.y) == CV_SUCCESS, "CVodeInit",
            data);
    require(CVodeSetUserData(r.mem, &data) == CV_SUCCESS, "CVodeSetUserData", data);
    require(CVodeWFtolerances(r.mem, cvode_error_weights) == CV_SUCCESS, "CVodeWFtolerances", data);
    require(CVodeSetMaxStep(r.mem, options.max_step) == CV_SUCCESS, "CVodeSetMaxStep", data);
    // CVODE fails outright when its error test fails at the minimum step, and its first steps
    // at tight tolerances are far below OpenSim's default 1e-8 (meant for Runge-Kutta): that
    // default is not imposed as a floor here; any other value is.
    if (options.min_step != kDefaultMinStep)
        require(CVodeSetMinStep(r.mem, options.min_step) == CV_SUCCESS, "CVodeSetMinStep", data);
    require(CVodeSetStopTime(r.mem, options.final_time) == CV_SUCCESS, "CVodeSetStopTime", data);
    if (bdf) {
        r.A = SUNDenseMatrix(n, n, r.ctx);
        require(r.A != nullptr, "SUNDenseMatrix", data);
        numerics::use_small_matrix_ops(r.A);
        r.LS = numerics::make_dense_lu_solver(r.lu, n, r.ctx);
        require(r.LS != nullptr, "the dense LU solver's creation", data);
        require(CVodeSetLinearSolver(r.mem, r.LS, r.A) == CV_SUCCESS, "CVodeSetLinearSolver", data);
        require(CVodeSetNonlinConvCoef(r.mem, std::min(0.1, kCorrectorRelativeError /
                                                                options.tolerance)) == CV_SUCCESS,
                "CVodeSetNonlinConvCoef", data);
    } else {
        r.NLS = SUNNonlinSol_FixedPoint(r.y, 0, r.ctx);
        require(r.NLS != nullptr, "SUNNonlinSol_FixedPoint", data);
        require(CVodeSetNonlinearSolver(r.mem, r.NLS) == CV_SUCCESS, "CVodeSetNonlinearSolver",
                data);
    }
}

void integrate_cvode(Run &run, Instance &instance, const ExcitationProvider *controls,
                     const std::vector<double> &x) {
    const ForwardOptions &options = run.options;
    const int n = run.plant.num_states();
    const double t0 = options.initial_time, tf = options.final_time;
    CvodeData data{&instance,
                   controls,
                   std::vector<double>(run.plant.num_inputs(), 0.0),
                   "",
                   "",
                   options.tolerance,
                   std::vector<double>(n, numerics::initial_auto_abstol(options.tolerance))};
    data.model_failure.reserve(512);
    data.cvode_message.reserve(512);
    numerics::grow_auto_abstol(data.reltol, x.data(), data.atol);
    CvodeResources r;
    try {
        setup_cvode(r, data, options, n, x);
    } catch (const Error &e) {
        run.fail(t0, std::string("CVODE cannot start: ") + e.what(), false);
        return;
    }
    void *mem = r.mem;
    N_Vector y = r.y;
    const long calls_before = instance.num_derivative_calls();
    double t = t0;
    run.result.ok = true;
    // The first step (and the first after a restart) is one CVODE step towards tf in both
    // modes: CVODE sizes it from the distance to its target, and the next report time must not
    // shrink it.
    bool first_step = true;
    const bool constrained = run.plant.num_constraints() > 0;
    std::vector<double> projected(constrained ? n : 0);
    int steps_before_restart = 0;  // CVodeReInit starts CVODE's step count again
    while (t < tf) {               // t: the last row written
        const bool one_step = !run.fixed_interval() || first_step;
        const double target = one_step ? tf : run.next_report_time();
        // CVODE's step limit counts the steps of one CVode call: the run's limit is what is
        // left of it. A target already passed needs no step (CVODE interpolates).
        const int steps_left = options.max_steps - run.result.steps;
        sunrealtype t_reached = t;
        CVodeGetCurrentTime(mem, &t_reached);
        if (steps_left <= 0 && (one_step || t_reached < target)) {
            run.fail_at_step_limit(t_reached);
            break;
        }
        CVodeSetMaxNumSteps(mem, std::max(steps_left, 1));
        sunrealtype t_returned = t;
        int flag = CVode(mem, target, y, &t_returned, one_step ? CV_ONE_STEP : CV_NORMAL);
        long steps = 0;
        CVodeGetNumSteps(mem, &steps);
        run.result.steps = steps_before_restart + static_cast<int>(steps);
        if (flag < 0) {
            if (flag == CV_TOO_MUCH_WORK)
                run.fail_at_step_limit(t_returned);
            else
                run.fail(t_returned,
                         "CVODE flag " + std::to_string(flag) + cvode_failure_reason(flag, data),
                         false);
            break;
        }
        data.model_failure.clear();  // refusals CVODE recovered from are no reason
        data.cvode_message.clear();
        const bool row = !(run.fixed_interval() && first_step);
        first_step = false;
        if (!row) continue;  // the rows come from the report times' calls
        t = t_returned;
        if (constrained) {
            bool moved = false;
            if (!project_for_cvode(instance, t, y, constraint_tolerance_of(options), projected,
                                   moved)) {
                run.fail(t, "the constraint projection failed: " + instance.message(), false);
                break;
            }
            if (moved) {  // CVODE goes on from the projected state, its history forgotten
                steps_before_restart = run.result.steps;
                if (CVodeReInit(mem, t, y) != CV_SUCCESS) {
                    run.fail(t, "CVodeReInit failed" + cvode_failure_reason(0, data), false);
                    break;
                }
                first_step = true;
            }
        }
        if (run.fixed_interval()) ++run.report_index;
        run.record(t, N_VGetArrayPointer(y));
    }
    // All of them: CVODE's own count leaves out those of its difference-quotient Jacobian.
    run.result.derivative_evaluations = instance.num_derivative_calls() - calls_before;
}

}  // namespace

void Run::fail(double t, const std::string &why, bool step_limit) {
    result.ok = false;
    char when[96];
    std::snprintf(when, sizeof when, "at t = %.6g s (of %g s)", t, options.final_time);
    char last[64];
    std::snprintf(last, sizeof last, "%.6g", last_time());
    result.message =
        "integration failed " + std::string(when) + ": " + why + "; last good state (t = " + last +
        ") kept with every row before it in " + result.partial_path +
        (result.mot_path.empty() ? "" : " (its coordinates in " + result.mot_path + ")");
    std::string fastest = fastest_states(plant, result.states.rows);
    if (!fastest.empty()) result.message += "; fastest-changing states: " + fastest;
    if (step_limit)
        result.message += std::string("; try ") +
                          (options.equilibrate ? ""
                                               : "--equilibrate on (muscle states far from "
                                                 "equilibrium make the start stiff) or ") +
                          "a larger --max-steps";
}

void integrate(Run &run, Instance &instance, const ExcitationProvider *controls,
               const std::vector<double> &x, SimTK::State &state) {
    const std::string &method = run.options.integrator;
    if (method.rfind("cvode", 0) == 0)
        integrate_cvode(run, instance, controls, x);
    else if (method == "rk-merson")
        integrate_pipeline(run, instance, controls, x);
    else
        integrate_simbody(run, state);
}

}  // namespace sinew::forward
