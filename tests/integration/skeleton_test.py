#!/usr/bin/python3
"""Integration tests of the coupled MPMD job (pimpleFoam : tfsi-engine) on the skeleton case.

Each scenario launches the real job through build/bin/tfsi and checks what crossed the boundary:
  run        N fluid ranks x M engine ranks (optionally with a regroup phase after every step): exit 0, mesh totals seen by the engine equal the mesh's,
             only the cells near the solid were exchanged, the fluid inside the solid moves with it,
             the HDF5 output holds every output time with the prescribed displacement.
  compare    the fluid velocity after runs with M = 1 and M = 2 engine ranks agrees to solver tolerance.
  fail       an engine that throws mid-run ends the whole job promptly, non-zero, with the reason.
  kill       kill -9 of one engine rank ends the whole job within 10 s, non-zero.
  badconfig  an invalid config is refused with status 2 before anything is written;
  deformable a deformable (NOSB-PD) body gives the same particles and fluid with M = 1 and M = 2;
  transport  the deformable body (rho_s = rho_f) is carried by the cavity vortex, stably, for 3 s.
  restart    a run stopped at 0.2 s and continued with tfsi run --restart equals the uninterrupted one bit for bit.
  sharpening the power, tanh and linear g(alpha_s) of (58) reach the forcing (written g_s = g(alpha_s)).
  fluid_ranks a deformable body with N = 1 and N = 2 fluid ranks: same motion to solver tolerance.
"""
import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
CASE = os.path.join(REPO, "configs", "skeleton", "case")
CONFIG = os.path.join(REPO, "configs", "skeleton", "run.yaml")

failures = []


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what)
    if not cond:
        failures.append(what)


def launch(tfsi, out, nf, nm, case=CASE, config=CONFIG, env=None, timeout=300, extra=()):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [tfsi, "run", "-n", str(nf), "-m", str(nm), "-o", out, "--timeout", str(timeout), *extra, case, config]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, **(env or {})})
    return p, time.time() - t0


def skeleton_case_copy(case, control):
    """A fresh copy of the skeleton case at `case` with the given controlDict entries replaced."""
    shutil.rmtree(case, ignore_errors=True)
    shutil.copytree(CASE, case)
    cd = os.path.join(case, "system", "controlDict")
    text = open(cd).read()
    for key, value in control.items():
        text = re.sub(r"\n" + key + r"\s+[^;]+;", f"\n{key} {value};", text)
    open(cd, "w").write(text)
    return case


def set_gmax(case, gmax):
    """Sets gMax of the case's tfsiDirectForcing fvOption (left out: 0.9 with the reaction force)."""
    fv = os.path.join(case, "constant", "fvOptions")
    text = open(fv).read()
    open(fv, "w").write(text.replace("fields  (U);", f"fields  (U);\n    gMax    {gmax};"))
    return case


def read_internal_vectors(path):
    """internalField of an ASCII OpenFOAM volVectorField (nonuniform or uniform)."""
    text = open(path).read()
    m = re.search(r"internalField\s+nonuniform\s+List<vector>\s*(\d+)\s*\(", text)
    if not m:
        m = re.search(r"internalField\s+uniform\s+\(([^)]*)\)", text)
        return np.array([[float(x) for x in m.group(1).split()]])
    n = int(m.group(1))
    body = text[m.end():]
    vals = re.findall(r"\(([^()]*)\)", body)[:n]
    return np.array([[float(x) for x in v.split()] for v in vals])


def final_velocity(out, nf, t="0.5"):
    case = os.path.join(out, "case")
    if nf == 1:
        return read_internal_vectors(os.path.join(case, t, "U"))
    return np.vstack([read_internal_vectors(os.path.join(case, f"processor{r}", t, "U")) for r in range(nf)])


def final_particles(out, run, *fields):
    """The last particle output of run `run` in `out`: its time and the named fields ordered by particle id."""
    with h5py.File(os.path.join(out, "output", f"{run}.h5"), "r") as f:
        last = f["steps"][sorted(f["steps"].keys())[-1]]
        order = np.argsort(last["id"][:])
        return float(last.attrs["time"]), [last[k][:][order] for k in fields]


def mesh_cells(case):
    owner = open(os.path.join(case, "constant", "polyMesh", "owner")).read()
    return int(re.search(r"nCells:\s*(\d+)", owner).group(1))


