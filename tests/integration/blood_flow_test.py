#!/usr/bin/python3
"""The demo clot (Tobin tube, d_p 0.8 mm, 5,760 cells, k_a 4 kPa) under the blood-flow set-ups of issue 20, briefly.

  pulsatile  --flow waveform: the carotid-like table (benchmarks/reference/pulsatile_carotid_waveform.csv) at a
             5 L/min mean through flowRateInletVelocity, 0.04 s (after the 0.02 s start-up from rest).
  carreau    --fluid carreau --wall-shear: shear-thinning blood (BirdCarreau, Cho & Kensey 1991) and OpenFOAM's
             wallShearStress on the tube wall, 0.02 s.

Checks, each: the coupled job (pimpleFoam : tfsi-engine) exits 0; the engine's coupling CSV has one row per fluid
step with the cells exchanged and the 332 particles; the force diagnostics (fluid side, particles' force (32), the
interface powers) are finite at every step and the particles' drag is non-zero at the end; pulsatile: the inlet
flux at the last write time is the table's flow rate there (to 1e-6); carreau: pimpleFoam selected BirdCarreau, the
engine ran with rho 1060, and the wall shear stress is finite and positive.

usage: blood_flow_test.py --work DIR pulsatile|carreau
"""
import argparse
import json
import math
import os
import re
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "benchmarks", "tobin"))
sys.path.insert(0, os.path.join(REPO, "benchmarks", "common"))
import tobin  # noqa: E402

failures = []


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


def patch_sum(path, patch):
    text = open(path).read()
    b = text[text.index(patch, text.index("boundaryField")):]
    m = re.search(r"value\s+(nonuniform\s+List<scalar>\s*(\d+)\s*\(([^)]*)\)|uniform\s+([-0-9.eE+]+))", b, re.S)
    return float(m.group(4)) if m.group(4) is not None else float(np.array(m.group(3).split(), dtype=float).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--work", required=True)
    ap.add_argument("scenario", choices=["pulsatile", "carreau"])
    a = ap.parse_args()
    t_end = 0.04 if a.scenario == "pulsatile" else 0.02
    extra = ["--flow", "waveform"] if a.scenario == "pulsatile" else ["--flow", "5", "--fluid", "carreau", "--wall-shear"]
    cmd = ["/usr/bin/python3", os.path.join(REPO, "benchmarks", "tobin", "tobin.py"), "--ka", "4e3", "--dp", "0.8e-3",
           "--n", "8", "--dx", "1e-3", "--courant", "0.8", "--t-end", str(t_end), "--output-interval", "0.01",
           "--out", a.work, "--json", os.path.join(a.work, "rows.json")] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    sys.stdout.write(p.stdout[-3000:])
    check(p.returncode == 0, f"tobin.py {' '.join(extra)} exits 0 (got {p.returncode}){': ' + p.stderr[-1500:] if p.returncode else ''}")
    if p.returncode != 0:
        sys.exit(1)
    row = json.load(open(os.path.join(a.work, "rows.json")))[0]
    run = os.path.join(a.work, row["name"])
    d = tobin.read_csv(run, row["name"])
    d = d[d["dt"] > 0]
    n_steps = int(round(t_end / row["dt"]))
    check(abs(len(d) - n_steps) <= 1, f"the coupling CSV has a row per fluid step ({len(d)} rows, {n_steps} steps)")
    check(bool(np.all(d["exchanged_cells"] > 0)), f"cells were exchanged at every step (min {d['exchanged_cells'].min():.0f})")
    check(bool(np.all(d["particles"] == 332)), "the 332 particles of the clot at every step")
    cols = [c for c in ("fluid_fx", "fluid_fy", "fluid_fz", "solid_fx", "solid_fy", "solid_fz", "power_fluid",
                        "power_solid", "power_net", "surface_damage") if c in d.dtype.names]
    bad = [c for c in cols if not np.all(np.isfinite(d[c]))]
    check(not bad, f"the force diagnostics are finite at every step ({', '.join(cols)}){': not ' + ', '.join(bad) if bad else ''}")
    check(abs(d["solid_fx"][-1]) > 1e-5,
          f"the particles feel the flow: drag (32) {1e3 * d['solid_fx'][-1]:.3f} mN at t = {d['time'][-1]:.3f} s")
    case = os.path.join(run, "case")
    last = max((x for x in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", x)), key=float)
    if a.scenario == "pulsatile":
        table = tobin.flow_table("waveform", t_end, 0.02)
        q_table = tobin.flow_at(table, float(last))
        q_inlet = -patch_sum(os.path.join(case, last, "phi"), "inlet")
        check(abs(q_inlet / q_table - 1) < 1e-6,
              f"inlet flux at t = {last} s is the waveform table's: {q_inlet / tobin.LPM:.5f} L/min "
              f"(table {q_table / tobin.LPM:.5f})")
        check(q_table / tobin.LPM < 5.0 < max(q for _, q in table) / tobin.LPM,
              "the table is pulsatile (below the 5 L/min mean at the start, above it in systole)")
    else:
        log = open(os.path.join(run, "log.tfsi")).read()
        check("Selecting incompressible transport model BirdCarreau" in log, "pimpleFoam selected BirdCarreau")
        resolved = open(os.path.join(run, "output", f"{row['name']}_resolved.yaml")).read()
        check(re.search(r"rho:\s*1060", resolved) is not None, "the engine ran with the blood density, rho 1060")
        tau = tobin.patch_vectors(os.path.join(case, last, "wallShearStress"), "wall")
        mag = np.linalg.norm(tau, axis=1) * tobin.BLOOD_RHO if tau is not None else np.zeros(1)
        check(tau is not None and bool(np.all(np.isfinite(mag))) and mag.mean() > 0,
              f"wall shear stress on the wall patch finite and positive (mean {mag.mean():.3f} Pa, max {mag.max():.3f})")
    print(f"{len(failures)} failed" if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
