#!/usr/bin/python3
"""Random search over the pole controller's gains (repeatable: fixed sampling seed).

Each candidate runs `sinew demo pole` for --duration seconds under pushes of seeds 1..3 and is
scored by how long the pole stays within 30 deg (then by the largest pole angle). Prints the
best candidates; docs/closed_loop.md records the runs that chose the demo's defaults.

--space cascade (the second design, docs/closed_loop.md): samples around --around (the
linearised design of bench/linearize_pole.py) with the hand loop's derivative filter N free;
a candidate must first keep the fixed 1 s run (seed 1) below 1.19 deg, then it is scored by how
many of --seeds balance 5 s with the hand within --hand-limit, then by the worst hand excursion.

--space reach (the third design, the demo's defaults): the cascade with the reach PD
(`sinew demo pole --reach d,kp,kd,n`); samples around --around (the 8 gains, the reach term's
d, kp, kd, N, then the co-contraction floor: the design of `bench/linearize_pole.py
--reach-optimise`) with all 12 free by a log spread --spread. A candidate must keep the fixed 1 s
run below --one-s deg, then it is scored by how many of --seeds balance 5 s with the hand within
--hand-limit and the pole within --angle-limit, then by the worst hand excursion plus a third of
the mean and 0.02 m per deg of the worst angle above --angle-soft. --samples 0 runs the centre
alone and prints every run: the nonlinear check of a design.

Every run passes --gains, so the demo's default reach term stays on unless --reach is given;
--reach 0,0,0,10 runs the cascade alone, as the wide and cascade searches did.

usage: bench/tune_pole_search.py [--samples N] [--duration S] [--jobs J] [--sinew build/sinew]
       [--space wide|cascade|reach] [--seeds 1-5] [--hand-limit 0.15] [--around G,...,FLOOR]
       [--reach d,kp,kd,n] [--spread 0.03] [--one-s 1.19] [--angle-limit 10] [--angle-soft 8.5]
"""
import argparse
import concurrent.futures as cf
import random
import re
import subprocess
import tempfile



def best_ten(jobs, cands, scorer):
    """Scores the candidates in parallel; the ten best (score, candidate, runs), best first."""
    best = []
    with cf.ThreadPoolExecutor(jobs) as ex:
        futures = {ex.submit(scorer, c): c for c in cands}
        for f in cf.as_completed(futures):
            s, res = f.result()
            best.append((s, futures[f], res))
            best.sort(key=lambda b: b[0], reverse=True)
            best = best[:10]
    return best

REACH = []  # d, kp, kd, n of the reach PD for every run (--reach); empty: the demo's default


def run(sinew, gains, seed, duration, cocontraction, reach=None):
    # Each run its own results folder: the demo writes its initial states there and the
    # S-function reads them back, so parallel runs must not share it.
    reach = REACH if reach is None else reach
    with tempfile.TemporaryDirectory(prefix="tune_pole") as out_dir:
        cmd = [sinew, "demo", "pole", "--duration", str(duration), "--seed", str(seed),
               "--no-plots", "--stop-angle", "30", "--gains",
               ",".join("%.6g" % g for g in gains), "--cocontraction", str(cocontraction),
               "--out", out_dir]
        if reach:
            cmd += ["--reach", ",".join("%.6g" % g for g in reach)]
        out = subprocess.run(cmd, capture_output=True, text=True).stdout
    stopped = re.search(r"stopped at t = ([0-9.eE+-]+)", out)
    largest = re.search(r"largest \|pole angle from vertical\|\s+([0-9.]+)", out)
    hand = re.search(r"largest hand excursion from start\s+([0-9.]+)", out)
    t = float(stopped.group(1)) if stopped else duration
    if hand and float(hand.group(1)) > 0.15:
        t = min(t, duration - 1e-3)  # left the allowed reach: not a success
    if not stopped and not largest:
        t = 0.0  # the run failed
    fell = 1.0 if stopped or not largest else 0.0
    return (t, float(largest.group(1)) if largest else 90.0,
            float(hand.group(1)) if hand else 1.0, fell)