def scenario_run(tfsi, work, nf, nm, regroup_every_step=False):
    out = os.path.join(work, f"run_n{nf}_m{nm}")
    p, wall = launch(tfsi, out, nf, nm, env={"TFSI_TEST_REGROUP_EVERY_STEP": "1"} if regroup_every_step else None)
    print(f"run N={nf} M={nm}: status {p.returncode}, {wall:.1f} s")
    check(p.returncode == 0, f"N={nf} M={nm}: the job exits 0 ({p.stderr.strip()[-300:]})")
    if p.returncode != 0:
        return out
    s = json.load(open(os.path.join(out, "output", "skeleton_summary.json")))
    n_cells = mesh_cells(os.path.join(out, "case"))
    check(s["fluid_ranks"] == nf and s["engine_ranks"] == nm, f"N={nf} M={nm}: both sides see the right rank counts")
    check(s["fluid_cells"] == n_cells, f"N={nf} M={nm}: engine saw {s['fluid_cells']} cells, the mesh has {n_cells}")
    check(abs(s["fluid_volume"] - 0.025) < 1e-12,
          f"N={nf} M={nm}: volume sum {s['fluid_volume']!r} equals the mesh volume 1 x 1 x 0.025 m^3")
    check(0 < s["exchanged_cells"] < n_cells // 4,
          f"N={nf} M={nm}: only cells near the solid are exchanged ({s['exchanged_cells']} of {n_cells})")
    check(s["steps"] == 100, f"N={nf} M={nm}: 100 coupled steps ({s['steps']})")
    if regroup_every_step:
        check(s["regroups"] == 101, f"N={nf} M={nm}: a regroup after every step, the last included ({s['regroups']})")
    # The box moves at u_s = (0.1, 0.05, 0) m/s; direct forcing holds the fluid inside it at u_s.
    u_s = math.hypot(0.1, 0.05)
    check(s["solid_cells"] >= 36, f"N={nf} M={nm}: fully solid cells exist ({s['solid_cells']})")
    check(s["solid_slip_final"] < 1e-4 * u_s,
          f"N={nf} M={nm}: max |u - u_s| in the solid = {s['solid_slip_final']:.3g} m/s < 1e-4 |u_s|")
    csv = np.genfromtxt(os.path.join(out, "output", "skeleton_coupling.csv"), delimiter=",", names=True)
    first = csv["solid_slip"][1]
    check(first > s["solid_slip_final"], f"N={nf} M={nm}: the slip decreases ({first:.3g} -> {s['solid_slip_final']:.3g})")
    # Particle output: every output time, displacement = u_s t.
    h5 = os.path.join(out, "output", "skeleton.h5")
    with h5py.File(h5, "r") as f:
        steps = sorted(f["steps"].keys())
        times = [float(f["steps"][k].attrs["time"]) for k in steps]
        check(np.allclose(times, [0, 0.1, 0.2, 0.3, 0.4, 0.5]), f"N={nf} M={nm}: output times {times}")
        last = f["steps"][steps[-1]]
        n = last["position"].shape[0]
        check(n == 64, f"N={nf} M={nm}: 64 particles in the output ({n})")
        disp = last["displacement"][:]
        check(np.allclose(disp, [0.05, 0.025, 0.0], atol=1e-12),
              f"N={nf} M={nm}: displacement at t = 0.5 s is u_s t = (0.05, 0.025, 0) m")
        ids = np.sort(last["id"][:])
        check(np.array_equal(ids, np.arange(64)), f"N={nf} M={nm}: particle ids 0..63 once each")
    log = open(os.path.join(out, "log.tfsi")).read()
    check("coupling.active_margin =" not in log,
          f"N={nf} M={nm}: no active-margin warning with the default margin (2 d_p = 2 cells)")
    # Rank placement and waiting (docs/architecture.md, "How the two sides wait"): more ranks than cores, and
    # no TFSI_MPIRUN_ARGS, adds yield-when-idle without binding, and the coupling's waits back off; else they spin.
    over = nf + nm > os.cpu_count() and not os.environ.get("TFSI_MPIRUN_ARGS")
    launch_line = next((l for l in log.splitlines() if l.startswith("tfsi: mpirun")), "")
    check(("--mca mpi_yield_when_idle 1 --bind-to none" in launch_line) == over,
          f"N={nf} M={nm} on {os.cpu_count()} cores: yield-when-idle {'added' if over else 'not added'} ({launch_line[:120]})")
    if not os.environ.get("TFSI_WAIT_SLEEP_CAP_US"):
        want = "back off with sleeps" if nf + nm > os.cpu_count() else "spin, yielding"
        check(f"coupling waits: {want}" in log, f"N={nf} M={nm}: the engine reports that the waits {want}")
    xdmf = open(os.path.join(out, "output", "skeleton.xdmf")).read()
    check(xdmf.count("<Grid") >= 7, f"N={nf} M={nm}: XDMF sidecar lists the output times")
    return out


def scenario_compare(work, a, b, nf):
    ua, ub = final_velocity(a, nf), final_velocity(b, nf)
    diff = np.abs(ua - ub).max() / np.abs(ua).max()
    print(f"compare: max |U(M=1) - U(M=2)| / max |U| = {diff:.3g}")
    check(diff < 1e-8, f"the fluid velocity does not depend on the engine rank count (rel. diff {diff:.3g} < 1e-8)")


