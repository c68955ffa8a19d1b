"""Sinew from Python: an OpenSim model as xdot = f(t, x, u), y = g(t, x, u).

A thin ctypes layer over the C ABI (include/sinew/sinew.h) in libsinew.so; numpy only.

    import sinew
    with sinew.Model("models/arm26.osim") as model, sinew.Instance(model) as inst:
        x0 = inst.initial_states(0.0)
        xdot = inst.derivatives(0.0, x0, [0.05] * model.num_inputs)

The library is found through $SINEW_LIBRARY, else beside this package, else build/libsinew.so
of the checkout the package sits in, else the dynamic loader's search path. Failed calls
raise SinewError carrying the ABI's message; SINEW_DISCARD raises SinewDiscard (a SinewError:
"retry with a smaller step"); SINEW_WARNING (e.g. excitations clamped to [0, 1]) issues one
SinewWarning per instance, naming the inputs, and returns the result. Unknown state, input
and output names raise KeyError listing the close matches.
"""

import ctypes
import difflib
import warnings
import weakref

import numpy as np

from . import _abi
from ._abi import DISCARD, ERROR, FATAL, OK, WARNING, find_library, library_path
from ._version import __version__
from .controls import (ControlSet, ControlsWarning, read_control_set, read_control_table,
                       read_controls)
from .storage import StoTable, read_sto, write_sto
from .sweep import plot_sweep, read_sweep

__all__ = ["Model", "Instance", "SinewError", "SinewDiscard", "SinewWarning", "ControlSet",
           "ControlsWarning", "read_control_set", "read_control_table", "read_controls",
           "StoTable", "read_sto", "write_sto", "read_sweep", "plot_sweep", "simulate", "Result",
           "UnknownName", "version",
           "find_library", "library_path", "__version__",
           "OK", "WARNING", "DISCARD", "ERROR", "FATAL"]

_ERR_SIZE = 4096
_c_double_p = ctypes.POINTER(ctypes.c_double)


class SinewError(RuntimeError):
    """A failed ABI call. `status` is the sinew_status value, the message the ABI's."""

    def __init__(self, message, status=ERROR):
        super().__init__(message)
        self.status = status
        self.message = message


class SinewDiscard(SinewError):
    """The state cannot be evaluated (SINEW_DISCARD): retry with a smaller step."""

    def __init__(self, message):
        super().__init__(message, DISCARD)


class SinewWarning(UserWarning):
    """A call succeeded but adjusted something (SINEW_WARNING)."""


def version():
    """Version of the loaded library, e.g. '0.1.0' (the package's __version__ matches it)."""
    return _abi.library().sinew_version().decode()


class UnknownName(KeyError):
    """A state, input or output name the model does not have (a KeyError)."""

    def __str__(self):
        return str(self.args[0]) if self.args else ""


def unknown_name(kind, name, known, where=""):
    """An UnknownName naming `name` and its close matches among `known`."""
    close = difflib.get_close_matches(str(name), list(known), n=3)
    text = "no %s '%s'%s" % (kind, name, where)
    text += "; close matches: " + ", ".join(close) if close else "; %d %ss exist" % (
        len(known), kind)
    return UnknownName(text)


def _text(b):
    return b.decode("utf-8", "replace") if b is not None else None


def _vector(values, n, what):
    """values as a contiguous float64 array of length n (no copy if it already is one)."""
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.ndim != 1 or a.shape[0] != n:
        raise ValueError("%s must have %d entries, got shape %s" % (what, n, a.shape))
    return a


def _ptr(a):
    return a.ctypes.data_as(_c_double_p)