def score_cascade(sinew, cand, duration, seeds, hand_limit):
    """(1 s below 1.19 deg, seeds balanced with the hand inside the limit, -worst hand,
    -1 s angle); the 5 s runs are skipped when the 1 s run misses."""
    gains, cocontraction = cand
    fixed = run(sinew, gains, 1, 1.0, cocontraction)
    if fixed[1] >= 1.19 or fixed[0] < 1.0:
        return (0, 0, -1.0, -fixed[1]), [fixed]
    results = [run(sinew, gains, s, duration, cocontraction) for s in seeds]
    passed = sum(1 for r in results if r[0] >= duration and r[2] < hand_limit)
    worst = max(1.0 if r[3] else r[2] for r in results)  # a fall counts as 1 m
    return (1, passed, -worst, -fixed[1]), [fixed] + results


def score_reach(sinew, cand, duration, seeds, a):
    """(1 s below --one-s, seeds balanced with hand and angle inside the limits, -(worst hand
    + mean hand / 3 + 0.02 per deg of worst angle above --angle-soft), -1 s angle); the 5 s
    runs are skipped when the 1 s run misses."""
    gains, reach, cocontraction = cand
    fixed = run(sinew, gains, 1, 1.0, cocontraction, reach)
    if fixed[1] >= a.one_s or fixed[0] < 1.0:
        return (0, 0, -1.0, -fixed[1]), [fixed]
    results = [run(sinew, gains, s, duration, cocontraction, reach) for s in seeds]
    passed = sum(1 for r in results
                 if r[0] >= duration and r[2] < a.hand_limit and r[1] < a.angle_limit)
    hands = [1.0 if r[3] else r[2] for r in results]  # a fall counts as 1 m
    worst_angle = max(r[1] for r in results)
    cost = max(hands) + sum(hands) / len(hands) / 3 + 0.02 * max(0.0, worst_angle - a.angle_soft)
    return (1, passed, -cost, -fixed[1]), [fixed] + results


def score(sinew, cand, duration):
    """(5 s survival of seeds 1-3, -excess of the fixed 1 s run over 1.19 deg, -worst angle)."""
    gains, cocontraction = cand
    fixed = run(sinew, gains, 1, 1.0, cocontraction)
    results = [run(sinew, gains, s, duration, cocontraction) for s in (1, 2, 3)]
    survive = min(r[0] for r in results)
    worst = max(r[1] for r in results)
    return (survive, -max(fixed[1] - 1.19, 0.0), -worst), [fixed] + results


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--samples", type=int, default=200)
    p.add_argument("--duration", type=float, default=5.0)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--sinew", default="build/sinew")
    p.add_argument("--around", default="", help="gains,...,cocontraction: search near these")
    p.add_argument("--spread", type=float, default=0.5, help="log10 spread of --around")
    p.add_argument("--space", choices=["wide", "cascade", "reach"], default="wide")
    p.add_argument("--seeds", default="1-5", help="cascade: push seeds of the 5 s runs (a-b)")
    p.add_argument("--hand-limit", type=float, default=0.15, help="cascade: m from the start")
    p.add_argument("--reach", default="", help="d,kp,kd,n: the reach PD for every run")
    p.add_argument("--one-s", type=float, default=1.19, help="reach: 1 s seed 1 limit (deg)")
    p.add_argument("--angle-limit", type=float, default=10.0, help="reach: 5 s angle (deg)")
    p.add_argument("--angle-soft", type=float, default=8.5,
                   help="reach: worst 5 s angle above this costs 0.02 m per deg")
    a = p.parse_args()
    if a.reach:
        REACH[:] = [float(v) for v in a.reach.split(",")]
    rng = random.Random(2012)
    cands = []
    if a.space == "cascade":
        return cascade(a, rng)
    if a.space == "reach":
        return reach_search(a, rng)
    if a.around:
        center = [float(v) for v in a.around.split(",")]
        for _ in range(a.samples):
            g = [c * 10 ** rng.uniform(-a.spread, a.spread) for c in center[:8]]
            g[7] = 100.0
            cc = min(0.3, max(0.01, center[8] * 10 ** rng.uniform(-a.spread, a.spread)))
            cands.append((g, cc))
    for _ in range(a.samples if not a.around else 0):
        kp = 10 ** rng.uniform(2.0, 3.5)          # N/rad
        kd = kp * 10 ** rng.uniform(-2.3, -0.7)   # N/(rad/s)
        ki = kp * rng.choice([0, 0, 10 ** rng.uniform(-1, 1)])
        n = 10 ** rng.uniform(1.5, 2.5)
        hkp = rng.choice([-1, 1]) * 10 ** rng.uniform(-2, 0.5)   # rad/m
        hkd = hkp * 10 ** rng.uniform(-1.5, 0)
        hki = rng.choice([0, hkp * 10 ** rng.uniform(-1, 0.5)])
        cocontraction = rng.choice([0.01, 0.03, 0.05, 0.1])
        cands.append(([kp, ki, kd, n, hkp, hki, hkd, 100.0], cocontraction))
    best = best_ten(a.jobs, cands, lambda c: score(a.sinew, c, a.duration))
    for s, (g, cc), res in best:
        print("survive %.2f s  1s-excess %.2f  worst %.2f deg  cocontraction %.3f  gains %s  "
              "1 s then 5 s per seed %s" %
              (s[0], -s[1], -s[2], cc, ",".join("%.4g" % x for x in g),
               " ".join("%.2fs/%.1fdeg" % r[:2] for r in res)))


