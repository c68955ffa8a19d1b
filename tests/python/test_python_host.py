"""The Python host end to end: python/sinew over libsinew.so, arm26 with SciPy's solve_ivp.

Run by tests/script_python.sh with the system interpreter (/usr/bin/python3, where Debian's
python3-numpy and python3-scipy live). Environment: SINEW_LIBRARY (libsinew.so), SINEW_BIN
(the sinew command), SINEW_SOURCE_DIR, SINEW_REFERENCE_DIR, SINEW_TEST_TMP (scratch).

Tolerances: the forward tool and both SciPy methods integrate at 1e-10; the joint angles of
the hosts at the forward tool's 101 report times (every 0.01 s) must agree to RMS < 1e-4 deg.
The comparison with the static-optimisation controls needs the reference collection and is
skipped without it; the rest uses the project's own models/.
"""

import os
import re
import subprocess
import sys
import unittest
import warnings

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
FLEXION = os.path.join(SOURCE, "models", "arm26_flexion_controls.xml")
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
        self.assertGreater(len(m.available_output_names), m.num_outputs)
        self.assertEqual(sinew.version().count("."), 2)
        self.assertEqual(m.excitation_names, m.input_names)  # arm26: muscles only

    def test_version_is_the_library_and_the_project(self):
        self.assertEqual(sinew.__version__, sinew.version())
        with open(os.path.join(SOURCE, "CMakeLists.txt")) as f:
            project = re.search(r"project\(Sinew VERSION ([0-9.]+)", f.read()).group(1)
        self.assertEqual(sinew.__version__, project)

    def test_unknown_names_raise_key_error_with_close_matches(self):
        m = self.model
        cases = [(m.state_index, "r_elbow_flx", "r_elbow_flex"),
                 (m.input_index, "BICLong", "BIClong"),
                 (m.output_index, "TRIlong.activaton", "TRIlong.activation")]
        for lookup, typo, close in cases:
            with self.assertRaises(KeyError) as ctx:
                lookup(typo)
            message = str(ctx.exception)
            self.assertIn("'%s'" % typo, message)
            self.assertIn("close matches: " + close, message)
        with self.assertRaises(KeyError) as ctx:
            m.state_index("zzzzzz")
        self.assertIn("16 states exist", str(ctx.exception))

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
        u = np.full(6, 0.2)
        u[3], u[5] = 1.5, -0.5  # BIClong, BRA out of [0, 1]
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for k in range(5):  # one warning for the instance, not one per call
                self.inst.derivatives(0.01 * k, x0, u)
        clamp = [w for w in caught if issubclass(w.category, sinew.SinewWarning)]
        self.assertEqual(len(clamp), 1, [str(w.message) for w in caught])
        self.assertIn("clamped", str(clamp[0].message))
        self.assertIn(": BIClong, BRA", str(clamp[0].message))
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