class Model:
    """A loaded model (immutable; may be shared by several Instances and threads).

    options: the load-option string of sinew_model_load_ex, e.g. "thelen=deprecated;
    outputs=states,muscle_forces", or a dict {"thelen": "deprecated"}.
    """

    def __init__(self, path, options=None):
        self._lib = _abi.library()
        self._handle = None
        self._instances = weakref.WeakSet()
        if isinstance(options, dict):
            options = ";".join("%s=%s" % kv for kv in options.items())
        self.path = str(path)
        self.options = options
        err = ctypes.create_string_buffer(_ERR_SIZE)
        handle = ctypes.c_void_p()
        status = self._lib.sinew_model_load_ex(
            self.path.encode(), options.encode() if options is not None else None,
            ctypes.byref(handle), err, _ERR_SIZE)
        if status != OK or not handle.value:
            raise SinewError(_text(err.value) or "sinew_model_load failed", status)
        if err.value:  # what the load ignored or repaired, one "WARNING: " line each
            warnings.warn(_text(err.value), SinewWarning, stacklevel=2)
        self._handle = handle
        lib, h = self._lib, handle
        self.num_states = lib.sinew_num_states(h)
        self.num_inputs = lib.sinew_num_inputs(h)
        self.num_outputs = lib.sinew_num_outputs(h)
        self.num_constraints = lib.sinew_num_constraints(h)
        self.output_feedthrough = lib.sinew_output_feedthrough(h) == 1
        self.state_names = tuple(_text(lib.sinew_state_name(h, i)) for i in range(self.num_states))
        self.input_names = tuple(_text(lib.sinew_input_name(h, i)) for i in range(self.num_inputs))
        self.output_names = tuple(
            _text(lib.sinew_output_name(h, i)) for i in range(self.num_outputs))
        self.available_output_names = tuple(
            _text(lib.sinew_available_output_name(h, i))
            for i in range(lib.sinew_num_available_outputs(h)))
        # Muscles' excitations (clamped to [0, 1]); other actuators' controls are unbounded.
        available = set(self.available_output_names)
        self.excitation_names = tuple(n for n in self.input_names
                                      if n + ".excitation" in available)

    def state_index(self, name):
        """Index of a state (3.x names or 4.x paths); KeyError (with close matches) if absent."""
        return self._index(self._lib.sinew_state_index, "state", name, self.state_names)

    def input_index(self, name):
        """Index of an input; KeyError (with close matches) if absent."""
        return self._index(self._lib.sinew_input_index, "input", name, self.input_names)

    def output_index(self, name):
        """Index of a selected output; KeyError (with close matches) if absent."""
        return self._index(self._lib.sinew_output_index, "output", name, self.output_names)

    def _index(self, lookup, kind, name, known):
        index = lookup(self._checked(), str(name).encode())
        if index < 0:
            raise unknown_name(kind, name, known, " in " + self.path)
        return index

    def _checked(self):
        if self._handle is None:
            raise SinewError("model is closed")
        return self._handle

    def close(self):
        """Frees the model, closing its instances first."""
        for inst in list(self._instances):
            inst.close()
        if self._handle is not None:
            self._lib.sinew_model_free(self._handle)
            self._handle = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __repr__(self):
        return "sinew.Model(%r: %d states, %d inputs, %d outputs)" % (
            self.path, self.num_states, self.num_inputs, self.num_outputs)


