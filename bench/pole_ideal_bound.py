#!/usr/bin/python3
"""The pole demo's targets on an ideal hand: what controllers reach without the arm's limits.

The demo's pole (10 kg uniform cylinder, 0.30 m, centre of mass 0.15 m above the pin, inertia
0.0765625 kg m^2 about it; models/arm26_pole.osim) stands on a pin that moves along a horizontal
line. Given the pin's trajectory and the pushes, the pole's motion is fixed, so every hand
trajectory the arm's muscles produce, a pin whose acceleration is set directly can produce
too. This script replaces the arm by such an ideal hand (its acceleration is the control,
unlimited, without lag, the whole state known) and samples controllers of two families:

  lqr     a = -K (p, pd, theta, theta_dot, int p) + K_theta theta_ref: K the LQR gain for
          Q = diag(q_p, q_v, q_theta, q_omega, q_int), R = 1 (weights log-uniform), and on half
          of the samples a dead-zone wall theta_ref = -(kw dz + kwd dz_dot), dz = p - clamp(p, -d,
          d), the structure of the demo's LQR;
  outer   a fast angle loop (an LQR on theta, theta_dot alone; its error in 1 s is about 0.3 deg)
          tracking theta_ref = -clamp(clamp(kp p + kd pd, -c, c) + kout (s - clamp(s, -d, d)),
          -cmax, cmax), s = p + pd |pd| / (2 ab): a lean of at most c near the start, and a wall
          on the hand's stopping point (a braking lean once the hand could not stop within d);
          kout = 0 on a third of the samples (a saturated lean alone).

Linear pole dynamics, 1 ms steps exact for the pushes (the stub host's: +-30 N at the centre of
mass, a new value every 10 ms, hosts/stub/src/blocks.cpp's splitmix64 as ported in
bench/linearize_pole.py); the setpoint is held over each step. For every sample, over the
tuning seeds (--tuning-seeds, default 1-50): the median and 95th percentile of the largest
|angle| in 1 s and the largest |p| in 10 s. Printed per family: the samples within --hand-limit
(0.15 m) on the tuning seeds with the lowest median and the lowest 95th percentile, each with
its figures on the validation seeds (--validation-seeds, default 51-250).

usage: bench/pole_ideal_bound.py [--samples 600] [--sampling-seed 2012] [--tuning-seeds 1-50]
       [--validation-seeds 51-250] [--hand-limit 0.15] [--family lqr,outer]
"""
import argparse
import math
import os
import sys

import numpy as np
import scipy.linalg as sla

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import linearize_pole as lp  # noqa: E402  (the stub host's pushes)

MASS, COM, INERTIA_COM, GRAVITY = 10.0, 0.15, 0.0765625, 9.80665
J_PIN = INERTIA_COM + MASS * COM * COM
DT, PERIOD = 1e-3, 0.01


def plant():
    """x = (p, pd, theta, theta_dot, int p); input a (pin acceleration); disturbance F (push).
    theta > 0: the centre of mass ahead (+x) of the pin."""
    A = np.zeros((5, 5))
    A[0, 1] = 1.0
    A[2, 3] = 1.0
    A[3, 2] = MASS * GRAVITY * COM / J_PIN
    A[4, 0] = 1.0
    B = np.zeros(5)
    B[1] = 1.0
    B[3] = -MASS * COM / J_PIN
    D = np.zeros(5)
    D[3] = COM / J_PIN
    return A, B, D


def lqr_gain(weights):
    A, B, _ = plant()
    P = sla.solve_continuous_are(A, B[:, None], np.diag(weights), np.eye(1))
    return (B[None, :] @ P)[0]


def angle_loop_gain():
    """The outer family's inner loop: an LQR of theta and theta_dot alone (p, pd, int p free)."""
    K = lqr_gain(np.array([1e-3, 1e-3, 1e5, 1e1, 1e-6]))
    K[[0, 1, 4]] = 0.0
    return K


def step_matrices(K):
    """Exact 1 ms step of the loop a = -K x + K_theta theta_ref: (Ad, push column, setpoint
    column)."""
    A, B, D = plant()
    M = np.zeros((7, 7))
    M[:5, :5] = (A - np.outer(B, K)) * DT
    M[:5, 5] = D * DT
    M[:5, 6] = B * K[2] * DT
    E = sla.expm(M)
    return E[:5, :5], E[:5, 5], E[:5, 6]


def lqr_wall_setpoint(p, v, q):
    d, kw, kwd = q[:, 0:1], q[:, 1:2], q[:, 2:3]
    dz = p - np.clip(p, -d, d)
    return -(kw * dz + kwd * np.where(np.abs(p) > d, v, 0.0))


def outer_setpoint(p, v, q):
    c, kp, kd, d, ab, kout, cmax = (q[:, j:j + 1] for j in range(7))
    s = p + v * np.abs(v) / (2.0 * ab)
    lean = np.clip(kp * p + kd * v, -c, c) + kout * (s - np.clip(s, -d, d))
    return -np.clip(lean, -cmax, cmax)


