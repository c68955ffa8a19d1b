// The Runge-Kutta-Merson 4(5) method with Simbody's step-size control (the method of OpenSim's
// Forward Dynamics Tool), over any derivative function: the forward tool runs it on Sinew's
// evaluation pipeline instead of Simbody's realize.
//
// Error control as Simbody's integrators weigh a state: the embedded error estimate of each
// group of states (coordinates, speeds, auxiliary states) is scaled per state and its RMS is
// taken; the largest group RMS is compared with the accuracy. A state weighs its error by its
// unit weight w (absolute), or, when relative, by min(w, 1 / |x|) at the step's start.
#pragma once
#include <string>
#include <vector>

namespace sinew {

// The system the method integrates. Calls return false when the point cannot be evaluated;
// message() then says why. A failed stage is retried with a smaller step, down to the minimum
// (a trial state of a step too long, NaN included, may be what failed); a failure at the end
// point of an accepted step ends the run, as in Simbody.
class OdeFunction {
  public:
    virtual ~OdeFunction() = default;
    virtual bool derivatives(double t, const double *x, double *xdot) = 0;
    // Puts x on the constraint manifold (nothing to do without constraints).
    virtual bool project(double, double *) { return true; }
    virtual bool has_constraints() const { return false; }
    virtual const std::string &message() const = 0;
};

struct ErrorWeights {
    std::vector<double> weight;  // unit weight of each state (1 / its unit change)
    std::vector<char> relative;  // 1: scale by min(weight, 1 / |x|)
    std::vector<int> group;      // 0 .. num_groups - 1: the RMS is taken per group
    int num_groups = 0;
};

struct RkMersonSettings {
    double accuracy = 1e-3;
    double initial_step = 0.01;
    double min_step = 1e-8;
    double max_step = 1;
};

class RkMerson {
  public:
    RkMerson(OdeFunction &f, ErrorWeights weights, const RkMersonSettings &settings);

    // Starts at (t0, x0); false if the derivative cannot be evaluated there.
    bool initialize(double t0, const double *x0);
    // One accepted step, ending no later than t_max. False with failure() set when no step
    // could be taken (an evaluation failed or the error estimate was not finite at the minimum
    // step, or the step's end point could not be evaluated); the last accepted step stays
    // current.
    bool step(double t_max);

    double time() const { return t_; }
    const std::vector<double> &state() const { return x_; }
    double previous_time() const { return t_prev_; }
    // The state at t in [previous_time(), time()], by cubic Hermite interpolation of the
    // last step's ends (projected onto the constraints when there are any).
    bool interpolate(double t, double *x);

    int steps() const { return steps_; }
    long evaluations() const { return evaluations_; }
    const std::string &failure() const { return failure_; }

  private:
    bool evaluate(double t, const double *x, double *xdot);
    // Trial step from (t_prev_, x_prev_) to t1: x_ holds the 4th-order result, error_ the
    // estimate. False if a stage could not be evaluated.
    bool attempt(double t1);
    double error_norm();
    // Simbody's rule: the next step size from the error norm; true if this step is accepted.
    bool adjust_step(double error, bool limited);

    OdeFunction &f_;
    ErrorWeights weights_;
    RkMersonSettings settings_;
    const int n_;
    double t_ = 0, t_prev_ = 0, h_ = 0;
    std::vector<double> x_, x_prev_, f_now_, f_prev_, scale_;
    std::vector<double> fa_, fb_, stage_, x_save_, error_;
    std::vector<double> group_sum_;
    std::vector<int> group_size_;
    int steps_ = 0;
    long evaluations_ = 0;
    std::string failure_;
};

}  // namespace sinew