def scenario_deformable(tfsi, work):
    """A deformable (NOSB-PD) block in the cavity flow with M = 1 and M = 2 engine ranks: both runs end
    cleanly and give the same particle states and the same fluid velocity (distribution independence of
    the two-way coupling: DistributedModel ghosts, pMesh partial sums)."""
    config = os.path.join(REPO, "configs", "skeleton", "deformable.yaml")
    states = {}
    for nm in (1, 2):
        out = os.path.join(work, f"deformable_m{nm}")
        p, wall = launch(tfsi, out, 2, nm, config=config)
        print(f"deformable N=2 M={nm}: status {p.returncode}, {wall:.1f} s")
        check(p.returncode == 0, f"deformable M={nm}: the job exits 0 ({p.stderr.strip()[-300:]})")
        if p.returncode != 0:
            return
        _, (x, v) = final_particles(out, "deformable", "position", "velocity")
        states[nm] = (x, v, final_velocity(out, 2))
    (x1, v1, u1), (x2, v2, u2) = states[1], states[2]
    dx = np.abs(x1 - x2).max()
    dv = np.abs(v1 - v2).max() / max(np.abs(v1).max(), 1e-300)
    du = np.abs(u1 - u2).max() / np.abs(u1).max()
    moved = np.abs(v1).max()
    print(f"deformable: M=1 vs M=2: max |dx| = {dx:.3g} m, rel. |dv| = {dv:.3g}, rel. |dU| = {du:.3g}; max |v| = {moved:.3g}")
    check(np.isfinite(x1).all() and moved > 0, "the deformable body moves and stays finite")
    check(dx < 1e-12, f"particle positions do not depend on the engine rank count ({dx:.3g} m)")
    check(dv < 1e-6, f"particle velocities do not depend on the engine rank count (rel. {dv:.3g})")
    check(du < 1e-8, f"the fluid velocity does not depend on the engine rank count (rel. {du:.3g})")


def scenario_deformable_transport(tfsi, work):
    """The soft block (rho_s = rho_f) is carried by the cavity's primary vortex: run 3 s. Below and left
    of the vortex centre (about (0.62, 0.74) at Re = 100) the clockwise circulation moves it towards -x and
    +y; it must stay in the cavity, stay slower than the lid, and barely move out of the plane."""
    case = skeleton_case_copy(os.path.join(work, "case_3s"), {"endTime": 3, "writeInterval": 0.5})
    out = os.path.join(work, "transport")
    p, wall = launch(tfsi, out, 1, 1, case=case, config=os.path.join(REPO, "configs", "skeleton", "deformable.yaml"))
    print(f"deformable transport: status {p.returncode}, {wall:.1f} s")
    check(p.returncode == 0, f"the 3 s deformable run exits 0 ({p.stderr.strip()[-300:]})")
    if p.returncode != 0:
        return
    t, (x, v) = final_particles(out, "deformable", "position", "velocity")
    c, vm = x.mean(0), v.mean(0)
    speed = np.linalg.norm(v, axis=1).max()
    print(f"deformable transport: t = {t}, centroid {c.round(4)}, mean v {vm.round(4)}, max |v| {speed:.3g}, "
          f"max |v_z| {np.abs(v[:, 2]).max():.2g}")
    check(abs(t - 3.0) < 1e-9, "the output reaches t = 3 s")
    check(vm[0] < -0.01 and vm[1] > 0.01, f"the block moves with the clockwise vortex (mean v = {vm[:2].round(4)})")
    check(c[0] < 0.5 and c[1] > 0.65, f"its centroid left (0.5, 0.65) towards -x, +y ({c[:2].round(4)})")
    check(speed < 1.0, f"it stays slower than the lid ({speed:.3g} m/s)")
    check(np.abs(v[:, 2]).max() < 1e-2 * speed, "it barely moves out of the plane of the 2D flow")
    check((x[:, 0] > 0).all() and (x[:, 0] < 1).all() and (x[:, 1] > 0).all() and (x[:, 1] < 1).all(),
          "every particle stays inside the cavity")


