"""Checks the viewer's screenshots (tests/script_viewer.sh): at each time the page showed the
frame asked for and logged no error; the hand marker is drawn where Sinew's kinematics (the C
ABI's marker output, projected with the camera written into the page) puts it; a muscle is
drawn in the colour its activation in the states file gives; and both move between the
times. Usage: viewer_check.py DIR MODEL T1 T2."""
import json
import math
import re
import sys

import matplotlib.image
import numpy as np

import sinew

PANEL = 150    # px: the page's control panel under the 3D view (ui shown)
PIXELS = 3.0   # hand marker: drawn centre vs projection (px)
COLOUR = 0.06  # muscle colour per channel (fraction of full scale; antialiasing at edges)
HAND = "r_radius_styloid"
MUSCLE = "BIClong"


def read_sto(path):
    lines = open(path).read().splitlines()
    end = lines.index("endheader")
    labels = lines[end + 1].split("\t")
    rows = np.array([[float(v) for v in line.split()] for line in lines[end + 2:] if line])
    return labels, rows


def page_data(html):
    text = open(html).read()
    m = re.search(r'<script type="application/json" id="sinew-data">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def page_status(dom, log):
    m = re.search(r'<div id="status">([^<]*)</div>', open(dom).read())
    assert m, "no #status in the dumped DOM"
    status = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    bad = [l for l in open(log) if "CONSOLE" in l and
           re.search(r"Uncaught|TypeError|ReferenceError|SyntaxError|RangeError", l)]
    return status, bad


def project(camera, p, width, height):
    """p (ground) to pixels with three.js's PerspectiveCamera looking at the target."""
    eye, target, up = (np.array(camera[k], float) for k in ("position", "target", "up"))
    back = eye - target
    back /= np.linalg.norm(back)
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    d = np.array(p, float) - eye
    xc, yc, zc = d @ right, d @ true_up, d @ back
    f = 1 / math.tan(math.radians(camera["fov"]) / 2)
    aspect = width / height
    ndc = (f / aspect * xc / -zc, f * yc / -zc)
    return np.array([(ndc[0] + 1) / 2 * width, (1 - ndc[1]) / 2 * height])


def marker_centre(image):
    """Centroid of the pure-green highlighted marker's pixels."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    ys, xs = np.nonzero((g > 0.85) & (r < 0.25) & (b < 0.25))
    assert len(xs) > 10, "the highlighted marker is not in the screenshot"
    return np.array([xs.mean() + 0.5, ys.mean() + 0.5]), len(xs)


def activation_colour(a, top):
    """The page's rule (docs/viewing.md): blue at 0, red at the file's largest activation."""
    lo, hi = np.array([0.10, 0.30, 0.95]), np.array([0.95, 0.10, 0.10])
    return lo + min(1.0, a / top) * (hi - lo)


def main(directory, model_path, times):
    labels, rows = read_sto(directory + "/flexion_states.sto")
    data = page_data(directory + "/view.html")
    model = sinew.Model(model_path, "outputs=%s.x,%s.y,%s.z" % (HAND, HAND, HAND))
    inst = sinew.Instance(model)
    inst.initial_states(0.0)
    names = list(model.state_names)
    muscle = [m["name"] for m in data["muscles"]].index(MUSCLE)
    act_col = labels.index(MUSCLE + ".activation")
    failures, hands, reds = [], [], []
    for t in times:
        status, bad = page_status("%s/t%s.dom" % (directory, t), "%s/t%s.log" % (directory, t))
        if not status["ok"] or status["errors"] or bad:
            failures.append("t=%s: page errors %s %s" % (t, status["errors"], bad))
        row = int(np.argmin(abs(rows[:, 0] - float(t))))
        if status["frame"] != row or abs(status["time"] - float(t)) > 1e-9:
            failures.append("t=%s: the page shows frame %s (t=%s), not row %d" %
                            (t, status["frame"], status["time"], row))
        image = matplotlib.image.imread("%s/t%s.png" % (directory, t))[..., :3]
        image = image[:image.shape[0] - PANEL]  # the 3D view: the window above the panel
        height, width = image.shape[:2]
        # Sinew's kinematics: the marker output of the C ABI at this row's state.
        x = np.zeros(model.num_states)
        for k, label in enumerate(labels[1:]):
            x[names.index(label)] = rows[row, k + 1]
        hand = inst.outputs(rows[row, 0], x, np.zeros(model.num_inputs))
        expected = project(data["camera"], hand, width, height)
        drawn, count = marker_centre(image)
        err = np.linalg.norm(drawn - expected)
        print("t=%s: hand at %s m; drawn (%.1f, %.1f) px from %d px, projected (%.1f, %.1f);"
              " %.2f px apart (tolerance %g)" % (t, np.round(hand, 4), *drawn, count,
                                                 *expected, err, PIXELS))
        if err > PIXELS:
            failures.append("t=%s: hand drawn %.2f px from its projection" % (t, err))
        hands.append(drawn)
        # The muscle's colour at the middle of its longest drawn segment.
        pts = np.array(data["frames"][row]["paths"][muscle]).reshape(-1, 3)
        seg = int(np.argmax(np.linalg.norm(pts[1:] - pts[:-1], axis=1)))
        px = project(data["camera"], (pts[seg] + pts[seg + 1]) / 2, width, height)
        ix, iy = int(px[0]), int(px[1])
        seen = np.median(image[iy - 1:iy + 2, ix - 1:ix + 2].reshape(-1, 3), axis=0)
        want = activation_colour(rows[row, act_col], data["activation_max"])
        print("t=%s: %s activation %.4f: colour %s, expected %s (tolerance %g)" %
              (t, MUSCLE, rows[row, act_col], np.round(seen, 3), np.round(want, 3), COLOUR))
        if np.max(abs(seen - want)) > COLOUR:
            failures.append("t=%s: %s drawn %s, expected %s" % (t, MUSCLE, seen, want))
        reds.append((rows[row, act_col], seen[0]))
    # Between the two times the hand moved on screen, and redness followed the activation.
    moved = np.linalg.norm(hands[1] - hands[0])
    print("hand moved %.1f px; %s red %.3f -> %.3f as activation %.4f -> %.4f" %
          (moved, MUSCLE, reds[0][1], reds[1][1], reds[0][0], reds[1][0]))
    if moved < 10:
        failures.append("the hand moved only %.1f px between the times" % moved)
    if (reds[1][1] - reds[0][1]) * (reds[1][0] - reds[0][0]) <= 0:
        failures.append("the muscle's red did not follow its activation")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2], sys.argv[3:]))