class ControlsPolicy(unittest.TestCase):
    """docs/controls.md: .xml and .sto controls, missing inputs 0 with one warning or strict."""

    def setUp(self):
        self.model = sinew.Model(ARM26)
        self.flexion = sinew.read_controls(FLEXION)

    def tearDown(self):
        self.model.close()

    def partial(self):
        return sinew.ControlSet([c for c in self.flexion.curves
                                 if c.actuator not in ("BRA", "TRImed")], "partial.xml")

    def test_partial_set_gives_zero_with_one_warning(self):
        for missing in (0.0, None):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                u = self.partial().for_inputs(self.model.input_names, missing=missing)
                values = [u(t) for t in np.linspace(0, 1, 7)]
            self.assertEqual(len(caught), 1, [str(w.message) for w in caught])
            self.assertTrue(issubclass(caught[0].category, sinew.ControlsWarning))
            self.assertIn("partial.xml: no control for inputs TRImed, BRA", str(caught[0].message))
            for v in values:
                self.assertEqual(v[self.model.input_index("BRA")], 0.0)
                self.assertEqual(v[self.model.input_index("TRImed")], 0.0)
            full = self.flexion.for_inputs(self.model.input_names)
            i = self.model.input_index("BIClong")
            self.assertEqual(values[3][i], full(0.5)[i])
            self.assertGreater(values[3][i], 0.0)

    def test_strict_raises_key_error_naming_the_inputs(self):
        with self.assertRaises(KeyError) as ctx:
            self.partial().for_inputs(self.model.input_names, strict=True)
        self.assertIn("no control for inputs TRImed, BRA", str(ctx.exception))
        with self.assertRaises(KeyError):
            sinew.simulate(self.model, (0, 0.01), controls=self.partial(), strict=True)

    def test_close_control_names_are_suggested(self):
        typo = sinew.ControlSet([sinew.controls.ControlCurve("BRAA.excitation", [0], [0.1])],
                                "typo.xml")
        with self.assertWarns(sinew.ControlsWarning) as ctx:
            typo.for_inputs(["BRA"])
        self.assertIn("BRA (close: BRAA)", str(ctx.warning))

    def test_bad_controls_files_name_the_file_and_element(self):
        os.makedirs(TMP, exist_ok=True)
        node = "<ControlLinear name='BRA.excitation'><x_nodes>%s</x_nodes></ControlLinear>"
        cases = [
            ("<ControlSet><objects>", "XML error"),
            ("<Other/>", "no <ControlSet> element"),
            ("<ControlSet><objects>%s</objects></ControlSet>" % (
                node % "<ControlLinearNode><t>0</t><value>high</value></ControlLinearNode>"),
             "<value> of ControlLinearNode 1 of ControlLinear 'BRA.excitation' must be a number, "
             "got 'high'"),
            ("<ControlSet><objects>%s</objects></ControlSet>" % (
                node % "<ControlLinearNode><value>1</value></ControlLinearNode>"),
             "ControlLinearNode 1 of ControlLinear 'BRA.excitation' has no <t>"),
            ("<ControlSet><objects>%s</objects></ControlSet>" % (node % ""),
             "ControlLinear 'BRA.excitation' has no x_nodes"),
            ("<ControlSet><objects><ControlSpline name='x'/></objects></ControlSet>",
             "unsupported control type <ControlSpline>"),
            ("<ControlSet><objects/></ControlSet>", "has no ControlLinear or ControlConstant"),
        ]
        for k, (text, expected) in enumerate(cases):
            path = os.path.join(TMP, "bad_controls_%d.xml" % k)
            with open(path, "w") as f:
                f.write(text)
            with self.assertRaises(ValueError) as ctx:
                sinew.read_controls(path)
            self.assertIn(path + ":", str(ctx.exception))  # path:line: or path:
            self.assertIn(expected, str(ctx.exception))

    def test_sto_controls_equal_the_xml(self):
        os.makedirs(TMP, exist_ok=True)
        times = np.linspace(0.0, 1.0, 201)
        xml = self.flexion.for_inputs(self.model.input_names)
        columns = {"time": times}
        for i, name in enumerate(self.model.input_names):
            columns[name + ".excitation"] = np.array([xml(t)[i] for t in times])
        path = sinew.write_sto(os.path.join(TMP, "flexion_controls.sto"), columns)
        sto = sinew.read_controls(path).for_inputs(self.model.input_names)
        # The table holds the ControlSet sampled every 5 ms; both are piecewise linear, so they
        # agree at the samples to rounding and in between to the sampling's error.
        for t in times:
            np.testing.assert_allclose(sto(t), xml(t), rtol=0, atol=1e-15)
        nodes = self.flexion.node_times()
        self.assertGreater(len(nodes), 2)  # the comparison above saw the kinks


