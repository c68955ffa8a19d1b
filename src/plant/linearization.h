// Linearisation of an instance's block at an operating point (t, x, u):
//   A = df/dx, B = df/du, C = dg/dx, D = dg/du   (row-major; docs/linearization.md),
// exact where the model knows the answer (qdot = u rows, outputs that are states), central
// differences with a step chosen per column elsewhere. For constrained models also in
// independent coordinates: x = x0 + T z to first order, z a subset of the states.
#pragma once
#include <string>
#include <vector>

#include "plant/instance.h"

namespace sinew {

// Row-major matrices; an empty one was not asked for.
struct LinearModel {
    int nx = 0, nu = 0, ny = 0;  // states (or reduced states), inputs, outputs
    std::vector<double> A, B, C, D;
    Status status = Status::Ok;  // Ok, or Warning with `note`
    std::string note;
};

// Which matrices to compute (C and D need output evaluations, A and B derivative ones).
struct LinearRequest {
    bool A = true, B = true, C = true, D = true;
};

// Independent coordinates at an operating point: z = x[states[k]] - x0[states[k]], and
// x - x0 = T z to first order on the constraint manifold (T is nx x nz, row-major).
struct ReducedBasis {
    int nx = 0;
    std::vector<int> states;  // nz indices into x: independent coordinates, their speeds,
                              // then every other (muscle) state
    std::vector<double> T;
    Status status = Status::Ok;  // Warning when x is off the constraint manifold (note)
    std::string note;
    int nz() const { return static_cast<int>(states.size()); }
};

// The linearisation at (t, x, u) (u null for a model without inputs). Throws sinew::Error
// for bad arguments, DiscardError when the point or a perturbed one cannot be evaluated,
// naming the column.
LinearModel linearize(Instance &instance, double t, const double *x, const double *u,
                      const LinearRequest &want = {});

// The independent coordinates at (t, x); throws as linearize.
ReducedBasis reduced_basis(Instance &instance, double t, const double *x, const double *u);

// The linearisation in the independent coordinates of reduced_basis: A = P (df/dx) T,
// B = P df/du, C = (dg/dx) T, D = dg/du, with P selecting the rows `states`.
LinearModel linearize_reduced(Instance &instance, double t, const double *x, const double *u,
                              const LinearRequest &want = {});

}  // namespace sinew
