#!/usr/bin/python3
"""Adaptive mesh refinement that follows a body (issue 21), on a short coupled job through build/bin/tfsi.

A prescribed sphere (radius 4 d_p) crosses a coarse hexahedral box, 32 x 8 x 8 cells of 4 d_p, at 0.2 m/s; the run
config's `refinement:` (2 levels, every step) makes tfsi run write the case's dynamicMeshDict, so the fluid refines
the cells the coupling exchanges down to d_p and unrefines those the body has left. Checks:

  follow     exit 0 and a clean stop; the cell count changes as the body moves; at every written time every cell
             the body covers (alpha_s > 0) is at the finest level, the finest cells lie around the body (their
             centres within the active box and the lead of its position) and none remain where it started; the
             solid volume the fluid sees, sum alpha_s V, equals the particles' volume at every step, on the mesh
             before, during and after every change (to 1e-9: the mesh is aligned with the particle lattice), and the
             force of the forcing changes across a refinement no more than across the steps between them;
             N = 2 fluid ranks give the same cell counts and the same force history to solver tolerance
  restart    the run stopped at a written time with a refined mesh and continued with tfsi run --restart: the
             same cell count at every step and the same force history as the uninterrupted run
  static     a static sphere (the engine answers only the first step, and the steps after each mesh change): the mesh
             refines around it in the first passes, then stays; every covered cell at the finest level and the solid
             volume the particles' at every step after the first refinement
  check      tfsi check refuses a mesh with non-hexahedral cells and particles finer than the finest level, naming
             the key, before anything runs (exit 2)

usage: refinement_test.py --tfsi BUILD/bin/tfsi --work DIR follow|restart|static|check
"""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
import yaml

failures = []

DP = 0.000625          # particle spacing = the finest cells (base 4 d_p, 2 levels)
BASE = 4 * DP
NX, NY, NZ = 32, 8, 8
SPEED = 0.2
RADIUS = 4 * DP
X0 = 0.02
DT = 1e-3


def check(cond, what):
    print(("  ok    " if cond else "  FAIL  ") + what, flush=True)
    if not cond:
        failures.append(what)


H = 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n'


