// The C ABI's linearisation calls (include/sinew/sinew.h, "Linearisation") over
// plant/linearization.h. Every exception is caught here; the caller's matrices are written only
// when the call succeeds.
#include <algorithm>
#include <exception>
#include <string>

#include "abi/abi_internal.h"
#include "model/error.h"
#include "plant/instance.h"
#include "plant/linearization.h"
#include "sinew/sinew.h"

namespace {

void copy_out(const std::vector<double> &from, double *to) {
    if (to) std::copy(from.begin(), from.end(), to);
}

// Runs `call` (returning a status) on a ready instance; exceptions become ERROR or DISCARD.
template <typename F>
sinew_status guarded(sinew_instance *s, const char *name, F &&call) {
    sinew_status status = SINEW_OK;
    sinew::Instance *instance = sinew::abi::ready_instance(s, name, &status);
    if (!instance) return status;
    try {
        sinew::abi::set_message(s, "");
        return call(*instance);
    } catch (const sinew::DiscardError &e) {
        sinew::abi::set_message(s, e.what());
        return SINEW_DISCARD;
    } catch (const std::exception &e) {
        sinew::abi::set_message(s, e.what());
        return SINEW_ERROR;
    } catch (...) {
        return sinew::abi::latch_fatal(s, std::string(name) + ": unknown error");
    }
}

sinew_status finish(sinew_instance *s, const sinew::LinearModel &lin, double *A, double *B,
                    double *C, double *D) {
    copy_out(lin.A, A);
    copy_out(lin.B, B);
    copy_out(lin.C, C);
    copy_out(lin.D, D);
    if (lin.status == sinew::Status::Warning) {
        sinew::abi::set_message(s, lin.note);
        return SINEW_WARNING;
    }
    return SINEW_OK;
}

sinew::LinearRequest request(const double *A, const double *B, const double *C, const double *D) {
    sinew::LinearRequest want;
    want.A = A != nullptr;
    want.B = B != nullptr;
    want.C = C != nullptr;
    want.D = D != nullptr;
    return want;
}

}  // namespace

extern "C" {

sinew_status sinew_linearize(sinew_instance *s, double t, const double *x, const double *u,
                             double *A, double *B, double *C, double *D) {
    return guarded(s, "sinew_linearize", [&](sinew::Instance &instance) {
        return finish(s, sinew::linearize(instance, t, x, u, request(A, B, C, D)), A, B, C, D);
    });
}

sinew_status sinew_linearize_reduced(sinew_instance *s, double t, const double *x, const double *u,
                                     double *A, double *B, double *C, double *D) {
    return guarded(s, "sinew_linearize_reduced", [&](sinew::Instance &instance) {
        return finish(s, sinew::linearize_reduced(instance, t, x, u, request(A, B, C, D)), A, B, C,
                      D);
    });
}

sinew_status sinew_reduced_basis(sinew_instance *s, double t, const double *x, const double *u,
                                 int *nz, int *states, double *T) {
    return guarded(s, "sinew_reduced_basis", [&](sinew::Instance &instance) {
        if (!nz) throw sinew::Error("sinew_reduced_basis: null nz");
        sinew::ReducedBasis basis = sinew::reduced_basis(instance, t, x, u);
        *nz = basis.nz();
        if (states) std::copy(basis.states.begin(), basis.states.end(), states);
        copy_out(basis.T, T);
        if (basis.status == sinew::Status::Warning) {
            sinew::abi::set_message(s, basis.note);
            return SINEW_WARNING;
        }
        return SINEW_OK;
    });
}

}  // extern "C"