class Storage(unittest.TestCase):
    def test_round_trip_is_exact_and_keeps_the_header(self):
        os.makedirs(TMP, exist_ok=True)
        t = np.linspace(0.0, 1.0, 11)
        data = {"time": t, "a": np.sin(t) / 3.0, "b.activation": np.exp(-t) * 1e-7}
        path = sinew.write_sto(os.path.join(TMP, "roundtrip.sto"), data, name="trial",
                               in_degrees=True, comments=["made by the Python test"])
        back = sinew.read_sto(path)
        self.assertEqual(back.labels, ["time", "a", "b.activation"])
        for k in data:
            np.testing.assert_array_equal(back[k], data[k])  # bit for bit
        self.assertEqual(back.name, "trial")
        self.assertTrue(back.in_degrees)
        self.assertEqual(back.header["nRows"], "11")
        self.assertEqual(back.comments, ["made by the Python test"])
        again = sinew.read_sto(sinew.write_sto(os.path.join(TMP, "again.sto"), back))
        self.assertEqual((again.name, again.header, again.comments),
                         (back.name, back.header, back.comments))

    def test_bad_tables_are_refused_with_the_reason(self):
        with self.assertRaises(ValueError) as ctx:
            sinew.write_sto(os.path.join(TMP, "bad.sto"), {"t": [0.0]})
        self.assertIn("first column must be 'time'", str(ctx.exception))
        with self.assertRaises(ValueError) as ctx:
            sinew.write_sto(os.path.join(TMP, "bad.sto"), {"time": [0.0, 1.0], "a": [1.0]})
        self.assertIn("column 'a'", str(ctx.exception))
        path = os.path.join(TMP, "short_row.sto")
        with open(path, "w") as f:
            f.write("x\nendheader\ntime\ta\n0\t1\n1\n")
        with self.assertRaises(ValueError) as ctx:
            sinew.read_sto(path)
        self.assertIn("short_row.sto:5: row has 1 values, expected 2", str(ctx.exception))

    def test_pandas_frame_or_a_clear_import_error(self):
        path = sinew.write_sto(os.path.join(TMP, "frame.sto"), {"time": [0.0, 1.0],
                                                                "a": [2.0, 3.0]})
        try:
            import pandas  # noqa: F401
        except ImportError:
            with self.assertRaises(ImportError) as ctx:
                sinew.read_sto(path, as_frame=True)
            self.assertIn("needs pandas", str(ctx.exception))
            return
        frame = sinew.read_sto(path, as_frame=True)
        self.assertEqual(list(frame.columns), ["time", "a"])
        self.assertEqual(frame.attrs["name"], "frame")
        back = sinew.read_sto(sinew.write_sto(os.path.join(TMP, "frame2.sto"), frame))
        np.testing.assert_array_equal(back["a"], [2.0, 3.0])


