// What the stub host's solver files share: tolerances as Simulink keeps them, its step-size
// defaults, and time formatting for messages. Internal to the solvers.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "host_error.h"
#include "numerics/auto_tolerances.h"
#include "solvers.h"

namespace sinew::stub::detail {

constexpr double kEps = std::numeric_limits<double>::epsilon();

inline std::string time_text(double t) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", t);
    return buf;
}

// Per-state absolute tolerances, Simulink-like: fixed values, or "auto" growing with the
// largest magnitude each state has reached.
class Tolerances {
  public:
    Tolerances(const SolverOptions &options, const std::vector<double> &x0)
        : reltol_(options.reltol),
          auto_(options.abstol.empty()),
          scale_(options.abstol.empty() && options.auto_scale_abstol),
          atol_(x0.size()) {
        check_tolerances(options);
        if (options.abstol.size() > 1 && options.abstol.size() != x0.size())
            throw HostError("solver: abstol has " + std::to_string(options.abstol.size()) +
                            " values but the diagram has " + std::to_string(x0.size()) +
                            " continuous states");
        for (size_t i = 0; i < x0.size(); ++i) {
            double a = auto_ ? numerics::initial_auto_abstol(reltol_)
                             : options.abstol[options.abstol.size() == 1 ? 0 : i];
            atol_[i] = a;
        }
        observe(x0.data());
    }
    // Grows the auto tolerances with |x|; true if any changed.
    bool observe(const double *x) {
        return scale_ && numerics::grow_auto_abstol(reltol_, x, atol_);
    }
    double reltol() const { return reltol_; }
    const std::vector<double> &atol() const { return atol_; }

  private:
    double reltol_;
    bool auto_, scale_;
    std::vector<double> atol_;
};

inline double auto_max_step(const SolverOptions &o, double t0, double tf) {
    return o.max_step > 0 ? o.max_step : (tf - t0) / 50.0;
}

inline double min_step_at(const SolverOptions &o, double t) {
    return std::max(o.min_step > 0 ? o.min_step : 0.0, 16.0 * kEps * std::fabs(t));
}

// The one-step stiff solvers (stiff_solvers.cpp).
SolveStats solve_rosenbrock23(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                              const SolverOptions &o);
SolveStats solve_trbdf2(OdeSystem &sys, double t0, double tf, std::vector<double> &x,
                        const SolverOptions &o);

}  // namespace sinew::stub::detail
