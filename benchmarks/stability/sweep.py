#!/usr/bin/python3
"""Numerical stability sweep (issue 8): one-at-a-time variations around the defaults for
  (a) a two-way coupled case: the skeleton lid-driven cavity (configs/skeleton/case) with the soft Ogden block
      of configs/skeleton/deformable.yaml, moved up to [0.3, 0.5] x [0.875, 0.975] (one cell below the lid) so
      that the lid's shear layer loads it within the 0.3 s simulated; run through build/bin/tfsi
      (pimpleFoam : tfsi-engine, 1 + 1 ranks), with coupling.solid_force slip (default) and reaction;
  (b) a PD-only fracture case: a pre-notched plate pulled apart (build/benchmarks/stability/fracture_stability).
Swept: fluid dt, particle Courant limit pd.courant, stiffness mu and kappa over two decades, delta/d_p
(particles.horizon_ratio 2-4), damping pd.damping, forcing sharpening, a sudden load (forcing.ramp duration 0,
and an impulsive start in a moving fluid) against a ramp; for (b) also the elastic sub-step factor pd.stability.
Each run is classified stable / unstable with the first step of instability: the engine's FATAL message
(a particle faster than pd.max_speed, non-finite or outside the fluid domain, naming the step), an OpenFOAM divergence (the last
time step it reached), or a non-zero exit. Writes the tables to stdout, into docs/stability.md
(between its BEGIN/END markers) and /tmp/tfsi_stability/results.json, and docs/validation/stability_coupled.png, stability_fracture.png.
Usage: /usr/bin/python3 benchmarks/stability/sweep.py [--only coupled|fracture] [--end 0.3]
"""
import argparse
import copy
import json
import os
import re
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.dont_write_bytecode = True  # no __pycache__ in tests/integration
sys.path.insert(0, os.path.join(REPO, "tests", "integration"))
from skeleton_test import skeleton_case_copy  # noqa: E402

TFSI = os.path.join(REPO, "build", "bin", "tfsi")
FRACTURE = os.path.join(REPO, "build", "benchmarks", "stability", "fracture_stability")
BASE_CONFIG = os.path.join(REPO, "configs", "skeleton", "deformable.yaml")
WORK = "/tmp/tfsi_stability"
LID_SPEED = 1.0  # m/s, configs/skeleton/case/0/U

# ---------------------------------------------------------------- (a) coupled cavity
# (parameter label, value label, {dotted yaml key: value}, {controlDict key: value}, initial fluid velocity)
DEFAULT_DT = 0.005


def coupled_variations():
    v = [("default", "-", {}, {}, None)]
    for dt in (0.0025, 0.01, 0.02, 0.04, 0.08):
        v.append(("fluid dt [s]", dt, {}, {"deltaT": dt}, None))
    for c in (0.001, 0.1, 1.0):
        v.append(("pd.courant", c, {"pd.courant": c}, {}, None))
    for s in (1.0, 4.0):
        v.append(("pd.stability", s, {"pd.stability": s}, {}, None))
    for mu in (3.6, 36.0, 3600.0, 36000.0):
        v.append(("mu [Pa]", mu, {"bodies.0.material.mu": mu}, {}, None))
    for k in (1.0e3, 1.0e5, 1.0e6):
        v.append(("kappa [Pa]", k, {"bodies.0.material.kappa": k}, {}, None))
    for h in (2.0, 4.0):
        v.append(("delta/d_p", h, {"particles.horizon_ratio": h}, {}, None))
    for d in (10.0, 100.0, 1000.0):
        v.append(("pd.damping [1/s]", d, {"pd.damping": d}, {}, None))
    for label, sh in (("none", {"type": "none"}), ("power m=2", {"type": "power", "exponent": 2}),
                      ("power m=5", {"type": "power", "exponent": 5}), ("tanh", {"type": "tanh"})):
        v.append(("sharpening", label, {"forcing.sharpening": sh}, {}, None))
    v.append(("load", "sudden (ramp 0)", {"forcing.ramp": {"start": 0.0, "duration": 0.0}}, {}, None))
    v.append(("load", "impulsive, ramp 0.05 s", {}, {}, (1.0, 0, 0)))
    v.append(("load", "impulsive, ramp 0", {"forcing.ramp": {"start": 0.0, "duration": 0.0}}, {}, (1.0, 0, 0)))
    v.append(("load", "impulsive, ramp 0, mu 3600", {"forcing.ramp": {"start": 0.0, "duration": 0.0},
                                                    "bodies.0.material.mu": 3600.0}, {}, (1.0, 0, 0)))
    return v


