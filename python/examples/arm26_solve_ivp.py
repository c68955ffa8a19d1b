"""arm26, open loop, 1 s: a controls file's excitations, integrated by SciPy.

    /usr/bin/python3 python/examples/arm26_solve_ivp.py [CONTROLS] [RK45|BDF|LSODA|...]

Prints the joint angles every 0.1 s. CONTROLS is a ControlSet .xml or a .sto/.mot table; it
defaults to the bundled models/arm26_flexion_controls.xml. The package is taken from this
checkout unless another is installed.
"""
import os
import sys

import numpy as np
from scipy.integrate import solve_ivp

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(os.path.dirname(here))
sys.path.append(os.path.join(root, "python"))
import sinew  # noqa: E402

controls_file = sys.argv[1] if len(sys.argv) > 1 and sys.argv[1] else os.path.join(
    root, "models", "arm26_flexion_controls.xml")
method = sys.argv[2] if len(sys.argv) > 2 else "RK45"

with sinew.Model(os.path.join(root, "models", "arm26.osim")) as model, \
        sinew.Instance(model) as inst:
    controls = sinew.read_controls(controls_file)
    u = controls.for_inputs(model.input_names)  # t -> excitations
    times = np.linspace(0.0, 1.0, 11)
    sol = solve_ivp(inst.rhs(u), (0.0, 1.0), inst.initial_states(0.0), method=method,
                    rtol=1e-8, atol=1e-8, t_eval=times)
    if not sol.success:
        sys.exit(sol.message)
    shoulder, elbow = model.state_index("r_shoulder_elev"), model.state_index("r_elbow_flex")
    print("   t   shoulder  elbow (deg)   [%s, %d derivative calls]" % (
        method, inst.num_derivative_calls))
    for k, t in enumerate(sol.t):
        print("%5.2f %9.3f %8.3f" % (t, np.degrees(sol.y[shoulder, k]),
                                     np.degrees(sol.y[elbow, k])))
