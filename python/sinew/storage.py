"""OpenSim storage files (.sto, .mot) as a dict of numpy columns, or a pandas DataFrame.

The layout is OpenSim 4's, as src/io/storage.h reads and writes it: a header of `key=value`
lines (name, version, nRows, nColumns, inDegrees) and free text up to `endheader`, a label
line starting with `time`, then one row of numbers per time, separated by tabs (or spaces).
Files are read by the library's reader (sinew_storage_load, the one every host uses), so
version-0 files and SIMM headers read as in OpenSim. Values are written in the shortest form
that reads back to the same double.
"""

import os

import numpy as np

from . import _abi

_TIME = "time"


class StoTable(dict):
    """Columns of a storage file by label (`time` first), numpy float64 arrays of one length.

    header: the header's `key=value` entries as text (e.g. {"version": "1", "inDegrees":
    "no"}); comments: its other lines, verbatim; name: the file's first line.
    """

    def __init__(self, columns=(), name="", header=None, comments=()):
        super().__init__(columns)
        self.name = name
        self.header = dict(header or {})
        self.comments = list(comments)

    @property
    def in_degrees(self):
        return self.header.get("inDegrees", "no").strip().lower() == "yes"

    @property
    def labels(self):
        return list(self.keys())


def read_sto(path, as_frame=False):
    """Reads a .sto/.mot file: a StoTable (dict of numpy arrays), or with as_frame=True a
    pandas DataFrame (needs pandas) whose .attrs hold name, header and comments. The header
    holds version (when the file has one), nRows (when declared), nColumns and inDegrees; the
    header's other lines are the comments. A file the reader refuses raises ValueError naming
    the file, line and value."""
    lib, handle = _abi.load_file("storage", path)
    try:
        table = _table(lib, handle)
    finally:
        lib.sinew_storage_free(handle)
    return _to_frame(table) if as_frame else table


def _table(lib, handle):
    rows, cols = lib.sinew_storage_num_rows(handle), lib.sinew_storage_num_columns(handle)
    labels = [lib.sinew_storage_column_name(handle, j).decode(errors="replace") for j in range(cols)]
    data = np.zeros((rows, cols))
    row = _abi.doubles(cols)
    for r in range(rows):
        lib.sinew_storage_row(handle, r, row)
        data[r, :] = row[:cols]
    header = {}
    if lib.sinew_storage_version(handle) >= 1:
        header["version"] = str(lib.sinew_storage_version(handle))
    if lib.sinew_storage_declared_rows(handle) >= 0:
        header["nRows"] = str(lib.sinew_storage_declared_rows(handle))
    header["nColumns"] = str(cols)
    header["inDegrees"] = "yes" if lib.sinew_storage_in_degrees(handle) == 1 else "no"
    comments = [lib.sinew_storage_comment(handle, i).decode(errors="replace")
                for i in range(lib.sinew_storage_num_comments(handle))]
    return StoTable(((lab, data[:, j].copy()) for j, lab in enumerate(labels)),
                    lib.sinew_storage_name(handle).decode(errors="replace"), header, comments)


def _to_frame(table):
    try:
        import pandas as pd
    except ImportError:
        raise ImportError("read_sto(..., as_frame=True) needs pandas (Debian: python3-pandas); "
                          "without it, read_sto returns a dict of numpy arrays") from None
    frame = pd.DataFrame({k: v for k, v in table.items()})
    frame.attrs.update(name=table.name, header=dict(table.header), comments=list(table.comments))
    return frame


def _columns_of(data):
    """[(label, 1-d float array)] of a StoTable, dict or pandas DataFrame, time first."""
    if hasattr(data, "columns") and hasattr(data, "to_numpy"):  # a DataFrame
        items = [(str(c), data[c].to_numpy(dtype=float)) for c in data.columns]
    else:
        items = [(str(k), np.asarray(v, dtype=float)) for k, v in data.items()]
    if not items or items[0][0] != _TIME:
        raise ValueError("the first column must be 'time', got %s" % (
            repr(items[0][0]) if items else "no columns"))
    n = items[0][1].shape
    for label, values in items:
        if values.ndim != 1 or values.shape != n:
            raise ValueError("column '%s' has shape %s; every column needs %s" % (
                label, values.shape, n))
    return items


def write_sto(path, data, name=None, in_degrees=None, comments=None):
    """Writes columns (a StoTable, a dict of sequences with 'time' first, or a pandas DataFrame)
    as an OpenSim 4 storage file (version=1). name, in_degrees and comments default to the
    table's own (a StoTable's attributes, a DataFrame's attrs), else the file's stem, "no" and
    none. Returns the path."""
    path = os.fspath(path)
    attrs = getattr(data, "attrs", None) or {}
    header = dict(getattr(data, "header", None) or attrs.get("header") or {})
    if name is None:
        name = getattr(data, "name", None) or attrs.get("name") or \
            os.path.splitext(os.path.basename(path))[0]
    if in_degrees is None:
        in_degrees = header.get("inDegrees", "no").strip().lower() == "yes"
    if comments is None:
        comments = getattr(data, "comments", None) or attrs.get("comments") or []
    items = _columns_of(data)
    rows = np.column_stack([v for _, v in items]) if items[0][1].size else \
        np.zeros((0, len(items)))
    lines = [name, "version=1", "nRows=%d" % rows.shape[0], "nColumns=%d" % len(items),
             "inDegrees=%s" % ("yes" if in_degrees else "no")]
    lines += list(comments)
    lines += ["endheader", "\t".join(label for label, _ in items)]
    lines += ["\t".join(repr(float(v)) for v in row) for row in rows]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path
