#!/usr/bin/python3
"""Linearise the pole closed loop and design its gains (docs/closed_loop.md, "Gains").

Plant: models/arm26_pole.osim at the demo's static-optimisation state (written by `sinew demo
pole` as pole_initial_states.sto), linearised by central differences through the C ABI in the
constraint's reduced coordinates: z = (hand x along the line, pole angle from vertical, their
speeds, the 12 muscle states). Inputs: the six excitations and the push at the pole's centre of
mass; the hand force command f enters through the demo's gain matrix (push column for f > 0,
pull column for f < 0). The closed loop is the demo's diagram: both PIDs with their filters.

Modes:
  (default)  LQR on a reduced model (muscles quasi-static; hand, angle, speeds, integral of the
             hand), mapped onto the cascade of PIDs, then an H2 refinement of the eight gains
             on the full linear loop (--no-refine: stop after the LQR; --start: these gains).
  --pareto N seeded random sampling of the gains on the linear loop; prints the front of the
             hand's std against the largest angle of the 1 s run of seed 1 (the stub host's
             pushes, replayed in the linear loop).
  --optimise K  then Nelder-Mead from the K best front points (or --start) on the largest hand
             excursion of 5 s linear runs of --seeds, the 1 s angle at most --one-s.
  --reach-optimise MAXFEV  the demo's cascade with its reach PD (a PD on the hand offset beyond
             a dead zone, added to the pole-angle setpoint): Nelder-Mead over the log of the 12
             gains (--free) from --start and --reach-start on the largest hand excursion of 5 s
             linear runs of --seeds, with the 1 s angle, the largest 5 s angle and the largest
             push command bounded; MAXFEV 0 only reports the start.

usage: bench/linearize_pole.py [--sinew build/sinew] [--lib build/libsinew.so] [--floor A]
       [--pareto N [--optimise K --seeds 1-20 --one-s DEG --forward-weight W]] [--start G,...]
       [--reach-optimise MAXFEV --reach-start d,kp,kd,n --free all|hand|reach
        --reach-angle-max DEG --seeds 1-20 --check-seeds 21-40 --one-s DEG --forward-weight W]
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
MODEL = os.path.join(ROOT, "models", "arm26_pole.osim")
PUSH_PSD = (60.0 ** 2 / 12.0) * 0.01  # uniform +-30 N held 10 ms: variance x period (N^2 s)


def demo_setup(sinew, floor):
    """The demo's initial state and hand drive per muscle, from a 1 ms run."""
    d = tempfile.mkdtemp(prefix="linpole")
    out = subprocess.run([sinew, "demo", "pole", "--duration", "0.001", "--no-plots", "--out", d,
                          "--cocontraction", repr(floor)], capture_output=True, text=True,
                         check=True).stdout
    line = re.search(r"per unit activation \(N\):(.*)", out).group(1).split()
    drive = np.array([float(v) for v in line[1::2]])
    with open(os.path.join(d, "pole_initial_states.sto")) as f:
        lines = f.read().splitlines()
    i = lines.index("endheader")
    labels = lines[i + 1].split()
    row = [float(v) for v in lines[i + 2].split()]
    for name in os.listdir(d):
        os.remove(os.path.join(d, name))
    os.rmdir(d)
    return dict(zip(labels[1:], row[1:])), drive


