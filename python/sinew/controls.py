"""Controls files: an OpenSim ControlSet XML (a Forward tool's controls file) or a storage
table (.sto/.mot, one column per control), read by the library's reader (sinew_controls_load,
the one every host uses), so files are accepted and refused with the same messages.

Evaluated as the library (src/io/control_set.h) and OpenSim's ControlLinear do: linear
interpolation between nodes (or steps with use_steps: node i+1's value on (t_i, t_i+1]);
outside the nodes the line through the two end nodes continued when extrapolate is on (and
use_steps off), else the end value held. ControlConstant is one value for all t. A table's
columns interpolate linearly and hold their end values, as the hosts' reader does.

Inputs without a control follow the policy of every host (docs/controls.md): 0, with one
warning naming them, or a KeyError with strict=True.
"""

import bisect
import difflib
import os
import warnings

import numpy as np

from . import _abi

_SUFFIX = ".excitation"


class ControlCurve:
    def __init__(self, name, times, values, extrapolate=True, use_steps=False):
        self.name = name
        self.actuator = target_name(name)
        self.times = np.asarray(times, dtype=float)
        self.values = np.asarray(values, dtype=float)
        self.extrapolate = extrapolate
        self.use_steps = use_steps
        self._t = list(self.times)

    @staticmethod
    def _line(t0, v0, t1, v1, t):
        return v0 if t1 == t0 else v0 + (v1 - v0) / (t1 - t0) * (t - t0)

    def __call__(self, t):
        ts, vs, n = self._t, self.values, len(self._t)
        if n == 0:
            return float("nan")
        after = bisect.bisect_right(ts, t)  # first node later than t
        outside_line = not self.use_steps and self.extrapolate and n >= 2
        if after == 0:
            return self._line(ts[0], vs[0], ts[1], vs[1], t) if outside_line else vs[0]
        if after == n:
            return (self._line(ts[-2], vs[-2], ts[-1], vs[-1], t) if outside_line
                    else vs[-1])
        lo, hi = after - 1, after
        if not self.use_steps:
            return self._line(ts[lo], vs[lo], ts[hi], vs[hi], t)
        return vs[lo] if t == ts[lo] else vs[hi]


def target_name(control_name):
    """The actuator a control drives: without a leading path and a trailing '.excitation'
    ('/forceset/BIClong.excitation' -> 'BIClong'), as the hosts' reader matches them."""
    base = control_name.rsplit("/", 1)[-1]
    return base[:-len(_SUFFIX)] if base.endswith(_SUFFIX) and len(base) > len(_SUFFIX) else base


class ControlSet:
    def __init__(self, curves, path=None):
        self.curves = list(curves)
        self.path = path

    @property
    def names(self):
        return [c.name for c in self.curves]

    def find(self, actuator):
        """The curve for an actuator: named exactly so, else the first whose target name
        (target_name) is the actuator's; None if there is none."""
        for c in self.curves:
            if c.name == actuator:
                return c
        for c in self.curves:
            if target_name(c.name) == actuator:
                return c
        return None

    def for_inputs(self, input_names, missing=0.0, strict=False):
        """A function t -> u (numpy array) in the order of input_names.

        Inputs without a curve get `missing` (None means 0), with one ControlsWarning naming
        them; strict=True raises KeyError naming them (and close control names) instead."""
        curves = [self.find(name) for name in input_names]
        absent = [name for name, c in zip(input_names, curves) if c is None]
        if absent:
            _report_missing(self, absent, strict)
        fill = 0.0 if missing is None else float(missing)
        values = np.zeros(len(curves))

        def u(t):
            for i, c in enumerate(curves):
                values[i] = c(t) if c is not None else fill
            return values.copy()
        return u

    def node_times(self):
        """Every node time of every curve, sorted (where the controls have kinks)."""
        return np.unique(np.concatenate([c.times for c in self.curves])) if self.curves else \
            np.zeros(0)


class ControlsWarning(UserWarning):
    """A controls file leaves inputs without a control (they get 0)."""


class MissingControls(KeyError):
    """Inputs without a control under strict=True (a KeyError, printed without quotes)."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


def _report_missing(control_set, absent, strict):
    where = control_set.path or "controls"
    targets = sorted({target_name(n) for n in control_set.names})
    hints = []
    for name in absent:
        close = difflib.get_close_matches(name, targets, n=3)
        if close:
            hints.append("%s (close: %s)" % (name, ", ".join(close)))
    text = "%s: no control for input%s %s" % (
        where, "s" if len(absent) > 1 else "", ", ".join(absent))
    if hints:
        text += "; " + "; ".join(hints)
    if strict:
        raise MissingControls(text)
    warnings.warn(text + " (they get 0; strict=True makes this an error)", ControlsWarning,
                  stacklevel=3)


def read_controls(path):
    """A ControlSet from a controls file: ControlSet XML, or a .sto/.mot table by its name.
    A file the reader refuses raises ValueError naming the file, line and value."""
    lib, handle = _abi.load_file("controls", path, None)
    try:
        curves = [_curve(lib, handle, i) for i in range(lib.sinew_controls_num(handle))]
    finally:
        lib.sinew_controls_free(handle)
    return ControlSet(curves, os.fspath(path))


def _curve(lib, handle, i):
    n = lib.sinew_controls_num_nodes(handle, i)
    t, v = _abi.doubles(n), _abi.doubles(n)
    lib.sinew_controls_nodes(handle, i, t, v)
    return ControlCurve(lib.sinew_controls_name(handle, i).decode(errors="replace"), t[:n], v[:n],
                        extrapolate=lib.sinew_controls_extrapolate(handle, i) == 1,
                        use_steps=lib.sinew_controls_use_steps(handle, i) == 1)


def read_control_table(path):
    """Each non-time column of a .sto/.mot table as a control (linear, end values held)."""
    return read_controls(path)


def read_control_set(path):
    """A ControlSet from an OpenSim ControlSet XML (ControlLinear, ControlConstant)."""
    return read_controls(path)
