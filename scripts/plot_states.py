#!/usr/bin/python3
"""Plots columns of OpenSim storage files (.sto/.mot) to a PNG.

usage: plot_states.py OUT.png FILE.sto [FILE2.sto ...] --columns a,b [--degrees] [--title T]
       [--histogram [--bins N]]
Rotational columns in radians are shown in degrees with --degrees. --histogram draws each
column's values as a histogram (the rows' distribution) instead of against time, with the
median and the 95th percentile marked.
"""
import argparse
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_storage(path):
    with open(path) as f:
        lines = f.read().splitlines()
    in_degrees = False
    for i, line in enumerate(lines):
        if line.strip().lower().startswith("indegrees"):
            in_degrees = line.split("=")[1].strip().lower() == "yes"
        if line.strip() == "endheader":
            labels = lines[i + 1].split("\t")
            rows = [[float(v) for v in l.split()] for l in lines[i + 2:] if l.strip()]
            return labels, rows, in_degrees
    sys.exit(f"{path}: no endheader")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("files", nargs="+")
    p.add_argument("--columns", required=True)
    p.add_argument("--degrees", action="store_true")
    p.add_argument("--title", default="")
    p.add_argument("--ylabel", default="")
    p.add_argument("--histogram", action="store_true")
    p.add_argument("--bins", type=int, default=30)
    a = p.parse_args()
    cols = [c for c in a.columns.split(",") if c]
    if a.histogram:
        return histogram(a, cols)
    fig, axes = plt.subplots(len(cols), 1, figsize=(7, 2.4 * len(cols)), sharex=True, squeeze=False)
    for path in a.files:
        labels, rows, in_deg = read_storage(path)
        t = [r[0] for r in rows]
        for ax, c in zip(axes[:, 0], cols):
            if c not in labels:
                sys.exit(f"{path}: no column {c}")
            k = labels.index(c)
            scale = 180.0 / math.pi if (a.degrees and not in_deg) else 1.0
            ax.plot(t, [r[k] * scale for r in rows], label=path.split("/")[-1])
            ax.set_ylabel(c + (" (deg)" if a.degrees else ""), fontsize=8)
            ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


def histogram(a, cols):
    fig, axes = plt.subplots(len(cols), 1, figsize=(7, 2.6 * len(cols)), squeeze=False)
    for path in a.files:
        labels, rows, _ = read_storage(path)
        for ax, c in zip(axes[:, 0], cols):
            if c not in labels:
                sys.exit(f"{path}: no column {c}")
            values = sorted(r[labels.index(c)] for r in rows)
            if not values:
                sys.exit(f"{path}: no rows")
            ax.hist(values, bins=a.bins, alpha=0.7, label=path.split("/")[-1])
            for q, style in ((0.5, "-"), (0.95, "--")):
                pos = q * (len(values) - 1)
                lo = int(math.floor(pos))
                hi = min(lo + 1, len(values) - 1)
                v = values[lo] + (pos - lo) * (values[hi] - values[lo])
                ax.axvline(v, color="k", linestyle=style, linewidth=1,
                           label="%s %.3g" % ("median" if q == 0.5 else "95th percentile", v))
            ax.set_xlabel(c, fontsize=8)
            ax.set_ylabel("runs", fontsize=8)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
