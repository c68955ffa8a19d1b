// The stub host's solvers; see solvers.h.
#include "solvers.h"

#include <cvode/cvode.h>
#include <dlfcn.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <sstream>

#include "host_error.h"
#include "numerics/small_cvode.h"
#include "solver_support.h"

namespace sinew::stub {

using namespace detail;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Zero continuous states: only major steps, at the max step and the breakpoints.
SolveStats solve_no_states(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                           const SolverOptions &o) {
    SolveStats stats;
    double h =
        o.kind == SolverKind::Rk4 && o.fixed_step > 0 ? o.fixed_step : auto_max_step(o, t0, tf);
    double t = t0;
    sys.major_step(t, x.data());
    long n = 0;
    while (t < tf) {
        double next = std::min({t0 + (n + 1) * h, tf, sys.next_breakpoint(t)});
        if (next >= t0 + (n + 1) * h) ++n;
        t = next;
        sys.major_step(t, x.data());
        ++stats.steps;
    }
    stats.t_end = t;
    return stats;
}

// ---- Dormand-Prince 5(4) -------------------------------------------------------------------

// Butcher tableau of Dormand & Prince (1980), the pair MATLAB's ode45 and Simulink's ode45 use.
constexpr double C[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
constexpr double A[7][6] = {
    {0, 0, 0, 0, 0, 0},
    {1.0 / 5, 0, 0, 0, 0, 0},
    {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
    {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
    {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
// Difference of the 5th- and 4th-order weights: the local error estimate is h * sum E_j k_j.
constexpr double E[7] = {71.0 / 57600,      0,          -71.0 / 16695, 71.0 / 1920,
                         -17253.0 / 339200, 22.0 / 525, -1.0 / 40};

constexpr double kDopriExponent = 1.0 / 5.0;

// The first step as MATLAB's ode45 chooses it: from the scaled size of f(t0, x0) = f0.
double dopri_initial_step(const std::vector<double> &x, const std::vector<double> &f0,
                          const Tolerances &tol, double hmax, double span, double hmin) {
    double rh = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        double scale = std::max(std::fabs(x[i]), tol.atol()[i] / tol.reltol());
        rh = std::max(rh, std::fabs(f0[i]) / scale);
    }
    rh /= 0.8 * std::pow(tol.reltol(), kDopriExponent);
    double h = std::min(hmax, span);
    if (h * rh > 1) h = 1 / rh;
    return std::max(h, hmin);
}

// Stages 2..7 of a step h from (t, x), k[0] given; stage 7's point, the 5th-order solution, goes
// to ynew. False if the system discarded a stage.
bool dopri_stages(OdeSystem &sys, double t, double h, const std::vector<double> &x,
                  std::vector<std::vector<double>> &k, std::vector<double> &stage,
                  std::vector<double> &ynew, SolveStats &stats) {
    const size_t n = x.size();
    for (int s = 1; s < 7; ++s) {
        for (size_t i = 0; i < n; ++i) {
            double sum = 0;
            for (int j = 0; j < s; ++j) sum += A[s][j] * k[j][i];
            stage[i] = x[i] + h * sum;
        }
        if (s == 6) ynew = stage;
        ++stats.derivative_evals;
        if (sys.derivatives(t + C[s] * h, stage.data(), k[s].data(), false) > 0) return false;
    }
    return true;
}

// The step's error, scaled by the tolerances (at most 1 passes).
double dopri_error(double h, const std::vector<double> &x, const std::vector<double> &ynew,
                   const std::vector<std::vector<double>> &k, const Tolerances &tol) {
    double err = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        double e = 0;
        for (int j = 0; j < 7; ++j) e += E[j] * k[j][i];
        e = std::fabs(h * e);
        double scale =
            std::max(tol.reltol() * std::max(std::fabs(x[i]), std::fabs(ynew[i])), tol.atol()[i]);
        err = std::max(err, e / scale);
    }
    return err;
}

SolveStats solve_dopri(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                       const SolverOptions &o) {
    const size_t n = x.size();
    SolveStats stats;
    Tolerances tol(o, x);
    const double hmax = auto_max_step(o, t0, tf);
    std::vector<std::vector<double>> k(7, std::vector<double>(n));
    std::vector<double> stage(n), ynew(n);

    double t = t0;
    if (sys.major_step(t, x.data())) tol.observe(x.data());
    bool need_k1 = true;
    double h = o.initial_step > 0 ? std::min(o.initial_step, hmax) : 0;

    while (t < tf) {
        if (need_k1) {
            ++stats.derivative_evals;
            if (sys.derivatives(t, x.data(), k[0].data(), true) > 0)
                throw HostError(
                    "ode45: the states cannot be evaluated at the start of the step, t = " +
                    time_text(t));
            need_k1 = false;
        }
        const double hmin = min_step_at(o, t);
        if (h <= 0) h = dopri_initial_step(x, k[0], tol, hmax, tf - t0, hmin);
        h = std::min(h, hmax);
        const double bp = sys.next_breakpoint(t);
        const double tend = std::min(tf, bp);
        bool hit = false;
        if (1.1 * h >= tend - t) {
            h = tend - t;
            hit = true;
        }

        bool failed_this_step = false;
        for (;;) {
            const bool discarded = !dopri_stages(sys, t, h, x, k, stage, ynew, stats);
            const double err = discarded ? 0 : dopri_error(h, x, ynew, k, tol);
            if (!discarded && err <= 1.0) {
                double tnew = hit ? tend : t + h;
                x = ynew;
                std::swap(k[0], k[6]);  // first same as last
                ++stats.steps;
                const double taken = h;
                if (!failed_this_step) {
                    double grow = 1.25 * std::pow(err, kDopriExponent);
                    h = grow > 0.2 ? taken / grow : 5.0 * taken;
                }
                t = tnew;
                bool reset = sys.major_step(t, x.data());
                tol.observe(x.data());
                if (reset || (hit && t >= bp)) need_k1 = true;
                break;
            }
            ++stats.rejected;
            if (stats.steps + stats.rejected > o.max_steps)
                throw HostError("ode45: more than " + std::to_string(o.max_steps) +
                                " steps before t = " + time_text(tf));
            if (discarded)
                h *= 0.25;
            else if (!failed_this_step)
                h *= std::max(0.1, 0.8 * std::pow(1.0 / err, kDopriExponent));
            else
                h *= 0.5;
            failed_this_step = true;
            hit = false;
            if (!(h >= hmin)) {
                throw HostError(std::string("ode45: ") +
                                (discarded ? "the model cannot be evaluated (DISCARD) "
                                           : "unable to meet the integration tolerances ") +
                                "without reducing the step below the minimum " + time_text(hmin) +
                                " at t = " + time_text(t));
            }
        }
        if (stats.steps + stats.rejected > o.max_steps)
            throw HostError("ode45: more than " + std::to_string(o.max_steps) +
                            " steps before t = " + time_text(tf));
    }
    stats.t_end = t;
    return stats;
}

// ---- RK4, fixed step -------------------------------------------------------------------------

SolveStats solve_rk4(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                     const SolverOptions &o) {
    const size_t n = x.size();
    SolveStats stats;
    const double h = o.fixed_step > 0 ? o.fixed_step : (tf - t0) / 50.0;
    std::vector<double> k1(n), k2(n), k3(n), k4(n), stage(n);
    double t = t0;
    long count = 0;  // whole steps taken, so the grid does not drift
    sys.major_step(t, x.data());
    auto eval = [&](double ts, const double *xs, double *dx, bool current) {
        ++stats.derivative_evals;
        if (sys.derivatives(ts, xs, dx, current) > 0)
            throw HostError(
                "ode4: the model cannot be evaluated (DISCARD) at t = " + time_text(ts) +
                "; a fixed-step solver cannot retry: use a smaller fixed_step or a "
                "variable-step solver");
    };
    while (t < tf) {
        const double grid = t0 + (count + 1) * h;
        const double tnext = std::min({grid, tf, sys.next_breakpoint(t)});
        const double hh = tnext - t;
        eval(t, x.data(), k1.data(), true);
        for (size_t i = 0; i < n; ++i) stage[i] = x[i] + 0.5 * hh * k1[i];
        eval(t + 0.5 * hh, stage.data(), k2.data(), false);
        for (size_t i = 0; i < n; ++i) stage[i] = x[i] + 0.5 * hh * k2[i];
        eval(t + 0.5 * hh, stage.data(), k3.data(), false);
        for (size_t i = 0; i < n; ++i) stage[i] = x[i] + hh * k3[i];
        eval(t + hh, stage.data(), k4.data(), false);
        for (size_t i = 0; i < n; ++i) x[i] += hh / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
        if (tnext >= grid) ++count;
        t = tnext;
        ++stats.steps;
        sys.major_step(t, x.data());
        if (stats.steps > o.max_steps)
            throw HostError("ode4: more than " + std::to_string(o.max_steps) + " steps");
    }
    stats.t_end = t;
    return stats;
}

// ---- CVODE (BDF or Adams) --------------------------------------------------------------------

struct CvodeData {
    OdeSystem *sys = nullptr;
    const Tolerances *tol = nullptr;
    long evals = 0;
    std::exception_ptr error;
    std::string message;
    std::vector<double> jacobian;  // row-major, for cvode_jacobian
};

// The system's own Jacobian into CVODE's dense (column-major) matrix.
int cvode_jacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void *user, N_Vector, N_Vector,
                   N_Vector) {
    auto *d = static_cast<CvodeData *>(user);
    try {
        const sunindextype n = SUNDenseMatrix_Rows(J);
        d->jacobian.resize(static_cast<size_t>(n * n));
        const int status = d->sys->jacobian(t, NV_DATA_S(y), d->jacobian.data());
        if (status > 0) return 1;  // recoverable: CVODE retries with a smaller step
        double *columns = SUNDenseMatrix_Data(J);
        for (sunindextype i = 0; i < n; ++i)
            for (sunindextype j = 0; j < n; ++j) columns[j * n + i] = d->jacobian[i * n + j];
        return 0;
    } catch (...) {
        d->error = std::current_exception();
        return -1;
    }
}

int cvode_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
    auto *d = static_cast<CvodeData *>(user);
    try {
        ++d->evals;
        int status = d->sys->derivatives(t, NV_DATA_S(y), NV_DATA_S(ydot), false);
        return status > 0 ? 1 : 0;  // positive: recoverable, CVODE retries with a smaller step
    } catch (...) {
        d->error = std::current_exception();
        return -1;
    }
}

// The relative error to which CVODE BDF's Newton corrector converges at loose tolerances.
constexpr double kCorrectorRelativeError = 1e-6;

// The error weights from the live tolerances (numerics::cvode_error_weights: sqrt(n) /
// (reltol |y_i| + abstol_i), so that no state exceeds its tolerance). A weight function instead
// of CVodeSVtolerances, because SUNDIALS 6 cannot take new tolerance vectors between steps
// without a reinitialisation, and auto tolerances grow with the states. On arm26 at reltol
// 1e-3 (16 states) the plain RMS test (no sqrt(n)) let the stiff fiber-length states go
// unresolved: ode15s ended 6 deg (shoulder) and 15 deg (elbow) RMS from the 1e-10 answer,
// against 0.1-0.5 deg with the factor, in fewer steps (docs/open_loop.md).
int cvode_error_weights(N_Vector y, N_Vector ewt, void *user) {
    const auto *d = static_cast<CvodeData *>(user);
    return numerics::cvode_error_weights(d->tol->reltol(), d->tol->atol(), NV_DATA_S(y),
                                         NV_DATA_S(ewt))
               ? 0
               : -1;
}

void cvode_error_handler(int code, const char *module, const char *function, char *msg,
                         void *user) {
    auto *d = static_cast<CvodeData *>(user);
    (void)code;
    d->message = std::string(module ? module : "CVODE") + "." + (function ? function : "") + ": " +
                 (msg ? msg : "");
}

struct CvodeResources {
    SUNContext ctx = nullptr;
    N_Vector y = nullptr;
    SUNMatrix A = nullptr;
    SUNLinearSolver LS = nullptr;
    SUNNonlinearSolver NLS = nullptr;
    void *mem = nullptr;
    numerics::DenseLu lu;
    ~CvodeResources() {
        if (mem) CVodeFree(&mem);
        if (NLS) SUNNonlinSolFree(NLS);
        if (LS) SUNLinSolFree(LS);
        if (A) SUNMatDestroy(A);
        if (y) N_VDestroy(y);
        if (ctx) SUNContext_Free(&ctx);
    }
};

// Debian's libSimTKmath 3.7 exports an old copy of SUNDIALS' serial N_Vector functions; when
// it comes before libsundials in a process's symbol search order, CVODE 6 gets vectors of the
// old layout and crashes. Refuse with a message instead.
void check_sundials_symbols() {
    Dl_info info;
    void *address = reinterpret_cast<void *>(&N_VNew_Serial);
    if (dladdr(address, &info) != 0 && info.dli_fname != nullptr &&
        std::strstr(info.dli_fname, "SimTK") != nullptr)
        throw HostError(std::string("CVODE: N_VNew_Serial comes from ") + info.dli_fname +
                        " (Simbody's bundled copy of old SUNDIALS), not libsundials: link "
                        "SUNDIALS before Simbody");
}

SolveStats solve_cvode(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                       const SolverOptions &o) {
    check_sundials_symbols();
    const bool bdf = o.kind == SolverKind::CvodeBdf;
    const char *name = bdf ? "CVODE BDF" : "CVODE Adams";
    const sunindextype n = static_cast<sunindextype>(x.size());
    SolveStats stats;
    Tolerances tol(o, x);
    CvodeData data;
    data.sys = &sys;
    CvodeResources r;
    auto check = [&](int flag, const char *call) {
        if (flag < 0) {
            if (data.error) std::rethrow_exception(data.error);
            throw HostError(std::string(name) + ": " + call + " failed (" +
                            CVodeGetReturnFlagName(flag) + ")" +
                            (data.message.empty() ? "" : ": " + data.message));
        }
    };
    if (SUNContext_Create(nullptr, &r.ctx) != 0) throw HostError("CVODE: no SUNContext");
    r.y = N_VNew_Serial(n, r.ctx);
    if (!r.y) throw HostError("CVODE: out of memory");
    numerics::use_small_vector_ops(r.y);  // CVODE's vectors are clones of y: they inherit them

    double t = t0;
    if (sys.major_step(t, x.data())) tol.observe(x.data());
    std::copy(x.begin(), x.end(), N_VGetArrayPointer(r.y));

    r.mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, r.ctx);
    if (!r.mem) throw HostError("CVODE: CVodeCreate failed");
    check(CVodeSetErrHandlerFn(r.mem, cvode_error_handler, &data), "CVodeSetErrHandlerFn");
    check(CVodeInit(r.mem, cvode_rhs, t0, r.y), "CVodeInit");
    check(CVodeSetUserData(r.mem, &data), "CVodeSetUserData");
    data.tol = &tol;
    check(CVodeWFtolerances(r.mem, cvode_error_weights), "CVodeWFtolerances");
    if (bdf) {
        r.A = SUNDenseMatrix(n, n, r.ctx);
        if (r.A) numerics::use_small_matrix_ops(r.A);
        r.LS = numerics::make_dense_lu_solver(r.lu, n, r.ctx);
        if (!r.A || !r.LS) throw HostError("CVODE: dense linear solver unavailable");
        check(CVodeSetLinearSolver(r.mem, r.LS, r.A), "CVodeSetLinearSolver");
        if (sys.provides_jacobian()) check(CVodeSetJacFn(r.mem, cvode_jacobian), "CVodeSetJacFn");
        // Newton's corrector stops, by CVODE's default, once its estimated error is below 0.1
        // of the local error tolerance. At loose tolerances that leaves the stiff muscle states
        // unresolved, and the result jumps with the exact tolerance; converging to 1e-6 of the
        // states (or the default's 0.1 of the tolerance, when that is tighter) resolves them
        // (figures in docs/open_loop.md).
        check(CVodeSetNonlinConvCoef(r.mem, std::min(0.1, kCorrectorRelativeError / o.reltol)),
              "CVodeSetNonlinConvCoef");
    } else {
        r.NLS = SUNNonlinSol_FixedPoint(r.y, 0, r.ctx);
        if (!r.NLS) throw HostError("CVODE: fixed-point solver unavailable");
        check(CVodeSetNonlinearSolver(r.mem, r.NLS), "CVodeSetNonlinearSolver");
    }
    check(CVodeSetMaxStep(r.mem, auto_max_step(o, t0, tf)), "CVodeSetMaxStep");
    if (o.initial_step > 0) check(CVodeSetInitStep(r.mem, o.initial_step), "CVodeSetInitStep");
    if (o.min_step > 0) check(CVodeSetMinStep(r.mem, o.min_step), "CVodeSetMinStep");
    check(CVodeSetMaxNumSteps(r.mem, 100000), "CVodeSetMaxNumSteps");

    while (t < tf) {
        const double bp = sys.next_breakpoint(t);
        const double stop = std::min(tf, bp);
        check(CVodeSetStopTime(r.mem, stop), "CVodeSetStopTime");
        double tret = t;
        int flag = CVode(r.mem, stop, r.y, &tret, CV_ONE_STEP);
        check(flag, "CVode");
        if (flag == CV_TSTOP_RETURN) tret = stop;
        t = tret;
        double *y = N_VGetArrayPointer(r.y);
        std::copy(y, y + n, x.begin());
        ++stats.steps;
        bool reset = sys.major_step(t, x.data());
        tol.observe(x.data());  // the weight function reads the grown tolerances
        if (t < tf && (reset || t >= bp)) {
            std::copy(x.begin(), x.end(), y);
            long failures = 0;  // CVodeReInit zeroes CVODE's counters
            CVodeGetNumErrTestFails(r.mem, &failures);
            stats.rejected += failures;
            check(CVodeReInit(r.mem, t, r.y), "CVodeReInit");
        }
        if (stats.steps > o.max_steps)
            throw HostError(std::string(name) + ": more than " + std::to_string(o.max_steps) +
                            " steps");
    }
    long failures = 0;
    CVodeGetNumErrTestFails(r.mem, &failures);
    stats.rejected += failures;
    stats.derivative_evals = data.evals;
    stats.t_end = t;
    return stats;
}

}  // namespace

