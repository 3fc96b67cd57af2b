#!/usr/bin/python3
"""Engine tests on the fluid dummy (no OpenFOAM): the real tfsi-engine against tfsi-fluid-dummy, a synthetic
Cartesian mesh with a prescribed shear flow, launched as one MPMD job by mpirun.

Scenarios (one per ctest test):
  ranks       a deformable block adhering to the floor, sheared by the flow: the particle outputs with M = 1, 2
              and 3 engine ranks (and F = 2 fluid ranks) agree to round-off (|dx| < 1e-12 m, |dv| < 1e-9 max |v|:
              the pMesh of each engine rank sums its cells' weights in its own order);
  reaction    the same with the reaction force (internal fluid rigid, relaxation): M = 1 and 3 agree to round-off,
              the run is stable and the block moves downstream;
  restart     a run to 0.2 s, and a run to 0.1 s continued with --restart to 0.2 s: every particle output and
              every coupling CSV row bit for bit the same;
  regroup     a free block carried across the mesh: it leaves its announced box (regroups happen), and a regroup
              after every step gives the same particles to round-off (each pMesh sums its own cells);
  guards      a particle pushed out of the mesh (exit 7), sub-steps above pd.max_substeps, a speed above
              pd.max_speed, kinetic energy above its bound (exit 6): each ends the job promptly, non-zero,
              naming the reason, with a readable last output;
  faults      a fluid that aborts, and an engine that throws, end the whole job promptly with the reason;
  outflow     a free block carried through the outlet: exit 0, every particle recorded once (time, place, patch)
              in the summary and the particle file, the run ends early with run.stop_when bodies_left, the
              outputs before the end equal a run to the end time bit for bit, and a restart taken while the block
              was leaving continues it bit for bit;
  wall        the same block pushed through a wall instead (an outlet elsewhere): the job fails (exit 7) naming
              the particle;
  bodies      a static body outside the mesh, one filling it, a prescribed body that moves out of it (exit 7),
              and a fluid whose time step changes (exit 3): each refused with a message that names it;
  patch_walls the adhering block with its wall made of the mesh's wall patch (walls[].patches) instead of an
              analytic fluid_region: the same anchors and the same run to round-off; an unknown patch is refused
              (exit 2) naming the mesh's wall patches;
  remesh      the free block carried across a mesh that changes every 5 steps between the grid and one twice as fine
              (as adaptive refinement does; F = 2, M = 2): the engine regroups on every new mesh, the solid volume
              the fluid sees, sum alpha_s V, is that of the fixed grid at every step (to 1e-9), and the block moves
              as on the fixed grid (to 2 % of its travel);
  interrupt   SIGTERM to the engine mid-run: the fluid is asked to write and stop, the engine writes a final
              checkpoint there and exits 143; the run continued from it equals the uninterrupted run bit for bit.

usage: dummy_test.py --bin BUILD/bin --work DIR SCENARIO
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np
import yaml

failures = []


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


DP = 0.02
MESH = ["--lo", "0", "0", "0", "--hi", "0.4", "0.2", "0.2", "--cells", "20", "10", "10"]


def config(name, **changes):
    """A soft block on the floor z = 0 of the dummy's box, adhering to anchors below it."""
    c = {
        "version": 1,
        "run": {"name": name, "output_dir": "output", "progress": "off", "output_interval": 0.05},
        "fluid": {"rho": 1000},
        "particles": {"spacing": DP},
        "pd": {"damping": 0, "courant": 0.01, "stability": 1.0},
        "coupling": {"active_margin": 2 * DP, "solid_force": "slip"},
        "walls": [{"name": "floor", "fluid_region": {"type": "box", "min": [-1, -1, 0], "max": [1, 1, 1]},
                   "region": {"type": "box", "min": [0.02, 0.02, -0.1], "max": [0.3, 0.18, 0.0]}}],
        "bodies": [{"name": "block", "kind": "deformable",
                    "shape": {"type": "box", "min": [0.1, 0.06, 0.0], "max": [0.2, 0.14, 0.06]},
                    "material": {"law": "ogden", "mu": 200, "beta": 7, "kappa": 5000, "rho": 1000,
                                 "adhesion": 2000, "adhesion_onset": 1.03, "adhesion_break": 1.05}}],
    }
    for key, value in changes.items():
        section, _, leaf = key.partition(".")
        if leaf:
            c.setdefault(section, {})[leaf] = value
        else:
            c[section] = value
    return c