class Simulate(unittest.TestCase):
    """sinew.simulate with the shipped flexion controls, against sinew forward at 1e-10."""

    def test_simulate_matches_the_forward_tool_and_sinew_compare_reads_its_file(self):
        os.makedirs(TMP, exist_ok=True)
        subprocess.run([SINEW_BIN, "forward", "--model", ARM26, "--controls", FLEXION,
                        "--tolerance", "1e-10", "--results-dir", TMP, "--name", "flexion",
                        "--quiet", "--equilibrate", "off", "--report-interval", "0.01",
                        "--precision", "14"], check=True)
        ref = sinew.read_sto(os.path.join(TMP, "flexion_states.sto"))
        result = sinew.simulate(ARM26, (0.0, 1.0), controls=FLEXION, method="RK45",
                                rtol=1e-10, t_eval=ref["time"])
        self.assertTrue(result.success, result.message)
        self.assertEqual(len(result.t), len(ref["time"]))
        for name in JOINTS:
            rms = float(np.sqrt(np.mean(np.degrees(result[name] - ref[name]) ** 2)))
            print("simulate RK45 1e-10 vs forward, %s: RMS %.3g deg" % (name, rms))
            self.assertLess(rms, RMS_LIMIT_DEG, name)
        self.assertGreater(np.degrees(result["r_elbow_flex"][-1]), 40.0)
        with self.assertRaises(KeyError):
            result["r_elbow_flx"]
        # What write_sto writes, sinew compare reads: against the forward tool's own file.
        columns = {"time": result.t}
        columns.update(result.states)
        mine = sinew.write_sto(os.path.join(TMP, "simulate_states.sto"), columns)
        out = subprocess.run([SINEW_BIN, "compare", mine, os.path.join(TMP,
                                                                       "flexion_states.sto")],
                             capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        line = next(l for l in out.stdout.splitlines() if l.split()[:1] == ["r_elbow_flex"])
        print("sinew compare:", line.strip())
        rms_rad = float(line.split()[line.split().index("rms") + 1])
        self.assertLess(rms_rad, np.radians(RMS_LIMIT_DEG))


    def test_bad_tolerances_and_time_spans_raise_value_error(self):
        for kwargs, text in [({"rtol": 0}, "rtol must be positive"),
                             ({"rtol": float("nan")}, "rtol must be positive"),
                             ({"atol": -1e-6}, "atol must be positive"),
                             ({"atol": [1e-6, 0.0]}, "atol must be positive")]:
            with self.assertRaisesRegex(ValueError, text):
                sinew.simulate(ARM26, (0.0, 0.01), **kwargs)
        for span in [(0.0, -1.0), (0.5, 0.5), (0.0, float("inf"))]:
            with self.assertRaisesRegex(ValueError, "t_span must go forward"):
                sinew.simulate(ARM26, span)

    def test_equilibrate_matches_the_forward_tool_equilibrating(self):
        os.makedirs(TMP, exist_ok=True)
        subprocess.run([SINEW_BIN, "forward", "--model", ARM26, "--controls", FLEXION,
                        "--tolerance", "1e-9", "--results-dir", TMP, "--name", "flexion_eq",
                        "--quiet", "--equilibrate", "on", "--report-interval", "0.05",
                        "--precision", "14"], check=True)
        ref = sinew.read_sto(os.path.join(TMP, "flexion_eq_states.sto"))
        result = sinew.simulate(ARM26, (0.0, 1.0), controls=sinew.read_controls(FLEXION),
                                method="BDF", rtol=1e-9, t_eval=ref["time"], equilibrate=True)
        self.assertTrue(result.success, result.message)
        self.assertEqual(len(result.t), len(ref["time"]))
        for name in JOINTS:
            rms = float(np.sqrt(np.mean(np.degrees(result[name] - ref[name]) ** 2)))
            print("simulate BDF 1e-9, equilibrated, vs forward --equilibrate on, %s: RMS %.3g deg"
                  % (name, rms))
            self.assertLess(rms, RMS_LIMIT_DEG, name)
        # Equilibrium changes the run: the fibers start elsewhere than the defaults.
        plain = sinew.simulate(ARM26, (0.0, 1.0), controls=FLEXION, method="BDF", rtol=1e-9,
                               t_eval=ref["time"])
        self.assertGreater(abs(np.degrees(plain["r_elbow_flex"][-1] -
                                          result["r_elbow_flex"][-1])), 1.0)


@unittest.skipUnless(os.path.exists(CONTROLS), "needs the reference collection "
                     "(opensim-core/HEAD/Forward/arm26_StaticOptimization_controls.xml)")
class Arm26AgainstForwardTool(unittest.TestCase):
    """Open-loop arm26, 1 s, static-optimisation controls: solve_ivp against sinew forward."""

    @classmethod
    def setUpClass(cls):
        from scipy.integrate import solve_ivp  # noqa: F401 (fails loudly if SciPy is absent)
        cls.labels, cls.ref = forward_reference()
        cls.model = sinew.Model(ARM26)
        cls.controls = sinew.read_controls(CONTROLS)

    @classmethod
    def tearDownClass(cls):
        cls.model.close()

    def run_method(self, method, tol):
        from scipy.integrate import solve_ivp
        with sinew.Instance(self.model) as inst:
            u = self.controls.for_inputs(self.model.input_names, strict=True)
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