void check_tolerances(const SolverOptions &options) {
    if (!(options.reltol > 0))
        throw HostError("solver: reltol must be > 0, got " + time_text(options.reltol));
    for (double a : options.abstol)
        if (!(a > 0)) throw HostError("solver: abstol must be > 0, got " + time_text(a));
}

SolverKind parse_solver_kind(const std::string &name) {
    if (name == "ode45" || name == "dopri5" || name == "dormand_prince")
        return SolverKind::DormandPrince45;
    if (name == "ode4" || name == "rk4") return SolverKind::Rk4;
    if (name == "ode15s" || name == "bdf" || name == "cvode_bdf" || name == "cvode")
        return SolverKind::CvodeBdf;
    if (name == "ode113" || name == "adams" || name == "cvode_adams") return SolverKind::CvodeAdams;
    if (name == "ode23s" || name == "rosenbrock") return SolverKind::Rosenbrock23;
    if (name == "ode23tb" || name == "trbdf2") return SolverKind::TrBdf2;
    throw HostError("unknown solver '" + name +
                    "' (ode45, ode4, ode15s/cvode_bdf, ode113/cvode_adams, ode23s, ode23tb)");
}

const char *solver_kind_name(SolverKind kind) {
    switch (kind) {
        case SolverKind::DormandPrince45:
            return "ode45";
        case SolverKind::Rk4:
            return "ode4";
        case SolverKind::CvodeBdf:
            return "cvode_bdf";
        case SolverKind::CvodeAdams:
            return "cvode_adams";
        case SolverKind::Rosenbrock23:
            return "ode23s";
        case SolverKind::TrBdf2:
            return "ode23tb";
    }
    return "?";
}