class Instance:
    """One simulation of a Model: use it from one thread at a time.

    The evaluation methods take numpy arrays (or sequences) and return new arrays; pass
    `out=` (a float64 array of the right size) to write in place without allocating.
    """

    def __init__(self, model):
        self.model = model
        self._lib = model._lib
        self._handle = None
        handle = ctypes.c_void_p()
        status = self._lib.sinew_instance_new(model._checked(), ctypes.byref(handle))
        if status != OK or not handle.value:
            raise SinewError("sinew_instance_new failed (status %s)" % _abi.STATUS_NAMES.get(
                status, status), status)
        self._handle = handle
        self._u = np.zeros(1)  # never a null pointer, even for a model without inputs
        self._warned = False
        model._instances.add(self)

    # -- helpers --------------------------------------------------------------------------

    def _check(self, status, call, u=None):
        if status == OK:
            return
        message = _text(self._lib.sinew_last_error(self._handle)) or call + " failed"
        if status == WARNING:
            if not self._warned:  # once per instance, not at every solver stage
                self._warned = True
                warnings.warn(self._clamp_text(message, u) + " (reported once per instance)",
                              SinewWarning, stacklevel=3)
        elif status == DISCARD:
            raise SinewDiscard(message)
        else:
            raise SinewError(message, status)

    def _checked(self):
        if self._handle is None:
            raise SinewError("instance is closed")
        return self._handle

    def _clamp_text(self, message, u):
        """The library's warning with the names of the excitations outside [0, 1] in u."""
        if u is None or not self.model.num_inputs:
            return message
        names = [n for n, v in zip(self.model.input_names, u)
                 if n in self.model.excitation_names and not 0.0 <= v <= 1.0]
        return message + (": " + ", ".join(names) if names else "")

    def _inputs(self, u):
        m = self.model.num_inputs
        if u is None:
            if m:
                raise ValueError("u is required: the model has %d inputs" % m)
            return self._u
        return _vector(u, m, "u") if m else self._u

    def _out(self, out, n, what):
        if out is None:
            return np.zeros(n)
        if not (isinstance(out, np.ndarray) and out.dtype == np.float64 and out.shape == (n,)
                and out.flags.c_contiguous):
            raise ValueError("out must be a contiguous float64 array of %d entries (%s)" % (
                n, what))
        return out

    # -- the ABI --------------------------------------------------------------------------

    def initial_states(self, t0=0.0, out=None):
        """The model's default initial state at t0 (pose, speeds, muscle defaults)."""
        x0 = self._out(out, self.model.num_states, "x0")
        self._check(self._lib.sinew_initial_states(self._checked(), float(t0), _ptr(x0)),
                    "sinew_initial_states")
        return x0

    def equilibrate(self, t, x, u=None):
        """Fiber lengths solved for tendon equilibrium; returns the new state (x untouched).
        u None: excitations equal the activations in x."""
        xe = np.array(_vector(x, self.model.num_states, "x"), copy=True)
        uv = None if u is None else _vector(u, self.model.num_inputs, "u")
        up = None if uv is None else _ptr(uv)
        self._check(self._lib.sinew_equilibrate(self._checked(), float(t), _ptr(xe), up),
                    "sinew_equilibrate", uv)
        return xe

    def derivatives(self, t, x, u=None, out=None):
        """xdot = f(t, x, u)."""
        xv = _vector(x, self.model.num_states, "x")
        uv = self._inputs(u)
        xdot = self._out(out, self.model.num_states, "xdot")
        self._check(self._lib.sinew_derivatives(self._checked(), float(t), _ptr(xv), _ptr(uv),
                                                _ptr(xdot)), "sinew_derivatives", uv)
        return xdot

    def outputs(self, t, x, u=None, out=None):
        """y = g(t, x, u), the selected outputs (Model.output_names)."""
        xv = _vector(x, self.model.num_states, "x")
        uv = self._inputs(u)
        y = self._out(out, self.model.num_outputs, "y")
        self._check(self._lib.sinew_outputs(self._checked(), float(t), _ptr(xv), _ptr(uv),
                                            _ptr(y)), "sinew_outputs", uv)
        return y

    def project(self, t, x, tolerance=1e-10, velocity_tolerance=None):
        """x moved onto the constraint manifold (a copy; a no-op without constraints): the
        positions to `tolerance`, the speeds to `velocity_tolerance` (default: the same)."""
        xp = np.array(_vector(x, self.model.num_states, "x"), copy=True)
        vtol = tolerance if velocity_tolerance is None else velocity_tolerance
        self._check(self._lib.sinew_project_ex(self._checked(), float(t), _ptr(xp),
                                               float(tolerance), float(vtol)),
                    "sinew_project_ex")
        return xp

    def rhs(self, inputs=None):
        """f(t, x) for scipy.integrate.solve_ivp and similar solvers.

        inputs: a function t -> u (e.g. ControlSet.for_inputs(model.input_names)), a constant
        vector, or None for a model without inputs. A state the model cannot evaluate
        (SINEW_DISCARD, or a non-finite trial x) gives a NaN derivative: scipy's error control
        then rejects the step and retries it smaller, which is what DISCARD asks for.
        """
        n = self.model.num_states
        if inputs is None or not callable(inputs):
            constant = self._inputs(inputs)
            inputs = lambda t: constant  # noqa: E731
        nan = np.full(n, np.nan)

        def f(t, x):
            if not np.all(np.isfinite(x)):
                return nan.copy()
            try:
                return self.derivatives(t, x, inputs(t))
            except SinewDiscard:
                return nan.copy()
        return f

    def reduced_basis(self, t, x, u=None):
        """Independent coordinates at (t, x): (states, T), states the indices in x of the nz
        reduced states (independent coordinates, their speeds, the muscle states), T the
        nx-by-nz array with x - x0 = T z to first order on the constraint manifold
        (docs/linearization.md)."""
        xv = _vector(x, self.model.num_states, "x")
        uv = None if u is None else _vector(u, self.model.num_inputs, "u")
        up = None if uv is None else _ptr(uv)
        nz = ctypes.c_int(0)
        h = self._checked()
        self._check(self._lib.sinew_reduced_basis(h, float(t), _ptr(xv), up, ctypes.byref(nz),
                                                  None, None), "sinew_reduced_basis")
        states = (ctypes.c_int * max(nz.value, 1))()
        T = np.zeros((self.model.num_states, nz.value))
        self._check(self._lib.sinew_reduced_basis(h, float(t), _ptr(xv), up, ctypes.byref(nz),
                                                  states, _ptr(T)), "sinew_reduced_basis")
        return np.array(states[:nz.value], dtype=int), T

    def linearize(self, t, x, u=None, reduced=False):
        """(A, B, C, D) of the block at (t, x, u) as numpy arrays: A = df/dx, B = df/du,
        C = dg/dx, D = dg/du (sinew_linearize). reduced=True: in the independent
        coordinates of reduced_basis (sinew_linearize_reduced), A nz by nz, C ny by nz."""
        xv = _vector(x, self.model.num_states, "x")
        uv = self._inputs(u)
        nx, nu, ny = self.model.num_states, self.model.num_inputs, self.model.num_outputs
        call = "sinew_linearize_reduced" if reduced else "sinew_linearize"
        if reduced:
            nx = self.reduced_basis(t, xv, u)[1].shape[1]
        A, B, C, D = np.zeros((nx, nx)), np.zeros((nx, nu)), np.zeros((ny, nx)), np.zeros((ny, nu))
        fn = getattr(self._lib, call)
        self._check(fn(self._checked(), float(t), _ptr(xv), _ptr(uv), _ptr(A), _ptr(B), _ptr(C),
                       _ptr(D)), call, uv)
        return A, B, C, D

    @property
    def num_derivative_calls(self):
        return int(self._lib.sinew_num_derivative_calls(self._checked()))

    @property
    def last_error(self):
        return _text(self._lib.sinew_last_error(self._checked()))

    def close(self):
        if self._handle is not None:
            self._lib.sinew_instance_free(self._handle)
            self._handle = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


from .simulate import Result, simulate  # noqa: E402 (uses Model and Instance above)
