"""Tables of `sinew sweep` (docs/sweeps.md): one CSV row per run.

    import sinew
    table = sinew.read_sweep("pole_seeds.csv")          # numpy structured array
    table["max_pole_angle"][table["status"] == "ok"]
    sinew.plot_sweep("pole_seeds.csv", "max_pole_angle", png="angles.png")
    sinew.plot_sweep("gains.csv", "max_pole_angle", against="kp", png="kp.png")

Columns: `run`, the varied parameters, the metrics, `status` (ok, stopped, failed) and
`message`. A column whose every cell is a number (or empty, for a failed run) reads as float64
(empty cells as NaN), `run` as int64, any other as text.
"""

import csv

import numpy as np

__all__ = ["read_sweep", "plot_sweep"]

_TEXT = ("status", "message")


def _column(name, cells):
    if name == "run":
        return np.array([int(c) for c in cells], dtype=np.int64)
    if name not in _TEXT:
        try:
            return np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
        except ValueError:
            pass
    width = max([len(c) for c in cells] + [1])
    return np.array(cells, dtype="U%d" % width)


def read_sweep(path, as_frame=False):
    """The table at `path` as a numpy structured array (one record per run, in the file's
    order); as_frame=True gives a pandas DataFrame instead (pandas must be installed), as
    read_sto does."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError("%s: empty, not a sweep table" % path)
    header, body = rows[0], rows[1:]
    if not header or header[0] != "run" or header[-2:] != ["status", "message"]:
        raise ValueError("%s: not a sweep table (columns %s)" % (path, ", ".join(header)))
    for number, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise ValueError("%s:%d: %d cells, the header has %d" % (
                path, number, len(row), len(header)))
    columns = [_column(name, [row[k] for row in body]) for k, name in enumerate(header)]
    if as_frame:
        import pandas as pd
        return pd.DataFrame({name: col for name, col in zip(header, columns)})
    table = np.empty(len(body), dtype=[(name, col.dtype) for name, col in zip(header, columns)])
    for name, col in zip(header, columns):
        table[name] = col
    return table


def plot_sweep(table, metric, against=None, png="sweep.png", title=None, only_ok=True):
    """A PNG of `metric`: its distribution (a histogram) or, with `against` a varied
    parameter, the metric against it (one point per run). `table` is a path or read_sweep's
    array. Runs whose status is not ok are left out (only_ok). Needs matplotlib. Returns png."""
    if isinstance(table, str):
        table = read_sweep(table)
    names = table.dtype.names
    for name in (metric, against):
        if name is not None and name not in names:
            raise KeyError("no column '%s' (columns: %s)" % (name, ", ".join(names)))
    rows = table[table["status"] == "ok"] if only_ok else table
    if len(rows) == 0:
        raise ValueError("no runs to plot (no status ok)")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    if against is None:
        ax.hist(rows[metric], bins=min(30, max(5, len(rows) // 4)), color="#3a6ea5")
        ax.set_xlabel(metric)
        ax.set_ylabel("runs")
    else:
        ax.plot(rows[against], rows[metric], "o", ms=4, color="#3a6ea5")
        ax.set_xlabel(against)
        ax.set_ylabel(metric)
    ax.set_title(title or "%s over %d runs" % (metric, len(rows)))
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    return png