def scenario_restart(tfsi, work, solid_force="slip"):
    """Checkpoint/restart (issue 8): a deformable block run 0 -> 0.4 s in one go, and the same run stopped at
    0.2 s and continued with `tfsi run --restart` to 0.4 s (M = 2 engine ranks; tests/pd test_pd_mpi shows
    that a checkpoint restores on any rank count). OpenFOAM writes
    binary fields, so the fluid restarts exactly; the engine restores its checkpoint, so the restarted job
    must reproduce the uninterrupted one bit for bit: particle states, every coupling CSV row, the output
    times."""
    import yaml
    cfg = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cfg["coupling"]["solid_force"] = solid_force
    # Weak bonds: the block, dragged and sheared by the lid's boundary layer, accumulates bond damage, which the
    # checkpoint must carry (anchors and adhesive damage: tests/pd test_pd_checkpoint, test_pd_mpi).
    cfg["bodies"][0]["material"].update({"damage_onset": 1.001, "damage_break": 1.02})
    cfg["bodies"][0]["shape"] = {"type": "box", "min": [0.4, 0.9, 0.0], "max": [0.6, 0.975, 0.025]}  # under the lid
    config = os.path.join(work, "restart.yaml")
    os.makedirs(work, exist_ok=True)
    yaml.safe_dump(cfg, open(config, "w"))
    control = {"writeFormat": "binary", "writeInterval": 0.1}
    full_case = skeleton_case_copy(os.path.join(work, "case_full"), {**control, "endTime": 0.4})
    half_case = skeleton_case_copy(os.path.join(work, "case_half"), {**control, "endTime": 0.2})
    # (with reaction the fvOption caps g at 0.9 by itself: the cases leave gMax out)
    full, half = os.path.join(work, "full"), os.path.join(work, "half")
    p, wall = launch(tfsi, full, 1, 2, case=full_case, config=config)
    check(p.returncode == 0, f"the uninterrupted run exits 0 ({p.stderr.strip()[-300:]})")
    p, wall_half = launch(tfsi, half, 1, 2, case=half_case, config=config)
    check(p.returncode == 0, f"the run to 0.2 s exits 0 ({p.stderr.strip()[-300:]})")
    if failures:
        return
    ck = sorted(os.listdir(os.path.join(half, "output", "checkpoints")))
    check(len(ck) == 2, f"two checkpoints kept (run.checkpoint_keep = 2): {ck}")
    with h5py.File(os.path.join(half, "output", "checkpoints", ck[-1]), "r") as f:
        t_ck = float(f.attrs["time"])
    check(abs(t_ck - 0.2) < 1e-12, f"the last checkpoint is at the last OpenFOAM write time, 0.2 s ({t_ck})")
    cd = os.path.join(half, "case", "system", "controlDict")
    text = open(cd).read()
    open(cd, "w").write(re.sub(r"\nendTime\s+[^;]+;", "\nendTime 0.4;", text))
    # What a run killed while writing a checkpoint leaves (integration.failure.engine_killed): a later, partial
    # file. The restart must not read it, and must remove it.
    stale = os.path.join(half, "output", "checkpoints", ck[-1].split("_checkpoint_")[0] + "_checkpoint_000009999.h5.tmp")
    open(stale, "wb").write(b"\x89HDF\r\n\x1a\n partial")
    cmd = [tfsi, "run", "-n", "1", "-m", "2", "--timeout", "300", "--restart", half]
    r = subprocess.run(cmd, capture_output=True, text=True)
    check(r.returncode == 0, f"tfsi run --restart exits 0 ({r.stderr.strip()[-400:]})")
    if r.returncode != 0:
        return
    log = open(os.path.join(half, "log.tfsi")).read()
    check("restart from" in log, "the engine reports the checkpoint it restarted from")
    check(not os.path.exists(stale) and "interrupted checkpoint write" in log,
          "the restarted run removed the interrupted checkpoint write it found, and said so")

    def state(run):
        with h5py.File(os.path.join(run, "output", "deformable.h5"), "r") as f:
            keys = sorted(f["steps"].keys())
            times = [float(f["steps"][k].attrs["time"]) for k in keys]
            last = f["steps"][keys[-1]]
            o = np.argsort(last["id"][:])
            return times, last["position"][:][o], last["velocity"][:][o], last["damage"][:][o]
    ta, xa, va, da = state(full)
    tb, xb, vb, db = state(half)
    # OpenFOAM restarts its clock from the time directory's name, so its times may differ in the last bit.
    check(len(ta) == len(tb) and np.allclose(ta, tb, rtol=0, atol=1e-14), f"the same output times ({tb})")
    check(np.array_equal(xa, xb) and np.array_equal(va, vb),
          f"particle positions and velocities at 0.4 s equal bit for bit (max |dx| {np.abs(xa - xb).max():.3g} m)")
    check(np.array_equal(da, db) and da.max() > 0, f"the same damage (max {da.max():.3g})")
    ca = open(os.path.join(full, "output", "deformable_coupling.csv")).read().splitlines()
    cb = open(os.path.join(half, "output", "deformable_coupling.csv")).read().splitlines()
    diff = [k for k, (a, b) in enumerate(zip(ca, cb)) if a != b]
    check(len(ca) == len(cb) and not diff,
          f"every coupling CSV row equal ({len(ca)} vs {len(cb)} lines; first difference at line "
          f"{diff[0] if diff else '-'})")
    if diff:
        print("   full: " + ca[diff[0]][:200] + "\n   half: " + cb[diff[0]][:200])
    moved = np.abs(va).max()
    check(moved > 1e-3, f"the block moves (max |v| {moved:.3g} m/s), so the comparison means something")


