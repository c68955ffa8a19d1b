// The stub host's solvers, after Simulink's: Dormand-Prince 5(4) (ode45), classical RK4 with a
// fixed step (ode4), SUNDIALS CVODE with BDF (ode15s-like) or Adams (ode113-like), and two
// one-step stiff solvers, the Rosenbrock 2(3) pair of MATLAB's ode23s and the TR-BDF2 of its
// ode23tb (stiff_solvers.cpp), which restart at an input's jump for free. Each one
// drives an OdeSystem the way Simulink drives a diagram: a major step at every accepted time,
// minor steps (derivative evaluations) at every stage in between.
#pragma once
#include <limits>
#include <string>
#include <vector>

namespace sinew::stub {

enum class SolverKind { DormandPrince45, Rk4, CvodeBdf, CvodeAdams, Rosenbrock23, TrBdf2 };

// Parses "ode45"/"dopri5", "ode4"/"rk4", "ode15s"/"bdf"/"cvode_bdf", "ode113"/"adams"/
// "cvode_adams", "ode23s"/"rosenbrock", "ode23tb"/"trbdf2"; throws sinew::stub::HostError for
// any other name.
SolverKind parse_solver_kind(const std::string &name);
const char *solver_kind_name(SolverKind kind);

struct SolverOptions {
    SolverKind kind = SolverKind::DormandPrince45;
    double reltol = 1e-3;           // Simulink's default
    std::vector<double> abstol;     // empty: auto (see absolute_tolerance_auto); 1 value: all
    bool auto_scale_abstol = true;  // with abstol auto: grow with the states' largest values
    double max_step = 0;            // <= 0: auto, (tf - t0) / 50 as Simulink
    double initial_step = 0;        // <= 0: auto
    double fixed_step = 0;          // ode4; <= 0: auto, (tf - t0) / 50
    double min_step = 0;            // <= 0: 16 eps |t|
    long max_steps = 10000000;      // accepted + rejected steps
};

// Throws HostError when reltol or an abstol value is not > 0 (solve checks them too; a host
// checks them before it opens its outputs).
void check_tolerances(const SolverOptions &options);

// What a solver integrates. The host's diagram implements it.
class OdeSystem {
  public:
    virtual ~OdeSystem() = default;
    virtual int size() const = 0;
    // A major step at (t, x): outputs, logging, updates. The system may move x (e.g. a
    // constraint projection); it then returns true and the solver restarts from the new x.
    // Throws on error.
    virtual bool major_step(double t, double *x) = 0;
    // dx = f(t, x). outputs_current: the outputs of the last major step belong to this very
    // (t, x), so no minor-step outputs are needed. Returns 0, or > 0 when x cannot be evaluated
    // (the solver retries with a smaller step). Throws on error.
    virtual int derivatives(double t, const double *x, double *dx, bool outputs_current) = 0;
    // Whether jacobian() gives df/dx; if not, the stiff solvers difference derivatives() and
    // CVODE BDF its own way.
    virtual bool provides_jacobian() const { return false; }
    // df/dx at (t, x) into dfdx (size() x size(), row-major), for the stiff solvers and CVODE
    // BDF. Returns 0, or > 0 when x cannot be evaluated. Throws on error.
    virtual int jacobian(double t, const double *x, double *dfdx) {
        (void)t;
        (void)x;
        (void)dfdx;
        return 1;
    }
    // The first time > t at which an input jumps; steps end there exactly. +inf if none.
    virtual double next_breakpoint(double t) const {
        (void)t;
        return std::numeric_limits<double>::infinity();
    }
};

struct SolveStats {
    long steps = 0;     // accepted (major) steps, not counting t0
    long rejected = 0;  // rejected steps (error test or discarded evaluations)
    long derivative_evals = 0;
    double t_end = 0;  // where the integration stopped
};

// The initial absolute tolerance Simulink's "auto" uses: reltol * 1e-3 when reltol <= 1e-3,
// else 1e-6; it then grows to reltol * max |x_i| seen so far.
double absolute_tolerance_auto(double reltol);

// Integrates from t0 to tf, x in: the initial state, out: the final one. Calls
// system.major_step at t0 and at every accepted step. Throws HostError on failure (step size
// too small, too many steps, CVODE failure) with a message naming the time.
SolveStats solve(OdeSystem &system, double t0, double tf, std::vector<double> &x,
                 const SolverOptions &options);

}  // namespace sinew::stub
