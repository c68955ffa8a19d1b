#include "numerics/auto_tolerances.h"

#include <cmath>
#include <cstddef>

namespace sinew::numerics {

double initial_auto_abstol(double reltol) {
    return reltol <= 1e-3 ? reltol * 1e-3 : 1e-6;
}

bool grow_auto_abstol(double reltol, const double *x, std::vector<double> &atol) {
    bool grew = false;
    for (std::size_t i = 0; i < atol.size(); ++i) {
        const double a = reltol * std::fabs(x[i]);
        if (a > atol[i]) {
            atol[i] = a;
            grew = true;
        }
    }
    return grew;
}

bool cvode_error_weights(double reltol, const std::vector<double> &atol, const double *y,
                         double *w) {
    const double scale = std::sqrt(static_cast<double>(atol.size()));
    for (std::size_t i = 0; i < atol.size(); ++i) {
        const double denom = reltol * std::fabs(y[i]) + atol[i];
        if (!(denom > 0)) return false;
        w[i] = scale / denom;
    }
    return true;
}

}  // namespace sinew::numerics