# coupling modes: (label, yaml overrides, gMax of the tfsiDirectForcing fvOption or None for its default)
# "default": coupling.solid_force auto (= reaction for the deformable block) with the fvOption's own gMax (0.9 in
# that mode) and pd.stabilisation_scale 0.333: what a config that names neither gets.
MODES = [("slip", {"coupling.solid_force": "slip"}, None),
         ("default (reaction, gMax 0.9)", {"coupling.solid_force": "auto"}, None)]
REACTION = {"coupling.solid_force": "reaction"}
# (parameter, value, yaml overrides, controlDict entries, gMax): the stiff interior-pressure mode of
# docs/architecture.md ("The force on deformable particles") and what does or does not cure it
EXTRA_REACTION = [("gMax", 0.95, REACTION, {}, 0.95),
                  ("gMax", 0.99, REACTION, {}, 0.99),
                  ("gMax 0.95 + fluid dt", 0.0025, REACTION, {"deltaT": 0.0025}, 0.95),
                  ("gMax 0.95 + pd.damping", 100.0, {**REACTION, "pd.damping": 100.0}, {}, 0.95),
                  ("gMax 0.95 + mu", 3600.0, {**REACTION, "bodies.0.material.mu": 3600.0}, {}, 0.95),
                  ("gMax 0.95 + ramp", "0.2 s", {**REACTION, "forcing.ramp": {"start": 0.0, "duration": 0.2}}, {}, 0.95)]


def all_coupled_runs():
    """(mode, parameter, value, yaml overrides, controlDict entries, initial velocity, gMax) of every run."""
    runs = []
    for mode, mode_ov, gmax in MODES:
        for param, value, ov, ctrl, u0 in coupled_variations():
            runs.append((mode, param, value, {**mode_ov, **ov}, ctrl, u0, gmax))
    for param, value, ov, ctrl, gmax in EXTRA_REACTION:
        runs.append(("reaction", param, value, ov, ctrl, None, gmax))
    return runs


def set_gmax(case, gmax):
    path = os.path.join(case, "constant", "fvOptions")
    text = open(path).read()
    text = text.replace("fields  (U);", "fields  (U);\n    gMax    %g;" % gmax, 1)
    open(path, "w").write(text)


def set_key(cfg, dotted, value):
    node = cfg
    keys = dotted.split(".")
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
    node[keys[-1]] = value


def coupled_config(overrides, path):
    cfg = yaml.safe_load(open(BASE_CONFIG))
    cfg["run"]["name"] = "stab"
    cfg["bodies"][0]["shape"]["min"] = [0.3, 0.875, 0.0]
    cfg["bodies"][0]["shape"]["max"] = [0.5, 0.975, 0.025]
    for k, val in overrides.items():
        set_key(cfg, k, copy.deepcopy(val))
    with open(path, "w") as f:
        yaml.safe_dump(cfg, f, sort_keys=False)
    return cfg


def set_initial_velocity(case, u):
    path = os.path.join(case, "0", "U")
    text = open(path).read()
    text = re.sub(r"internalField\s+uniform\s+\([^)]*\);", "internalField uniform (%g %g %g);" % u, text, count=1)
    open(path, "w").write(text)


