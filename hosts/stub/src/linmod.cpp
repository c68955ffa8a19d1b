// linmod's numerical perturbation of one S-function block; see linmod.h.
#include "linmod.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "host_error.h"
#include "sfunction_block.h"

namespace sinew::stub {

namespace {

// One S-function block wired to an input buffer, initialised as Simulink does (sizes, sample
// times and work widths, mdlStart, initial conditions), then evaluated on demand.
class StandaloneBlock {
  public:
    StandaloneBlock(const LinmodOptions &o, double t) : block_("linmod", o.module, o.parameters) {
        block_.declare();
        std::vector<int> widths = block_.set_input_widths(
            std::vector<int>(static_cast<size_t>(block_.num_input_ports()), 0));
        block_.out.assign(widths.size(), {});
        for (size_t p = 0; p < widths.size(); ++p)
            block_.out[p].assign(static_cast<size_t>(widths[p]), 0.0);
        nu_ = static_cast<int>(block_.model_input_names().size());
        u_.assign(static_cast<size_t>(nu_), 0.0);
        block_.in.assign(static_cast<size_t>(block_.num_input_ports()), {});
        if (!block_.in.empty())
            for (double &v : u_) block_.in[0].push_back(&v);
        block_.configure(t, t + 1.0);
        block_.start();
        std::vector<double> x0(static_cast<size_t>(block_.num_states()));
        block_.initial_states(t, x0.data());
    }
    ~StandaloneBlock() { block_.terminate(); }

    int nx() const { return block_.num_states(); }
    int nu() const { return nu_; }
    int ny() const { return block_.out.empty() ? 0 : static_cast<int>(block_.out[0].size()); }
    SfunctionBlock &block() { return block_; }

    // mdlOutputs then mdlDerivatives at (t, x, u), as a solver's minor step.
    void evaluate(double t, const std::vector<double> &x, const std::vector<double> &u,
                  std::vector<double> &dx, std::vector<double> &y) {
        std::copy(u.begin(), u.end(), u_.begin());  // the input pointers stay on u_
        block_.outputs(t, x.data(), false);
        y = block_.out.empty() ? std::vector<double>{} : block_.out[0];
        dx.assign(x.size(), 0.0);
        block_.derivatives(t, x.data(), dx.data());
        for (double v : dx)
            if (!std::isfinite(v))
                throw HostError(
                    "linmod: the block's derivatives are not finite at the "
                    "perturbed point (it asked for a smaller step)");
    }

  private:
    SfunctionBlock block_;
    int nu_ = 0;
    std::vector<double> u_;
};

// Column j of the differences: forward (f(v + d) - f(v)) / d, or central.
void put_column(const std::vector<double> &plus, const std::vector<double> &minus, double span,
                int j, int ncols, std::vector<double> &M) {
    for (size_t i = 0; i < plus.size(); ++i)
        M[i * static_cast<size_t>(ncols) + static_cast<size_t>(j)] = (plus[i] - minus[i]) / span;
}

}  // namespace

LinmodResult linmod(const LinmodOptions &o, double t, const std::vector<double> &x,
                    const std::vector<double> &u) {
    StandaloneBlock b(o, t);
    LinmodResult r;
    r.nx = b.nx();
    r.nu = b.nu();
    r.ny = b.ny();
    if (static_cast<int>(x.size()) != r.nx || static_cast<int>(u.size()) != r.nu)
        throw HostError("linmod: the block has " + std::to_string(r.nx) + " states and " +
                        std::to_string(r.nu) + " inputs; given " + std::to_string(x.size()) +
                        " and " + std::to_string(u.size()));
    r.input_names = b.block().model_input_names();
    r.output_names = b.block().model_output_names();
    r.A.assign(static_cast<size_t>(r.nx) * r.nx, 0.0);
    r.B.assign(static_cast<size_t>(r.nx) * r.nu, 0.0);
    r.C.assign(static_cast<size_t>(r.ny) * r.nx, 0.0);
    r.D.assign(static_cast<size_t>(r.ny) * r.nu, 0.0);
    std::vector<double> dx0, y0, dxp, yp, dxm, ym;
    b.evaluate(t, x, u, dx0, y0);
    std::vector<double> xs = x, us = u;
    for (int j = 0; j < r.nx + r.nu; ++j) {
        const bool state = j < r.nx;
        double &value = state ? xs[static_cast<size_t>(j)] : us[static_cast<size_t>(j - r.nx)];
        const double v = value, delta = o.perturbation * (1.0 + std::fabs(v));
        value = v + delta;
        b.evaluate(t, xs, us, dxp, yp);
        double span = delta;
        if (o.central) {
            value = v - delta;
            b.evaluate(t, xs, us, dxm, ym);
            span = 2 * delta;
        } else {
            dxm = dx0;
            ym = y0;
        }
        value = v;
        if (state) {
            put_column(dxp, dxm, span, j, r.nx, r.A);
            put_column(yp, ym, span, j, r.nx, r.C);
        } else {
            put_column(dxp, dxm, span, j - r.nx, r.nu, r.B);
            put_column(yp, ym, span, j - r.nx, r.nu, r.D);
        }
    }
    return r;
}

}  // namespace sinew::stub