def launch(bin_dir, work, name, cfg, nf=1, nm=1, end=0.2, start=0.0, restart=False, dummy=(), env=None,
           timeout=120, fresh=True):
    run = os.path.join(work, name)
    if fresh:
        shutil.rmtree(run, ignore_errors=True)
    os.makedirs(run, exist_ok=True)
    path = os.path.join(run, "run.yaml")
    yaml.safe_dump(cfg, open(path, "w"))
    mpi = ["mpirun", "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    cmd = mpi + ["-np", str(nf), os.path.join(bin_dir, "tfsi-fluid-dummy"), *MESH, "--dt", "0.002", "--start", str(start),
                 "--end", str(end), "--write-interval", "0.05", "--flow", "0.05", "0", "0", "--shear", "2",
                 "--ramp", "0.05", "--state-dir", run, *dummy,
                 ":", "-np", str(nm), os.path.join(bin_dir, "tfsi-engine"), "run", path] + (["--restart"] if restart else [])
    t0 = time.time()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})})
    except subprocess.TimeoutExpired:
        check(False, f"{name}: the job ends within {timeout} s")
        return None, timeout, run
    open(os.path.join(run, "log"), "a").write(p.stdout + p.stderr)
    return p, time.time() - t0, run


def outputs(run, name):
    """Every particle output: (time, {field: array ordered by id})."""
    out = []
    with h5py.File(os.path.join(run, "output", f"{name}.h5"), "r") as f:
        for k in sorted(f["steps"].keys()):
            s = f["steps"][k]
            o = np.argsort(s["id"][:])
            out.append((float(s.attrs["time"]), {d: s[d][:][o] for d in s}))
    return out


def same_outputs(a, b):
    """Every field bit for bit; the times (and the detachment times) to 1e-14 s: a restarted clock starts from the
    checkpoint's rounded time, as OpenFOAM's restarts from its time directory's name."""
    if len(a) != len(b):
        return False
    def same(d, x, y):  # detach_time holds times too
        return np.allclose(x, y, rtol=0, atol=1e-14) if d == "detach_time" else np.array_equal(x, y)
    return all(abs(ta - tb) <= 1e-14 and fa.keys() == fb.keys() and all(same(d, fa[d], fb[d]) for d in fa)
               for (ta, fa), (tb, fb) in zip(a, b))


def ok(p, what):
    check(p is not None and p.returncode == 0, f"{what}: the job exits 0" +
          ("" if p is None or p.returncode == 0 else f" (status {p.returncode}: {p.stderr.strip()[-400:]})"))
    return p is not None and p.returncode == 0


def scenario_ranks(b, work):
    runs = {}
    for nf, nm in [(1, 1), (1, 2), (1, 3), (2, 2)]:
        p, wall, run = launch(b, work, f"ranks_f{nf}_m{nm}", config("block"), nf=nf, nm=nm)
        print(f"F = {nf}, M = {nm}: {wall:.1f} s")
        if not ok(p, f"F = {nf}, M = {nm}"):
            return
        runs[(nf, nm)] = outputs(run, "block")
    ref = runs[(1, 1)]
    disp = np.abs(ref[-1][1]["displacement"]).max()
    check(disp > 1e-4, f"the block deforms under the flow (max displacement {disp:.3g} m)")
    vmax = max(np.abs(f["velocity"]).max() for _, f in ref)
    for key, o in runs.items():
        if key == (1, 1):
            continue
        check(len(o) == len(ref) and all(ta == tb for (ta, _), (tb, _) in zip(ref, o)), f"F, M = {key}: the same output times")
        dx = max(np.abs(fa["position"] - fb["position"]).max() for (_, fa), (_, fb) in zip(ref, o))
        dv = max(np.abs(fa["velocity"] - fb["velocity"]).max() for (_, fa), (_, fb) in zip(ref, o))
        check(dx < 1e-12 and dv < 1e-9 * vmax,
              f"F = {key[0]}, M = {key[1]}: every output equals M = 1 to round-off (|dx| {dx:.2g} m, |dv| {dv:.2g} m/s)")


