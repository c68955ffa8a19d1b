// Linearisation by directional differences on Instance's public calls (derivatives, outputs,
// load), with the rows the model knows exactly written directly. Steps and coordinates are
// explained in docs/linearization.md (and docs/design_notes.md, "Linearisation").
#include "plant/linearization.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/error.h"

namespace sinew {

namespace {

// Each column is differenced at the steps h_k = kLargestStep 10^-k max(|v|, 1), k < kSteps,
// for the perturbed value v, and keeps the estimate of least error (its change from the next
// larger step, or its rounding if larger): truncation error shrinks with the step, rounding grows,
// and muscles make the right step differ by orders of magnitude between columns (a fiber
// length near zero fiber velocity needs 1e-8 m, a joint angle is smooth at 1e-4 rad).
const double kLargestStep = 1e-3;
const int kSteps = 7;
// The rows whose estimate is below this fraction of the column's largest do not choose its step.
const double kRowFloor = 1e-6;
// The step of the moving-speed correction of the reduced basis (smooth constraint geometry).
const double kGeometryStep = std::cbrt(std::numeric_limits<double>::epsilon());
// A pivot below this fraction of the constraint Jacobian's largest entry ends its rank.
const double kRankTolerance = 1e-9;
// A position constraint error above this (m or rad) makes a reduced linearisation a WARNING.
const double kManifoldTolerance = 1e-6;

// Joints whose mobilizer has one q per coordinate with qdot = u (the plant's
// joint_takes_motion): their coordinates' rate rows are exact.
bool joint_rates_are_speeds(JointType type) {
    return type == JointType::Pin || type == JointType::Slider || type == JointType::Custom ||
           type == JointType::Universal || type == JointType::Planar;
}

// Whether qdot_c = u_c exactly (a free coordinate of such a joint).
bool rate_is_speed(const Plant &plant, int c) {
    if (plant.coordinate_motion(c)) return false;  // locked or prescribed: qdot = f'(t)
    const int joint = plant.spec().coordinates[c].joint;
    return joint >= 0 && joint_rates_are_speeds(plant.spec().joints[joint].type);
}

double step_scale(double value) {
    return std::max(std::fabs(value), 1.0);
}

// The largest relative change between two estimates of a column, over its significant rows.
double relative_change(const std::vector<double> &a, const std::vector<double> &b) {
    double largest = 0.0;
    for (double v : b) largest = std::max(largest, std::fabs(v));
    const double floor = std::max(kRowFloor * largest, std::numeric_limits<double>::min());
    double change = 0.0;
    for (size_t i = 0; i < a.size(); ++i)
        change = std::max(change, std::fabs(a[i] - b[i]) / std::max(std::fabs(b[i]), floor));
    return change;
}

// The relative rounding error of estimate rows est (from values plus and minus over span),
// over the rows significant against `largest`, the column's largest estimate.
double relative_rounding(const std::vector<double> &plus, const std::vector<double> &minus,
                         double span, const double *est, double largest) {
    const double floor = std::max(kRowFloor * largest, std::numeric_limits<double>::min());
    const double eps = std::numeric_limits<double>::epsilon();
    double rounding = 0.0;
    for (size_t i = 0; i < plus.size(); ++i)
        rounding = std::max(rounding, eps * (std::fabs(plus[i]) + std::fabs(minus[i])) / span /
                                          std::max(std::fabs(est[i]), floor));
    return rounding;
}

// Evaluates f and g around one operating point; differences along state directions and input
// columns. Every evaluation's failure is thrown naming what was perturbed.
class Differencer {
  public:
    Differencer(Instance &instance, double t, const double *x, const double *u, bool need_f,
                bool need_g)
        : instance_(instance),
          plant_(instance.plant()),
          t_(t),
          need_f_(need_f),
          need_g_(need_g && !plant_.outputs().empty()) {
        const int nx = plant_.num_states(), nu = plant_.num_inputs();
        const int ny = static_cast<int>(plant_.outputs().size());
        x0_.assign(x, x + nx);
        u0_.assign(nu, 0.0);
        if (u) std::copy(u, u + nu, u0_.begin());
        f0_.assign(nx, 0.0);
        g0_.assign(ny, 0.0);
        xp_ = x0_;
        up_ = u0_;
        fp_ = fm_ = f0_;
        gp_ = gm_ = g0_;
        estimate_.assign(nx + ny, 0.0);
        previous_ = best_ = estimate_;
        // The operating point itself: its warning (clamped excitations) is the call's.
        evaluate(x0_, u0_, f0_, g0_, "at the operating point");
    }