def read_internal_scalars(path):
    """internalField of an ASCII OpenFOAM volScalarField (nonuniform or uniform)."""
    text = open(path).read()
    m = re.search(r"internalField\s+nonuniform\s+List<scalar>\s*(\d+)\s*\(", text)
    if not m:
        m = re.search(r"internalField\s+uniform\s+([^;]+);", text)
        return np.array([float(m.group(1))])
    n = int(m.group(1))
    return np.array([float(x) for x in text[m.end():].split(")")[0].split()[:n]])


def scenario_sharpening(tfsi, work):
    """The interface sharpening g(alpha_s) of eq. (58) chosen in the YAML reaches the fluid's forcing: for the
    power (m = 2), tanh (alpha_t = 0.4, l_w = 0.1) and linear forms the written g_s equals g(alpha_s) in every
    cell, the partly solid cells see the expected weights, and the solid still holds the fluid."""
    import yaml
    base = yaml.safe_load(open(CONFIG))
    forms = {
        "power": ({"type": "power", "exponent": 2.0}, lambda a: a ** 2.0),
        "tanh": ({"type": "tanh", "threshold": 0.4, "width": 0.1},
                 lambda a: (np.tanh((a - 0.4) / 0.1) + np.tanh(4.0)) / (np.tanh(6.0) + np.tanh(4.0))),
        "none": ({"type": "none"}, lambda a: a),
    }
    for name, (spec, g) in forms.items():
        cfg = dict(base)
        cfg["forcing"] = dict(base.get("forcing") or {}, sharpening=spec)
        path = os.path.join(work, f"sharpen_{name}.yaml")
        os.makedirs(work, exist_ok=True)
        yaml.safe_dump(cfg, open(path, "w"))
        out = os.path.join(work, name)
        p, wall = launch(tfsi, out, 1, 1, config=path)
        check(p.returncode == 0, f"sharpening {name}: the job exits 0 ({p.stderr.strip()[-300:]})")
        if p.returncode != 0:
            continue
        # At 0.3 s the box (moving 0.1, 0.05 m/s) sits off the 0.025 m cell grid: its edge cells are partly solid.
        a = read_internal_scalars(os.path.join(out, "case", "0.3", "alpha_s"))
        gs = read_internal_scalars(os.path.join(out, "case", "0.3", "g_s"))
        partial = (a > 1e-6) & (a < 1 - 1e-6)
        err = np.abs(gs - g(a)).max()
        print(f"sharpening {name}: {partial.sum()} partly solid cells, max |g_s - g(alpha_s)| = {err:.3g}")
        check(partial.sum() > 10, f"sharpening {name}: the interface has partly solid cells ({partial.sum()})")
        check(err < 1e-8, f"sharpening {name}: g_s = g(alpha_s) of (58) in every cell (max error {err:.3g})")
        check(np.abs(gs[a == 0]).max() == 0 and np.abs(gs[a >= 1 - 1e-12] - 1).max() < 1e-9,
              f"sharpening {name}: g(0) = 0 and g(1) = 1")
        s = json.load(open(os.path.join(out, "output", "skeleton_summary.json")))
        check(s["solid_slip_final"] < 1e-4 * math.hypot(0.1, 0.05),
              f"sharpening {name}: the solid holds the fluid (slip {s['solid_slip_final']:.3g} m/s)")


