#include "tools/forward_tool.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "io/control_set.h"
#include "io/forward_setup.h"
#include "io/model_reader.h"
#include "model/error.h"
#include "plant/instance.h"

namespace sinew {

namespace {

using Clock = std::chrono::steady_clock;

// Excitations from a ControlSet, by actuator name; actuators without a control get 0.
class ControlSetExcitations : public ExcitationProvider {
  public:
    ControlSetExcitations(ControlSet controls, const Plant &plant)
        : controls_(std::move(controls)) {
        for (int i = 0; i < plant.num_inputs(); ++i)
            index_.push_back(controls_.find(plant.input_names()[i]));
    }
    void excitations(double t, double *u) const override {
        for (size_t i = 0; i < index_.size(); ++i)
            u[i] = index_[i] >= 0 ? controls_.value(index_[i], t) : 0.0;
    }

  private:
    ControlSet controls_;
    std::vector<int> index_;
};

// Shows simulated time, steps and wall time on a terminal, at most five times a second.
class Progress {
  public:
    Progress(bool enabled, double t0, double tf)
        : enabled_(enabled && isatty(fileno(stderr))),
          t0_(t0),
          tf_(tf),
          start_(Clock::now()),
          last_(start_) {}
    void update(double t, int steps, bool force = false) {
        if (!enabled_) return;
        auto now = Clock::now();
        if (!force && std::chrono::duration<double>(now - last_).count() < 0.2) return;
        last_ = now;
        double frac = tf_ > t0_ ? (t - t0_) / (tf_ - t0_) : 1.0;
        std::fprintf(stderr, "\r  t = %.4f s (%3.0f%%)  steps %d  wall %.2f s   ", t, 100 * frac,
                     steps, std::chrono::duration<double>(now - start_).count());
        std::fflush(stderr);
    }
    void finish(double t, int steps) {
        if (!enabled_) return;
        update(t, steps, true);
        std::fprintf(stderr, "\n");
    }

  private:
    bool enabled_;
    double t0_, tf_;
    Clock::time_point start_, last_;
};

std::string describe_state(const Plant &plant, const double *x) {
    std::ostringstream o;
    o.precision(10);
    for (int i = 0; i < plant.num_states(); ++i)
        o << (i ? ", " : "") << plant.state_names()[i] << " = " << x[i];
    return o.str();
}

// Initial states: model defaults, overridden by the states file's values at t0 (by name).
void apply_states_file(const std::string &path, const Plant &plant, double t0, double *x) {
    Storage s = read_storage(path);
    if (s.num_rows() == 0) throw Error(path + ": no rows in the initial states file");
    if (s.in_degrees) convert_to_radians(s);
    int matched = 0;
    for (int c = 1; c < s.num_columns(); ++c) {
        int i = plant.state_index(s.labels[c]);
        if (i < 0) continue;
        x[i] = interpolate(s, c, t0);
        ++matched;
    }
    if (matched == 0)
        throw Error(path + ": none of its columns names a state of the model (e.g. " +
                    plant.state_names().front() + ")");
}

struct CvodeData {
    Instance *instance;
    int n;
    std::string failure;
};

int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    auto *d = static_cast<CvodeData *>(user);
    Status st =
        d->instance->derivatives(t, N_VGetArrayPointer(y), nullptr, N_VGetArrayPointer(ydot));
    if (st == Status::Ok || st == Status::Warning) return 0;
    d->failure = d->instance->message();
    return st == Status::Discard ? 1 : -1;  // positive: CVODE retries with a smaller step
}

}  // namespace

