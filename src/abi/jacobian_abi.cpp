// sinew_jacobian: the C entry point over plant/jacobian.h.
#include "abi/abi_internal.h"
#include "plant/jacobian.h"

namespace {

struct JacobianCall {
    double t;
    const double *x;
    const double *u;
    double *dfdx;
};

sinew::Status jacobian(sinew::Instance &instance, sinew::StateJacobian &workspace, void *context) {
    const auto &c = *static_cast<const JacobianCall *>(context);
    return workspace.evaluate(instance, c.t, c.x, c.u, c.dfdx);
}

}  // namespace

extern "C" sinew_status sinew_jacobian(sinew_instance *s, double t, const double *x,
                                       const double *u, double *dfdx) {
    JacobianCall call{t, x, u, dfdx};
    return sinew::abi::evaluation_call(s, x, u, dfdx, "sinew_jacobian", jacobian, &call);
}