    Status status() const { return status_; }
    const std::string &note() const { return note_; }

    // d(f, g)/ds of (f, g)(x0 + s d) at s = 0 into df (nx) and dg (ny), each nullable.
    void along_state(const std::vector<double> &d, const std::string &what, double *df,
                     double *dg) {
        double scale = std::numeric_limits<double>::infinity();
        for (size_t j = 0; j < d.size(); ++j)
            if (d[j] != 0.0) scale = std::min(scale, step_scale(x0_[j]) / std::fabs(d[j]));
        if (!std::isfinite(scale)) throw Error("linearize: zero direction for " + what);
        const std::string where = "perturbing " + what;
        choose_step([&](double h) {
            for (size_t j = 0; j < d.size(); ++j) xp_[j] = x0_[j] + h * scale * d[j];
            evaluate(xp_, u0_, fp_, gp_, where);
            for (size_t j = 0; j < d.size(); ++j) xp_[j] = x0_[j] - h * scale * d[j];
            evaluate(xp_, u0_, fm_, gm_, where);
            return 2 * h * scale;
        });
        xp_ = x0_;
        write(df, dg);
        // Exact rows: a coordinate's rate is its speed; an output that is a state is that state.
        const int nc = plant_.num_coordinates();
        if (df)
            for (int c = 0; c < nc; ++c)
                if (rate_is_speed(plant_, c)) df[c] = d[nc + c];
        if (dg) {
            const auto &outs = plant_.outputs();
            for (size_t i = 0; i < outs.size(); ++i)
                if (outs[i].kind == OutputKind::State) dg[i] = d[outs[i].index];
        }
    }

    // The column of input j: central, or one-sided into [0, 1] for an excitation within the
    // step of a bound.
    void along_input(int j, double *df, double *dg) {
        const double v = u0_[j], scale = step_scale(v);
        const bool bounded = plant_.input_is_excitation(j);
        const std::string where =
            "perturbing input " + std::to_string(j) + " '" + plant_.input_names()[j] + "'";
        choose_step([&](double h) {
            double above = h * scale, below = above;
            if (bounded && v - below < 0.0) below = 0.0;
            if (bounded && v + above > 1.0) above = 0.0;
            side(v + above, above > 0.0, fp_, gp_, j, where);
            side(v - below, below > 0.0, fm_, gm_, j, where);
            return above + below;
        });
        up_[j] = v;
        write(df, dg);
        const int nc = plant_.num_coordinates();
        if (df)
            for (int c = 0; c < nc; ++c)
                if (rate_is_speed(plant_, c)) df[c] = 0.0;
        if (dg) {
            const auto &outs = plant_.outputs();
            for (size_t i = 0; i < outs.size(); ++i)
                if (outs[i].kind == OutputKind::State) dg[i] = 0.0;
        }
    }

  private:
    // Input j at `value` (evaluated if `moved`, else the operating point's results).
    void side(double value, bool moved, std::vector<double> &f, std::vector<double> &g, int j,
              const std::string &where) {
        if (!moved) {
            f = f0_;
            g = g0_;
            return;
        }
        up_[j] = value;
        evaluate(x0_, up_, f, g, where);
    }

    // Runs `perturb(h)` (which fills fp_, fm_, gp_, gm_ and returns the span) at each step and
    // keeps in best_ the estimate of least error: the larger of its change from the next
    // larger step (truncation) and its rounding error, the larger step on a tie.
    template <typename Perturb>
    void choose_step(Perturb &&perturb) {
        double least = std::numeric_limits<double>::infinity();
        const size_t nf = fp_.size();
        for (int k = 0; k < kSteps; ++k) {
            const double span = perturb(kLargestStep * std::pow(10.0, -k));
            for (size_t i = 0; i < nf; ++i) estimate_[i] = (fp_[i] - fm_[i]) / span;
            for (size_t i = 0; i < gp_.size(); ++i) estimate_[nf + i] = (gp_[i] - gm_[i]) / span;
            if (k > 0) {
                double largest = 0.0;
                for (double v : estimate_) largest = std::max(largest, std::fabs(v));
                const double error = std::max(
                    relative_change(previous_, estimate_),
                    std::max(relative_rounding(fp_, fm_, span, estimate_.data(), largest),
                             relative_rounding(gp_, gm_, span, estimate_.data() + nf, largest)));
                if (k == 1 || error < least) {  // the first pair stands if none is finite
                    least = error;
                    best_ = estimate_;
                }
            }
            previous_.swap(estimate_);
        }
    }