def scenario_reaction(b, work):
    cfg = config("block", coupling={"active_margin": 2 * DP, "solid_force": "reaction"})
    res = {}
    for nm in (1, 3):
        p, wall, run = launch(b, work, f"reaction_m{nm}", cfg, nm=nm)
        if not ok(p, f"reaction M = {nm}"):
            return
        res[nm] = outputs(run, "block")
    a, c = res[1][-1][1], res[3][-1][1]
    dx = np.abs(a["position"] - c["position"]).max()
    vmax = np.abs(a["velocity"]).max()
    check(dx < 1e-12, f"reaction force: M = 3 equals M = 1 to round-off (max |dx| {dx:.3g} m)")
    check(np.isfinite(a["position"]).all() and vmax < 0.2, f"stable (max |v| {vmax:.3g} m/s)")
    check(a["displacement"][:, 0].mean() > 0, "the block is pushed downstream (+x)")


def scenario_restart(b, work):
    cfg = config("block", **{"run": {"name": "block", "output_dir": "output", "progress": "off",
                                     "output_interval": 0.02}})
    cfg["bodies"][0]["material"].update({"damage_onset": 1.01, "damage_break": 1.04})
    p, _, full = launch(b, work, "restart_full", cfg, end=0.2)
    if not ok(p, "uninterrupted run"):
        return
    p, _, half = launch(b, work, "restart_half", cfg, end=0.1)
    if not ok(p, "run to 0.1 s"):
        return
    p, _, half = launch(b, work, "restart_half", cfg, end=0.2, start=0.1, restart=True, fresh=False)
    if not ok(p, "--restart from 0.1 s"):
        return
    log = open(os.path.join(half, "log")).read()
    check("restart from" in log, "the engine names the checkpoint it restarted from")
    a, c = outputs(full, "block"), outputs(half, "block")
    check(same_outputs(a, c), f"every particle output ({len(a)}) equals the uninterrupted run's bit for bit")
    ca = open(os.path.join(full, "output", "block_coupling.csv")).read()
    cb = open(os.path.join(half, "output", "block_coupling.csv")).read()
    check(ca == cb, f"every coupling CSV row equal ({len(ca.splitlines())} vs {len(cb.splitlines())} lines)")
    check(a[-1][1]["damage"].max() > 0 or np.abs(a[-1][1]["velocity"]).max() > 1e-3,
          "the state evolves (damage or motion), so the comparison means something")


def scenario_regroup(b, work):
    # A free block (no walls) carried downstream faster than its margin per output.
    cfg = config("free", walls=[])
    cfg["bodies"][0]["material"]["adhesion"] = 0
    res = {}
    for every in (False, True):
        p, _, run = launch(b, work, f"regroup_{int(every)}", cfg, end=0.3, dummy=["--flow", "0.4", "0", "0"],
                           env={"TFSI_TEST_REGROUP_EVERY_STEP": "1"} if every else None)
        if not ok(p, f"regroup every step {every}"):
            return
        res[every] = (outputs(run, "free"), open(os.path.join(run, "log")).read())
    import re
    regroups = len(re.findall(r"\] regroup \d+", res[False][1]))
    check(regroups > 2, f"the moving block triggers regroups ({regroups})")
    a, c = res[False][0][-1][1], res[True][0][-1][1]
    dx = np.abs(a["position"] - c["position"]).max()
    check(dx < 1e-12, f"a regroup after every step gives the same particles to round-off (max |dx| {dx:.3g} m)")
    moved = a["displacement"][:, 0].mean()
    check(moved > 2 * DP, f"the block travelled {moved:.3g} m downstream")


def coupling_rows(run, name):
    import csv
    return list(csv.DictReader(open(os.path.join(run, "output", f"{name}_coupling.csv"))))


