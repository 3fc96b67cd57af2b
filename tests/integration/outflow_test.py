#!/usr/bin/python3
"""An embolized clot leaves through the outlet (paper Section 3.6, the main job's case): the coupled job
(pimpleFoam : tfsi-engine) ends with exit 0, records when and where each particle left, and the particles'
output before they left is unchanged by the exit.

Two runs of the coarse Tobin clot (d_p 0.8 mm, k_a 4 kPa, 5 L/min): one with run.stop_when bodies_left, one to
the end time. Checks: both exit 0; the summary records every free particle as gone through 'outlet' with its
first and last exit times, after the detachment, and the particle file's /exits lists each particle once beyond
the outlet plane; every particle is in every output up to its exit time and in none after; the first run ends one
step after the last particle left; and its outputs equal the other run's at every common time bit for bit.

With --through-wall instead: the same clot with anchors on the lower half of the tube wall only; the reaction force
lifts the detached clot to the top, and with nothing to collide with there it is pushed through the upper wall.
Checks: the job ends non-zero (exit 7) promptly, the message names the particle, its body, where it is (outside
the tube) and that it did not leave through an exit patch, and the particle output stays readable.

usage: outflow_test.py --tfsi build/bin/tfsi --work DIR [--through-wall]
"""
import argparse
import json
import os
import shutil
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "benchmarks", "tobin"))
sys.path.insert(0, os.path.join(REPO, "benchmarks", "common"))
import foamcase as fc  # noqa: E402
import tobin  # noqa: E402

failures = []


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


def run(work, name, stop_when, t_end=0.11, lower_anchors_only=False):
    src = os.path.join(work, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    dp, n, dx, ka = 0.8e-3, 8, 1e-3, 4e3
    table = tobin.flow_table("5", t_end, 0.02)
    dt = 5e-4
    tobin.make_case(os.path.join(src, "case"), n, dx, t_end, dt, 0.005, table)
    config = os.path.join(src, "run.yaml")
    tobin.make_config(config, "clot", dp, ka, 0.005, 1.0, stop_when=stop_when)
    out = os.path.join(work, name)
    shutil.rmtree(out, ignore_errors=True)
    if lower_anchors_only:
        import subprocess
        import yaml
        c = yaml.safe_load(open(config))
        c["walls"][0]["region"]["max"][2] = 0.0  # no anchors above z = 0
        yaml.safe_dump(c, open(config, "w"))
        t0 = time.time()
        p = subprocess.run([fc.TFSI, "run", "-o", out, os.path.join(src, "case"), config], capture_output=True, text=True)
        return p, time.time() - t0, out
    wall = fc.run_tfsi(os.path.join(src, "case"), config, out)
    print(f"{name}: {wall:.1f} s", flush=True)
    return out


def outputs(out):
    res = []
    with h5py.File(os.path.join(out, "output", "clot.h5"), "r") as f:
        for k in sorted(f["steps"].keys()):
            s = f["steps"][k]
            o = np.argsort(s["id"][:])
            res.append((float(s.attrs["time"]), {d: s[d][:][o] for d in s}))
        g = f["exits"]
        exits = {d: g[d][:] for d in g}
    return res, exits


def through_wall(work):
    import re
    p, wall, out = run(work, "through_wall", "end_time", t_end=0.12, lower_anchors_only=True)
    text = p.stderr + open(os.path.join(out, "log.tfsi")).read()
    m = re.search(r"particle (\d+) \(body 'clot'\) at \(([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\) m has left the fluid domain", text)
    r = float(np.hypot(float(m.group(3)), float(m.group(4)))) if m else 0.0
    print(f"through the wall: status {p.returncode} after {wall:.1f} s; {m.group(0) if m else '(no message)'}")
    check(p.returncode == 7, f"the job ends with exit 7 ({p.returncode})")
    check(m is not None and r > tobin.R, f"the message names the particle, its body and its place, outside the tube (r = {r * 1e3:.3f} mm)")
    check("not through an exit patch (exits: inlet, outlet)" in text, "... and says it did not leave through an exit patch")
    with h5py.File(os.path.join(out, "output", "clot.h5"), "r") as f:
        check(len(f["steps"]) > 1, f"the particle output stays readable ({len(f['steps'])} outputs)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tfsi", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--through-wall", action="store_true", help="the clot pushed through the upper wall instead")
    a = ap.parse_args()
    fc.TFSI = a.tfsi
    os.makedirs(a.work, exist_ok=True)
    if a.through_wall:
        through_wall(a.work)
        print("FAILED: " + "; ".join(failures) if failures else "all checks passed")
        sys.exit(1 if failures else 0)
    early = run(a.work, "stop_when_left", "bodies_left")  # exits non-zero (SystemExit) if the job fails
    full = run(a.work, "to_end_time", "end_time")
    check(True, "both jobs exit 0")
    s = json.load(open(os.path.join(early, "output", "clot_summary.json")))
    body = s["exits"]["bodies"][0]
    n = body["free_particles"]
    check(body["left"] == n and body["patches"] == {"outlet": n},
          f"every free particle ({n}) left through 'outlet' ({body['patches']})")
    check(s["detach_time"] > 0 and s["detach_time"] < body["first_exit_time"] <= body["left_at"],
          f"detached at {s['detach_time']} s, then left from {body['first_exit_time']} s to {body['left_at']} s")
    check(s["stopped_by"] == "bodies_left" and abs(s["end_time"] - body["left_at"] - 5e-4) < 1e-9,
          f"the run ended one step after the last particle left (end {s['end_time']} s)")
    oa, ea = outputs(early)
    ob, eb = outputs(full)
    exit_time = dict(zip(ea["id"].tolist(), ea["time"].tolist()))
    check(len(exit_time) == n and (ea["position"][:, 0] > tobin.X1 - tobin.R).all(),
          "the particle file's /exits lists each particle once, at the outlet end of the tube")
    ok = True
    for t, f in oa:
        present = set(f["id"].tolist())
        # The output at t was written before the step from t, where a particle found beyond the outlet at t leaves.
        expected = {i for i, te in exit_time.items() if te >= t - 1e-12} | (set(oa[0][1]["id"].tolist()) - set(exit_time))
        ok = ok and present == expected
    check(ok, "every particle is in every output up to its exit time and in none after")
    by_time = {round(t, 9): f for t, f in ob}
    common = [(t, f) for t, f in oa if round(t, 9) in by_time]
    same = all(all(np.array_equal(f[d], by_time[round(t, 9)][d]) for d in f) for t, f in common)
    # All but the last (the final output at the early end, between two output times) are common.
    check(len(common) == len(oa) - 1 and same,
          f"the outputs before the end ({len(common)} of {len(oa)}) equal the run to the end time bit for bit")
    check(all(np.array_equal(ea[d][np.argsort(ea["id"])], eb[d][np.argsort(eb["id"])]) for d in ea),
          "both runs record the same exits")
    print("FAILED: " + "; ".join(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