def max_particle_speed(h5path):
    vmax = 0.0
    with h5py.File(h5path, "r") as f:
        for name in f["steps"]:
            v = f["steps"][name]["velocity"][()]
            if v.size:
                vmax = max(vmax, float(np.nanmax(np.linalg.norm(v.reshape(-1, 3), axis=1))))
    return vmax


def coupled_run(i, mode, param, value, overrides, control, u0, gmax, end):
    d = os.path.join(WORK, "coupled_%02d" % i)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    dt = control.get("deltaT", DEFAULT_DT)
    ctrl = {"endTime": end, "deltaT": dt, "writeInterval": end / 5}
    case = skeleton_case_copy(os.path.join(d, "case"), ctrl)
    if u0:
        set_initial_velocity(case, u0)
    if gmax is not None:
        set_gmax(case, gmax)
    cfgpath = os.path.join(d, "stab.yaml")
    coupled_config(overrides, cfgpath)
    out = os.path.join(d, "run")
    t0 = time.time()
    p = subprocess.run([TFSI, "run", "-o", out, "--force", "--timeout", "300", case, cfgpath],
                       capture_output=True, text=True)
    wall = time.time() - t0
    log = open(os.path.join(out, "log.tfsi"), errors="replace").read() if os.path.exists(os.path.join(out, "log.tfsi")) else p.stdout + p.stderr
    res = {"case": "coupled", "mode": mode, "gMax": gmax, "param": param, "value": value, "rc": p.returncode, "wall_s": round(wall, 2),
           "fluid_dt": dt, "end": end}
    fatal = re.search(r"FATAL: (.*)", log)
    times = re.findall(r"^Time = ([0-9.eE+-]+)", log, re.M)
    last_t = float(times[-1]) if times else 0.0
    if fatal:
        msg = fatal.group(1)
        m = re.search(r"at step (\d+)", msg)
        res["first_unstable_step"] = int(m.group(1)) if m else int(round(last_t / dt))
        res["reason"] = msg[:160]
    elif p.returncode != 0:
        res["first_unstable_step"] = int(round(last_t / dt))
        tail = [l for l in log.splitlines() if l.strip()][-3:]
        res["reason"] = "exit %d (OpenFOAM/job) at t = %g: %s" % (p.returncode, last_t, " | ".join(tail)[:160])
    res["stable"] = p.returncode == 0 and not fatal
    h5 = os.path.join(out, "output", "stab.h5")
    csv = os.path.join(out, "output", "stab_coupling.csv")
    if os.path.exists(h5):
        try:
            res["vmax_over_lid"] = max_particle_speed(h5) / LID_SPEED
        except Exception:  # noqa: BLE001 (a crashed run may leave a truncated file)
            pass
    if os.path.exists(csv):
        data = np.genfromtxt(csv, delimiter=",", names=True)
        if data.size:
            res["max_substeps"] = int(np.nanmax(np.atleast_1d(data["pd_substeps"])))
            res["max_slip"] = float(np.nanmax(np.atleast_1d(data["solid_slip"])))
    # a "stable" run whose block moves much faster than the lid is flagged: physically bounded by the lid speed
    if res["stable"] and res.get("vmax_over_lid", 0.0) > 2.0:
        res["stable"] = False
        res["reason"] = "particle speed %.3g x lid speed (bounded run, unphysical)" % res["vmax_over_lid"]
        res["first_unstable_step"] = -1
    return res