def write_case(case, end_time=0.05, write_interval=0.01):
    shutil.rmtree(case, ignore_errors=True)
    for d in ("0", "constant", "system"):
        os.makedirs(os.path.join(case, d))
    lx, ly, lz = NX * BASE, NY * BASE, NZ * BASE
    files = {
        "system/blockMeshDict": H % ("dictionary", "blockMeshDict") + f"""
convertToMeters 1;
vertices ((0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0) (0 0 {lz}) ({lx} 0 {lz}) ({lx} {ly} {lz}) (0 {ly} {lz}));
blocks (hex (0 1 2 3 4 5 6 7) ({NX} {NY} {NZ}) simpleGrading (1 1 1));
boundary
(
    walls {{ type wall; faces ((0 4 7 3) (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7)); }}
    outlet {{ type patch; faces ((1 2 6 5)); }}
);
""",
        "system/controlDict": H % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom latestTime; startTime 0; stopAt endTime; endTime {end_time}; deltaT {DT};
writeControl runTime; writeInterval {write_interval}; purgeWrite 0; writeFormat binary; writePrecision 12;
timeFormat general; timePrecision 6; runTimeModifiable false;
libs ("libtfsiFoamAdapter.so");
functions {{ tfsi {{ type tfsiCoupling; libs ("libtfsiFoamAdapter.so"); }} }}
""",
        "system/fvSchemes": H % ("dictionary", "fvSchemes") + """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""",
        "system/fvSolution": H % ("dictionary", "fvSolution") + """
solvers
{
    p { solver PCG; preconditioner DIC; tolerance 1e-9; relTol 0.01; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-10; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 0; }
""",
        "system/decomposeParDict": H % ("dictionary", "decomposeParDict") + """
numberOfSubdomains 2; method simple; coeffs { n (2 1 1); }
""",
        "constant/transportProperties": H % ("dictionary", "transportProperties") + "transportModel Newtonian; nu 1e-5;\n",
        "constant/turbulenceProperties": H % ("dictionary", "turbulenceProperties") + "simulationType laminar;\n",
        "constant/fvOptions": H % ("dictionary", "fvOptions") + """
tfsiForcing { type tfsiDirectForcing; libs ("libtfsiFoamAdapter.so"); fields (U); }
""",
        "0/U": H % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { walls { type noSlip; } outlet { type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0); } }
""",
        "0/p": H % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { walls { type zeroGradient; } outlet { type fixedValue; value uniform 0; } }
""",
    }
    for rel, text in files.items():
        open(os.path.join(case, rel), "w").write(text)
    return case


def write_config(path, kind="prescribed", **refinement):
    cfg = {
        "version": 1,
        "run": {"name": "amr", "output_dir": "output", "progress": "plain"},
        "fluid": {"rho": 1000},
        "particles": {"spacing": DP},
        "refinement": {"levels": 2, "interval": 2, "buffer_layers": 1, **refinement},
        "bodies": [{"name": "sphere", "kind": kind,
                    "shape": {"type": "sphere", "centre": [X0, NY * BASE / 2, NZ * BASE / 2], "radius": RADIUS},
                    "motion": {"velocity": [SPEED, 0, 0]}}],
    }
    if kind == "static":
        del cfg["bodies"][0]["motion"]
    yaml.safe_dump(cfg, open(path, "w"))
    return path


def run(tfsi, out, case, config, nf=1, extra=()):
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.time()
    p = subprocess.run([tfsi, "run", "-n", str(nf), "-m", "1", "-o", out, "--timeout", "300", *extra, case, config],
                       capture_output=True, text=True)
    return p, time.time() - t0


def rows(out):
    return list(csv.DictReader(open(os.path.join(out, "output", "amr_coupling.csv"))))


def foam_field(path):
    """internalField of an OpenFOAM field file, ASCII or binary, as an array (n,) or (n, 3)."""
    data = open(path, "rb").read()
    binary = re.search(rb"format\s+binary", data[:2000]) is not None
    m = re.search(rb"internalField\s+(uniform|nonuniform)\s+", data)
    if m.group(1) == b"uniform":
        raise ValueError(f"{path}: uniform field")
    vector = b"vectorfield" in data[:data.find(b"}")].lower()
    m2 = re.compile(rb"List<\w+>\s+(\d+)\s*\(").search(data, m.end())
    n, body = int(m2.group(1)), m2.end()
    k = 3 if vector else 1
    if binary:
        arr = np.frombuffer(data[body:body + 8 * k * n], dtype="<f8")
    else:
        text = data[body:data.index(b")\n;", body) if not vector else None].decode()
        arr = np.array(re.findall(r"[-+0-9.eE]+", text)[:k * n], dtype=float)
    return arr.reshape(n, 3) if vector else arr


def time_dirs(case):
    out = []
    for d in os.listdir(case):
        try:
            t = float(d)
        except ValueError:
            continue
        if t > 0 and os.path.isfile(os.path.join(case, d, "alpha_s")):
            out.append((t, d))
    return sorted(out)


def cell_data(case, tdir):
    """(centres, cellLevel, alpha_s) of a serial case's written time (postProcess writes the centres)."""
    c = os.path.join(case, tdir, "C")
    if not os.path.isfile(c):
        subprocess.run(["postProcess", "-func", "writeCellCentres", "-case", case, "-time", tdir],
                       capture_output=True, text=True, env={"WM_PROJECT_DIR": "/usr/share/openfoam", **os.environ})
    return foam_field(c), foam_field(os.path.join(case, tdir, "cellLevel")), \
        foam_field(os.path.join(case, tdir, "alpha_s"))


def scenario_follow(tfsi, work):
    case = write_case(os.path.join(work, "case"))
    config = write_config(os.path.join(work, "amr.yaml"))
    out = os.path.join(work, "n1")
    p, wall = run(tfsi, out, case, config)
    log = open(os.path.join(out, "log.tfsi")).read() if os.path.isfile(os.path.join(out, "log.tfsi")) else ""
    check(p.returncode == 0, f"the refining run exits 0 in {wall:.1f} s ({p.stderr.strip()[-400:]})")
    if p.returncode != 0:
        return
    check("engine stopped cleanly" in log, "the adapter reports a clean stop")
    check("dynamicRefineFvMesh" in open(os.path.join(out, "case", "constant", "dynamicMeshDict")).read(),
          "tfsi run wrote constant/dynamicMeshDict from the config")
    r = rows(out)
    cells = np.array([float(x["fluid_cells"]) for x in r])
    base = NX * NY * NZ
    changes = int(np.count_nonzero(np.diff(cells)))
    check(cells[0] == base and cells.max() > 2 * base and changes >= 10,
          f"the mesh refines and changes as the body moves: {base} cells at the start, up to {cells.max():.0f}, "
          f"{changes} changes over {len(r)} steps")
    check("the fluid mesh changed (1)" in log, "the engine reports the mesh changes")

    # Refinement follows the body.
    case_out = os.path.join(out, "case")
    lead = 2 * 3 * 2 * DT * SPEED          # refinement.lead_time default, 2 (levels + 1) interval dt, times the speed
    margin = 2 * DP                        # coupling.active_margin default
    reach = RADIUS + DP / 2 + margin + lead + 2 * BASE  # + the buffer layer and a coarse cell's overlap
    stale = 0
    for t, tdir in time_dirs(case_out):
        x, level, alpha = cell_data(case_out, tdir)
        xc = X0 + SPEED * t
        solid = alpha > 0
        fine = level >= 2
        far = np.abs(x[fine, 0] - xc).max()
        check(solid.any() and np.all(level[solid] == 2),
              f"t = {t:g} s: every cell the body covers ({int(solid.sum())}) is at the finest level")
        check(far <= reach, f"t = {t:g} s: the finest cells ({int(fine.sum())}) lie within {far * 1e3:.2f} mm of the "
                            f"body's centre along its path (bound {reach * 1e3:.2f} mm)")
        if t >= 0.04:
            stale += int(np.count_nonzero(fine & (np.abs(x[:, 0] - X0) < RADIUS)))
    check(stale == 0, "where the body started, no finest cells remain once it has moved on (t >= 0.04 s)")

    # Conservation across refinement.
    n_particles = int(re.search(r'"particles":\s*(\d+)', open(os.path.join(out, "output", "amr_summary.json")).read()).group(1))
    vp = n_particles * DP ** 3
    vol = np.array([float(x["solid_volume"]) for x in r[1:]])
    worst = np.abs(vol - vp).max() / vp
    check(worst < 1e-9, f"sum alpha_s V = the particles' volume {vp:.5g} m^3 at every step, across {changes} mesh "
                        f"changes (largest relative difference {worst:.2e})")
    fx = np.array([float(x["fluid_fx"]) for x in r])
    jumps = np.abs(np.diff(fx))
    changed = np.diff(cells) != 0
    # The row of step k carries the forcing of step k - 1: the step solved on a new mesh is row k + 1.
    at_change = jumps[1:][changed[:-1]]
    between = jumps[1:][~changed[:-1]]
    later = slice(5, None)  # past the impulsive start
    check(at_change[later].max() <= 3 * between[later].max(),
          f"the forcing's force changes across a refinement by at most {at_change[later].max():.3g} N, within 3x its "
          f"largest change between refinements ({between[later].max():.3g} N)")

    out2 = os.path.join(work, "n2")
    p2, wall2 = run(tfsi, out2, case, config, nf=2)
    check(p2.returncode == 0, f"N = 2 fluid ranks: exit 0 in {wall2:.1f} s ({p2.stderr.strip()[-300:]})")
    if p2.returncode != 0:
        return
    r2 = rows(out2)
    cells2 = np.array([float(x["fluid_cells"]) for x in r2])
    check(len(cells2) == len(cells) and np.array_equal(cells, cells2), "N = 2: the same cell count at every step")
    fx2 = np.array([float(x["fluid_fx"]) for x in r2])
    scale = np.abs(fx).max()
    d = np.abs(fx - fx2).max() / scale
    check(d < 1e-3, f"N = 2: the same force history to solver tolerance (largest difference {d:.2e} of the peak)")


def scenario_restart(tfsi, work):
    config = write_config(os.path.join(work, "amr.yaml"))
    full_case = write_case(os.path.join(work, "case_full"), end_time=0.04)
    half_case = write_case(os.path.join(work, "case_half"), end_time=0.02)
    full, half = os.path.join(work, "full"), os.path.join(work, "half")
    p, _ = run(tfsi, full, full_case, config)
    check(p.returncode == 0, f"the uninterrupted run exits 0 ({p.stderr.strip()[-300:]})")
    p, _ = run(tfsi, half, half_case, config)
    check(p.returncode == 0, f"the run to 0.02 s exits 0 ({p.stderr.strip()[-300:]})")
    if failures:
        return
    written = os.path.join(half, "case", "0.02", "polyMesh")
    check(os.path.isdir(written), "the refined mesh was written with the fields at 0.02 s")
    cd = os.path.join(half, "case", "system", "controlDict")
    text = open(cd).read()
    open(cd, "w").write(re.sub(r"endTime\s+[^;]+;", "endTime 0.04;", text))
    r = subprocess.run([tfsi, "run", "-n", "1", "-m", "1", "--timeout", "300", "--restart", half],
                       capture_output=True, text=True)
    check(r.returncode == 0, f"tfsi run --restart exits 0 ({r.stderr.strip()[-400:]})")
    if r.returncode != 0:
        return
    a, b = rows(full), rows(half)
    ca = np.array([float(x["fluid_cells"]) for x in a])
    cb = np.array([float(x["fluid_cells"]) for x in b])
    check(len(ca) == len(cb) and np.array_equal(ca, cb),
          f"the same cell count at every step ({len(ca)} vs {len(cb)} rows; {ca[-1]:.0f} cells at the end)")
    fa = np.array([float(x["fluid_fx"]) for x in a])
    fb = np.array([float(x["fluid_fx"]) for x in b])
    d = np.abs(fa - fb).max() / np.abs(fa).max() if len(fa) == len(fb) else np.inf
    check(d < 1e-6, f"the same force history after the restart (largest difference {d:.2e} of the peak)")


def scenario_static(tfsi, work):
    case = write_case(os.path.join(work, "case"), end_time=0.02)
    config = write_config(os.path.join(work, "static.yaml"), kind="static")
    out = os.path.join(work, "run")
    p, wall = run(tfsi, out, case, config)
    check(p.returncode == 0, f"the static refining run exits 0 in {wall:.1f} s ({p.stderr.strip()[-400:]})")
    if p.returncode != 0:
        return
    r = rows(out)
    cells = np.array([float(x["fluid_cells"]) for x in r])
    last_change = int(np.nonzero(np.diff(cells))[0].max()) + 1 if np.any(np.diff(cells)) else 0
    check(cells[-1] > 2 * cells[0] and last_change <= 6,
          f"the mesh refines in the first passes and then stays ({cells[0]:.0f} -> {cells[-1]:.0f} cells, last "
          f"change at step {last_change})")
    x, level, alpha = cell_data(os.path.join(out, "case"), time_dirs(os.path.join(out, "case"))[-1][1])
    check(np.all(level[alpha > 0] == 2), f"every cell the sphere covers ({int((alpha > 0).sum())}) is at the finest "
                                         f"level")
    n_particles = int(re.search(r'"particles":\s*(\d+)', open(os.path.join(out, "output", "amr_summary.json")).read()).group(1))
    vp = n_particles * DP ** 3
    vol = np.array([float(x["solid_volume"]) for x in r[last_change + 1:]])
    worst = np.abs(vol - vp).max() / vp
    check(worst < 1e-9, f"after the refinement, sum alpha_s V = the particles' volume (largest relative difference "
                        f"{worst:.2e}): the engine answered the steps on the new meshes")


def scenario_check(tfsi, work):
    case = write_case(os.path.join(work, "case"))
    fine = write_config(os.path.join(work, "fine.yaml"), levels=1)
    p = subprocess.run([tfsi, "check", case, fine], capture_output=True, text=True)
    check(p.returncode == 2 and "refinement.levels" in p.stderr and "set refinement.levels >= 2" in p.stderr,
          f"particles finer than the finest level are refused naming refinement.levels (exit {p.returncode}: "
          f"{p.stderr.strip()[-300:]})")
    ok = write_config(os.path.join(work, "ok.yaml"))
    p = subprocess.run([tfsi, "check", case, ok], capture_output=True, text=True)
    check(p.returncode == 0, f"the test's own config passes tfsi check ({p.stderr.strip()[-300:]})")
    # A mesh with prisms: a block whose top face collapses onto an edge (a wedge) gives cells that are not hexahedra.
    tet = write_case(os.path.join(work, "case_prism"))
    lx, ly, lz = NX * BASE, NY * BASE, NZ * BASE
    open(os.path.join(tet, "system", "blockMeshDict"), "w").write(H % ("dictionary", "blockMeshDict") + f"""
convertToMeters 1;
vertices ((0 0 0) ({lx} 0 0) ({lx} {ly} 0) (0 {ly} 0) (0 0 {lz}) ({lx} 0 {lz}));
blocks (hex (0 1 2 3 4 5 5 4) ({NX} {NY} {NZ}) simpleGrading (1 1 1));
boundary ();
defaultPatch {{ name walls; type wall; }}
""")
    p = subprocess.run([tfsi, "check", tet, ok], capture_output=True, text=True)
    check(p.returncode == 2 and "not hexahedra" in p.stderr,
          f"a mesh with cells that are not hexahedra is refused (exit {p.returncode}: {p.stderr.strip()[-300:]})")
    out = os.path.join(work, "refused")
    p, _ = run(tfsi, out, case, fine)
    check(p.returncode == 2 and not os.path.exists(out), "tfsi run refuses it too, and writes nothing")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tfsi", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("scenario", choices=["follow", "restart", "static", "check"])
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    {"follow": scenario_follow, "restart": scenario_restart, "static": scenario_static,
     "check": scenario_check}[a.scenario](a.tfsi, a.work)
    print("FAILED: " + "; ".join(failures) if failures else "all checks passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
