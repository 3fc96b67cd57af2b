#!/usr/bin/python3
"""The Tobin clot (paper Section 3.6) described two ways (issue: patient-specific scenes): the analytic shapes
(the clot as the intersection of two cylinders, the wall anchors outside an analytic cylinder) against what a
user's own case gives (the clot from an STL that gmsh writes of the same intersection, benchmarks/tobin/clot_stl.py,
and the anchors from the CFD mesh's own wall patch, walls[].patches), and the two mixed. The main job's case:
d_p 0.8 mm, 5,760 cells, k_a 4 kPa, 5 L/min, run until the clot has left through the outlet.

Prints, per description: particles and whether the set equals the analytic one, anchors (common with the
analytic set, only here, only there, and how far the differing ones lie from the analytic cylinder), wall
particles, the detachment time, the first and last exit times, and the wall time.

usage: two_descriptions.py [--out DIR]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import tobin  # noqa: E402

CASES = [("analytic", []), ("clot STL", ["--clot-stl"]), ("mesh wall", ["--wall-from-mesh"]),
         ("mesh wall + clot STL", ["--wall-from-mesh", "--clot-stl"])]
COMMON = ["--ka", "4e3", "--flow", "5", "--dp", "0.8e-3", "--n", "8", "--dx", "1e-3", "--courant", "0.8",
          "--t-end", "0.15", "--output-interval", "0.005", "--stop-when", "bodies_left"]


def run(out, flags):
    t0 = time.time()
    p = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "tobin.py"), *COMMON, *flags, "--out", out],
                       capture_output=True, text=True, env={**os.environ, "TFSI_QUIET": "1"})
    if p.returncode != 0:
        sys.exit(f"tobin.py {' '.join(flags)} failed:\n{p.stdout[-1500:]}\n{p.stderr[-1500:]}")
    name = "tobin_ka4k_5" + "".join({"--wall-from-mesh": "_meshwall", "--clot-stl": "_stl"}[f] for f in flags)
    return os.path.join(out, name), time.time() - t0


def read(run_dir):
    name = os.path.basename(run_dir)
    with h5py.File(os.path.join(run_dir, "output", f"{name}.h5"), "r") as f:
        first = f["steps"][sorted(f["steps"].keys())[0]]
        x = first["position"][:]
        anchors = f["anchors"]["position"][:] if "anchors" in f else np.zeros((0, 3))
    summary = json.load(open(os.path.join(run_dir, "output", f"{name}_summary.json")))
    log = open(os.path.join(run_dir, "log.tfsi")).read()
    m = re.search(r"(\d+) wall particles", log)
    dropped = re.search(r"(\d+) anchor site\(s\) hold particles", log)
    return dict(x=x, anchors=anchors, summary=summary, wall_particles=int(m.group(1)) if m else -1,
                dropped=int(dropped.group(1)) if dropped else 0)


def as_set(points, d):
    return {tuple(np.round(p / d - 0.5).astype(int)) for p in points}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(tobin.fc.REPO, "build", "benchmarks", "tobin_two"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    d = 0.8e-3
    rows = []
    for label, flags in CASES:
        r, wall = run(a.out, flags)
        rows.append((label, read(r), wall))
    ref = rows[0][1]
    ref_p, ref_a = as_set(ref["x"], d), as_set(ref["anchors"], d)
    print(f"{'description':22s} {'particles':>9s} {'same set':>8s} {'anchors':>7s} {'common':>7s} {'only here':>9s} "
          f"{'only ref':>8s} {'|r - R| of differing, mm':>25s} {'dropped':>7s} {'wall p.':>7s} {'t_det s':>7s} "
          f"{'exit s':>13s} {'wall s':>6s}")
    for label, r, wall in rows:
        p, an = as_set(r["x"], d), as_set(r["anchors"], d)
        here, there = an - ref_a, ref_a - an
        diff = np.array([((np.array(k) + 0.5) * d) for k in (here | there)]) if (here | there) else np.zeros((0, 3))
        dev = np.abs(np.hypot(diff[:, 1], diff[:, 2]) - tobin.R) * 1e3 if len(diff) else np.zeros(0)
        s, b = r["summary"], r["summary"]["exits"]["bodies"][0]
        span = f"{dev.min():.2f}-{dev.max():.2f}" if len(dev) else "-"
        print(f"{label:22s} {len(p):9d} {str(p == ref_p):>8s} {len(an):7d} {len(an & ref_a):7d} {len(here):9d} "
              f"{len(there):8d} {span:>25s} {r['dropped']:7d} {r['wall_particles']:7d} {s['detach_time']:7.4f} "
              f"{b['first_exit_time']:6.4f}-{b['left_at']:6.4f} {wall:6.0f}")
    print("\n# anchors: lattice points beyond the wall within 3 d_p; analytic: of an inside lattice point of the cylinder,"
          "\n# mesh: of the wall patch's faces (a 32-gon at this resolution, its chords up to 0.03 mm inside the"
          "\n# cylinder); 'dropped': anchor sites holding clot particles (the analytic clot reaches past the faceted wall).")


if __name__ == "__main__":
    main()