# ---------------------------------------------------------------- (b) PD fracture plate
def fracture_variations():
    v = [("default", "-", {})]
    for s in (0.125, 0.5, 1.0, 2.0, 4.0):  # Courant limit off: the elastic limit alone sets the sub-step
        v.append(("pd.stability (sub-step), courant off", s, {"stability": s, "courant": 1e9}))
    for f in (2.0, 4.0, 8.0, 16.0):  # beyond what the schema allows (pd.stability <= 4): dt = f * the limit at 4
        v.append(("dt / limit at pd.stability 4", f, {"stability": 4.0, "courant": 1e9, "dt_scale": f}))
    for c in (0.001, 0.1, 1.0):
        v.append(("pd.courant", c, {"courant": c}))
    for mu in (1e4, 1e6):
        v.append(("mu [Pa] (kappa = 3 mu)", mu, {"mu": mu, "kappa": 3 * mu}))
    for k in (1e5, 3e6, 1e7):
        v.append(("kappa [Pa] (mu = 1e5)", k, {"kappa": k}))
    for h in (2.0, 4.0):
        v.append(("delta/d_p", h, {"horizon": h}))
    for d in (1e3, 1e4, 1e5):
        v.append(("pd.damping [1/s]", d, {"damping": d}))
    for r in (1.0, 5.0):
        v.append(("load ramp [L/c_P]", r, {"ramp": r}))
    v.append(("load", "sudden, v_g = 0.1 c_P", {"grip_ratio": 0.1}))
    return v


def fracture_run(param, value, args):
    cmd = [FRACTURE] + ["%s=%r" % (k, float(v)) for k, v in args.items()]
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    res = {"case": "fracture", "param": param, "value": value, "rc": p.returncode, "wall_s": round(time.time() - t0, 2)}
    if p.returncode == 0:
        res.update(json.loads(p.stdout.strip().splitlines()[-1]))
    else:
        res.update({"stable": False, "first_unstable_step": -1, "reason": "exit %d: %s" % (p.returncode, p.stderr[-160:])})
    return res


# ---------------------------------------------------------------- report
def fmt_value(v):
    return "%g" % v if isinstance(v, float) else str(v)


def table_coupled(rows):
    out = ["| solid force | parameter | value | result | first unstable step | max PD sub-steps / fluid step | max particle speed / lid speed | wall [s] | note |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append("| %s | %s | %s | %s | %s | %s | %s | %.1f | %s |" % (
            r["mode"], r["param"], fmt_value(r["value"]), "stable" if r["stable"] else "**unstable**",
            r.get("first_unstable_step", "-") if not r["stable"] else "-", r.get("max_substeps", "-"),
            "%.3g" % r["vmax_over_lid"] if "vmax_over_lid" in r else "-", r["wall_s"],
            r.get("reason", "").replace("|", "/")))
    return "\n".join(out)


def table_fracture(rows):
    out = ["| parameter | value | result | first unstable step | sub-steps | t / t_end | dt_min / dt_max [s] | max speed / v_grip | crack front [mm] | wall [s] | note |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        capped = r.get("t", 1) < 0.999 * r.get("t_end", 0)
        collapse = r.get("dt_min", 0) < 0.1 * r.get("dt_max", 0)
        note = r.get("reason", "") or (("sub-step cap reached" + (" (dt collapse)" if collapse else "")) if capped else "")
        out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %.1f | %s |" % (
            r["param"], fmt_value(r["value"]), "stable" if r["stable"] else "**unstable**",
            r["first_unstable_step"] if not r["stable"] else "-", r.get("steps", "-"),
            "%.2f" % (r["t"] / r["t_end"]) if "t" in r else "-",
            "%.2g / %.2g" % (r["dt_min"], r["dt_max"]) if "dt_min" in r else "-",
            "%.3g" % r["vmax_over_vgrip"] if "vmax_over_vgrip" in r else "-",
            "%.3g" % r["crack_front_mm"] if "crack_front_mm" in r else "-", r["wall_s"], note))
    return "\n".join(out)


DOC = os.path.join(REPO, "docs", "stability.md")


def update_doc(name, text):
    """Replace the block between <!-- BEGIN name --> and <!-- END name --> in docs/stability.md."""
    if not os.path.exists(DOC):
        return
    doc = open(DOC).read()
    begin, end = "<!-- BEGIN %s -->" % name, "<!-- END %s -->" % name
    i, j = doc.find(begin), doc.find(end)
    if i < 0 or j < 0:
        return
    open(DOC, "w").write(doc[:i + len(begin)] + "\n" + text + "\n" + doc[j:])