def scenario_fluid_ranks(tfsi, work):
    """N-independence of the two-way coupling: a deformable block dragged by the lid (solid_force reaction,
    no damage) with N = 1 and N = 2 fluid ranks gives the same particle motion and fluid velocity to solver
    tolerance (the decomposed pressure solve differs in round-off)."""
    import yaml
    cfg = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cfg["coupling"]["solid_force"] = "reaction"
    cfg["bodies"][0]["shape"] = {"type": "box", "min": [0.4, 0.9, 0.0], "max": [0.6, 0.975, 0.025]}
    config = os.path.join(work, "fluid_ranks.yaml")
    os.makedirs(work, exist_ok=True)
    yaml.safe_dump(cfg, open(config, "w"))
    case = skeleton_case_copy(os.path.join(work, "case"), {"endTime": 0.2, "writeInterval": 0.1})
    res = {}
    for nf in (1, 2):
        out = os.path.join(work, f"n{nf}")
        p, wall = launch(tfsi, out, nf, 1, case=case, config=config)
        check(p.returncode == 0, f"N={nf}: the job exits 0 ({p.stderr.strip()[-300:]})")
        if p.returncode != 0:
            return
        if nf > 1:  # the global cell order, as the N = 1 run writes it
            r = subprocess.run(["reconstructPar", "-case", os.path.join(out, "case"), "-time", "0.2"],
                               capture_output=True, text=True,
                               env={**os.environ, "WM_PROJECT_DIR": os.environ.get("WM_PROJECT_DIR", "/usr/share/openfoam")})
            check(r.returncode == 0, f"reconstructPar of the N={nf} run ({r.stderr.strip()[-200:]})")
        _, (disp,) = final_particles(out, "deformable", "displacement")
        res[nf] = (disp, final_velocity(out, 1, "0.2"))
    (d1, u1), (d2, u2) = res[1], res[2]
    dd = np.abs(d1 - d2).max() / np.abs(d1).max()
    du = np.abs(u1 - u2).max() / np.abs(u1).max()
    print(f"fluid ranks: max displacement {np.abs(d1).max():.3g} m; N=1 vs N=2: rel. |d(disp)| {dd:.3g}, rel. |dU| {du:.3g}")
    check(np.abs(d1).max() > 1e-3, "the block moves (displacement > 1 mm), so the comparison means something")
    check(dd < 1e-5, f"particle displacements do not depend on the fluid rank count (rel. {dd:.3g} < 1e-5)")
    check(du < 1e-5, f"the fluid velocity does not depend on the fluid rank count (rel. {du:.3g} < 1e-5)")


def scenario_guards(tfsi, work):
    """Run-time guards end the job with the reason, non-zero on both programs, and leave a readable last
    output: a deformable body that pokes out of the fluid mesh, a PD sub-step count above pd.max_substeps, the
    kinetic energy above pd.max_kinetic_energy, and the growth of an unstable coupling (pd.kinetic_energy_growth)."""
    import yaml
    base = yaml.safe_load(open(os.path.join(REPO, "configs", "skeleton", "deformable.yaml")))
    cases = {
        "outside": ({"bodies": [dict(base["bodies"][0], shape={"type": "box", "min": [0.95, 0.5, 0.0],
                                                                 "max": [1.05, 0.6, 0.025]})]},
                    "has left the fluid domain"),
        "substeps": ({"pd": dict(base.get("pd", {}), max_substeps=1)}, "pd.max_substeps = 1"),
        "kinetic_energy": ({"pd": dict(base.get("pd", {}), max_kinetic_energy=1e-30)}, "pd.max_kinetic_energy"),
        # The unstable coupling of docs/stability.md (reaction force with gMax 0.99 and relaxation 0.5: the
        # interior pressure mode grows fast): the growth guard stops it while the state is still finite.
        "kinetic_energy_growth": ({"coupling": dict(base["coupling"], solid_force="reaction", reaction_relaxation=0.5)},
                                  "pd.kinetic_energy_growth"),
    }
    unstable_case = set_gmax(skeleton_case_copy(os.path.join(work, "case_gmax099"), {}), 0.99)
    # A margin below the cell size is a warning (naming both sizes), not a failure.
    small = yaml.safe_load(open(CONFIG))
    small["coupling"] = dict(small.get("coupling") or {}, active_margin=0.005)
    path = os.path.join(work, "small_margin.yaml")
    os.makedirs(work, exist_ok=True)
    yaml.safe_dump(small, open(path, "w"))
    p, wall = launch(tfsi, os.path.join(work, "small_margin"), 1, 1, config=path)
    log = open(os.path.join(work, "small_margin", "log.tfsi")).read()
    check(p.returncode == 0 and "coupling.active_margin = 0.005 m is smaller than the largest fluid cell" in log
          and "0.025 m" in log, "a margin below the cell size runs with a warning naming both sizes")
    for name, (change, reason) in cases.items():
        cfg = dict(base, **change)
        cfg["run"] = dict(base["run"], name=name)
        path = os.path.join(work, f"{name}.yaml")
        os.makedirs(work, exist_ok=True)
        yaml.safe_dump(cfg, open(path, "w"))
        out = os.path.join(work, name)
        p, wall = launch(tfsi, out, 1, 1, config=path, case=unstable_case if name == "kinetic_energy_growth" else CASE)
        log = open(os.path.join(out, "log.tfsi")).read()
        print(f"guard {name}: status {p.returncode}, {wall:.1f} s")
        check(p.returncode != 0, f"guard {name}: non-zero status ({p.returncode})")
        check(wall < 60, f"guard {name}: the job ends promptly ({wall:.1f} s)")
        check(reason in log and "FATAL" in log, f"guard {name}: the log names the reason ('{reason}')")
        if name == "outside":  # the cavity has walls only: no exit patch, so this stays a failure naming the particle
            check(re.search(r"particle \d+ \(body 'blob'\) at \(", log) is not None
                  and "not through an exit patch (the mesh has none)" in log, "guard outside: the message names the particle")
        with h5py.File(os.path.join(out, "output", f"{name}.h5"), "r") as f:
            steps = sorted(f["steps"].keys())
            check(len(steps) >= 1 and f["steps"][steps[-1]]["position"].shape[0] > 0,
                  f"guard {name}: the particle output is readable ({len(steps)} outputs)")