def linearise(lib, floor, sinew):
    os.environ["SINEW_LIBRARY"] = lib
    sys.path.insert(0, os.path.join(ROOT, "python"))
    import sinew as sw

    x0map, drive = demo_setup(sinew, floor)
    model = sw.Model(MODEL, "external_force=pole@0,0.15,0@ground;outputs=wrist.x,wrist.y")
    inst = sw.Instance(model)
    inst.initial_states(0.0)
    n = model.num_states
    x0 = np.array([x0map[name] for name in model.state_names])
    nm = 6
    u0 = np.zeros(model.num_inputs)
    mus = [model.state_index(nm_ + ".activation") for nm_ in model.input_names[:nm]]
    fib = [model.state_index(nm_ + ".fiber_length") for nm_ in model.input_names[:nm]]
    u0[:nm] = x0[mus]
    iq = [model.state_index(c) for c in ("r_shoulder_elev", "r_elbow_flex", "pole_angle")]
    iu = [model.state_index(c + "_u") for c in ("r_shoulder_elev", "r_elbow_flex", "pole_angle")]

    # Wrist Jacobian over shoulder and elbow; v slides the wrist +x with y fixed.
    J = np.zeros((2, 2))
    for j in range(2):
        xp, xm = x0.copy(), x0.copy()
        xp[iq[j]] += 1e-6
        xm[iq[j]] -= 1e-6
        J[:, j] = (inst.outputs(0, xp, u0) - inst.outputs(0, xm, u0)) / 2e-6
    v = np.linalg.solve(J, [1.0, 0.0])
    V = np.array([[v[0], 0], [v[1], 0], [-(v[0] + v[1]), 1]])  # dq = V (dx_hand, dtheta)
    Pq = np.array([[J[0, 0], J[0, 1], 0], [1, 1, 1]])  # (dx_hand, dtheta) = Pq dq

    # z = (x_hand, theta, x_hand', theta', a_1..6, l_1..6); x = x0 + T z, z = P dx.
    nz = 4 + 2 * nm
    T = np.zeros((n, nz))
    P = np.zeros((nz, n))
    T[iq, 0:2] = V
    T[iu, 2:4] = V
    P[0:2, iq] = Pq
    P[2:4, iu] = Pq
    for k in range(nm):
        T[mus[k], 4 + k] = 1
        T[fib[k], 4 + nm + k] = 1
        P[4 + k, mus[k]] = 1
        P[4 + nm + k, fib[k]] = 1
    steps = np.array([1e-6, 1e-6, 1e-5, 1e-5] + [1e-6] * nm + [1e-8] * nm)
    f0 = inst.derivatives(0, x0, u0)
    # Thelen's activation has one time constant rising (u > a) and another falling: at u = a
    # its derivative jumps. Central differences give their mean ("mean"); one-sided ones give
    # the rising ("rise": activation 10 ms scaled) and the falling ("fall") regime.
    mats = {}
    for regime in ("mean", "rise", "fall"):
        A = np.zeros((nz, nz))
        for k in range(nz):
            dx = T[:, k] * steps[k]
            fp, fm = inst.derivatives(0, x0 + dx, u0), inst.derivatives(0, x0 - dx, u0)
            if 4 <= k < 4 + nm and regime == "rise":  # a below u
                A[:, k] = P @ (f0 - fm) / steps[k]
            elif 4 <= k < 4 + nm and regime == "fall":  # a above u
                A[:, k] = P @ (fp - f0) / steps[k]
            else:
                A[:, k] = P @ (fp - fm) / (2 * steps[k])
        B = np.zeros((nz, nm + 1))  # excitations, then the push (x)
        ifx = model.input_index("pole.force_x")
        for k, ui in enumerate(list(range(nm)) + [ifx]):
            h = 1e-6 if k < nm else 1e-3
            up, um = u0.copy(), u0.copy()
            up[ui] += h
            um[ui] -= h
            fp, fm = inst.derivatives(0, x0, up), inst.derivatives(0, x0, um)
            if k < nm and regime == "rise":
                B[:, k] = P @ (fp - f0) / h
            elif k < nm and regime == "fall":
                B[:, k] = P @ (f0 - fm) / h
            else:
                B[:, k] = P @ (fp - fm) / (2 * h)
        mats[regime] = (A, B)
    xd0 = P @ f0
    push2 = sum(d * d for d in drive if d > 0)
    pull2 = sum(d * d for d in drive if d < 0)
    Gp = np.array([d / push2 if d > 0 else 0 for d in drive])
    Gn = np.array([d / pull2 if d < 0 else 0 for d in drive])
    lins = {}
    for regime, (A, B) in mats.items():
        lins[regime] = dict(A=A, Be=B[:, :nm], Bd=B[:, nm], Bp=B[:, :nm] @ Gp,
                            Bn=B[:, :nm] @ Gn, drive=drive, x0=x0, xd0=xd0, u0=u0[:nm], J=J,
                            P=P, state_names=list(model.state_names))
    return lins


def reduce_quasi_static(A, b):
    """Mechanical states only, muscles at their quasi-static values."""
    m, s = slice(0, 4), slice(4, A.shape[0])
    Ass_inv = np.linalg.inv(A[s, s])
    Ar = A[m, m] - A[m, s] @ Ass_inv @ A[s, m]
    br = [bb[m] - A[m, s] @ Ass_inv @ bb[s] for bb in b]
    return Ar, br


