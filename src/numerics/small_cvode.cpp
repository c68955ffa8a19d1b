// Small-system SUNDIALS operations for CVODE; see small_cvode.h.
#include "numerics/small_cvode.h"

#include <algorithm>
#include <cmath>

namespace sinew::numerics {

namespace {

// (The callbacks below reach the serial vectors' data through NV_DATA_S and NV_LENGTH_S, the
// header's macros: the accessor functions are calls into the library at every use.)
// CVODE's most frequent vector operations for a system of a few states, where SUNDIALS'
// serial ones cost several times their arithmetic. The same cases and operations as
// SUNDIALS' N_VLinearSum, N_VScale, N_VConst and N_VWrmsNorm (the results are
// bit-identical).
void linear_sum(sunrealtype a, N_Vector xv, sunrealtype b, N_Vector yv, N_Vector zv) {
    const sunindextype n = NV_LENGTH_S(xv);
    const double *x = NV_DATA_S(xv), *y = NV_DATA_S(yv);
    double *z = NV_DATA_S(zv);
    auto add_to = [n](double c, const double *from, double *to) {  // to += c from
        if (c == 1.0)
            for (sunindextype i = 0; i < n; ++i) to[i] += from[i];
        else if (c == -1.0)
            for (sunindextype i = 0; i < n; ++i) to[i] -= from[i];
        else
            for (sunindextype i = 0; i < n; ++i) to[i] += c * from[i];
    };
    if (b == 1.0 && zv == yv) return add_to(a, x, z);
    if (a == 1.0 && zv == xv) return add_to(b, y, z);
    if (a == 1.0 && b == 1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = x[i] + y[i];
    } else if (a == 1.0 && b == -1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = x[i] - y[i];
    } else if (a == -1.0 && b == 1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = y[i] - x[i];
    } else if (a == 1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = b * y[i] + x[i];
    } else if (b == 1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = a * x[i] + y[i];
    } else if (a == -1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = b * y[i] - x[i];
    } else if (b == -1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = a * x[i] - y[i];
    } else if (a == b) {
        for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
    } else if (a == -b) {
        for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
    } else {
        for (sunindextype i = 0; i < n; ++i) z[i] = a * x[i] + b * y[i];
    }
}

void scale(sunrealtype c, N_Vector xv, N_Vector zv) {
    const sunindextype n = NV_LENGTH_S(xv);
    const double *x = NV_DATA_S(xv);
    double *z = NV_DATA_S(zv);
    if (zv == xv) {
        for (sunindextype i = 0; i < n; ++i) z[i] *= c;
    } else if (c == 1.0) {
        std::copy(x, x + n, z);
    } else if (c == -1.0) {
        for (sunindextype i = 0; i < n; ++i) z[i] = -x[i];
    } else {
        for (sunindextype i = 0; i < n; ++i) z[i] = c * x[i];
    }
}

void constant(sunrealtype c, N_Vector zv) {
    std::fill(NV_DATA_S(zv), NV_DATA_S(zv) + NV_LENGTH_S(zv), c);
}

sunrealtype weighted_rms_norm(N_Vector xv, N_Vector wv) {
    const sunindextype n = NV_LENGTH_S(xv);
    const double *x = NV_DATA_S(xv), *w = NV_DATA_S(wv);
    double sum = 0.0;
    for (sunindextype i = 0; i < n; ++i) {
        const double p = x[i] * w[i];
        sum += p * p;
    }
    return std::sqrt(sum / static_cast<double>(n));
}

// The Newton matrix M = I - gamma J is formed at every setup from the saved Jacobian: a copy
// and a scale-and-add-identity, as SUNDIALS' dense matrix does them (bit-identical), written
// for a few states.
int dense_copy(SUNMatrix from, SUNMatrix to) {
    const sunindextype size = SUNDenseMatrix_Rows(from) * SUNDenseMatrix_Columns(from);
    if (SUNDenseMatrix_Rows(to) * SUNDenseMatrix_Columns(to) != size) return SUNMAT_ILL_INPUT;
    std::copy(SUNDenseMatrix_Data(from), SUNDenseMatrix_Data(from) + size, SUNDenseMatrix_Data(to));
    return SUNMAT_SUCCESS;
}

int dense_scale_add_identity(sunrealtype c, SUNMatrix A) {
    const sunindextype rows = SUNDenseMatrix_Rows(A), columns = SUNDenseMatrix_Columns(A);
    double *a = SUNDenseMatrix_Data(A);  // column-major
    for (sunindextype j = 0; j < columns; ++j) {
        double *col = a + j * rows;
        for (sunindextype i = 0; i < rows; ++i) col[i] *= c;
        if (j < rows) col[j] += 1.0;
    }
    return SUNMAT_SUCCESS;
}

// A dense matrix with the operations above (CVODE keeps its saved Jacobian in a clone).
void install_small_matrix_ops(SUNMatrix A);
SUNMatrix dense_clone(SUNMatrix A) {
    SUNMatrix B = SUNDenseMatrix(SUNDenseMatrix_Rows(A), SUNDenseMatrix_Columns(A), A->sunctx);
    if (B) install_small_matrix_ops(B);
    return B;
}
void install_small_matrix_ops(SUNMatrix A) {
    A->ops->clone = dense_clone;
    A->ops->copy = dense_copy;
    A->ops->scaleaddi = dense_scale_add_identity;
}

// The Newton systems' dense LU (partial pivoting, as SUNDIALS' dense solver), written for
// small systems: a model's 16 states take about a fifth of the instructions of SUNDIALS'
// general routines, which CVODE BDF calls at every Newton iteration.

int dense_lu_setup(SUNLinearSolver S, SUNMatrix A) {
    auto &lu = *static_cast<DenseLu *>(S->content);
    const sunindextype n = SUNDenseMatrix_Rows(A);
    double *a = SUNDenseMatrix_Data(A);  // column-major: a[j * n + i] is row i, column j
    lu.failed_column = 0;
    for (sunindextype k = 0; k < n; ++k) {
        double *col_k = a + k * n;
        sunindextype p = k;
        for (sunindextype i = k + 1; i < n; ++i)
            if (std::fabs(col_k[i]) > std::fabs(col_k[p])) p = i;
        lu.pivot[k] = p;
        if (col_k[p] == 0.0) {
            lu.failed_column = k + 1;
            return static_cast<int>(k + 1);  // recoverable: CVODE retries with a smaller step
        }
        if (p != k)
            for (sunindextype j = 0; j < n; ++j) std::swap(a[j * n + k], a[j * n + p]);
        const double scale = 1.0 / col_k[k];
        for (sunindextype i = k + 1; i < n; ++i) col_k[i] *= scale;
        for (sunindextype j = k + 1; j < n; ++j) {
            double *col_j = a + j * n;
            const double factor = col_j[k];
            if (factor == 0.0) continue;
            for (sunindextype i = k + 1; i < n; ++i) col_j[i] -= factor * col_k[i];
        }
    }
    return SUNLS_SUCCESS;
}

int dense_lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype) {
    const auto &lu = *static_cast<const DenseLu *>(S->content);
    if (lu.failed_column != 0) return SUNLS_PACKAGE_FAIL_UNREC;
    const sunindextype n = SUNDenseMatrix_Rows(A);
    const double *a = SUNDenseMatrix_Data(A);
    double *y = NV_DATA_S(x);
    const double *rhs = NV_DATA_S(b);
    if (y != rhs) std::copy(rhs, rhs + n, y);
    // The factor's rows were swapped whole, so the interchanges go first, then L y = P b.
    for (sunindextype k = 0; k < n; ++k) std::swap(y[k], y[lu.pivot[k]]);
    for (sunindextype k = 0; k < n; ++k) {
        const double *col_k = a + k * n;
        const double yk = y[k];
        if (yk != 0.0)
            for (sunindextype i = k + 1; i < n; ++i) y[i] -= yk * col_k[i];
    }
    for (sunindextype k = n - 1; k >= 0; --k) {  // U x = y
        const double *col_k = a + k * n;
        y[k] /= col_k[k];
        const double yk = y[k];
        for (sunindextype i = 0; i < k; ++i) y[i] -= yk * col_k[i];
    }
    return SUNLS_SUCCESS;
}

}  // namespace