    void write(double *df, double *dg) const {
        const size_t nf = fp_.size();
        if (df) std::copy(best_.begin(), best_.begin() + nf, df);
        if (dg) std::copy(best_.begin() + nf, best_.end(), dg);
    }

    void evaluate(const std::vector<double> &x, const std::vector<double> &u,
                  std::vector<double> &f, std::vector<double> &g, const std::string &where) {
        const double *up = u.empty() ? nullptr : u.data();
        if (need_f_) check(instance_.derivatives(t_, x.data(), up, f.data()), where);
        if (need_g_) check(instance_.outputs(t_, x.data(), up, g.data()), where);
    }

    void check(Status status, const std::string &where) {
        if (status == Status::Ok) return;
        const std::string text = "linearize: " + where + ": " + instance_.message();
        if (status == Status::Warning) {
            if (status_ == Status::Ok) note_ = text;
            status_ = Status::Warning;
            return;
        }
        if (status == Status::Discard) throw DiscardError(text);
        throw Error(text);
    }

    Instance &instance_;
    const Plant &plant_;
    double t_;
    bool need_f_, need_g_;
    std::vector<double> x0_, u0_, f0_, g0_;
    std::vector<double> xp_, up_, fp_, fm_, gp_, gm_;
    std::vector<double> estimate_, previous_, best_;  // f rows then g rows of one column
    Status status_ = Status::Ok;
    std::string note_;
};

// need_u: the call evaluates f or g (the reduced basis only loads the state: u may be null).
void check_arguments(const Instance &instance, double t, const double *x, const double *u,
                     bool need_u = true) {
    const Plant &plant = instance.plant();
    if (!x) throw Error("linearize: null x");
    if (need_u && !u && plant.num_inputs() > 0)
        throw Error("linearize: null u for a model with inputs");
    if (!std::isfinite(t)) throw Error("linearize: time is not finite");
}

std::string state_label(const Plant &plant, int j) {
    return "state " + std::to_string(j) + " '" + plant.state_names()[j] + "'";
}

// The matrices of `want` sized for nx columns of states (full or reduced) and nrows rows of
// A and B.
LinearModel sized_model(const Plant &plant, int nrows, int ncols, const LinearRequest &want) {
    LinearModel lin;
    lin.nx = ncols;
    lin.nu = plant.num_inputs();
    lin.ny = static_cast<int>(plant.outputs().size());
    if (want.A) lin.A.assign(static_cast<size_t>(nrows) * ncols, 0.0);
    if (want.B) lin.B.assign(static_cast<size_t>(nrows) * lin.nu, 0.0);
    if (want.C) lin.C.assign(static_cast<size_t>(lin.ny) * ncols, 0.0);
    if (want.D) lin.D.assign(static_cast<size_t>(lin.ny) * lin.nu, 0.0);
    return lin;
}

// Fills the columns of lin along the given state directions (columns of T, or unit vectors)
// and every input, keeping the rows `rows` of df (all of them when empty).
void fill_columns(Differencer &diff, const Plant &plant, const std::vector<double> &T,
                  const std::vector<int> &rows, LinearModel &lin) {
    const int nx = plant.num_states(), ncols = lin.nx, ny = lin.ny;
    const int nrows = rows.empty() ? nx : static_cast<int>(rows.size());
    auto keep = [&](int r) { return rows.empty() ? r : rows[r]; };
    std::vector<double> d(nx), df(nx), dg(ny);
    const bool want_f = !lin.A.empty() || !lin.B.empty();
    const bool want_g = !lin.C.empty() || !lin.D.empty();
    if (!lin.A.empty() || !lin.C.empty()) {
        for (int k = 0; k < ncols; ++k) {
            for (int j = 0; j < nx; ++j) d[j] = T[static_cast<size_t>(j) * ncols + k];
            const std::string what =
                rows.empty() ? state_label(plant, k) : "reduced " + state_label(plant, rows[k]);
            diff.along_state(d, what, want_f ? df.data() : nullptr, want_g ? dg.data() : nullptr);
            if (!lin.A.empty())
                for (int r = 0; r < nrows; ++r)
                    lin.A[static_cast<size_t>(r) * ncols + k] = df[keep(r)];
            if (!lin.C.empty())
                for (int i = 0; i < ny; ++i) lin.C[static_cast<size_t>(i) * ncols + k] = dg[i];
        }
    }
    if (lin.B.empty() && lin.D.empty()) return;
    for (int j = 0; j < lin.nu; ++j) {
        diff.along_input(j, want_f ? df.data() : nullptr, want_g ? dg.data() : nullptr);
        if (!lin.B.empty())
            for (int r = 0; r < nrows; ++r)
                lin.B[static_cast<size_t>(r) * lin.nu + j] = df[keep(r)];
        if (!lin.D.empty())
            for (int i = 0; i < ny; ++i) lin.D[static_cast<size_t>(i) * lin.nu + j] = dg[i];
    }
}

// ---- independent coordinates ------------------------------------------------------------

// Solves M X = R for X (M r x r, R r x k, row-major; overwritten) by Gaussian elimination with
// partial pivoting. Throws if M is singular.
void solve_in_place(std::vector<double> &M, std::vector<double> &R, int r, int k) {
    for (int col = 0; col < r; ++col) {
        int best = col;
        for (int i = col + 1; i < r; ++i)
            if (std::fabs(M[i * r + col]) > std::fabs(M[best * r + col])) best = i;
        if (M[best * r + col] == 0.0) throw Error("linearize: singular constraint Jacobian");
        if (best != col) {
            for (int j = 0; j < r; ++j) std::swap(M[col * r + j], M[best * r + j]);
            for (int j = 0; j < k; ++j) std::swap(R[col * k + j], R[best * k + j]);
        }
        for (int i = 0; i < r; ++i) {
            if (i == col) continue;
            const double factor = M[i * r + col] / M[col * r + col];
            if (factor == 0.0) continue;
            for (int j = col; j < r; ++j) M[i * r + j] -= factor * M[col * r + j];
            for (int j = 0; j < k; ++j) R[i * k + j] -= factor * R[col * k + j];
        }
    }
    for (int i = 0; i < r; ++i)
        for (int j = 0; j < k; ++j) R[i * k + j] /= M[i * r + i];
}

// The rank-revealing split of the position constraint Jacobian Phi (m x n, row-major): rows
// and columns of its pivots by Gaussian elimination with complete pivoting.
void pivot_split(std::vector<double> phi, int m, int n, std::vector<int> &pivot_rows,
                 std::vector<int> &pivot_cols) {
    double largest = 0.0;
    for (double v : phi) largest = std::max(largest, std::fabs(v));
    std::vector<bool> row_used(m, false), col_used(n, false);
    for (int step = 0; step < std::min(m, n); ++step) {
        int pr = -1, pc = -1;
        double best = 0.0;
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < n; ++j)
                if (!row_used[i] && !col_used[j] && std::fabs(phi[i * n + j]) > best)
                    best = std::fabs(phi[i * n + j]), pr = i, pc = j;
        if (pr < 0 || best <= kRankTolerance * largest) break;
        row_used[pr] = col_used[pc] = true;
        pivot_rows.push_back(pr);
        pivot_cols.push_back(pc);
        for (int i = 0; i < m; ++i) {
            if (row_used[i]) continue;
            const double factor = phi[i * n + pc] / phi[pr * n + pc];
            for (int j = 0; j < n; ++j) phi[i * n + j] -= factor * phi[pr * n + j];
        }
    }
}

// Pq (position constraint Jacobian, Simbody's q order) at x with every coordinate's value.
SimTK::Matrix constraint_jacobian(Instance &instance, double t, const double *x, const double *u) {
    instance.load(t, x, u, SimTK::Stage::Position);
    SimTK::Matrix pq;
    instance.plant().matter().calcPq(instance.state(), pq);
    return pq;
}

void check_reducible(const Instance &instance, const SimTK::State &state) {
    const Plant &plant = instance.plant();
    const int nc = plant.num_coordinates();
    if (state.getNQ() != nc || state.getNU() != nc)
        throw Error("linearize_reduced: the model's joints have " + std::to_string(state.getNQ()) +
                    " positions for " + std::to_string(nc) +
                    " coordinates; independent coordinates need one each");
    for (int c = 0; c < nc; ++c) {
        if (plant.coordinate_motion(c) || rate_is_speed(plant, c)) continue;
        const int joint = plant.spec().coordinates[c].joint;
        const std::string of = joint < 0 ? std::string()
                                         : std::string(" of ") +
                                               joint_type_name(plant.spec().joints[joint].type) +
                                               " joint '" + plant.spec().joints[joint].name + "'";
        throw Error("linearize_reduced: coordinate '" + plant.spec().coordinates[c].name + "'" +
                    of +
                    ": its speed is not its rate; independent coordinates need pin, slider, "
                    "custom, universal or planar joints");
    }
}

// The coordinates split by the position constraint Jacobian: dq_dependent = -X dq_independent.
struct ConstraintSplit {
    std::vector<int> independent, dependent;  // coordinates, in model order
    std::vector<int> rows;                    // Pq's independent rows (pivot rows)
    std::vector<double> Md;                   // Pq_D on those rows (r x r)
    std::vector<double> X;                    // Pq_D^-1 Pq_I (r x ni; rows: dependents)
    int r() const { return static_cast<int>(dependent.size()); }
    int ni() const { return static_cast<int>(independent.size()); }
};

// Splits the free coordinates by complete pivoting on Pq's columns of them (m = 0: all
// independent).
ConstraintSplit split_coordinates(const Plant &plant, const SimTK::Matrix &pq, int m) {
    std::vector<int> free;
    for (int c = 0; c < plant.num_coordinates(); ++c)
        if (!plant.coordinate_motion(c)) free.push_back(c);
    const int nf = static_cast<int>(free.size());
    std::vector<double> phi(static_cast<size_t>(m) * nf);
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < nf; ++j) phi[i * nf + j] = pq(i, plant.coordinate_q_index(free[j]));
    ConstraintSplit split;
    std::vector<int> pivot_cols;
    pivot_split(phi, m, nf, split.rows, pivot_cols);
    std::vector<bool> dependent(nf, false);
    for (int pc : pivot_cols) dependent[pc] = true;
    for (int j = 0; j < nf; ++j)
        (dependent[j] ? split.dependent : split.independent).push_back(free[j]);
    const int r = split.r(), ni = split.ni();
    split.Md.assign(static_cast<size_t>(r) * r, 0.0);
    split.X.assign(static_cast<size_t>(r) * ni, 0.0);
    for (int i = 0; i < r; ++i) {
        int di = 0, ii = 0;
        for (int j = 0; j < nf; ++j) {
            const double v = phi[split.rows[i] * nf + j];
            if (dependent[j])
                split.Md[i * r + di++] = v;
            else
                split.X[i * ni + ii++] = v;
        }
    }
    std::vector<double> M = split.Md;
    if (r > 0) solve_in_place(M, split.X, r, ni);
    return split;
}

