#!/usr/bin/env bash
# bench/pole_ideal_bound.py (docs/closed_loop.md, "What the targets ask of any controller") on
# a few samples: the ideal hand's fast angle loop holds the pole within 0.5 deg in 1 s while the
# hand drifts more than a metre in 10 s, and both families report their best samples.
set -euo pipefail
py=/usr/bin/python3
"$py" -c 'import numpy, scipy' || { echo "need python3-numpy and python3-scipy for $py"; exit 1; }
out=$("$py" "$SINEW_SOURCE_DIR/bench/pole_ideal_bound.py" --samples 12 --tuning-seeds 1-10 \
  --validation-seeds 11-20 --hand-limit 0.3)
echo "$out"
echo "$out" | "$py" -c '
import re, sys
text = sys.stdin.read()
m = re.search(r"angle loop alone.*tuning ([0-9.]+) / ([0-9.]+) / ([0-9.]+) deg, hand ([0-9.]+) m", text)
assert m, "no line for the angle loop alone"
median, p95, worst, hand = map(float, m.groups())
assert worst < 0.5, "the angle loop alone leans %g deg" % worst
assert hand > 1.0, "without a hand loop the hand stays within %g m" % hand
for family in ("lqr", "outer"):
    assert re.search(r"^%s: 12 samples, [0-9]+ balanced" % family, text, re.M), family
print("ok: angle loop %.3f deg worst, hand %.2f m" % (worst, hand))
'