def scenario_cluster(tfsi, work):
    """The launches of docs/cluster.md on one machine: an MPI hostfile, and the single-application form that
    srun --multi-prog uses (TFSI_APPNUM instead of MPMD contexts). Both give the MPMD run's fluid field bit
    for bit (N = 2 fluid ranks, M = 2 engine ranks)."""
    hostfile = os.path.join(work, "hosts.txt")
    os.makedirs(work, exist_ok=True)
    open(hostfile, "w").write("localhost slots=8\n")
    fields = {}
    for name, extra in (("mpmd", ()), ("hostfile", ("--hostfile", hostfile)), ("multi_prog", ("--multi-prog",))):
        out = os.path.join(work, name)
        p, wall = launch(tfsi, out, 2, 2, extra=extra)
        print(f"cluster {name}: status {p.returncode}, {wall:.1f} s")
        check(p.returncode == 0, f"cluster {name}: the job exits 0 ({p.stderr.strip()[-300:]})")
        if p.returncode != 0:
            return
        fields[name] = final_velocity(out, 2)
    check(os.path.exists(os.path.join(work, "multi_prog", "multi-prog.conf")),
          "the multi-prog launch leaves its srun --multi-prog file")
    for name in ("hostfile", "multi_prog"):
        d = np.abs(fields[name] - fields["mpmd"]).max()
        check(d == 0.0, f"cluster {name}: the fluid velocity equals the MPMD run's bit for bit (max diff {d:.3g})")


def scenario_fail(tfsi, work, who):
    out = os.path.join(work, "fail_" + who)
    var = {"engine": "TFSI_FAULT_ENGINE_STEP", "fluid": "TFSI_FAULT_FLUID_STEP"}[who]
    p, wall = launch(tfsi, out, 2, 2, env={var: "10"})
    log = open(os.path.join(out, "log.tfsi")).read()
    print(f"fail ({who}): status {p.returncode}, {wall:.1f} s")
    check(p.returncode != 0, f"a failing {who} gives a non-zero status ({p.returncode})")
    check(wall < 30, f"a failing {who} ends the job promptly ({wall:.1f} s)")
    check("fault injected" in log and "FATAL" in log, f"the log names the reason ({who})")


