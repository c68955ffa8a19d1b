// Per-state absolute tolerances as Simulink keeps them with abstol "auto", and CVODE's error
// weights from per-state tolerances: the one rule of the forward tool's CVODE and the stub
// host's solvers.
#pragma once
#include <vector>

namespace sinew::numerics {

// The first "auto" absolute tolerance of every state: reltol * 1e-3, or 1e-6 above reltol 1e-3.
double initial_auto_abstol(double reltol);

// Grows each atol[i] to reltol |x[i]| where that is larger (the auto tolerances follow the
// largest magnitude each state has reached); true if any grew.
bool grow_auto_abstol(double reltol, const double *x, std::vector<double> &atol);

// CVODE's error weights w[i] = sqrt(n) / (reltol |y[i]| + atol[i]), n = atol.size(). CVODE
// tests its local error in the weighted RMS norm, which lets one state's error reach sqrt(n)
// times its tolerance while the others are small; with the factor the norm is the Euclidean
// norm of the scaled errors, never below their largest, so no state exceeds its tolerance (as
// MATLAB's ode15s tests the largest). False if a denominator is not positive.
bool cvode_error_weights(double reltol, const std::vector<double> &atol, const double *y,
                         double *w);

}  // namespace sinew::numerics