def plot(rows, path, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    params = []
    for r in rows:
        if r["param"] not in params:
            params.append(r["param"])
    fig, ax = plt.subplots(figsize=(8, 0.42 * len(params) + 1.2), dpi=80)
    for y, prm in enumerate(params):
        sel = [r for r in rows if r["param"] == prm]
        for x, r in enumerate(sel):
            ax.scatter(x, y, s=260, marker="s", color="tab:green" if r["stable"] else "tab:red", edgecolor="k")
            ax.annotate(fmt_value(r["value"])[:14], (x, y), xytext=(0, 9), textcoords="offset points",
                        ha="center", fontsize=6.5)
            if not r["stable"] and r.get("first_unstable_step", -1) >= 0:
                ax.annotate(str(r["first_unstable_step"]), (x, y), ha="center", va="center", fontsize=6, color="w")
    ax.set_yticks(range(len(params)))
    ax.set_yticklabels(params, fontsize=8)
    ax.set_xticks([])
    ax.set_ylim(-0.6, len(params) - 0.3)
    ax.set_xlim(-0.6, max(len([r for r in rows if r["param"] == p]) for p in params) - 0.4)
    ax.invert_yaxis()
    ax.set_title(title + "  (green stable, red unstable: number = first unstable step)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", choices=["coupled", "fracture"])
    ap.add_argument("--end", type=float, default=0.3, help="simulated time of each coupled run [s]")
    a = ap.parse_args()
    for exe in (TFSI, FRACTURE):
        if not os.path.exists(exe):
            sys.exit("missing %s: build it (cmake --build build --target tfsi-engine fracture_stability)" % exe)
    os.makedirs(WORK, exist_ok=True)
    t0 = time.time()
    results_path = os.path.join(WORK, "results.json")
    results = json.load(open(results_path)) if os.path.exists(results_path) and a.only else {}
    if a.only != "fracture":
        rows = []
        for i, (mode, param, value, ov, ctrl, u0, gmax) in enumerate(all_coupled_runs()):
            r = coupled_run(i, mode, param, value, ov, ctrl, u0, gmax, a.end)
            status = "stable" if r["stable"] else "UNSTABLE at step %s" % r.get("first_unstable_step")
            print("coupled  %-18s %-18s %-28s %s  %.1f s" % (mode, param, fmt_value(value), status, r["wall_s"]), flush=True)
            rows.append(r)
        results["coupled"] = rows
    if a.only != "coupled":
        rows = []
        for param, value, args in fracture_variations():
            r = fracture_run(param, value, args)
            print("fracture %-24s %-22s %s  %.1f s" % (param, fmt_value(value), "stable" if r["stable"] else "UNSTABLE " + str(r.get("first_unstable_step")), r["wall_s"]), flush=True)
            rows.append(r)
        results["fracture"] = rows
    results["wall_s_total"] = round(time.time() - t0, 1)
    json.dump(results, open(results_path, "w"), indent=1)
    vdir = os.path.join(REPO, "docs", "validation")
    if "coupled" in results:
        print("\n## (a) coupled cavity, soft block (%g s simulated each)\n" % a.end)
        print(table_coupled(results["coupled"]))
        update_doc("coupled", table_coupled(results["coupled"]))
        plot([{**r, "param": r["mode"] + ": " + r["param"]} for r in results["coupled"]], os.path.join(vdir, "stability_coupled.png"), "(a) coupled cavity + soft block")
    if "fracture" in results:
        print("\n## (b) PD fracture, pre-notched plate\n")
        print(table_fracture(results["fracture"]))
        update_doc("fracture", table_fracture(results["fracture"]))
        plot(results["fracture"], os.path.join(vdir, "stability_fracture.png"), "(b) PD pre-notched plate")
    print("\nwall time %.0f s (this invocation; 2 cores shared with other jobs)" % (time.time() - t0))


if __name__ == "__main__":
    main()