def lqr_design(lin, hand_max, angle_max, f_max, int_hand_max, n, hand_n):
    """LQR on (x, theta, x', theta', int x), muscles quasi-static; mapped onto the PIDs.

    Only one integral can be removed by one input, and a steady hand force leans the pole by
    (almost) nothing (the transfer f -> theta has a zero near s = 0): the integral goes on the
    hand position, the pole PID's ki stays 0. The cascade gives f = kp (theta_sp - theta) +
    kd (theta_sp' - theta'), theta_sp = hkp x + hki int x + hkd x', so its x, x', int x
    coefficients are kp hkp + kd hki, kp hkd + kd hkp, kp hki (and kd hkd on x'', left out).
    """
    b_f = 0.5 * (lin["Bp"] + lin["Bn"])
    Ar, (br, _) = reduce_quasi_static(lin["A"], [b_f, lin["Bd"]])
    As = np.zeros((5, 5))
    As[:4, :4] = Ar
    As[4, 0] = 1
    Bs = np.zeros((5, 1))
    Bs[:4, 0] = br
    Q = np.diag([1 / hand_max ** 2, 1 / angle_max ** 2, 0, 0, 1 / int_hand_max ** 2])
    R = np.array([[1 / f_max ** 2]])
    S = sla.solve_continuous_are(As, Bs, Q, R)
    K = (np.linalg.solve(R, Bs.T @ S)).ravel()  # f = -K s
    kp, kd = K[1], K[3]
    hki = -K[4] / kp
    hkp = (-K[0] - kd * hki) / kp
    hkd = (-K[2] - kd * hkp) / kp
    return dict(K=K, Ar=Ar, br=br, closed=np.linalg.eigvals(As - Bs @ K[None, :]),
                gains=[kp, 0.0, kd, n, hkp, hki, hkd, hand_n])


# Where the hand PID's output goes: "setpoint" (the pole angle setpoint, rad/m: the demo's
# cascade) or "force" (added to the hand force command, N/m: a parallel loop).
# "derivative": the pole PID's derivative acts on its error ("error", the PID block) or on the
# measured angle only ("measurement": a PD-free PI on the error plus a D block on the angle).
STRUCTURE = {"hand": "setpoint", "derivative": "error"}


def closed_loop(lin, g, branch):
    """Closed-loop matrices of the diagram (both PIDs with their filters) for one column."""
    kp, ki, kd, n, hkp, hki, hkd, hn = g
    A = lin["A"]
    b = {"push": lin["Bp"], "pull": lin["Bn"], "mean": 0.5 * (lin["Bp"] + lin["Bn"])}[branch]
    nz = A.shape[0]
    N = nz + 4  # + hand integral, hand filter, pole integral, pole filter
    ih, sh, ip, sp = nz, nz + 1, nz + 2, nz + 3
    # theta_sp = c_sp . X ; e = c_e . X ; f = c_f . X
    c_sp = np.zeros(N)
    c_sp[0] = hkp + hkd * hn
    c_sp[ih] = hki
    c_sp[sh] = -hkd * hn
    parallel = STRUCTURE["hand"] == "force"
    c_e = np.zeros(N) if parallel else c_sp.copy()
    c_e[1] -= 1
    c_d = c_e.copy()  # what the derivative filter sees
    if STRUCTURE["derivative"] == "measurement":
        c_d = np.zeros(N)
        c_d[1] = -1
    c_f = kp * c_e + kd * n * c_d
    c_f[ip] += ki
    c_f[sp] -= kd * n
    if parallel:
        c_f += c_sp
    Acl = np.zeros((N, N))
    Acl[:nz, :nz] = A
    Acl[:nz, :] += np.outer(b, c_f)
    Acl[ih, 0] = 1
    Acl[sh, 0] = hn
    Acl[sh, sh] -= hn
    Acl[ip, :] = c_e
    Acl[sp, :] = n * c_d
    Acl[sp, sp] -= n
    Bd = np.zeros(N)
    Bd[:nz] = lin["Bd"]
    return Acl, Bd, c_f


BRANCHES = [(r, c) for r in ("mean", "rise", "fall") for c in ("push", "pull")]


def h2(lins, g, regime="mean", column="push"):
    """Steady-state std of hand, angle and command under white-noise pushes; max Re(eig)."""
    Acl, Bd, c_f = closed_loop(lins[regime], g, column)
    ev = np.linalg.eigvals(Acl)
    if ev.real.max() >= 0:
        return None, ev.real.max()
    S = sla.solve_continuous_lyapunov(Acl, -PUSH_PSD * np.outer(Bd, Bd))
    std = [math.sqrt(max(0.0, v)) for v in (S[0, 0], S[1, 1], c_f @ S @ c_f)]
    return tuple(std), ev.real.max()


def report(lins, g, label):
    print("%s: gains %s" % (label, ",".join("%.4g" % x for x in g)))
    for regime, column in BRANCHES:
        s, ev = h2(lins, g, regime, column)
        if s is None:
            print("   %-4s activation, %-4s column: UNSTABLE (max Re eig %.3g)" %
                  (regime, column, ev))
        else:
            print("   %-4s activation, %-4s column: hand std %.4f m, angle std %.3f deg, "
                  "command std %.1f N, slowest mode %.3g 1/s" %
                  (regime, column, s[0], math.degrees(s[1]), s[2], ev))


