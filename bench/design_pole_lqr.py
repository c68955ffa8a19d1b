#!/usr/bin/python3
"""LQR for the pole demo on the linearised loop with the muscle states (docs/closed_loop.md).

The plant is bench/linearize_pole.py's: z = (hand x along the line, pole angle from vertical,
their speeds, six activations, six fiber lengths), the hand force command f entering through the
demo's signed gain matrix (push column for f > 0, pull column for f < 0). The controller:

  f = -K [z; int x] + K_angle theta_wall,   theta_wall = PD (filtered) on dz = x - clamp(x, -d, d)

K is the LQR gain of (z, int x) for the mean of the two columns, weights
Q = diag(1/hand^2, 1/angle^2, 0, 1/speed^2 (angle speed), 0..., 1/int^2), R = 1/force^2.
The wall (a pole-angle setpoint, rad/m) pulls the hand back once it is farther than d from its
start.

Linear runs replay the stub host's pushes (1 ms exact steps, the column and the wall's region
chosen from the state at each step's start), all seeds at once.

--optimise MAXFEV: Nelder-Mead in the log of the four weights (hand, angle, angle speed, hand
integral; the force weight stays) and the wall's d, kp, kd, N, from --weights and --wall, on
the linear runs of --seeds: minimise the median plus half the 95th percentile of the largest
angle over 1 s, with 100 per m of the largest hand excursion over --duration s beyond
--hand-max, 0.02 per N of command beyond 100 N, and every piece of the loop stable by 0.01 1/s.

--pid-pareto N: the PID cascade's front instead (docs/closed_loop.md, "PID's front"): N seeded
samples (log10 spread --spread) of its 12 gains around the demo's defaults on the linear runs of
--seeds; prints the samples not dominated in (1 s median angle, largest hand over --duration).

--brake c,kp,kd,d,ab,kout,cmax: instead of the wall, a braking setpoint (the outer family of
bench/pole_ideal_bound.py on the arm): theta_ref = clamp(clamp(kp x + kd v, -c, c) + kout (s -
clamp(s, -d, d)), -cmax, cmax), s = x + v |v| / (2 ab), v the hand's speed; held over each 1 ms
step of the linear runs. With --optimise: Nelder-Mead in the log of the seven, the weights fixed.

usage: bench/design_pole_lqr.py --pid-pareto N [--spread 0.3] [--seeds 1-50]
       bench/design_pole_lqr.py --weights hand,angle,speed,int,force --wall d,kp,kd,n
       [--seeds 1-50] [--duration 10] [--optimise MAXFEV --hand-max 0.13]
prints the gains as `sinew demo pole --controller lqr` takes them (LQR and WALL lines).
"""
import argparse
import math
import os
import sys

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import linearize_pole as lp  # noqa: E402


def lqr(lin, w):
    hand, angle, speed, integ, force = w
    A, b = lin["A"], 0.5 * (lin["Bp"] + lin["Bn"])
    nz = A.shape[0]
    As = np.zeros((nz + 1, nz + 1))
    As[:nz, :nz] = A
    As[nz, 0] = 1
    Bs = np.zeros((nz + 1, 1))
    Bs[:nz, 0] = b
    Q = np.zeros((nz + 1, nz + 1))
    Q[0, 0], Q[1, 1], Q[3, 3], Q[nz, nz] = hand ** -2, angle ** -2, speed ** -2, integ ** -2
    R = np.array([[force ** -2]])
    S = sla.solve_continuous_are(As, Bs, Q, R)
    return (np.linalg.solve(R, Bs.T @ S)).ravel()  # f = -K [z; int x]


