// Simulink's linmod on one S-function block, as Simulink asks a block that has no Jacobian of
// its own (linmod's numerical perturbation, `linmod(..., 'v5')` with its default para(1) =
// 1e-5): each state and input is moved by delta = 1e-5 (1 + |v|), the block's mdlOutputs and
// mdlDerivatives are called at the moved point (minor time steps, outputs first), and forward
// differences give A, B, C, D (docs/linearization.md, "The stub host").
#pragma once
#include <string>
#include <vector>

namespace sinew::stub {

struct LinmodOptions {
    std::string module;                   // the S-function (default_sfunction_module())
    std::vector<std::string> parameters;  // the block's dialog parameters, as strings
    double perturbation = 1e-5;           // linmod's para(1)
    bool central = false;                 // central instead of forward differences
};

struct LinmodResult {
    int nx = 0, nu = 0, ny = 0;
    std::vector<double> A, B, C, D;  // row-major
    std::vector<std::string> input_names, output_names;
};

// Loads the S-function in a diagram of its own (inputs from a buffer), initialises it as
// Simulink does, and linearises it at (t, x, u). Throws HostError with the block's error.
LinmodResult linmod(const LinmodOptions &options, double t, const std::vector<double> &x,
                    const std::vector<double> &u);

}  // namespace sinew::stub