def refine(lins, g0, hand_std, angle_std, effort, margins):
    """Nelder-Mead over the log of the eight gains (signs fixed), minimising the H2 cost of the
    push and pull columns (mean activation), both stable. Run once per margin in turn, each from
    the last result: the slowest mode must be faster than -margin (the cost is computed on the
    shifted matrix A + margin I, so a feasible start stays feasible)."""
    idx = [0, 1, 2, 4, 5, 6]  # the filters N stay as given
    g0 = list(g0)
    if g0[1] == 0:
        g0[1] = 1.0  # the pole integral: a tiny start the search may grow
    if g0[5] == 0:
        g0[5] = 1e-3
    sign = np.sign([g0[i] if g0[i] != 0 else 1 for i in idx])

    def gains(p):
        g = list(g0)
        for k, i in enumerate(idx):
            g[i] = sign[k] * math.exp(p[k])
        return g

    def cost(p, margin):
        g = gains(p)
        total = 0
        for column in ("push", "pull"):
            Acl, Bd, c_f = closed_loop(lins["mean"], g, column)
            ev = np.linalg.eigvals(Acl).real.max()
            if ev > -margin:
                return 1e6 * (1 + ev + margin)
            Sh = sla.solve_continuous_lyapunov(Acl + margin * np.eye(len(Bd)),
                                               -PUSH_PSD * np.outer(Bd, Bd))
            total += Sh[0, 0] / hand_std ** 2 + Sh[1, 1] / angle_std ** 2 + (
                c_f @ Sh @ c_f) / effort ** 2
        return total

    p = np.array([math.log(abs(g0[i])) for i in idx])
    c = None
    for margin in margins:
        r = so.minimize(cost, p, args=(margin,), method="Nelder-Mead",
                        options=dict(maxiter=8000, maxfev=16000, xatol=1e-5, fatol=1e-8,
                                     adaptive=True))
        p, c = r.x, r.fun
        print("  margin %.2f: cost %.5g, gains %s" %
              (margin, c, ",".join("%.4g" % x for x in gains(p))))
    return gains(p), c


M64 = (1 << 64) - 1


def pushes(seed, n, amplitude=30.0):
    """The stub host's random block (hosts/stub/src/blocks.cpp): splitmix64 of (seed,
    interval), uniform in [-amplitude, amplitude], one value per interval."""
    out = np.zeros(n)
    for k in range(n):
        z = (seed + 0x9E3779B97F4A7C15 * (k * 1024 + 1)) & M64
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
        z ^= z >> 31
        out[k] = -amplitude + 2 * amplitude * ((z >> 11) * (1.0 / 9007199254740992.0))
    return out


def seed_pushes(seeds, duration, period=0.01):
    """The pushes of every seed over duration s: (seeds, intervals + 1)."""
    return np.array([pushes(sd, int(round(duration / period)) + 1) for sd in seeds])


FORWARD_WEIGHT = [1.0]


