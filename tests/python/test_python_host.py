"""The Python host end to end: python/sinew over libsinew.so, arm26 with SciPy's solve_ivp.

Run by tests/script_python.sh with the system interpreter (/usr/bin/python3, where Debian's
python3-numpy and python3-scipy live). Environment: SINEW_LIBRARY (libsinew.so), SINEW_BIN
(the sinew command), SINEW_SOURCE_DIR, SINEW_REFERENCE_DIR, SINEW_TEST_TMP (scratch).

Tolerances: the forward tool and both SciPy methods integrate at 1e-10; the joint angles of
the hosts at the forward tool's 101 report times (every 0.01 s) must agree to RMS < 1e-4 deg.
"""

import os
import subprocess
import sys
import unittest

import numpy as np

SOURCE = os.environ.get("SINEW_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "python"))
import sinew  # noqa: E402

REFERENCE = os.environ.get("SINEW_REFERENCE_DIR", os.path.join(SOURCE, "..", "shared",
                                                               "reference"))
SINEW_BIN = os.environ.get("SINEW_BIN", os.path.join(SOURCE, "build", "sinew"))
TMP = os.path.join(os.environ.get("SINEW_TEST_TMP", "/tmp"), "python_host")
ARM26 = os.path.join(SOURCE, "models", "arm26.osim")
PENDULUM = os.path.join(SOURCE, "models", "pendulum.osim")
CONTROLS = os.path.join(REFERENCE, "opensim-core", "HEAD", "Forward",
                        "arm26_StaticOptimization_controls.xml")
JOINTS = ("r_shoulder_elev", "r_elbow_flex")
RMS_LIMIT_DEG = 1e-4
REPORT_TIMES = 101  # 0 .. 1 s every 0.01 s


def read_sto(path):
    """(labels, data) of an OpenSim storage file."""
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    labels = lines[end + 1].split("\t")
    data = np.array([[float(v) for v in line.split()] for line in lines[end + 2:] if line.strip()])
    return labels, data


_forward_cache = {}


def forward_reference():
    """The forward tool's arm26 run (1e-10, rows every 0.01 s), computed once."""
    if "ref" not in _forward_cache:
        os.makedirs(TMP, exist_ok=True)
        cmd = [SINEW_BIN, "forward", "--model", ARM26, "--controls", CONTROLS, "--tolerance",
               "1e-10", "--results-dir", TMP, "--name", "forward", "--quiet", "--equilibrate",
               "off", "--report-interval", "0.01", "--precision", "14"]
        subprocess.run(cmd, check=True)
        _forward_cache["ref"] = read_sto(os.path.join(TMP, "forward_states.sto"))
    return _forward_cache["ref"]


class ModelAndInstance(unittest.TestCase):
    def setUp(self):
        self.model = sinew.Model(ARM26)
        self.inst = sinew.Instance(self.model)

    def tearDown(self):
        self.inst.close()
        self.model.close()

    def test_names_and_sizes_mirror_the_abi(self):
        m = self.model
        self.assertEqual((m.num_states, m.num_inputs, m.num_outputs), (16, 6, 16))
        self.assertEqual(m.state_names[:4], ("r_shoulder_elev", "r_elbow_flex",
                                             "r_shoulder_elev_u", "r_elbow_flex_u"))
        self.assertEqual(m.state_names[4:6], ("TRIlong.activation", "TRIlong.fiber_length"))
        self.assertEqual(m.input_names, ("TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort",
                                         "BRA"))
        self.assertEqual(m.output_names, m.state_names)  # default selection: the states
        self.assertEqual(m.state_index("/jointset/r_elbow/r_elbow_flex/value"), 1)
        self.assertEqual(m.input_index("BRA"), 5)
        self.assertEqual(m.state_index("nonsense"), -1)
        self.assertGreater(len(m.available_output_names), m.num_outputs)
        self.assertEqual(sinew.version().count("."), 2)

    def test_evaluations(self):
        x0 = self.inst.initial_states(0.0)
        self.assertEqual(x0.shape, (16,))
        self.assertEqual(x0[0], 0.0)
        u = np.full(6, 0.2)
        xdot = self.inst.derivatives(0.0, x0, u)
        self.assertTrue(np.all(np.isfinite(xdot)))
        self.assertEqual(xdot[0], x0[2])  # q' = u for these pin joints
        # In place, into a preallocated buffer: the same numbers.
        buf = np.zeros(16)
        same = self.inst.derivatives(0.0, x0, u, out=buf)
        self.assertIs(same, buf)
        np.testing.assert_array_equal(buf, xdot)
        y = self.inst.outputs(0.0, x0, u)
        np.testing.assert_array_equal(y, x0)
        xe = self.inst.equilibrate(0.0, x0, u)
        self.assertNotEqual(xe[5], x0[5])  # TRIlong fiber length moved to equilibrium
        np.testing.assert_array_equal(xe[:5], x0[:5])
        np.testing.assert_array_equal(self.inst.project(0.0, x0), x0)  # no constraints
        with self.assertRaises(sinew.SinewError) as ctx:
            self.inst.project(0.0, x0, 1e-10, velocity_tolerance=-1.0)
        self.assertIn("projection tolerance must be positive", str(ctx.exception))
        self.assertGreaterEqual(self.inst.num_derivative_calls, 2)

    def test_errors_carry_the_abi_message(self):
        x0 = self.inst.initial_states(0.0)
        bad = x0.copy()
        bad[1] = np.nan
        with self.assertRaises(sinew.SinewError) as ctx:
            self.inst.derivatives(0.0, bad, np.zeros(6))
        self.assertEqual(ctx.exception.status, sinew.ERROR)
        self.assertIn("r_elbow_flex", str(ctx.exception))
        self.assertEqual(str(ctx.exception), self.inst.last_error)
        with self.assertWarns(sinew.SinewWarning):  # excitations clamped to [0, 1]
            self.inst.derivatives(0.0, x0, np.full(6, 1.5))
        with self.assertRaises(ValueError):
            self.inst.derivatives(0.0, x0[:3], np.zeros(6))
        with self.assertRaises(ValueError):
            self.inst.derivatives(0.0, x0)  # u missing for a model with inputs
        self.inst.close()
        with self.assertRaises(sinew.SinewError):
            self.inst.initial_states(0.0)

    def test_bad_model_path_reports_the_abi_message(self):
        missing = os.path.join(TMP, "no", "such", "model.osim")
        with self.assertRaises(sinew.SinewError) as ctx:
            sinew.Model(missing)
        message = str(ctx.exception)
        self.assertIn(missing, message)
        # The same text as the library's own report (the CLI prints it after its prefix).
        cli = subprocess.run([SINEW_BIN, "info", missing], capture_output=True, text=True)
        self.assertNotEqual(cli.returncode, 0)
        self.assertEqual(cli.stderr.strip(), "sinew info: " + message)
        with self.assertRaises(sinew.SinewError) as ctx:
            sinew.Model(ARM26, options="thelen=sideways")
        self.assertIn("sideways", str(ctx.exception))

    def test_options_and_a_model_without_inputs(self):
        with sinew.Model(ARM26, {"outputs": "muscle_forces"}) as m:
            self.assertEqual(m.num_outputs, 6)
        with sinew.Model(PENDULUM) as m, sinew.Instance(m) as inst:
            self.assertEqual(m.num_inputs, 0)
            x0 = inst.initial_states(0.0)
            self.assertEqual(inst.derivatives(0.0, x0).shape, (m.num_states,))


class Arm26AgainstForwardTool(unittest.TestCase):
    """Open-loop arm26, 1 s, static-optimisation controls: solve_ivp against sinew forward."""

    @classmethod
    def setUpClass(cls):
        from scipy.integrate import solve_ivp  # noqa: F401 (fails loudly if SciPy is absent)
        cls.labels, cls.ref = forward_reference()
        cls.model = sinew.Model(ARM26)
        cls.controls = sinew.read_control_set(CONTROLS)

    @classmethod
    def tearDownClass(cls):
        cls.model.close()

    def run_method(self, method, tol):
        from scipy.integrate import solve_ivp
        with sinew.Instance(self.model) as inst:
            u = self.controls.for_inputs(self.model.input_names, missing=None)
            times = self.ref[:, 0]
            sol = solve_ivp(inst.rhs(u), (0.0, 1.0), inst.initial_states(0.0), method=method,
                            rtol=tol, atol=tol, t_eval=times)
            calls = inst.num_derivative_calls
        self.assertTrue(sol.success, sol.message)
        self.assertEqual(sol.y.shape[1], REPORT_TIMES)
        rms = {}
        for name in JOINTS:
            i, j = self.model.state_names.index(name), self.labels.index(name)
            d = np.degrees(sol.y[i] - self.ref[:, j])
            rms[name] = float(np.sqrt(np.mean(d ** 2)))
        print("%s tol %g: %d rows, %d derivative calls, RMS deg shoulder %.3g elbow %.3g, "
              "elbow at 1 s %.4f deg" % (method, tol, sol.y.shape[1], calls,
                                         rms["r_shoulder_elev"], rms["r_elbow_flex"],
                                         np.degrees(sol.y[1, -1])))
        for name in JOINTS:
            self.assertLess(rms[name], RMS_LIMIT_DEG, name)
        # The run went somewhere: the elbow flexes by tens of degrees.
        self.assertGreater(np.degrees(sol.y[1, -1]), 40.0)

    def test_reference_is_the_full_run(self):
        self.assertEqual(self.ref.shape[0], REPORT_TIMES)
        self.assertAlmostEqual(self.ref[-1, 0], 1.0)

    def test_rk45(self):
        self.run_method("RK45", 1e-10)

    def test_bdf(self):
        self.run_method("BDF", 1e-10)


if __name__ == "__main__":
    unittest.main(verbosity=2)