def scenario_kill(tfsi, work, who):
    out = os.path.join(work, "kill_" + who)
    shutil.rmtree(out, ignore_errors=True)
    case = skeleton_case_copy(os.path.join(work, "long_case"), {"endTime": 1000})
    # Own session: this job's processes are found (and, whatever happens, cleaned up) by session id, so
    # other jobs on the machine neither confuse nor survive the test.
    proc = subprocess.Popen([tfsi, "run", "-n", "2", "-m", "2", "-o", out, "--timeout", "120", case, CONFIG],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    sid = str(proc.pid)
    job_sid = []  # tfsi runs the MPI job in a session of its own (that of its mpirun)

    def session(prog):
        if not job_sid:
            job_sid.extend(subprocess.run(["pgrep", "-P", sid, "-x", "mpirun"], capture_output=True,
                                          text=True).stdout.split())
        return [p for s in [sid] + job_sid
                for p in subprocess.run(["pgrep", "-s", s, "-x", prog], capture_output=True, text=True).stdout.split()]

    # Wait until the coupled loop is running past the first checkpoint (t = 0.1 s, the first OpenFOAM write
    # time: a complete *.h5 in the checkpoint folder, and the coupling log grown beyond it), then kill one
    # rank. Counting coupling rows alone raced the checkpoint write (the row of step 20 is logged before the
    # checkpoint of that step is renamed into place), so a kill could land before any checkpoint existed.
    csv = os.path.join(out, "output", "skeleton_coupling.csv")
    ckdir = os.path.join(out, "output", "checkpoints")

    def complete_checkpoints():
        return [c for c in os.listdir(ckdir) if c.endswith(".h5")] if os.path.isdir(ckdir) else []

    t0 = time.time()
    while time.time() - t0 < 60:
        if complete_checkpoints() and os.path.exists(csv) and sum(1 for _ in open(csv)) > 24:
            break
        time.sleep(0.2)
    prog = {"engine": "tfsi-engine", "fluid": "pimpleFoam"}[who]
    pids = session(prog)
    check(len(pids) == 2, f"two {prog} ranks are running ({pids})")
    if pids:
        os.kill(int(pids[0]), signal.SIGKILL)
    t1 = time.time()
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        pass
    wall = time.time() - t1
    print(f"kill: status {proc.returncode}, ended {wall:.1f} s after kill -9")
    check(proc.returncode != 0, f"kill -9 of a {who} rank gives a non-zero status ({proc.returncode})")
    check(wall < 10, f"the job ends within 10 s of the kill ({wall:.1f} s)")
    h5 = os.path.join(out, "output", "skeleton.h5")
    with h5py.File(h5, "r") as f:
        check(len(f["steps"]) >= 1, "the HDF5 output of the killed run still opens with its completed outputs")
    # The checkpoint taken at t = 0.1 s (the kill came later) is still complete.
    # A kill that lands while a checkpoint is being written leaves that one as <name>.h5.tmp (restart reads
    # only complete *.h5 files; the next run removes it at its start); every *.h5 must be complete.
    files = sorted(os.listdir(ckdir)) if os.path.isdir(ckdir) else []
    cks = [c for c in files if c.endswith(".h5")]
    partial = [c for c in files if c.endswith(".h5.tmp")]
    check(len(cks) >= 1 and len(cks) + len(partial) == len(files) and len(partial) <= 1,
          f"the killed run left complete checkpoint(s) {cks} and at most one interrupted write {partial}")
    for c in cks:
        with h5py.File(os.path.join(ckdir, c), "r") as f:
            check(float(f.attrs["time"]) > 0 and "rigid_x" in f["real"], f"checkpoint {c} opens and holds the particles")
    # Every rank of both programs is gone within 10 s of the kill (zombies are reaped by then too).
    while True:
        left = session("pimpleFoam") + session("tfsi-engine")
        if not left or time.time() - t1 > 10:
            break
        time.sleep(0.2)
    check(not left, f"no process of either program is left 10 s after the kill ({left})")
    for s in [sid] + job_sid:
        subprocess.run(["pkill", "-9", "-s", s])


def scenario_badconfig(tfsi, work):
    bad = os.path.join(work, "bad.yaml")
    open(bad, "w").write(open(CONFIG).read().replace("spacing: 0.025", "spacing: -0.025"))
    out = os.path.join(work, "bad_run")
    shutil.rmtree(out, ignore_errors=True)
    p = subprocess.run([tfsi, "run", "-o", out, CASE, bad], capture_output=True, text=True)
    print(f"badconfig: status {p.returncode}: {p.stderr.strip()}")
    check(p.returncode == 2, f"an invalid config gives status 2 ({p.returncode})")
    check("particles.spacing" in p.stderr and "bad.yaml" in p.stderr, "the message names the file and the key")
    check(not os.path.exists(out), "nothing is written for an invalid config")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tfsi", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("scenario", choices=["run", "compare", "fail", "kill", "badconfig", "deformable", "transport", "restart",
                                         "sharpening", "fluid_ranks",
                                         "guards", "cluster"])
    ap.add_argument("--side", choices=["engine", "fluid"], default="engine")
    ap.add_argument("--regroup-every-step", action="store_true")
    ap.add_argument("--solid-force", choices=["slip", "reaction"], default="slip")
    ap.add_argument("-n", type=int, default=2)
    ap.add_argument("-m", type=int, default=1)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    if a.scenario == "run":
        scenario_run(a.tfsi, a.work, a.n, a.m, a.regroup_every_step)
    elif a.scenario == "compare":
        r1 = scenario_run(a.tfsi, os.path.join(a.work, "m1"), a.n, 1)
        r2 = scenario_run(a.tfsi, os.path.join(a.work, "m2"), a.n, 2)
        if not failures:
            scenario_compare(a.work, r1, r2, a.n)
    elif a.scenario == "deformable":
        scenario_deformable(a.tfsi, a.work)
    elif a.scenario == "transport":
        scenario_deformable_transport(a.tfsi, a.work)
    elif a.scenario == "cluster":
        scenario_cluster(a.tfsi, a.work)
    elif a.scenario == "sharpening":
        scenario_sharpening(a.tfsi, a.work)
    elif a.scenario == "fluid_ranks":
        scenario_fluid_ranks(a.tfsi, a.work)
    elif a.scenario == "restart":
        scenario_restart(a.tfsi, a.work, a.solid_force)
    elif a.scenario == "guards":
        scenario_guards(a.tfsi, a.work)
    elif a.scenario == "fail":
        scenario_fail(a.tfsi, a.work, a.side)
    elif a.scenario == "kill":
        scenario_kill(a.tfsi, a.work, a.side)
    else:
        scenario_badconfig(a.tfsi, a.work)
    print(f"{a.scenario}: {len(failures)} failure(s)")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