// z: the independent coordinates, their speeds, then every state after the speeds; T for a
// state at rest.
void fill_basis(const ConstraintSplit &split, int nc, ReducedBasis &basis) {
    const int nx = basis.nx, r = split.r(), ni = split.ni();
    for (int c : split.independent) basis.states.push_back(c);
    for (int c : split.independent) basis.states.push_back(nc + c);
    for (int j = 2 * nc; j < nx; ++j) basis.states.push_back(j);
    const int nz = basis.nz();
    basis.T.assign(static_cast<size_t>(nx) * nz, 0.0);
    auto T = [&](int row, int col) -> double & {
        return basis.T[static_cast<size_t>(row) * nz + col];
    };
    for (int k = 0; k < ni; ++k) {
        T(split.independent[k], k) = 1.0;
        T(nc + split.independent[k], ni + k) = 1.0;
        for (int i = 0; i < r; ++i) {
            T(split.dependent[i], k) = -split.X[i * ni + k];
            T(nc + split.dependent[i], ni + k) = -split.X[i * ni + k];
        }
    }
    for (int j = 2 * nc; j < nx; ++j) T(j, 2 * ni + (j - 2 * nc)) = 1.0;
}

// Moving speeds: a position change turns the velocity constraint Pq(q) u = 0, so the
// dependent speeds follow the position columns too: Pq_D du_D = -(dPq/dq dq) u0.
void follow_moving_speeds(Instance &instance, double t, const double *x, const double *u,
                          const ConstraintSplit &split, ReducedBasis &basis) {
    const Plant &plant = instance.plant();
    const int nc = plant.num_coordinates(), nx = basis.nx, nz = basis.nz();
    const int r = split.r(), ni = split.ni();
    SimTK::Vector qdot(instance.state().getNQ(), 0.0);
    for (int c = 0; c < nc; ++c) qdot[plant.coordinate_q_index(c)] = x[nc + c];
    std::vector<double> xs(x, x + nx), rhs(static_cast<size_t>(r) * ni);
    for (int k = 0; k < ni; ++k) {
        double h = std::numeric_limits<double>::infinity();
        for (int j = 0; j < nc; ++j) {
            const double d = basis.T[static_cast<size_t>(j) * nz + k];
            if (d != 0.0) h = std::min(h, kGeometryStep * step_scale(x[j]) / std::fabs(d));
        }
        SimTK::Vector turned[2];
        for (int side = 0; side < 2; ++side) {
            const double s = side == 0 ? h : -h;
            for (int j = 0; j < nc; ++j)
                xs[j] = x[j] + s * basis.T[static_cast<size_t>(j) * nz + k];
            turned[side] = constraint_jacobian(instance, t, xs.data(), u) * qdot;
        }
        for (int i = 0; i < r; ++i)
            rhs[i * ni + k] = (turned[0][split.rows[i]] - turned[1][split.rows[i]]) / (2 * h);
    }
    std::vector<double> M = split.Md;
    solve_in_place(M, rhs, r, ni);
    for (int k = 0; k < ni; ++k)
        for (int i = 0; i < r; ++i)
            basis.T[static_cast<size_t>(nc + split.dependent[i]) * nz + k] = -rhs[i * ni + k];
}

}  // namespace