ForwardResult run_forward(const ForwardOptions &options) {
    ForwardResult result;
    auto start = Clock::now();
    ModelSpec spec = read_model_file(options.model_file);
    auto plant = Plant::build(spec, options.load);
    Instance instance(plant);
    const int n = plant->num_states();
    std::vector<double> x(n);
    const double t0 = options.initial_time, tf = options.final_time;
    if (!(tf > t0)) throw Error("forward: final_time must be after initial_time");
    if (!(options.tolerance > 0)) throw Error("forward: integrator_error_tolerance must be > 0");
    if (instance.initial_states(t0, x.data()) != Status::Ok) throw Error(instance.message());
    if (!options.states_file.empty()) apply_states_file(options.states_file, *plant, t0, x.data());

    std::unique_ptr<ControlSetExcitations> controls;
    if (!options.controls_file.empty()) {
        ControlSet set = read_control_set(options.controls_file);
        for (const auto &c : set.controls)
            if (plant->input_index(c.actuator) < 0)
                throw Error(options.controls_file + ": control '" + c.name +
                            "' names no actuator of the model " + options.model_file);
        controls = std::make_unique<ControlSetExcitations>(std::move(set), *plant);
    }
    std::vector<double> u(plant->num_inputs(), 0.0);
    if (controls) controls->excitations(t0, u.data());
    if (options.equilibrate && plant->num_muscles() > 0) {
        if (instance.equilibrate(t0, x.data(), u.data()) != Status::Ok &&
            !instance.message().empty())
            throw Error("forward: muscle equilibrium failed: " + instance.message());
    }

    std::filesystem::create_directories(options.results_directory);
    std::string name = options.name.empty() ? spec.name : options.name;
    result.states_path = options.results_directory + "/" + name + "_states.sto";
    std::vector<std::string> labels{"time"};
    const auto &state_labels =
        options.state_path_names ? plant->state_path_names() : plant->state_names();
    for (const auto &s : state_labels) labels.push_back(s);
    StorageWriter writer(result.states_path, name, labels, false, options.precision, 50);
    result.states.name = name;
    result.states.labels = labels;
    std::vector<double> row(n + 1);
    // Rows go out at every internal step, or with report_interval > 0 at t0 + k * interval
    // (the integrators interpolate there) and at the final time.
    const bool fixed_interval = options.report_interval > 0;
    int report_index = 0;
    auto next_report_time = [&]() {
        double t = t0 + (report_index + 1) * options.report_interval;
        return t > tf - 1e-12 * (1 + std::fabs(tf)) ? tf : t;
    };
    auto record = [&](double t, const double *xs) {
        row[0] = t;
        for (int i = 0; i < n; ++i) row[i + 1] = xs[i];
        writer.write_row(row.data());
        result.states.rows.push_back(row);
    };
    Progress progress(!options.quiet, t0, tf);

    // Like OpenSim's assembly at initSystem: start on the constraint manifold (a model's
    // default pose may miss its own constraints slightly; leg6dof9musc's coupler by 2e-8 rad).
    const double constraint_tolerance =
        options.constraint_tolerance > 0 ? options.constraint_tolerance : options.tolerance / 10;
    if (plant->num_constraints() > 0 &&
        instance.project(t0, x.data(), std::min(constraint_tolerance, 1e-10)) != Status::Ok)
        throw Error("forward: the initial state cannot be put on the constraints: " +
                    instance.message());

    // The state handed to the integrators: the instance's, with x loaded and controls attached.
    SimTK::State &state = instance.upd_state();
    state.setTime(t0);
    plant->x_to_state(x.data(), state);
    plant->set_excitations(state, u.data());
    if (controls) plant->set_excitation_provider(state, controls.get());
    record(t0, x.data());

    const auto integration_start = Clock::now();
    const std::string &method = options.integrator;
    if (method == "cpodes") {
        // Debian's Simbody 3.7 is built with assertions on, and its CPodes wrapper trips one
        // (nvector_SimTK.h: "!treatAsConst") on the first step, aborting the process. Refuse
        // it rather than crash; CVODE's BDF is the same method family.
        throw Error(
            "forward: integrator 'cpodes' is unavailable with this Simbody build "
            "(Simbody 3.7's CPodes aborts on an internal assertion when built without "
            "NDEBUG, as Debian's is); use cvode-bdf or cvode-adams");
    }
    if (method == "rk-merson" || method == "rk-feldberg" || method == "rk3") {
        std::unique_ptr<SimTK::Integrator> integ;
        if (method == "rk-merson")
            integ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(plant->system());
        else if (method == "rk-feldberg")
            integ = std::make_unique<SimTK::RungeKuttaFeldbergIntegrator>(plant->system());
        else
            integ = std::make_unique<SimTK::RungeKutta3Integrator>(plant->system());
        integ->setAccuracy(options.tolerance);
        integ->setConstraintTolerance(constraint_tolerance);
        integ->setMaximumStepSize(options.max_step);
        integ->setMinimumStepSize(options.min_step);
        integ->setInternalStepLimit(options.max_steps);
        integ->setReturnEveryInternalStep(!fixed_interval);
        integ->setFinalTime(tf);
        std::vector<double> xs(n);
        try {
            integ->initialize(state);
            while (true) {
                double target = fixed_interval ? next_report_time() : tf;
                auto status = integ->stepTo(target);
                if (status == SimTK::Integrator::StartOfContinuousInterval) continue;
                const SimTK::State &s = integ->getState();
                plant->state_to_x(s, xs.data());
                result.steps = integ->getNumStepsTaken();
                // Simbody's error control accepts a step whose result is NaN (every comparison
                // with NaN is false): stop there rather than write it.
                for (int i = 0; i < n; ++i)
                    if (!std::isfinite(xs[i]))
                        throw Error("the step to t = " + std::to_string(s.getTime()) +
                                    " gave a non-finite " + plant->state_names()[i] +
                                    " (singular mass matrix or NaN geometry?)");
                if (fixed_interval) {
                    if (s.getTime() < target) continue;  // an event or internal return
                    ++report_index;
                }
                record(s.getTime(), xs.data());
                progress.update(s.getTime(), result.steps);
                if (status == SimTK::Integrator::EndOfSimulation || s.getTime() >= tf) break;
                if (result.steps >= options.max_steps) {
                    throw Error("reached maximum_number_of_integrator_steps (" +
                                std::to_string(options.max_steps) + ")");
                }
            }
            result.ok = true;
        } catch (const std::exception &e) {
            // The last good state is the last row written (the integrator's current state may
            // be the one that failed).
            const std::vector<double> &last = result.states.rows.back();
            result.message = "forward: integration failed at t = " +
                             std::to_string(integ->getState().getTime()) + ": " + e.what() +
                             "; last good state (t = " + std::to_string(last[0]) +
                             "): " + describe_state(*plant, last.data() + 1);
        }
        result.derivative_evaluations = integ->getNumRealizations();
    } else if (method == "cvode-bdf" || method == "cvode-adams") {
        SUNContext ctx = nullptr;
        SUNContext_Create(nullptr, &ctx);
        N_Vector y = N_VNew_Serial(n, ctx);
        for (int i = 0; i < n; ++i) NV_Ith_S(y, i) = x[i];
        bool bdf = method == "cvode-bdf";
        void *mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
        CvodeData data{&instance, n, ""};
        SUNMatrix A = nullptr;
        SUNLinearSolver LS = nullptr;
        SUNNonlinearSolver NLS = nullptr;
        // Instance::derivatives loads x into the same State; the provider stays attached.
        CVodeInit(mem, cvode_rhs, t0, y);
        CVodeSStolerances(mem, options.tolerance, options.tolerance);
        CVodeSetUserData(mem, &data);
        CVodeSetMaxStep(mem, options.max_step);
        CVodeSetMinStep(mem, options.min_step);
        CVodeSetMaxNumSteps(mem, options.max_steps);
        CVodeSetStopTime(mem, tf);
        if (bdf) {
            A = SUNDenseMatrix(n, n, ctx);
            LS = SUNLinSol_Dense(y, A, ctx);
            CVodeSetLinearSolver(mem, LS, A);
        } else {
            NLS = SUNNonlinSol_FixedPoint(y, 0, ctx);
            CVodeSetNonlinearSolver(mem, NLS);
        }
        double t = t0;
        result.ok = true;
        while (t < tf) {
            double target = fixed_interval ? next_report_time() : tf;
            int flag = CVode(mem, target, y, &t, fixed_interval ? CV_NORMAL : CV_ONE_STEP);
            if (flag < 0) {
                result.ok = false;
                result.message =
                    "forward: CVODE failed at t = " + std::to_string(t) + " (flag " +
                    std::to_string(flag) + ")" + (data.failure.empty() ? "" : ": " + data.failure) +
                    "; last good state (t = " + std::to_string(result.states.rows.back()[0]) +
                    "): " + describe_state(*plant, result.states.rows.back().data() + 1);
                break;
            }
            long steps = 0;
            CVodeGetNumSteps(mem, &steps);
            result.steps = static_cast<int>(steps);
            if (fixed_interval) ++report_index;
            record(t, N_VGetArrayPointer(y));
            progress.update(t, result.steps);
        }
        long nfe = 0;
        CVodeGetNumRhsEvals(mem, &nfe);
        result.derivative_evaluations = nfe;
        CVodeFree(&mem);
        if (LS) SUNLinSolFree(LS);
        if (A) SUNMatDestroy(A);
        if (NLS) SUNNonlinSolFree(NLS);
        N_VDestroy(y);
        SUNContext_Free(&ctx);
    } else {
        throw Error("forward: unknown integrator '" + method +
                    "' (rk-merson, rk-feldberg, rk3, cvode-bdf, cvode-adams)");
    }
    result.integration_seconds =
        std::chrono::duration<double>(Clock::now() - integration_start).count();
    writer.close();
    if (options.write_mot) {
        result.mot_path = options.results_directory + "/" + name + "_coordinates.mot";
        write_storage(result.mot_path, coordinates_motion(*plant, result.states),
                      options.precision);
    }
    progress.finish(result.states.rows.back()[0], result.steps);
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