void use_small_vector_ops(N_Vector y) {
    y->ops->nvlinearsum = linear_sum;
    y->ops->nvwrmsnorm = weighted_rms_norm;
    y->ops->nvscale = scale;
    y->ops->nvconst = constant;
}

void use_small_matrix_ops(SUNMatrix A) {
    install_small_matrix_ops(A);
}

// A SUNLinearSolver over `lu` (which outlives it).
SUNLinearSolver make_dense_lu_solver(DenseLu &lu, sunindextype n, SUNContext ctx) {
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    if (!S) return nullptr;
    lu.pivot.assign(static_cast<size_t>(n), 0);
    S->content = &lu;
    S->ops->gettype = [](SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; };
    S->ops->getid = [](SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; };
    S->ops->initialize = [](SUNLinearSolver) { return static_cast<int>(SUNLS_SUCCESS); };
    S->ops->setup = dense_lu_setup;
    S->ops->solve = dense_lu_solve;
    S->ops->lastflag = [](SUNLinearSolver s) {
        return static_cast<const DenseLu *>(s->content)->failed_column;
    };
    S->ops->free = [](SUNLinearSolver s) {
        s->content = nullptr;  // owned by the caller
        SUNLinSolFreeEmpty(s);
        return static_cast<int>(SUNLS_SUCCESS);
    };
    return S;
}

}  // namespace sinew::numerics