def scenario_remesh(b, work):
    cfg = config("free", walls=[])
    cfg["bodies"][0]["material"]["adhesion"] = 0
    res = {}
    for every in (0, 5):
        p, _, run = launch(b, work, f"remesh_{every}", cfg, nf=2, nm=2, end=0.3, dummy=["--flow", "0.4", "0", "0"] +
                           (["--remesh-every", str(every)] if every else []))
        if not ok(p, f"remesh every {every or 'never'}"):
            return
        res[every] = (outputs(run, "free"), coupling_rows(run, "free"), open(os.path.join(run, "log")).read())
    rows, log = res[5][1], res[5][2]
    cells = [float(r["fluid_cells"]) for r in rows]
    changes = sum(1 for a, c in zip(cells, cells[1:]) if a != c)
    check(set(cells) == {2000.0, 16000.0} and changes >= 25,
          f"the fluid mesh alternates between 2,000 and 16,000 cells ({changes} changes over {len(rows)} steps)")
    check("the fluid mesh changed (1)" in log, "the engine reports the first mesh changes")
    # The row of step k carries the fluid's sum over the fields of step k - 1's answer, each on the mesh it was
    # computed for (the dummy moves the fields to a new mesh before the exchange): compared with the fixed grid's.
    moving = [float(r["solid_volume"]) for r in rows[1:]]
    fixed = [float(r["solid_volume"]) for r in res[0][1][1:]]
    worst = max(abs(v - w) / w for v, w in zip(moving, fixed))
    check(len(moving) == len(fixed) and worst < 1e-9,
          f"sum alpha_s V on the changing mesh = on the fixed grid, step by step across {changes} changes "
          f"(largest relative difference {worst:.2e}; {fixed[0]:.6g} m^3 at the start)")
    a, c = res[0][0][-1][1], res[5][0][-1][1]
    travel = a["displacement"][:, 0].mean()
    diff = np.abs(a["displacement"] - c["displacement"]).max()
    check(travel > 2 * DP and diff < 0.02 * travel,
          f"the block travels as on the fixed grid ({travel:.4g} m; largest difference {diff:.3g} m)")


def scenario_guards(b, work):
    base = config("guard")
    cases = {
        # No walls, a fast flow toward x = 0.4: the block leaves the mesh.
        "outside": (dict(base, walls=[]), ["--flow", "1.5", "0", "0"], 7, "has left the fluid domain"),
        "substeps": (dict(base, pd=dict(base["pd"], max_substeps=1)), [], 6, "pd.max_substeps = 1"),
        "speed": (dict(base, pd=dict(base["pd"], max_speed=1e-4)), [], 6, "pd.max_speed"),
        "kinetic_energy": (dict(base, pd=dict(base["pd"], max_kinetic_energy=1e-30)), [], 6, "pd.max_kinetic_energy"),
    }
    for name, (cfg, dummy, code, reason) in cases.items():
        cfg = dict(cfg)
        if name == "outside":
            cfg["bodies"] = [dict(cfg["bodies"][0], material=dict(cfg["bodies"][0]["material"], adhesion=0))]
        p, wall, run = launch(b, work, f"guard_{name}", cfg, end=1.0, dummy=dummy)
        if p is None:
            continue
        text = p.stdout + p.stderr
        print(f"guard {name}: status {p.returncode}, {wall:.1f} s")
        check(p.returncode == code, f"guard {name}: exit status {code} ({p.returncode})")
        check(reason in text and "FATAL" in text, f"guard {name}: the message names the reason ('{reason}')")
        check(wall < 60, f"guard {name}: the job ends promptly ({wall:.1f} s)")
        if name == "outside":
            check("particle " in text and "body 'block'" in text, "guard outside: the message names the particle")
        with h5py.File(os.path.join(run, "output", "guard.h5"), "r") as f:
            check(len(f["steps"]) >= 1, f"guard {name}: the particle output stays readable ({len(f['steps'])} outputs)")


def scenario_faults(b, work):
    p, wall, _ = launch(b, work, "fault_fluid", config("fault"), end=1.0, dummy=["--fail-step", "10"])
    check(p is not None and p.returncode != 0 and "fault injected by --fail-step" in p.stderr,
          f"a fluid that aborts ends the job, non-zero, with its reason ({p.returncode if p else '-'})")
    check(wall < 30, f"... promptly ({wall:.1f} s)")
    p, wall, _ = launch(b, work, "fault_engine", config("fault"), end=1.0, env={"TFSI_FAULT_ENGINE_STEP": "10"})
    check(p is not None and p.returncode != 0 and "fault injected by TFSI_FAULT_ENGINE_STEP" in p.stderr,
          f"an engine that throws ends the job, non-zero, with its reason ({p.returncode if p else '-'})")
    check(wall < 30, f"... promptly ({wall:.1f} s)")


