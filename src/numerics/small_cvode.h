// SUNDIALS operations written for the few states of a model (16 for arm26), where SUNDIALS'
// generic serial vectors, dense matrices and dense LU cost several times their arithmetic:
// CVODE BDF calls them at every step and Newton iteration. The results are bit-identical to
// SUNDIALS' own. Shared by the forward tool's CVODE and the stub host's.
#pragma once
#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <vector>

namespace sinew::numerics {

// Replaces y's linear sum, scale, constant and weighted RMS norm (CVODE's vectors are clones
// of y: they inherit them). y must be a serial vector.
void use_small_vector_ops(N_Vector y);
// Replaces a dense matrix's copy, scale-and-add-identity and clone (the clones get them too).
void use_small_matrix_ops(SUNMatrix A);

struct DenseLu {
    std::vector<sunindextype> pivot;
    sunindextype failed_column = 0;  // 1 + the column of a zero pivot, 0 if none
};

// A direct SUNLinearSolver over `lu` (which must outlive it) for n x n dense matrices.
SUNLinearSolver make_dense_lu_solver(DenseLu &lu, sunindextype n, SUNContext ctx);

}  // namespace sinew::numerics