class Sim:
    """X = (z, int x, wall filter s); f = c . X + c0 per (column, region)."""

    def __init__(self, lin, K, wall, dt=1e-3):
        d, kw, kwd, nw = wall[:4]
        A = lin["A"]
        nz = A.shape[0]
        N = nz + 2
        self.d, self.dt = d, dt
        Ads, bds, cds, cfs, cf0s, self.As = [], [], [], [], [], []
        for b in (lin["Bp"], lin["Bn"]):
            for region in (-1, 0, 1):
                on = 0.0 if region == 0 else 1.0
                # dz = on * (x - region d); wall force = -(kw + kwd nw) dz + kwd nw s
                # the wall: a pole-angle setpoint kw dz + kwd D(dz), through K's angle gain
                kx, kv = -K[1] * kw, -K[1] * kwd
                cf = np.zeros(N)
                cf[:nz + 1] = -K
                cf[0] -= (kx + kv * nw) * on
                cf[nz + 1] += kv * nw
                cf0 = (kx + kv * nw) * on * region * d
                M = np.zeros((N, N))
                M[:nz, :nz] = A
                M[:nz, :] += np.outer(b, cf)
                c = np.zeros(N)
                c[:nz] = b * cf0
                M[nz, 0] = 1
                M[nz + 1, 0] = nw * on
                M[nz + 1, nz + 1] = -nw
                c[nz + 1] = -nw * on * region * d
                bd = np.zeros(N)
                bd[:nz] = lin["Bd"]
                E = np.zeros((N + 2, N + 2))
                E[:N, :N] = M * dt
                E[:N, N] = bd * dt
                E[:N, N + 1] = c * dt
                E = sla.expm(E)
                Ads.append(E[:N, :N])
                bds.append(E[:N, N])
                cds.append(E[:N, N + 1])
                cfs.append(cf)
                cf0s.append(cf0)
                self.As.append(M)
        self.Ads, self.bds, self.cds = np.array(Ads), np.array(bds), np.array(cds)
        self.cfs, self.cf0s = np.array(cfs), np.array(cf0s)

    def slowest(self):
        return max(np.linalg.eigvals(M).real.max() for M in self.As)

    def run(self, seeds, duration, period=0.01):
        P = lp.seed_pushes(seeds, duration, period)
        S, N = len(seeds), self.Ads.shape[1]
        X = np.zeros((N, S))
        angle, hand, fmax = np.zeros(S), np.zeros(S), np.zeros(S)
        one_s = None
        per = int(round(period / self.dt))
        for k in range(int(round(duration / self.dt))):
            region = np.where(X[0] > self.d, 2, np.where(X[0] < -self.d, 0, 1))
            f = np.einsum("ij,ji->i", self.cfs[region], X) + self.cf0s[region]
            m = np.where(f > 0, region, region + 3)
            X = np.einsum("sij,js->is", self.Ads[m], X) + (
                self.bds[m] * P[:, k // per][:, None] + self.cds[m]).T
            angle = np.maximum(angle, np.abs(X[1]))
            hand = np.maximum(hand, np.abs(X[0]))
            fmax = np.maximum(fmax, np.abs(f))
            if k + 1 == int(round(1.0 / self.dt)):
                one_s = np.degrees(angle.copy())
        return one_s, np.degrees(angle), hand, fmax


class BrakeSim:
    """X = (z, int x); f = -K X + K_angle theta_ref, theta_ref the braking setpoint (--brake)
    from the state at each step's start, held over the step; the column by the sign of f."""

    def __init__(self, lin, K, dt=1e-3):
        A = lin["A"]
        nz = A.shape[0]
        N = nz + 1
        self.K, self.dt = K, dt
        Ads, pushes, refs = [], [], []
        for b in (lin["Bp"], lin["Bn"]):
            E = np.zeros((N + 2, N + 2))
            E[:nz, :nz] = A * dt
            E[:nz, :N] -= np.outer(b, K) * dt
            E[nz, 0] = dt
            E[:nz, N] = lin["Bd"] * dt
            E[:nz, N + 1] = b * K[1] * dt
            E = sla.expm(E)
            Ads.append(E[:N, :N])
            pushes.append(E[:N, N])
            refs.append(E[:N, N + 1])
        self.Ads, self.pushes, self.refs = np.array(Ads), np.array(pushes), np.array(refs)

    def run(self, seeds, duration, brake, period=0.01):
        c, kp, kd, d, ab, kout, cmax = brake
        P = lp.seed_pushes(seeds, duration, period)
        S, N = len(seeds), self.Ads.shape[1]
        X = np.zeros((S, N))
        angle, hand, fmax = np.zeros(S), np.zeros(S), np.zeros(S)
        one_s = None
        per = int(round(period / self.dt))
        with np.errstate(all="ignore"):
            for k in range(int(round(duration / self.dt))):
                x, v = X[:, 0], X[:, 2]
                s = x + v * np.abs(v) / (2 * ab)
                ref = np.clip(np.clip(kp * x + kd * v, -c, c) + kout * (s - np.clip(s, -d, d)),
                              -cmax, cmax)
                f = -(X @ self.K) + self.K[1] * ref
                m = np.where(f > 0, 0, 1)
                X = (np.einsum("sij,sj->si", self.Ads[m], X) +
                     self.pushes[m] * P[:, k // per][:, None] + self.refs[m] * ref[:, None])
                angle = np.maximum(angle, np.abs(X[:, 1]))
                hand = np.maximum(hand, np.abs(X[:, 0]))
                fmax = np.maximum(fmax, np.abs(f))
                if k + 1 == int(round(1.0 / self.dt)):
                    one_s = np.degrees(angle.copy())
        return one_s, np.degrees(angle), hand, fmax


def brake_design(lin, w, brake, seeds, duration, hand_max, maxfev):
    """Evaluates (and with maxfev > 0 optimises) the braking setpoint for the weights w."""
    K = lqr(lin, w)
    sim = BrakeSim(lin, K)
    best = [math.inf, list(brake)]

    def cost(p):
        b = [math.exp(v) for v in p]
        one, ang, hand, fmax = sim.run(seeds, duration, b)
        if not np.all(np.isfinite(ang)) or ang.max() > 30:
            return 500.0
        c = np.median(one) + 0.5 * np.percentile(one, 95) + 100 * max(0, hand.max() - hand_max)
        if c < best[0]:
            best[:] = [c, b]
        return c

    if maxfev:
        so.minimize(cost, [math.log(v) for v in brake], method="Nelder-Mead",
                    options=dict(maxfev=maxfev, xatol=1e-3, fatol=1e-4, adaptive=True))
    one, ang, hand, fmax = sim.run(seeds, duration, best[1])
    nz = lin["A"].shape[0]
    closed = np.zeros((nz + 1, nz + 1))  # the loop inside the saturation, mean column
    closed[:nz, :nz] = lin["A"]
    closed[:nz, :] -= np.outer(0.5 * (lin["Bp"] + lin["Bn"]), K)
    closed[nz, 0] = 1
    summary("weights %s brake %s" % (",".join("%.6g" % v for v in w),
                                     ",".join("%.6g" % v for v in best[1])),
            one, ang, hand, fmax, np.linalg.eigvals(closed).real.max())


def full_gain(lin_info, K):
    """K over (z, int x) as a row over the model's full state (z = P (x - x0))."""
    nz = len(K) - 1
    return K[:nz] @ lin_info["P"], K[nz]


def evaluate(lin, w, wall, seeds, long_duration):
    K = lqr(lin, w)
    sim = Sim(lin, K, wall)
    ev = sim.slowest()
    one, ang, hand, fmax = sim.run(seeds, long_duration)
    return K, ev, one, ang, hand, fmax


def summary(label, one, ang, hand, fmax, ev):
    print("%s: 1 s median %.3f p95 %.3f worst %.3f deg | long: angle worst %.2f deg, hand "
          "worst %.4f m, |f| max %.0f N | slowest %.3f" %
          (label, np.median(one), np.percentile(one, 95), one.max(), ang.max(), hand.max(),
           fmax.max(), ev), flush=True)


def design_cost(lin, w, wall, seeds, duration, hand_max):
    try:
        K = lqr(lin, w)
    except (np.linalg.LinAlgError, ValueError):
        return 1e6, None
    sim = Sim(lin, K, wall)
    ev = sim.slowest()
    if ev > -0.01:
        return 1000 + ev, None
    one, ang, hand, fmax = sim.run(seeds, duration)
    if not np.all(np.isfinite(ang)) or ang.max() > 30:
        return 500, None
    med, p95 = np.median(one), np.percentile(one, 95)
    cost = med + 0.5 * p95 + 100 * max(0, hand.max() - hand_max) + 0.02 * max(0, fmax.max() - 100)
    return cost, (one, ang, hand, fmax, ev)


def optimise(lin, w0, wall0, seeds, duration, hand_max, maxfev):
    best = [math.inf, w0, wall0]

    def cost(p):
        e = [math.exp(v) for v in p]
        w, wall = e[:4] + [w0[4]], e[4:8]
        c, _ = design_cost(lin, w, wall, seeds, duration, hand_max)
        if c < best[0]:
            best[:] = [c, w, wall]
        return c

    so.minimize(cost, [math.log(v) for v in w0[:4] + wall0[:4]], method="Nelder-Mead",
                options=dict(maxfev=maxfev, xatol=1e-3, fatol=1e-4, adaptive=True))
    return best[1], best[2]


PID_DEFAULTS = [326.225, 865.152, 202.913, 996.96, 0.25041, 0.0696765, 0.328925, 3.76975,
                0.0365463, 0.270782, 0.0856564, 11.8986]


def pid_pareto(lins, samples, spread, seeds, duration):
    rng = np.random.default_rng(2012)
    scored = []
    for k in range(samples + 1):
        x = list(PID_DEFAULTS) if k == 0 else [
            v * 10 ** rng.uniform(-spread, spread) for v in PID_DEFAULTS]
        sim = lp.ReachSim(lins, x[:8], x[8:])
        if sim.slowest_mode() > -0.01:
            continue
        one = sim.run(seeds, 1.0)[0]
        angle, fwd, back, _, _ = sim.run(seeds, duration)
        if not np.all(np.isfinite(angle)) or angle.max() > 30:
            continue
        hand = np.maximum(fwd, back).max()
        scored.append((np.median(one), np.percentile(one, 95), hand, x))
    front = [c for c in scored if not any(
        o[0] <= c[0] and o[2] <= c[2] and o is not c for o in scored)]
    print("PID front (%d of %d samples stable and balanced), seeds %d-%d, linear:" %
          (len(scored), samples + 1, seeds[0], seeds[-1]))
    for med, p95, hand, x in sorted(front, key=lambda c: c[0]):
        print("  1 s median %.3f deg, 95th percentile %.3f deg; %g s hand %.4f m; --gains %s "
              "--reach %s" % (med, p95, duration, hand, ",".join("%.6g" % v for v in x[:8]),
                              ",".join("%.6g" % v for v in x[8:])))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--sinew", default=os.path.join(lp.ROOT, "build", "sinew"))
    p.add_argument("--lib", default=os.path.join(lp.ROOT, "build", "libsinew.so"))
    p.add_argument("--weights", default="0.59183,0.0078428,0.52793,0.079031,40")
    p.add_argument("--wall", default="0.043002,0.83212,0.013065,3.7932")
    p.add_argument("--seeds", default="1-50")
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--optimise", type=int, default=0, metavar="MAXFEV")
    p.add_argument("--hand-max", type=float, default=0.13)
    p.add_argument("--pid-pareto", type=int, default=0, metavar="N")
    p.add_argument("--spread", type=float, default=0.3)
    p.add_argument("--brake", default="", metavar="c,kp,kd,d,ab,kout,cmax")
    a = p.parse_args()
    lins = lp.linearise(a.lib, 0.024, a.sinew)
    lin = lins["mean"]
    lo, hi = (int(v) for v in a.seeds.split("-"))
    seeds = list(range(lo, hi + 1))
    if a.pid_pareto:
        return pid_pareto(lins, a.pid_pareto, a.spread, seeds, a.duration)
    w = [float(v) for v in a.weights.split(",")]
    if a.brake:
        return brake_design(lin, w, [float(v) for v in a.brake.split(",")], seeds, a.duration,
                            a.hand_max, a.optimise)
    wall = [float(v) for v in a.wall.split(",")]
    if a.optimise:
        w, wall = optimise(lin, w, wall, seeds, a.duration, a.hand_max, a.optimise)
    K, ev, one, ang, hand, fmax = evaluate(lin, w, wall, seeds, a.duration)
    summary("weights %s wall %s" % (",".join("%.6g" % v for v in w),
                                    ",".join("%.6g" % v for v in wall)), one, ang, hand, fmax, ev)
    print("LQR " + ",".join("%.6g" % v for v in K))
    print("WALL " + ",".join("%.6g" % v for v in wall[:4]))


if __name__ == "__main__":
    main()