def exits_table(run, name):
    with h5py.File(os.path.join(run, "output", f"{name}.h5"), "r") as f:
        if "exits" not in f:
            return None
        g = f["exits"]
        return {d: g[d][:] for d in g}


def scenario_outflow(b, work):
    import json
    cfg = config("clot", walls=[])
    cfg["bodies"][0]["material"]["adhesion"] = 0
    cfg["run"]["output_interval"] = 0.02
    flow = ["--flow", "1.0", "0", "0", "--outlet", "x+"]
    until_end = dict(cfg, run=dict(cfg["run"], stop_when="end_time"))
    early = dict(cfg, run=dict(cfg["run"], stop_when="bodies_left"))
    p, _, full = launch(b, work, "outflow_end", until_end, end=0.6, dummy=flow)
    if not ok(p, "outflow, run to the end time"):
        return
    p, _, stop = launch(b, work, "outflow_early", early, end=0.6, dummy=flow)
    if not ok(p, "outflow, stop_when bodies_left"):
        return
    sa = json.load(open(os.path.join(full, "output", "clot_summary.json")))
    sb = json.load(open(os.path.join(stop, "output", "clot_summary.json")))
    body = sb["exits"]["bodies"][0]
    n = body["free_particles"]
    check(n == 60 and body["left"] == n and body["patches"] == {"outlet": n},
          f"every particle of the block left through 'outlet' ({body})")
    check(sb["stopped_by"] == "bodies_left" and sa["stopped_by"] == "end_time", "the summaries say what ended each run")
    check(body["left_at"] is not None and sb["end_time"] < 0.6 and abs(sb["end_time"] - body["left_at"] - 0.002) < 1e-9,
          f"the run ended one step after the last particle left ({body['left_at']} s; end {sb['end_time']} s)")
    check(sa["end_time"] > 0.59, f"the other run went on to the end time ({sa['end_time']} s)")
    frags = sb["fragments"]
    check(len(frags) == 1 and frags[0]["particles"] == n and frags[0]["left"] == n,
          f"the block left as one fragment of {n} particles ({frags})")
    ta, tb = exits_table(full, "clot"), exits_table(stop, "clot")
    check(tb is not None and len(tb["id"]) == n and len(set(tb["id"])) == n, "the particle file's /exits lists each particle once")
    check(tb is not None and (tb["position"][:, 0] > 0.4).all() and np.allclose(tb["patch"], 1),
          "each recorded exit lies beyond the outlet plane x = 0.4")
    order = lambda t: np.argsort(t["id"])  # noqa: E731
    check(ta is not None and tb is not None and all(np.array_equal(ta[k][order(ta)], tb[k][order(tb)]) for k in ta),
          "both runs record the same exits bit for bit")
    oa, ob = outputs(full, "clot"), outputs(stop, "clot")
    check(len(ob) < len(oa) and same_outputs(oa[:len(ob) - 1], ob[:-1]),
          f"the outputs of the stopped run ({len(ob)}) equal the full run's up to its end, bit for bit")
    counts = [len(f["id"]) for _, f in oa]
    check(counts[0] == n and counts[-1] == 0 and all(x >= y for x, y in zip(counts, counts[1:])),
          f"the particles drop out of the outputs as they leave ({counts})")
    # Restart in the middle of the exit: the checkpoint carries who left. A time on both the output (0.02 s) and
    # the checkpoint (0.05 s) grid, so that the run to it writes no output the uninterrupted one does not.
    t_first = body["first_exit_time"]
    t_mid = round(0.1 * math.ceil((t_first + 1e-9) / 0.1), 6)
    p, _, half = launch(b, work, "outflow_half", until_end, end=t_mid, dummy=flow)
    if not ok(p, f"outflow, run to {t_mid} s"):
        return
    left_then = json.load(open(os.path.join(half, "output", "clot_summary.json")))["exits"]["bodies"][0]["left"]
    p, _, half = launch(b, work, "outflow_half", until_end, end=0.6, start=t_mid, restart=True, fresh=False, dummy=flow)
    if not ok(p, f"outflow, --restart from {t_mid} s"):
        return
    check(0 < left_then < n, f"the restart point lies inside the exit ({left_then} of {n} gone at {t_mid} s)")
    oc, tc = outputs(half, "clot"), exits_table(half, "clot")
    check(same_outputs(oa, oc), "the restarted run's outputs equal the uninterrupted run's bit for bit")
    check(tc is not None and all(np.array_equal(ta[k][order(ta)], tc[k][order(tc)]) for k in ta if k != "time")
          and np.allclose(ta["time"][order(ta)], tc["time"][order(tc)], rtol=0, atol=1e-14),
          "... and so do its exits (the times to 1e-14 s: the restarted clock)")