LinearModel linearize(Instance &instance, double t, const double *x, const double *u,
                      const LinearRequest &want) {
    check_arguments(instance, t, x, u);
    const Plant &plant = instance.plant();
    const int nx = plant.num_states();
    Differencer diff(instance, t, x, u, want.A || want.B, want.C || want.D);
    std::vector<double> identity(static_cast<size_t>(nx) * nx, 0.0);
    for (int j = 0; j < nx; ++j) identity[static_cast<size_t>(j) * nx + j] = 1.0;
    LinearModel lin = sized_model(plant, nx, nx, want);
    fill_columns(diff, plant, identity, {}, lin);
    lin.status = diff.status();
    lin.note = diff.note();
    return lin;
}

ReducedBasis reduced_basis(Instance &instance, double t, const double *x, const double *u) {
    check_arguments(instance, t, x, u, false);
    const Plant &plant = instance.plant();
    const int nc = plant.num_coordinates();
    ReducedBasis basis;
    basis.nx = plant.num_states();
    SimTK::Matrix pq;
    int m = 0;
    if (plant.num_constraints() > 0) {
        pq = constraint_jacobian(instance, t, x, u);
        const SimTK::State &state = instance.state();
        check_reducible(instance, state);
        const double error = state.getNQErr() > 0 ? state.getQErr().normInf() : 0.0;
        if (error > kManifoldTolerance) {
            basis.status = Status::Warning;
            basis.note = "linearize_reduced: x is off the constraint manifold by " +
                         std::to_string(error) + " (sinew_project it first)";
        }
        m = pq.nrow();
    }
    const ConstraintSplit split = split_coordinates(plant, pq, m);
    fill_basis(split, nc, basis);
    bool moving = false;
    for (int c = 0; c < nc; ++c) moving = moving || x[nc + c] != 0.0;
    if (split.r() > 0 && moving) follow_moving_speeds(instance, t, x, u, split, basis);
    return basis;
}

LinearModel linearize_reduced(Instance &instance, double t, const double *x, const double *u,
                              const LinearRequest &want) {
    check_arguments(instance, t, x, u);
    ReducedBasis basis = reduced_basis(instance, t, x, u);
    const Plant &plant = instance.plant();
    Differencer diff(instance, t, x, u, want.A || want.B, want.C || want.D);
    LinearModel lin = sized_model(plant, basis.nz(), basis.nz(), want);
    fill_columns(diff, plant, basis.T, basis.states, lin);
    lin.status = basis.status == Status::Warning ? basis.status : diff.status();
    lin.note = basis.status == Status::Warning ? basis.note : diff.note();
    return lin;
}

}  // namespace sinew
