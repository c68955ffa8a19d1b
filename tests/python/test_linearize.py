"""Linearisation from Python and the command line: Instance.linearize, arm26_pole in reduced
coordinates against bench/linearize_pole.py, `sinew linearize` (.txt, .npz, --method linmod).

Run by tests/script_linearize.sh with the system interpreter. Environment: SINEW_LIBRARY,
SINEW_BIN, SINEW_SOURCE_DIR, SINEW_TEST_TMP. Uses the project's own models/ only.

Tolerances (named where used): the reduced pole matrices agree with the bench script's to
POLE_MATRIX_TOL of each column's largest entry and their eigenvalues to POLE_EIGEN_TOL of
max(|lambda|, 1) (the bench script differences with fixed steps, sinew_linearize with a step
chosen per column); linmod's forward differences (delta = 1e-5 (1 + |v|)) agree with
sinew_linearize on the smooth pendulum to LINMOD_TOL of each column's largest entry.
"""

import os
import subprocess
import sys
import unittest

import numpy as np

SOURCE = os.environ.get("SINEW_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(SOURCE, "python"))
sys.path.insert(0, os.path.join(SOURCE, "bench"))
import sinew  # noqa: E402

SINEW_BIN = os.environ.get("SINEW_BIN", os.path.join(SOURCE, "build", "sinew"))
TMP = os.path.join(os.environ.get("SINEW_TEST_TMP", "/tmp"), "linearize")
PENDULUM = os.path.join(SOURCE, "models", "pendulum.osim")
POLE = os.path.join(SOURCE, "models", "arm26_pole.osim")
PENDULUM_OPTIONS = "external_force=bob@0,-1,0@ground@torque"
POLE_OPTIONS = "external_force=pole@0,0.15,0@ground;outputs=wrist.x,wrist.y"
POLE_MATRIX_TOL = 1e-4
POLE_EIGEN_TOL = 0.01
LINMOD_TOL = 1e-4


def column_error(a, b):
    """Largest difference per column over the column's largest entry (0 for zero columns)."""
    scale = np.abs(b).max(axis=0)
    diff = np.abs(a - b).max(axis=0)
    return np.where(scale > 0, diff / np.where(scale > 0, scale, 1), diff)


def read_octave_text(path):
    """The matrices and strings of an Octave text file, as Octave's `load` reads them."""
    with open(path) as f:
        lines = f.read().splitlines()
    out, i = {}, 0
    while i < len(lines):
        if not lines[i].startswith("# name: "):
            i += 1
            continue
        name, kind = lines[i][8:], lines[i + 1][8:]
        if kind == "matrix":
            rows, cols = int(lines[i + 2][8:]), int(lines[i + 3][11:])
            data = [[float(v) for v in lines[i + 4 + r].split()] for r in range(rows)]
            out[name] = np.array(data).reshape(rows, cols)
            i += 4 + rows
        else:  # string: "# elements: N", then "# length: L" and the row, N times
            n = int(lines[i + 2][12:])
            out[name] = [lines[i + 4 + 2 * k].rstrip() for k in range(n)]
            i += 3 + 2 * n
    return out


def write_states(path, names, row):
    with open(path, "w") as f:
        f.write("states\nversion=1\nnRows=2\nnColumns=%d\ninDegrees=no\nendheader\n" %
                (len(names) + 1))
        f.write("time\t" + "\t".join(names) + "\n")
        for t in (0.0, 1.0):
            f.write("\t".join(repr(v) for v in [t] + list(row)) + "\n")


def run_cli(*args):
    return subprocess.run([SINEW_BIN, "linearize"] + list(args), capture_output=True, text=True)


class InstanceLinearize(unittest.TestCase):
    def setUp(self):
        self.model = sinew.Model(PENDULUM, PENDULUM_OPTIONS)
        self.inst = sinew.Instance(self.model)
        self.inst.initial_states(0.0)
        self.x = np.array([1.0, 0.3])
        self.u = np.array([2.0, -1.0, 0.5, 0.0, 0.0, 0.7])

    def tearDown(self):
        self.inst.close()
        self.model.close()

    def test_shapes_and_exact_rows(self):
        A, B, C, D = self.inst.linearize(0.0, self.x, self.u)
        self.assertEqual((A.shape, B.shape, C.shape, D.shape), ((2, 2), (2, 6), (2, 2), (2, 6)))
        self.assertEqual(A[0].tolist(), [0.0, 1.0])  # theta' = theta_u exactly
        np.testing.assert_array_equal(C, np.eye(2))
        inertia = 1 + 1e-6
        self.assertAlmostEqual(B[1, 5], 1 / inertia, delta=1e-8)  # torque_z

    def test_reduced_without_constraints_is_the_full_one(self):
        states, T = self.inst.reduced_basis(0.0, self.x, self.u)
        self.assertEqual(states.tolist(), [0, 1])
        np.testing.assert_array_equal(T, np.eye(2))
        full = self.inst.linearize(0.0, self.x, self.u)
        reduced = self.inst.linearize(0.0, self.x, self.u, reduced=True)
        for a, b in zip(full, reduced):
            np.testing.assert_array_equal(a, b)

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            self.inst.linearize(0.0, [1.0], self.u)
        with self.assertRaises(sinew.SinewError) as e:
            self.inst.linearize(0.0, [np.nan, 0.0], self.u)
        self.assertIn("not finite", str(e.exception))


class PoleAgainstBenchScript(unittest.TestCase):
    """arm26_pole at the demo's static-optimisation state, reduced, against the bench script
    (its coordinates: hand x, absolute pole angle, their speeds, the muscle states)."""

    @classmethod
    def setUpClass(cls):
        import linearize_pole  # bench/
        cls.lin = linearize_pole.linearise(os.environ["SINEW_LIBRARY"], 0.024,
                                           SINEW_BIN)["mean"]
        cls.model = sinew.Model(POLE, POLE_OPTIONS)
        cls.inst = sinew.Instance(cls.model)
        cls.inst.initial_states(0.0)

    @classmethod
    def tearDownClass(cls):
        cls.inst.close()
        cls.model.close()

    def bench_coordinates(self):
        """The bench script's P (its z = P dx on the manifold), rebuilt from its J."""
        m, J, nm = self.model, self.lin["J"], 6
        P = np.zeros((4 + 2 * nm, m.num_states))
        iq = [m.state_index(c) for c in ("r_shoulder_elev", "r_elbow_flex", "pole_angle")]
        iu = [m.state_index(c + "_u") for c in ("r_shoulder_elev", "r_elbow_flex", "pole_angle")]
        Pq = np.array([[J[0, 0], J[0, 1], 0], [1, 1, 1]])
        P[0:2, iq] = Pq
        P[2:4, iu] = Pq
        for k, name in enumerate(m.input_names[:nm]):
            P[4 + k, m.state_index(name + ".activation")] = 1
            P[4 + nm + k, m.state_index(name + ".fiber_length")] = 1
        return P

    def test_reduced_matches_the_bench_script(self):
        x0, u0 = self.lin["x0"], np.zeros(self.model.num_inputs)
        u0[:6] = self.lin["u0"]
        states, T = self.inst.reduced_basis(0.0, x0, u0)
        self.assertEqual(len(states), self.model.num_states - 2)
        A, B, C, D = self.inst.linearize(0.0, x0, u0, reduced=True)
        S = self.bench_coordinates() @ T  # bench z = S z
        A_bench_coords = S @ A @ np.linalg.inv(S)
        B_bench_coords = (S @ B)[:, list(range(6)) + [self.model.input_index("pole.force_x")]]
        bench_B = np.column_stack([self.lin["Be"], self.lin["Bd"]])
        self.assertLess(column_error(A_bench_coords, self.lin["A"]).max(), POLE_MATRIX_TOL)
        self.assertLess(column_error(B_bench_coords, bench_B).max(), POLE_MATRIX_TOL)
        ours = np.sort_complex(np.linalg.eigvals(A))
        theirs = np.sort_complex(np.linalg.eigvals(self.lin["A"]))
        self.assertEqual(len(ours), 16)
        rel = np.abs(ours - theirs) / np.maximum(np.abs(theirs), 1)
        self.assertLess(rel.max(), POLE_EIGEN_TOL, "ours %s, bench %s" % (ours, theirs))
        self.assertGreater(ours.real.max(), 1.0)  # the pole falls without control
        # wrist.y is held by the constraint.
        self.assertLess(np.abs(C[1, :4]).max(), 1e-8)


class Command(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.makedirs(TMP, exist_ok=True)
        cls.states = os.path.join(TMP, "pendulum_states.sto")
        write_states(cls.states, ["theta", "theta_u"], [1.0, 0.3])
        cls.inputs = "bob.force_x=2,bob.force_y=-1,bob.force_z=0.5,bob.torque_z=0.7"
        model = sinew.Model(PENDULUM, PENDULUM_OPTIONS)
        inst = sinew.Instance(model)
        inst.initial_states(0.0)
        cls.expected = inst.linearize(0.0, [1.0, 0.3], [2.0, -1.0, 0.5, 0.0, 0.0, 0.7])

    def run_ok(self, *args):
        r = run_cli(PENDULUM, "--states", self.states, "--load-options", PENDULUM_OPTIONS,
                    "--inputs", self.inputs, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def test_text_for_octave_and_npz_for_numpy(self):
        txt, npz = os.path.join(TMP, "lin.txt"), os.path.join(TMP, "lin.npz")
        self.run_ok("-o", txt, "--time", "0.5")
        self.run_ok("-o", npz)
        text, arrays = read_octave_text(txt), np.load(npz)
        for name, want in zip("ABCD", self.expected):
            np.testing.assert_array_equal(text[name], want)  # %.17g round-trips
            np.testing.assert_array_equal(arrays[name], want)
        self.assertEqual(text["state_names"], ["theta", "theta_u"])
        self.assertEqual(list(arrays["input_names"])[:2], ["bob.force_x", "bob.force_y"])
        self.assertEqual(text["t"][0, 0], 0.5)
        np.testing.assert_array_equal(arrays["x0"].ravel(), [1.0, 0.3])

    def test_linmod_through_the_sfunction_agrees_on_a_smooth_model(self):
        out = os.path.join(TMP, "linmod.npz")
        self.run_ok("--method", "linmod", "-o", out)
        got = np.load(out)
        for name, want in zip("ABCD", self.expected):
            err = column_error(got[name], want)
            self.assertLess(err.max(), LINMOD_TOL, name)
        self.assertGreater(np.abs(got["A"] - self.expected[0]).max(), 0)  # differenced anew

    def test_reduced_pole_from_the_command(self):
        out = os.path.join(TMP, "pole.npz")
        # The default co-contraction, as PoleAgainstBenchScript's state.
        demo = os.path.join(TMP, "demo")
        subprocess.run([SINEW_BIN, "demo", "pole", "--duration", "0.001", "--no-plots", "--out",
                        demo], check=True, capture_output=True)
        r = run_cli(POLE, "--states", os.path.join(demo, "pole_initial_states.sto"),
                    "--load-options", POLE_OPTIONS, "--reduced", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        d = np.load(out)
        self.assertEqual(d["A"].shape, (16, 16))
        self.assertEqual(d["T"].shape, (18, 16))
        self.assertEqual(list(d["reduced_state_names"][:2]), ["r_elbow_flex", "pole_angle"])

    def test_usage_errors_name_the_option(self):
        r = run_cli(PENDULUM, "-o", os.path.join(TMP, "x.txt"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("--states", r.stderr)
        r = run_cli(PENDULUM, "--states", self.states, "--time", "5", "-o",
                    os.path.join(TMP, "x.txt"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("spans 0", r.stderr)
        r = run_cli(PENDULUM, "--states", self.states, "--load-options", PENDULUM_OPTIONS,
                    "--inputs", "bob.forcex=1", "-o", os.path.join(TMP, "x.txt"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("did you mean bob.force_x", r.stderr)
        r = run_cli(PENDULUM, "--states", self.states, "-o", os.path.join(TMP, "x.mat"))
        self.assertEqual(r.returncode, 1)
        self.assertIn(".txt", r.stderr)
        r = run_cli(PENDULUM, "--states", self.states, "--method", "linmod", "--reduced", "-o",
                    os.path.join(TMP, "x.txt"))
        self.assertEqual(r.returncode, 2)


if __name__ == "__main__":
    unittest.main()