def scenario_wall(b, work):
    cfg = config("wall", walls=[])
    cfg["bodies"][0]["material"]["adhesion"] = 0
    p, wall, _ = launch(b, work, "wall", cfg, end=1.0, dummy=["--flow", "0", "1.0", "0", "--outlet", "x+"])
    if p is None:
        return
    text = p.stdout + p.stderr
    check(p.returncode == 7, f"a particle pushed through a wall ends the job with exit 7 ({p.returncode})")
    check("particle " in text and "body 'block'" in text and "not through an exit patch (exits: outlet)" in text,
          "the message names the particle, its body and the exits it did not take")
    check(wall < 60, f"promptly ({wall:.1f} s)")


def scenario_bodies(b, work):
    static = {"name": "plate", "kind": "static", "shape": {"type": "box", "min": [0.1, 0.06, 0.02], "max": [0.2, 0.14, 0.06]}}
    cases = {
        "outside": ([dict(static, shape={"type": "box", "min": [0.6, 0.06, 0.02], "max": [0.7, 0.14, 0.06]})], [], 7,
                    "static body 'plate' overlaps no fluid cell at the start"),
        "fills": ([dict(static, shape={"type": "box", "min": [-0.1, -0.1, -0.1], "max": [0.5, 0.3, 0.3]})], [], 7,
                  "static body 'plate' fills the whole fluid domain"),
        "prescribed_leaves": ([dict(static, kind="prescribed", motion={"velocity": [2.0, 0, 0]})], [], 7,
                              "prescribed body 'plate' has left the fluid mesh"),
        "dt_change": (None, ["--dt-change", "20", "2"], 3, "the fluid's time step changed from 0.002 s to 0.004 s"),
    }
    for name, (bodies, dummy, code, reason) in cases.items():
        cfg = config("bodies", walls=[]) if bodies is None else dict(config("bodies", walls=[]), bodies=bodies)
        p, wall, _ = launch(b, work, f"bodies_{name}", cfg, end=0.5, dummy=dummy)
        if p is None:
            continue
        text = p.stdout + p.stderr
        print(f"{name}: status {p.returncode}, {wall:.1f} s")
        check(p.returncode == code and reason in text and "FATAL" in text,
              f"{name}: exit {code} naming it ('{reason}'; got {p.returncode})")


def scenario_patch_walls(b, work):
    import re
    analytic = config("block")
    region = analytic["walls"][0]["region"]
    patches = config("block", walls=[{"name": "floor", "patches": ["walls"], "region": region}])
    res = {}
    for name, cfg in (("analytic", analytic), ("patches", patches)):
        p, _, run = launch(b, work, f"walls_{name}", cfg, end=0.1)
        if not ok(p, f"wall from {name}"):
            return
        m = re.search(r"wall 'floor': (\d+) anchor particles", p.stdout)
        res[name] = (int(m.group(1)) if m else -1, outputs(run, "block"))
    (na, oa), (np_, op) = res["analytic"], res["patches"]
    check(na > 0 and na == np_, f"the same anchor count from the patch's faces as from the fluid_region ({np_} vs {na})")
    dx = max(np.abs(fa["position"] - fb["position"]).max() for (_, fa), (_, fb) in zip(oa, op))
    check(len(oa) == len(op) and dx < 1e-12, f"the same run to round-off (max |dx| {dx:.2g} m)")
    bad = config("block", walls=[{"name": "floor", "patches": ["wal"]}])
    p, _, _ = launch(b, work, "walls_unknown", bad, end=0.1)
    text = (p.stdout + p.stderr) if p else ""
    check(p is not None and p.returncode == 2 and "no wall patch 'wal' (its wall patches: walls)" in text,
          "an unknown patch is refused with exit 2 naming the mesh's wall patches")


