"""Controls files: an OpenSim ControlSet XML (a Forward tool's controls file) or a storage
table (.sto/.mot, one column per control), read with the standard library.

Evaluated as the C++ reader (src/io/control_set.h) and OpenSim's ControlLinear do: linear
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
import xml.etree.ElementTree as ET

import numpy as np

_SUFFIX = ".excitation"


def _bool(text):
    return text.strip().lower() in ("true", "1", "yes")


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
    """A ControlSet from a controls file: ControlSet XML, or a .sto/.mot table by its name."""
    if os.fspath(path).lower().endswith((".sto", ".mot")):
        return read_control_table(path)
    return read_control_set(path)


def read_control_table(path):
    """Each non-time column of a storage table as a control (linear, end values held)."""
    from .storage import read_sto
    table = read_sto(path)
    t = table["time"]
    if len(t) == 0:
        raise ValueError("%s: the table has no rows" % path)
    if np.any(np.diff(t) < 0):
        k = int(np.argmax(np.diff(t) < 0)) + 1
        raise ValueError("%s: row %d: time %g is before the previous row's %g" % (
            path, k + 1, t[k], t[k - 1]))
    curves = [ControlCurve(label, t, v, extrapolate=False) for label, v in table.items()
              if label != "time"]
    if not curves:
        raise ValueError("%s: the table has no control columns" % path)
    return ControlSet(curves, os.fspath(path))


def _number(element, tag, path, where):
    """The float in element's child <tag>, or a ValueError naming the file, element and text."""
    child = element.find(tag) if element is not None else None
    if child is None or child.text is None:
        raise ValueError("%s: %s has no <%s>" % (path, where, tag))
    try:
        value = float(child.text)
    except ValueError:
        value = float("nan")
    if not np.isfinite(value):
        raise ValueError("%s: <%s> of %s must be a finite number, got '%s'" % (
            path, tag, where, child.text.strip()))
    return value


def read_control_set(path):
    """A ControlSet from an OpenSim ControlSet XML (ControlLinear, ControlConstant)."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise ValueError("%s: XML error: %s" % (path, e)) from None
    cs = root if root.tag == "ControlSet" else root.find("ControlSet")
    if cs is None:
        raise ValueError("%s: no <ControlSet> element (expected a ControlSet XML or a .sto "
                         "table)" % path)
    defaults = {"extrapolate": True, "use_steps": False}
    d = cs.find("defaults/ControlLinear")
    if d is not None:
        for key in defaults:
            if d.find(key) is not None:
                defaults[key] = _bool(d.find(key).text or "")
    curves = []
    objects = cs.find("objects")
    for e in (objects if objects is not None else []):
        name = e.get("name", "")
        props = dict(defaults)
        for key in props:
            if e.find(key) is not None:
                props[key] = _bool(e.find(key).text or "")
        if e.tag == "ControlLinear":
            nodes = e.find("x_nodes")
            if nodes is None:
                nodes = e.find("nodes")
            times, values = [], []
            for k, n in enumerate(nodes if nodes is not None else [], start=1):
                where = "ControlLinearNode %d of ControlLinear '%s'" % (k, name)
                times.append(_number(n, "t", path, where))
                values.append(_number(n, "value" if n.find("value") is not None else "x", path,
                                      where))
            if not times:
                raise ValueError("%s: ControlLinear '%s' has no x_nodes" % (path, name))
            if any(b < a for a, b in zip(times, times[1:])):
                raise ValueError("%s: ControlLinear '%s': nodes are not in time order" % (
                    path, name))
            curves.append(ControlCurve(name, times, values, **props))
        elif e.tag == "ControlConstant":
            value = _number(e, "value", path, "ControlConstant '%s'" % name)
            curves.append(ControlCurve(name, [0.0], [value], **props))
        else:
            raise ValueError("%s: unsupported control type <%s> ('%s'); only ControlLinear and "
                             "ControlConstant are read" % (path, e.tag, name))
    if not curves:
        raise ValueError("%s: the ControlSet has no ControlLinear or ControlConstant" % path)
    return ControlSet(curves, os.fspath(path))