class Runs:
    """All seeds and a batch of samples at once."""

    def __init__(self, seeds, duration=10.0):
        self.P = lp.seed_pushes(seeds, duration, PERIOD)
        self.steps = int(round(duration / DT))
        self.one_second = int(round(1.0 / DT))

    def run(self, gains, setpoint, params):
        """gains (n, 5), params (n, m) for setpoint(p, v, params) -> theta_ref. Returns the
        (n, seeds) largest |angle| in 1 s (deg) and |p| over the run (m), NaN where diverged."""
        mats = [step_matrices(K) for K in gains]
        AdT = np.array([np.transpose(m[0]) for m in mats])
        push = np.array([m[1] for m in mats])[:, None, :]
        ref_col = np.array([m[2] for m in mats])[:, None, :]
        n, S = len(gains), self.P.shape[0]
        X = np.zeros((n, S, 5))
        angle, hand = np.zeros((n, S)), np.zeros((n, S))
        per = int(round(PERIOD / DT))
        with np.errstate(all="ignore"):
            for k in range(self.steps):
                ref = setpoint(X[:, :, 0], X[:, :, 1], params)
                X = (np.matmul(X, AdT) + self.P[:, k // per][None, :, None] * push +
                     ref[:, :, None] * ref_col)
                if k < self.one_second:
                    angle = np.maximum(angle, np.abs(X[:, :, 2]))
                hand = np.maximum(hand, np.abs(X[:, :, 0]))
        bad = ~np.isfinite(hand) | (hand > 10.0)
        angle = np.degrees(angle)
        angle[bad] = np.nan
        hand[bad] = np.nan
        return angle, hand


def figures(angle, hand):
    """(median, 95th percentile, worst largest angle in deg, worst hand in m), None if a run
    diverged."""
    if np.isnan(angle).any() or np.isnan(hand).any():
        return None
    return (float(np.median(angle)), float(np.percentile(angle, 95)), float(angle.max()),
            float(hand.max()))


def sample_lqr(rng, count):
    gains, params = [], []
    while len(gains) < count:
        # hand 1e-1..1e5 1/m^2, hand speed, angle, angle speed, hand integral
        w = 10.0 ** rng.uniform([-1, -3, -2, -4, -3], [5, 3, 4, 2, 4])
        wall = [math.inf, 0.0, 0.0]
        if rng.uniform() < 0.5:
            wall = [10 ** rng.uniform(-2, -0.8), 10 ** rng.uniform(-1.5, 1.5),
                    10 ** rng.uniform(-2.5, 0.5)]
        try:
            gains.append(lqr_gain(w))
        except (np.linalg.LinAlgError, ValueError):
            continue
        params.append(wall)
    return np.array(gains), lqr_wall_setpoint, np.array(params), ("d", "kw", "kwd")


def sample_outer(rng, count):
    params = []
    for i in range(count):
        q = [math.radians(rng.uniform(0.2, 2.0)), 10 ** rng.uniform(-1.5, 1.5),
             10 ** rng.uniform(-1.5, 1.5), rng.uniform(0.03, 0.14),
             GRAVITY * math.radians(rng.uniform(2, 20)), 10 ** rng.uniform(-0.5, 2),
             math.radians(rng.uniform(3, 25))]
        if i % 3 == 0:
            q[5] = 0.0  # the saturated lean alone
        params.append(q)
    gains = np.tile(angle_loop_gain(), (count, 1))
    return gains, outer_setpoint, np.array(params), ("c", "kp", "kd", "d", "ab", "kout", "cmax")


def evaluate(runs, gains, setpoint, params, batch=100):
    out = []
    for i in range(0, len(gains), batch):
        angle, hand = runs.run(gains[i:i + batch], setpoint, params[i:i + batch])
        out += [figures(angle[j], hand[j]) for j in range(len(angle))]
    return out


def seeds_of(text):
    a, b = (int(v) for v in text.split("-"))
    return list(range(a, b + 1))


def describe(f):
    return "diverged" if f is None else "%.3f / %.3f / %.3f deg, hand %.3f m" % f


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=600, help="per family")
    ap.add_argument("--sampling-seed", type=int, default=2012)
    ap.add_argument("--tuning-seeds", default="1-50")
    ap.add_argument("--validation-seeds", default="51-250")
    ap.add_argument("--hand-limit", type=float, default=0.15)
    ap.add_argument("--family", default="lqr,outer")
    args = ap.parse_args()

    tuning = Runs(seeds_of(args.tuning_seeds))
    validation = Runs(seeds_of(args.validation_seeds))
    print("ideal hand; median / 95th percentile / worst largest angle in 1 s, worst hand in 10 s; "
          "tuning seeds %s, validation seeds %s; targets: median < 1.19 deg, 95th percentile "
          "< 2 deg, hand within %.2f m" % (args.tuning_seeds, args.validation_seeds,
                                            args.hand_limit))
    print("the fast angle loop alone (outer family, no lean): tuning %s" %
          describe(evaluate(tuning, angle_loop_gain()[None, :], outer_setpoint,
                            np.array([[0, 0, 0, 1e3, 1, 0, 0]]))[0]))
    samplers = {"lqr": sample_lqr, "outer": sample_outer}
    for family in args.family.split(","):
        rng = np.random.default_rng(args.sampling_seed)
        gains, setpoint, params, names = samplers[family](rng, args.samples)
        tuned = evaluate(tuning, gains, setpoint, params)
        inside = [i for i, f in enumerate(tuned) if f is not None and f[3] <= args.hand_limit]
        print("%s: %d samples, %d balanced with the hand within %.2f m on the tuning seeds" %
              (family, len(gains), len(inside), args.hand_limit))
        for label, key in (("lowest median", 0), ("lowest 95th percentile", 1)):
            if not inside:
                break
            i = min(inside, key=lambda j: tuned[j][key])
            checked = evaluate(validation, gains[i:i + 1], setpoint, params[i:i + 1])[0]
            print("  %s: tuning %s | validation %s | %s" %
                  (label, describe(tuned[i]), describe(checked),
                   " ".join("%s %.4g" % nv for nv in zip(names, params[i]))))


if __name__ == "__main__":
    main()
