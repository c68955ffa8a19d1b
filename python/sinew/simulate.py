"""sinew.simulate: a model integrated by SciPy's solve_ivp, returning time and named states."""

import os

import numpy as np

from . import Instance, Model, unknown_name
from .controls import ControlSet, read_controls


class Result:
    """A simulation's time and states: t (k times), y (states x times), states (a dict of
    each state's k values by name; result["r_elbow_flex"] is the same). success, message,
    num_derivative_calls and the solver's own result (solution) as solve_ivp gave them."""

    def __init__(self, model, solution, calls):
        self.t = solution.t
        self.y = solution.y
        self.state_names = model.state_names
        self.states = {name: self.y[i] for i, name in enumerate(model.state_names)}
        self.success = bool(solution.success)
        self.message = solution.message
        self.num_derivative_calls = calls
        self.solution = solution

    def __getitem__(self, name):
        try:
            return self.states[name]
        except KeyError:
            raise unknown_name("state", name, self.state_names) from None

    def __repr__(self):
        return "sinew.Result(%d times in [%g, %g], %d states, %s)" % (
            len(self.t), self.t[0] if len(self.t) else 0, self.t[-1] if len(self.t) else 0,
            len(self.state_names), "success" if self.success else self.message)


def _input_function(model, controls, strict):
    """t -> u for the model's inputs from a controls file, ControlSet, callable, vector or None."""
    if controls is None:
        zero = np.zeros(model.num_inputs)
        return lambda t: zero
    if isinstance(controls, (str, os.PathLike)):
        controls = read_controls(controls)
    if isinstance(controls, ControlSet):
        return controls.for_inputs(model.input_names, strict=strict)
    if callable(controls):
        return controls
    constant = np.asarray(controls, dtype=float)
    if constant.shape != (model.num_inputs,):
        raise ValueError("controls: a constant vector needs %d entries (%s), got shape %s" % (
            model.num_inputs, ", ".join(model.input_names), constant.shape))
    return lambda t: constant


def simulate(model, t_span, controls=None, method="RK45", rtol=1e-6, atol=None, t_eval=None,
             x0=None, equilibrate=False, strict=False, options=None, **solver_options):
    """Integrates a model with scipy.integrate.solve_ivp; returns a Result.

    model: a Model or a model file (loaded with `options`). t_span: (t0, tf). controls: a
    controls file (ControlSet .xml, .sto, .mot), a ControlSet, a function t -> u, a constant
    vector, or None (all inputs 0); inputs without a control get 0 with one warning, or a
    KeyError with strict=True. x0: the initial state (default: the model's, with the fibers at
    equilibrium when equilibrate=True). atol defaults to rtol. Further keywords (max_step,
    first_step, ...) go to solve_ivp. A failed integration gives success False and its
    message, as solve_ivp does.
    """
    from scipy.integrate import solve_ivp
    t0, tf = float(t_span[0]), float(t_span[1])
    if not (np.isfinite(t0) and np.isfinite(tf) and tf > t0):
        raise ValueError(f"t_span must go forward between finite times, got ({t0:g}, {tf:g})")
    tolerances = {"rtol": rtol, "atol": rtol if atol is None else atol}
    for name, value in tolerances.items():
        v = np.asarray(value, dtype=float)
        if not (np.all(np.isfinite(v)) and np.all(v > 0)):
            raise ValueError(f"{name} must be positive and finite, got {value!r}")
    own = not isinstance(model, Model)
    if own:
        model = Model(model, options)
    try:
        u = _input_function(model, controls, strict)
        with Instance(model) as inst:
            x = inst.initial_states(t0) if x0 is None else np.array(x0, dtype=float)
            if equilibrate:
                x = inst.equilibrate(t0, x, u(t0) if model.num_inputs else None)
            solution = solve_ivp(inst.rhs(u), (t0, tf), x, method=method, rtol=rtol,
                                 atol=rtol if atol is None else atol, t_eval=t_eval,
                                 **solver_options)
            return Result(model, solution, inst.num_derivative_calls)
    finally:
        if own:
            model.close()