double absolute_tolerance_auto(double reltol) {
    return numerics::initial_auto_abstol(reltol);
}

SolveStats solve(OdeSystem &system, double t0, double tf, std::vector<double> &x,
                 const SolverOptions &options) {
    if (!(tf >= t0))
        throw HostError("solver: stop time " + time_text(tf) + " is before start time " +
                        time_text(t0));
    if (static_cast<int>(x.size()) != system.size())
        throw HostError("solver: state vector has " + std::to_string(x.size()) +
                        " values, system has " + std::to_string(system.size()));
    if (tf == t0) {
        system.major_step(t0, x.data());
        SolveStats s;
        s.t_end = t0;
        return s;
    }
    if (x.empty()) return solve_no_states(system, t0, tf, x, options);
    switch (options.kind) {
        case SolverKind::DormandPrince45:
            return solve_dopri(system, t0, tf, x, options);
        case SolverKind::Rk4:
            return solve_rk4(system, t0, tf, x, options);
        case SolverKind::CvodeBdf:
        case SolverKind::CvodeAdams:
            return solve_cvode(system, t0, tf, x, options);
        case SolverKind::Rosenbrock23:
            return solve_rosenbrock23(system, t0, tf, x, options);
        case SolverKind::TrBdf2:
            return solve_trbdf2(system, t0, tf, x, options);
    }
    throw HostError("solver: unknown kind");
}

}  // namespace sinew::stub