class LinearSim:
    """The linearised closed loop under the seeded pushes, 1 ms steps (exact for each step's
    column: push when the command is positive at the step's start, pull otherwise)."""

    def __init__(self, lins, g, dt=1e-3, regime="mean"):
        self.dt = dt
        self.steps = {}
        for column in ("push", "pull"):
            Acl, Bd, c_f = closed_loop(lins[regime], g, column)
            n = len(Bd)
            M = np.zeros((n + 1, n + 1))
            M[:n, :n] = Acl * dt
            M[:n, n] = Bd * dt
            E = sla.expm(M)
            self.steps[column] = (E[:n, :n], E[:n, n])
        self.c_f = c_f

    def run(self, seed, duration, period=0.01):
        d = pushes(seed, int(round(duration / period)) + 1)
        per = int(round(period / self.dt))
        X = np.zeros(len(self.c_f))
        worst_angle = forward = back = 0.0
        for k in range(int(round(duration / self.dt))):
            Ad, bd = self.steps["push" if self.c_f @ X > 0 else "pull"]
            X = Ad @ X + bd * d[k // per]
            worst_angle = max(worst_angle, abs(X[1]))
            forward, back = max(forward, X[0]), max(back, -X[0])
        # The hand's reach ends about 0.20 m forward (the elbow straightens): a forward
        # excursion counts FORWARD_WEIGHT times.
        return math.degrees(worst_angle), max(forward * FORWARD_WEIGHT[0], back)


def pareto(lins, samples, seed, margin, effort_max):
    """Seeded random sampling of the eight gains (log-uniform), each scored on the linearised
    loop: both columns stable by the margin, command std at most effort_max; returns the
    candidates on the front of (hand std, angle std), worst column of each."""
    rng = np.random.default_rng(seed)
    keep = []
    parallel = STRUCTURE["hand"] == "force"
    hand = (0, 2.5, 0.5, 2.5, 0, 2) if parallel else (-1, 0.2, -2, 0, -1.5, -0.2)
    pole_i = (-1, 3) if parallel else (2.5, 3.7)
    for _ in range(samples):
        kp = 10 ** rng.uniform(2.3, 3.2)
        g = [kp, 10 ** rng.uniform(*pole_i), kp * 10 ** rng.uniform(-1.1, -0.4), 261.8,
             10 ** rng.uniform(hand[0], hand[1]), 10 ** rng.uniform(hand[2], hand[3]),
             10 ** rng.uniform(hand[4], hand[5]), 10 ** rng.uniform(0, 1.3)]
        worst = None
        for column in ("push", "pull"):
            st, ev = h2(lins, g, "mean", column)
            if st is None or ev > -margin or st[2] > effort_max:
                worst = None
                break
            worst = st if worst is None else tuple(max(a, b) for a, b in zip(worst, st))
        if worst is not None:
            keep.append((worst, g))
    # The fixed 1 s run (seed 1) in the linear loop: its largest angle replaces the angle std.
    scored = []
    for (hand, angle, f), g in keep:
        one_s, _ = LinearSim(lins, g).run(1, 1.0)
        scored.append(((hand, one_s, f, angle), g))
    front = [k for k in scored
             if not any(o[0][0] <= k[0][0] and o[0][1] <= k[0][1] and o is not k for o in scored)]
    return sorted(front, key=lambda k: k[0][1]), len(keep)


def seeds_objective(lins, g, seeds, one_s_max, margin):
    """Largest hand excursion over 5 s runs of the seeds in the linear loop (plus a third of
    their mean), penalised when the fixed 1 s run (seed 1) exceeds one_s_max deg or a column
    is not stable by the margin. Returns (objective, 1 s angle, [(angle, hand) per seed])."""
    for column in ("push", "pull"):
        Acl, _, _ = closed_loop(lins["mean"], g, column)
        ev = np.linalg.eigvals(Acl).real.max()
        if ev > -margin:
            return 100 + ev, None, []
    sim = LinearSim(lins, g)
    one_s = sim.run(1, 1.0)[0]
    runs = [sim.run(sd, 5.0) for sd in seeds]
    hands = [h for _, h in runs]
    obj = max(hands) + np.mean(hands) / 3 + 10 * max(0.0, one_s - one_s_max)
    return obj, one_s, runs


def optimise(lins, starts, seeds, one_s_max, margin):
    """Nelder-Mead over the log of all eight gains from each start; the best result."""
    best = None
    for g0 in starts:
        def cost(p):
            return seeds_objective(lins, [math.exp(v) for v in p], seeds, one_s_max, margin)[0]

        r = so.minimize(cost, [math.log(v) for v in g0], method="Nelder-Mead",
                        options=dict(maxfev=600, xatol=1e-3, fatol=1e-5, adaptive=True))
        g = [math.exp(v) for v in r.x]
        print("  from %s: objective %.4f, gains %s" %
              (",".join("%.4g" % x for x in g0), r.fun, ",".join("%.4g" % x for x in g)))
        if best is None or r.fun < best[0]:
            best = (r.fun, g)
    return best[1]


class ReachSim:
    """The linearised loop with the demo's reach PD (docs/closed_loop.md): on the hand offset
    beyond the dead zone, dz = x - clamp(x, -d, d), r = kp2 dz + kd2 N2 (dz - s) with
    s' = N2 (dz - s), added to the pole-angle setpoint. The loop is piecewise affine: one exact
    1 ms step per (column, region of x: below -d, inside, above d), chosen from the state at the
    step's start, as LinearSim does for the column. All seeds are run at once."""

    def __init__(self, lins, g, reach, dt=1e-3, regime="mean"):
        lin = lins[regime]
        d, kp2, kd2, n2 = reach
        kp, ki, kd, n = g[:4]
        nz = lin["A"].shape[0]
        ip, sp = nz + 2, nz + 3  # the pole PID's integral and filter (closed_loop's order)
        self.dt, self.d = dt, d
        Ads, bds, cds, cfs, cf0s, self.A = [], [], [], [], [], []
        for column in ("push", "pull"):
            Acl, Bd, c_f = closed_loop(lin, g, column)
            b = lin["Bp"] if column == "push" else lin["Bn"]
            n0 = len(Bd)
            N, s2 = n0 + 1, n0
            for region in (-1, 0, 1):
                on = 0.0 if region == 0 else 1.0
                # r = rc . X + r0 (X with the reach filter state s2 appended)
                rc = np.zeros(N)
                rc[0] = (kp2 + kd2 * n2) * on
                rc[s2] = -kd2 * n2
                r0 = (kp2 + kd2 * n2) * (-region * d)
                A = np.zeros((N, N))
                A[:n0, :n0] = Acl
                c = np.zeros(N)
                # r adds to the pole PID's error: through kp + kd N to the command, and into
                # the PID's integral and derivative filter.
                A[:nz, :] += np.outer(b, (kp + kd * n) * rc)
                c[:nz] += b * (kp + kd * n) * r0
                A[ip, :] += rc
                c[ip] += r0
                A[sp, :] += n * rc
                c[sp] += n * r0
                A[s2, 0] += n2 * on
                A[s2, s2] -= n2
                c[s2] += n2 * (-region * d)
                cf = np.zeros(N)
                cf[:n0] = c_f
                cf += (kp + kd * n) * rc
                bd = np.zeros(N)
                bd[:n0] = Bd
                M = np.zeros((N + 2, N + 2))
                M[:N, :N] = A * dt
                M[:N, N] = bd * dt
                M[:N, N + 1] = c * dt
                E = sla.expm(M)
                Ads.append(E[:N, :N])
                bds.append(E[:N, N])
                cds.append(E[:N, N + 1])
                cfs.append(cf)
                cf0s.append((kp + kd * n) * r0)
                self.A.append(A)
        self.Ads, self.bds, self.cds = np.array(Ads), np.array(bds), np.array(cds)
        self.cfs, self.cf0s = np.array(cfs), np.array(cf0s)

    def slowest_mode(self):
        """Largest real part of the eigenvalues over the six affine pieces."""
        return max(np.linalg.eigvals(A).real.max() for A in self.A)

    def run(self, seeds, duration, period=0.01):
        """Per seed: largest |angle| (deg), largest forward and backward hand excursion (m),
        largest push (+) and pull (-) command (N)."""
        P = np.array([pushes(sd, int(round(duration / period)) + 1) for sd in seeds])
        S, N = len(seeds), self.Ads.shape[1]
        X = np.zeros((N, S))
        angle, fwd, back, fp, fn = (np.zeros(S) for _ in range(5))
        per = int(round(period / self.dt))
        for k in range(int(round(duration / self.dt))):
            region = np.where(X[0] > self.d, 2, np.where(X[0] < -self.d, 0, 1))
            f = np.einsum("ij,ji->i", self.cfs[region], X) + self.cf0s[region]
            m = np.where(f > 0, region, region + 3)  # push pieces first, then pull
            X = np.einsum("sij,js->is", self.Ads[m], X) + (
                self.bds[m] * P[:, k // per][:, None] + self.cds[m]).T
            angle = np.maximum(angle, np.abs(X[1]))
            fwd, back = np.maximum(fwd, X[0]), np.maximum(back, -X[0])
            fp, fn = np.maximum(fp, f), np.maximum(fn, -f)
        return np.degrees(angle), fwd, back, fp, fn


def reach_objective(lins, x, seeds, limits):
    """x: the eight PID gains then the reach term (d, kp, kd, N). The largest hand excursion
    over 5 s linear runs of the seeds (a forward one counted FORWARD_WEIGHT times) plus a third
    of their mean, penalised when the fixed 1 s run (seed 1) passes limits["one_s"] deg, the
    largest 5 s angle limits["angle"] deg, the largest push command limits["push"] N (the
    pushing muscles saturate near 78 N), or a piece of the loop is not stable by
    limits["margin"]. Returns (objective, figures or None)."""
    g, reach = list(x[:8]), list(x[8:])
    if reach[0] < limits["d_min"]:
        return 10 + 100 * (limits["d_min"] - reach[0]), None
    sim = ReachSim(lins, g, reach)
    ev = sim.slowest_mode()
    if ev > -limits["margin"]:
        return 100 + ev, None
    one_s = sim.run([1], 1.0)[0][0]
    angle, fwd, back, fp, fn = sim.run(seeds, 5.0)
    hand = np.maximum(fwd * FORWARD_WEIGHT[0], back)
    obj = (hand.max() + hand.mean() / 3 + 10 * max(0.0, one_s - limits["one_s"]) +
           0.05 * max(0.0, angle.max() - limits["angle"]) +
           0.002 * max(0.0, fp.max() - limits["push"]))
    return obj, dict(one_s=one_s, angle=angle, hand=np.maximum(fwd, back), fwd=fwd, back=back,
                     push=fp.max(), pull=fn.max(), slowest=ev)


def reach_optimise(lins, x0, free, seeds, limits, maxfev):
    """Nelder-Mead over the log of the free entries of x (the eight gains, then d, kp, kd, N of
    the reach term) on reach_objective."""
    idx = {"all": list(range(12)), "hand": list(range(4, 12)), "reach": list(range(8, 12))}[free]
    best = [math.inf, list(x0)]

    def cost(p):
        x = list(x0)
        for k, i in enumerate(idx):
            x[i] = math.exp(p[k])
        obj = reach_objective(lins, x, seeds, limits)[0]
        if obj < best[0]:
            best[0], best[1] = obj, x
        return obj

    if maxfev > 0:
        so.minimize(cost, [math.log(x0[i]) for i in idx], method="Nelder-Mead",
                    options=dict(maxfev=maxfev, xatol=1e-3, fatol=1e-5, adaptive=True))
    return best[1]


def reach_report(lins, x, seeds, check_seeds, limits):
    obj, r = reach_objective(lins, x, seeds, limits)
    print("gains %s, reach %s: objective %.4f" % (",".join("%.6g" % v for v in x[:8]),
                                                 ",".join("%.6g" % v for v in x[8:]), obj))
    if r is None:
        print("  infeasible (unstable or dead zone below --reach-d-min)")
        return
    print("  linear: 1 s seed 1 %.3f deg; slowest mode %.3f 1/s; largest command +%.0f / -%.0f N"
          % (r["one_s"], r["slowest"], r["push"], r["pull"]))
    for label, sds in (("optimised", seeds), ("check", check_seeds)):
        _, rr = reach_objective(lins, x, sds, limits)
        print("  %s seeds %d-%d (linear, 5 s): largest angle %.2f deg, hand %.4f m "
              "(forward %.4f, back %.4f); per seed angle/hand %s" %
              (label, sds[0], sds[-1], rr["angle"].max(), rr["hand"].max(), rr["fwd"].max(),
               rr["back"].max(), " ".join("%d:%.1f/%.3f" % (sd, a, h) for sd, a, h in
                                          zip(sds, rr["angle"], rr["hand"]))))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--sinew", default=os.path.join(ROOT, "build", "sinew"))
    p.add_argument("--lib", default=os.path.join(ROOT, "build", "libsinew.so"))
    p.add_argument("--floor", type=float, default=0.024, help="baseline co-contraction floor")
    p.add_argument("--hand-max", type=float, default=0.03, help="LQR: hand weight 1/max^2 (m)")
    p.add_argument("--angle-max", type=float, default=0.05, help="LQR: angle weight (rad)")
    p.add_argument("--force-max", type=float, default=30.0, help="LQR: command weight (N)")
    p.add_argument("--int-hand-max", type=float, default=0.03, help="LQR: int hand (m s)")
    p.add_argument("--n", type=float, default=250.0, help="pole PID derivative filter (1/s)")
    p.add_argument("--hand-n", type=float, default=100.0, help="hand PID filter (1/s)")
    p.add_argument("--hand-std", type=float, default=0.02, help="H2 refinement scale (m)")
    p.add_argument("--angle-std", type=float, default=0.02, help="H2 refinement scale (rad)")
    p.add_argument("--effort", type=float, default=30.0, help="H2 refinement scale (N)")
    p.add_argument("--margins", default="0,0.5,1", help="refinement stages: slowest mode limits")
    p.add_argument("--start", default="", help="8 gains: evaluate/refine these instead of LQR")
    p.add_argument("--no-refine", action="store_true")
    p.add_argument("--pareto", type=int, default=0, help="N: seeded random sampling, print the "
                   "front of hand std against angle std")
    p.add_argument("--pareto-margin", type=float, default=0.3)
    p.add_argument("--pareto-effort", type=float, default=15.0, help="command std limit (N)")
    p.add_argument("--optimise", type=int, default=0, help="K: Nelder-Mead on the seeds' linear "
                   "hand excursion from the K front points with the lowest std meeting --one-s")
    p.add_argument("--one-s", type=float, default=1.05, help="linear 1 s seed 1 limit (deg)")
    p.add_argument("--seeds", default="1-10", help="push seeds of the 5 s runs (a-b)")
    p.add_argument("--check-seeds", default="11-30", help="reported, not optimised (a-b)")
    p.add_argument("--structure", choices=["setpoint", "force"], default="setpoint",
                   help="the hand PID feeds the pole setpoint (cascade) or the force command")
    p.add_argument("--derivative", choices=["error", "measurement"], default="error",
                   help="the pole PID's derivative on its error or on the angle alone")
    p.add_argument("--forward-weight", type=float, default=1.0,
                   help="linear runs: weight of a forward hand excursion against a backward one")
    p.add_argument("--reach-optimise", type=int, default=-1, metavar="MAXFEV",
                   help="Nelder-Mead (MAXFEV evaluations; 0: only report) of the cascade with "
                   "the reach PD from --start and --reach-start, on the linear runs")
    p.add_argument("--reach-start", default="0.04,0.3,0.1,10", help="d,kp,kd,N of the reach PD")
    p.add_argument("--free", choices=["all", "hand", "reach"], default="all",
                   help="--reach-optimise: all 12 gains, the hand PID and reach PD, or the reach")
    p.add_argument("--reach-angle-max", type=float, default=8.5,
                   help="--reach-optimise: largest linear 5 s angle (deg)")
    p.add_argument("--reach-push-max", type=float, default=78.0,
                   help="--reach-optimise: largest linear push command (N)")
    p.add_argument("--reach-d-min", type=float, default=0.025,
                   help="--reach-optimise: smallest dead zone (m)")
    p.add_argument("--reach-margin", type=float, default=0.02,
                   help="--reach-optimise: slowest mode faster than -margin (1/s)")
    a = p.parse_args()
    STRUCTURE["hand"] = a.structure
    STRUCTURE["derivative"] = a.derivative
    FORWARD_WEIGHT[0] = a.forward_weight
    lins = linearise(a.lib, a.floor, a.sinew)
    lin = lins["mean"]
    np.set_printoptions(precision=4, suppress=False, linewidth=150)
    print("floor %.3f; residual z' at x0: %s" % (a.floor, np.abs(lin["xd0"]).max()))
    print("hand drive per unit activation (N):", lin["drive"])
    for regime in ("mean", "rise", "fall"):
        print("open-loop eigenvalues (%s activation):" % regime,
              np.sort_complex(np.linalg.eigvals(lins[regime]["A"])))
    print("push at pole COM b (mech rows):", lin["Bd"][:4])
    seed_range = lambda txt: list(range(int(txt.split("-")[0]), int(txt.split("-")[1]) + 1))
    if a.reach_optimise >= 0:
        start = [float(v) for v in a.start.split(",")] if a.start else [
            355.7, 1032, 200.2, 1090, 0.244, 0.04821, 0.3213, 3.713]
        x0 = start + [float(v) for v in a.reach_start.split(",")]
        limits = dict(one_s=a.one_s, angle=a.reach_angle_max, push=a.reach_push_max, d_min=a.reach_d_min,
                      margin=a.reach_margin)
        seeds, check = seed_range(a.seeds), seed_range(a.check_seeds)
        reach_report(lins, x0, seeds, check, limits)
        x = reach_optimise(lins, x0, a.free, seeds, limits, a.reach_optimise)
        reach_report(lins, x, seeds, check, limits)
        report(lins, x[:8], "cascade alone (inside the dead zone)")
        print("GAINS " + ",".join("%.6g" % v for v in x[:8]))
        print("REACH " + ",".join("%.6g" % v for v in x[8:]))
        return
    if a.pareto:
        front, n = pareto(lins, a.pareto, 2012, a.pareto_margin, a.pareto_effort)
        print("%d of %d samples stable (margin %g) with command std <= %g N; front:" %
              (n, a.pareto, a.pareto_margin, a.pareto_effort))
        for (hand, one_s, f, angle), g in front:
            print("  hand std %.4f m  1 s seed 1 %.3f deg  angle std %.3f deg  command std "
                  "%.1f N  gains %s" % (hand, one_s, math.degrees(angle), f,
                                       ",".join("%.4g" % x for x in g)))
        if not a.optimise:
            return
        ok = [k for k in front if k[0][1] <= a.one_s]
        starts = [g for _, g in sorted(ok, key=lambda k: k[0][0])[:a.optimise]]
        if a.start:
            starts = [[float(v) for v in a.start.split(",")]]
        g = optimise(lins, starts, seed_range(a.seeds), a.one_s, a.pareto_margin)
        for label, seeds in (("optimised", seed_range(a.seeds)),
                             ("check", seed_range(a.check_seeds))):
            obj, one_s, runs = seeds_objective(lins, g, seeds, a.one_s, a.pareto_margin)
            print("%s seeds %d-%d (linear): 1 s %.3f deg; 5 s angle/hand %s" %
                  (label, seeds[0], seeds[-1], one_s,
                   " ".join("%d:%.1f/%.3f" % (sd, an, h) for sd, (an, h) in zip(seeds, runs))))
        report(lins, g, "optimised")
        print("GAINS " + ",".join("%.6g" % x for x in g))
        return
    if a.start:
        g = [float(v) for v in a.start.split(",")]
    else:
        d = lqr_design(lin, a.hand_max, a.angle_max, a.force_max, a.int_hand_max, a.n,
                       a.hand_n)
        print("reduced (quasi-static muscles) A:\n", d["Ar"], "\n b:", d["br"])
        print("LQR K (x, theta, x', theta', int x):", d["K"])
        print("LQR closed-loop eigenvalues (reduced):", np.sort_complex(d["closed"]))
        g = d["gains"]
    report(lins, g, "start")
    print("   linear, 1 s seed 1: largest angle %.3f deg, hand %.4f m" %
          LinearSim(lins, g).run(1, 1.0))
    if not a.no_refine:
        g, c = refine(lins, g, a.hand_std, a.angle_std, a.effort,
                      [float(m) for m in a.margins.split(",")])
        report(lins, g, "refined (cost %.4g)" % c)
    print("GAINS " + ",".join("%.6g" % x for x in g))


if __name__ == "__main__":
    main()
