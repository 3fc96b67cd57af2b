#!/usr/bin/python3
"""A stand-in for a coupled run in the sweep test: Q_det(k_a, d_p) from a closed form, written like tobin.py --json.

Q_det = 3.5 + 2 log10(ka / 1e3) + 100 dp [L/min] on the ramp (51) (4 L/min, +0.25 per 0.1 s from 0.2 s to 5.5 at
0.8 s); below 4 L/min it detaches at once (t = 0.01 s, Q = 4), above 5.5 it stays attached. Every call appends a
line to --count; --fail-if FILE makes it fail while FILE exists.
"""
import argparse
import json
import math
import os
import sys

ap = argparse.ArgumentParser()
ap.add_argument("--ka", type=float, required=True)
ap.add_argument("--dp", type=float, default=0.0)
ap.add_argument("--result", required=True)
ap.add_argument("--count", required=True)
ap.add_argument("--fail-if", default="")
a = ap.parse_args()
with open(a.count, "a") as f:
    f.write(f"{a.ka} {a.dp}\n")
if a.fail_if and os.path.exists(a.fail_if):
    sys.exit(1)
q = 3.5 + 2.0 * math.log10(a.ka / 1e3) + 100.0 * a.dp
if q > 5.5:
    t, qd = -1.0, float("nan")
elif q <= 4.0:
    t, qd = 0.01, 4.0
else:
    t, qd = 0.2 + (q - 4.0) / 0.25 * 0.1, q
json.dump([dict(t_detach=t, q_detach=qd, dg_final=0.95 if t > 0 else 0.1)], open(a.result, "w"))