def cascade(a, rng):
    lo, hi = (int(v) for v in a.seeds.split("-"))
    seeds = list(range(lo, hi + 1))
    center = [float(v) for v in a.around.split(",")]
    cands = [(center[:8], center[8])]  # the centre itself first
    for _ in range(a.samples):
        g = [c * 10 ** rng.uniform(-a.spread, a.spread) for c in center[:8]]
        g[3] = center[3]  # the pole PID's derivative filter stays
        cands.append((g, center[8]))
    best = best_ten(a.jobs, cands,
                    lambda c: score_cascade(a.sinew, c, a.duration, seeds, a.hand_limit))
    for s, (g, cc), res in best:
        print("1s-ok %d  passed %d/%d  worst hand %.3f m  1 s %.3f deg  cocontraction %.3f  "
              "gains %s  per run (s/deg/m) %s" %
              (s[0], s[1], len(seeds), -s[2], -s[3], cc, ",".join("%.4g" % x for x in g),
               " ".join("%.2f/%.1f/%.3f" % r[:3] for r in res)))


def reach_search(a, rng):
    lo, hi = (int(v) for v in a.seeds.split("-"))
    seeds = list(range(lo, hi + 1))
    center = [float(v) for v in a.around.split(",")]
    if len(center) != 13:
        raise SystemExit("--space reach: --around needs 8 gains, d,kp,kd,n and the floor")
    cands = [(center[:8], center[8:12], center[12])]  # the centre itself first
    for _ in range(a.samples):
        x = [c * 10 ** rng.uniform(-a.spread, a.spread) for c in center[:12]]
        cands.append((x[:8], x[8:12], center[12]))
    best = best_ten(a.jobs, cands, lambda c: score_reach(a.sinew, c, a.duration, seeds, a))
    for s, (g, reach, cc), res in best:
        print("1s-ok %d  passed %d/%d  cost %.4f  1 s %.3f deg  worst hand %.4f m  worst angle "
              "%.2f deg\n  --gains %s --reach %s --cocontraction %g\n  per run (s/deg/m) %s" %
              (s[0], s[1], len(seeds), -s[2], -s[3], max([r[2] for r in res[1:]] or [0]),
               max([r[1] for r in res[1:]] or [0]), ",".join("%.6g" % x for x in g),
               ",".join("%.6g" % x for x in reach), cc,
               " ".join("%.2f/%.2f/%.4f" % r[:3] for r in res)), flush=True)


if __name__ == "__main__":
    main()