def scenario_interrupt(b, work):
    import signal
    import subprocess as sp
    cfg = config("block")
    cfg["run"]["output_interval"] = 0.02
    p, _, full = launch(b, work, "interrupt_full", cfg, end=0.4)
    if not ok(p, "uninterrupted run"):
        return
    run = os.path.join(work, "interrupt_half")
    shutil.rmtree(run, ignore_errors=True)
    os.makedirs(run)
    path = os.path.join(run, "run.yaml")
    yaml.safe_dump(cfg, open(path, "w"))
    mpi = ["mpirun", "--oversubscribe"] + (["--allow-run-as-root"] if os.geteuid() == 0 else [])
    # A slowed-down fluid (a sleep per step would need an option; instead a finer mesh) so the signal lands mid-run.
    cmd = mpi + ["-np", "1", os.path.join(b, "tfsi-fluid-dummy"), *MESH, "--dt", "0.002", "--end", "0.4",
                 "--write-interval", "0.05", "--flow", "0.05", "0", "0", "--shear", "2", "--ramp", "0.05",
                 "--state-dir", run, ":", "-np", "1", os.path.join(b, "tfsi-engine"), "run", path]
    log = open(os.path.join(run, "log"), "w")
    job = sp.Popen(cmd, stdout=log, stderr=sp.STDOUT)
    deadline = time.time() + 60
    h5 = os.path.join(run, "output", "block.h5")
    while time.time() < deadline and job.poll() is None:  # wait for a few outputs
        time.sleep(0.05)
        try:
            with h5py.File(h5, "r") as f:
                if len(f["steps"]) >= 4:
                    break
        except (OSError, KeyError):
            pass
    engine = sp.run(["pgrep", "-f", f"^{os.path.join(b, 'tfsi-engine')} run {path}"], capture_output=True,
                    text=True).stdout.split()
    check(job.poll() is None and len(engine) == 1, "the job is running when the signal is sent")
    for pid in engine:
        os.kill(int(pid), signal.SIGTERM)
    t0 = time.time()
    rc = job.wait(timeout=60)
    text = open(os.path.join(run, "log")).read()
    print(f"interrupted: mpirun status {rc}, {time.time() - t0:.1f} s after SIGTERM")
    check(rc != 0 and "SIGTERM received" in text and "interrupted by SIGTERM" in text,
          f"the engine notes SIGTERM, the job ends non-zero ({rc})")
    import re
    m = re.search(r"interrupted by SIGTERM at t = ([0-9.e-]+) s", text)
    t_stop = float(m.group(1)) if m else -1
    check(f"checkpoint at t = {t_stop:.9g} s" in text, "the engine checkpointed the stop time")
    check(t_stop > 0 and abs(t_stop / 0.002 - round(t_stop / 0.002)) < 1e-6 and t_stop < 0.4,
          f"a final checkpoint at the time the fluid wrote on being asked to stop (t = {t_stop} s)")
    state = os.path.join(run, f"state_0_{t_stop:.9g}.bin")
    check(os.path.exists(state), "the fluid wrote its coupling fields there")
    p, _, _ = launch(b, work, "interrupt_half", cfg, end=0.4, start=t_stop, restart=True, fresh=False)
    if not ok(p, f"--restart from the final checkpoint (t = {t_stop} s)"):
        return
    a, c = outputs(full, "block"), outputs(run, "block")
    # The interrupted run wrote a final output at t_stop, off the output grid: compare on the grid.
    on_grid = [o for o in c if abs(o[0] / 0.02 - round(o[0] / 0.02)) < 1e-6]
    check(same_outputs(a, on_grid), f"the continued run's outputs ({len(on_grid)} on the grid) equal the uninterrupted run's")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", required=True, help="the build's bin/ folder (tfsi-engine, tfsi-fluid-dummy)")
    ap.add_argument("--work", required=True)
    ap.add_argument("scenario", choices=["ranks", "reaction", "restart", "regroup", "guards", "faults", "outflow", "wall",
                                         "bodies", "interrupt", "patch_walls", "remesh"])
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    globals()["scenario_" + a.scenario](a.bin, a.work)
    print("FAILED: " + "; ".join(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
