#!/usr/bin/python3
"""Cylinder oscillating in fluid at rest (paper Section 3.3) against Dütsch et al. (1998).

D = 1 m, u_x(t) = -u_m cos(2 pi f t), u_m = 0.1 m/s, f = 0.02 Hz, nu = 1e-3 (Re = 100, KC = 5), 2D, four
cycles. The cylinder is a cloud of prescribed-motion particles of D/n (no PD solve); the fluid feels it only
through the direct forcing. The mesh is uniform (D/n, aligned with the particles) on [-2, 2]^2 and graded out
to a no-slip box at +-8 D. u and v are sampled on the lines x/D = -0.6, 0, 0.6, 1.2 (lab frame, the
cylinder oscillates about the origin) at the phases 180 and 210 degrees of the fourth cycle and compared
with the digitised profiles in benchmarks/reference/dutsch1998_oscillating_cylinder_profiles.csv (grade B:
one digitisation of a re-plot; a few per cent of digitisation error are expected). The error of a profile
is reported relative to the reference peak velocity of that profile (its maximum and its RMS over the
reference points); the table gives the median over the 16 profiles.

--reference bodyfitted adds a sharp-interface reference computed here: the same problem with OpenFOAM alone
(pimpleFoam, no tfsi) on a body-fitted polar O-grid (r = 0.5 D to 8 D, nt cells per quarter circumference, 2 nt
radial cells graded from half the wall spacing) that translates rigidly with the cylinder
(dynamicMotionSolverFvMesh, solidBody, oscillatingLinearMotion: displacement -A sin(2 pi f t), A = u_m / (2 pi f));
movingWallVelocity on the cylinder, U = 0 (fluid at rest in the lab frame) on the moving outer circle, second-order
time (backward) at a wall Courant number of about 0.5. U is the lab-frame velocity; a lab point (x, y) is the
mesh-frame point (x - x_c(t), y), interpolated linearly on the cell centres and the wall (the cylinder's velocity
inside it). The immersed runs, the coarser body-fitted grids and the Dütsch digitisation are compared with the
finest body-fitted grid on the same 16 lines at 121 points |y| <= 1.5 D, over the fluid points, / the body-fitted
profile's peak (and / u_m).

--n N:M runs the core at D/N with the band around the cylinder's path (|x| <= 1.4 D, |y| <= 0.7 D: its travel and
its Stokes layer) refined to D/M (a tensor-product block mesh; particles of D/M).

--n N+L runs the core at D/N and refines it L levels where the cylinder is, following it (adaptive refinement,
docs/refinement.md; particles of D/(N 2^L)): the cells within --amr-margin (D) of the particles and a lead ahead of
their motion, refreshed every --amr-interval steps. hexRef8 also splits the cells across the depth, so the case is
one base cell (D/N) deep and the cylinder's particles fill it.

usage: oscillating_cylinder.py [--n 10 25 25:50 25+1] [--amr-margin 0.2] [--amr-interval 2] [--reference dutsch|bodyfitted] [--bf-nt 24 36 54]
                               [--bf-far R] [--reuse]
                               [--out DIR] [--plot FILE.png] [--error-plot FILE.png] [--assert-rms E]
"""
import argparse
import csv
import math
import os
import shutil
import sys
import time
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

D, UM, F, NU = 1.0, 0.1, 0.02, 1e-3
T = 1.0 / F
CORE, FAR = 2.0, 8.0
PHASES = (180, 210)
CYCLE = 3  # sample in the fourth cycle (0-based 3)


BAND_X, BAND_Y = 1.4, 0.7  # half-widths of the refined band: the cylinder's path (+-0.80 D) and its Stokes layer


def transition(length, first, last):
    """Cells and simpleGrading of a block of `length` graded geometrically from cells of `first` to `last`."""
    q = (length - first) / (length - last)  # growth rate of the geometric series with both end cells fixed
    cells = max(1, round(math.log(last / first) / math.log(q) + 1))
    return cells, last / first


def make_case(case, n, dt_steps_per_period, band_n=None, levels=0):
    """Uniform D/n on the core [-2, 2]^2, graded out to the far box. band_n: the band |x| <= 1.4 D, |y| <= 0.7 D
    (the cylinder's path and its Stokes layer) is uniform D/band_n instead, graded to D/n at the core's edge in
    both directions (a tensor-product mesh: no hanging faces; the band's rows and columns run on through the
    graded far field, where cells get long and thin: checkMesh passes, max aspect ratio 35 at 25:50)."""
    dx = D / n
    no = max(8, round(n * 0.8))           # graded cells from the core to the far boundary
    patches = {"farfield": ("wall", ["bottom", "top", "left", "right"])}
    if band_n is None:
        nc = round(2 * CORE / dx)
        lines = [-FAR, -CORE, CORE, FAR]
        fc.blockmesh_3x3(case, lines, lines, [no, nc, no], [no, nc, no], [1 / 8, 1, 8], [1 / 8, 1, 8], dx,
                         patches, core_first=True)
        fine = dx / 2 ** levels
        if levels:
            nc = None  # the mesh changes: sampled on each time's cell centres
    else:
        fine = D / band_n
        xb, yb = round(BAND_X / fine) * fine, round(BAND_Y / fine) * fine  # band edges on the particle lattice
        ntx, gtx = transition(CORE - xb, fine, dx)
        nty, gty = transition(CORE - yb, fine, dx)
        nbx, nby = round(2 * xb / fine), round(2 * yb / fine)
        xs = [-FAR, -CORE, -xb, xb, CORE, FAR]
        ys = [-FAR, -CORE, -yb, yb, CORE, FAR]
        fc.blockmesh_grid(case, xs, ys, [no, ntx, nbx, ntx, no], [no, nty, nby, nty, no],
                          [1 / 8, 1 / gtx, 1, gtx, 8], [1 / 8, 1 / gty, 1, gty, 8], fine, patches, first=(2, 2))
        nc = None
    dt = T / dt_steps_per_period
    t_end = (CYCLE + 1) * T
    sample_steps = [round((CYCLE + ph / 360.0) * dt_steps_per_period) for ph in PHASES]
    step_gcd = math.gcd(*sample_steps)
    fc.control_dict(case, t_end, dt, "timeStep", step_gcd)
    fc.write_common(case, NU)
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { farfield { type noSlip; } frontAndBack { type empty; } }
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { farfield { type zeroGradient; } frontAndBack { type empty; } }
""")
    return dict(dx=fine, depth=dx if levels else fine, nc=nc, dt=dt, t_end=t_end, levels=levels,
                sample_times=[s * dt for s in sample_steps])


def make_config(path, name, dx, depth=None, levels=0, margin=0.2, interval=2):
    """dx: the particles; depth: the case's (one cell); levels > 0: adaptive refinement within margin D."""
    fc.write(path, fc.rigid_config(name, dx, f"""  - name: cylinder
    kind: prescribed
    shape: {{type: cylinder, base: [0, 0, 0], axis: [0, 0, {depth or dx}], radius: {D / 2}}}
    motion: {{amplitude: [{-UM}, 0, 0], frequency: {F}}}
""", extra=fc.refinement_yaml(levels, interval=interval, margin=margin * D)))


def reference():
    with open(os.path.join(fc.REFERENCE, "dutsch1998_oscillating_cylinder_profiles.csv")) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    prof = defaultdict(list)
    for r in rows:
        if int(r["phase_deg"]) in PHASES:
            prof[(r["component"], int(r["phase_deg"]), float(r["x_over_D"]))].append(
                (float(r["y_over_D"]), float(r["value_over_Um"])))
    return {k: np.array(sorted(v)) for k, v in prof.items()}


def time_dir(case, t):
    dirs = [d for d in os.listdir(case) if d.replace(".", "", 1).replace("e-", "", 1).isdigit()]
    return os.path.join(case, min(dirs, key=lambda d: abs(float(d) - t)))


def core_sampler(case, info, t):
    """(u, v) at lab points of the run's time t: bilinear on the uniform core block (its cells come first), or,
    on a banded or refining mesh, linear on the Delaunay triangulation of the cell centres within 2.5 D (a refining
    mesh: that time's centres, the cells split across the depth averaged into one point)."""
    tdir = time_dir(case, t)
    U = fc.read_vectors(os.path.join(tdir, "U"))
    nc = info["nc"]
    if nc is not None:
        xc = -CORE + (np.arange(nc) + 0.5) * info["dx"]
        core = U[: nc * nc].reshape(nc, nc, 3)
        return lambda k, x, y: fc.bilinear(core[:, :, k], xc, xc, x, y)
    from scipy.interpolate import LinearNDInterpolator
    if info.get("levels"):
        if not os.path.exists(os.path.join(tdir, "C")):
            fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", os.path.basename(tdir))
        c = fc.read_vectors(os.path.join(tdir, "C"))[:, :2]
        key = np.round(c / (info["dx"] * 1e-3)).astype(np.int64)
        uniq, inv = np.unique(key, axis=0, return_inverse=True)
        inv = inv.ravel()
        count = np.bincount(inv)
        c = np.c_[np.bincount(inv, c[:, 0]), np.bincount(inv, c[:, 1])] / count[:, None]
        U = np.c_[np.bincount(inv, U[:, 0]), np.bincount(inv, U[:, 1]), np.zeros(len(uniq))] / count[:, None]
        near = np.abs(c).max(axis=1) < 2.5 * D
        interp = LinearNDInterpolator(c[near], U[near, :2])
        return lambda k, x, y: interp(np.c_[x, y])[:, k]
    c = fc.read_vectors(os.path.join(case, "0", "C"))[:, :2]
    near = np.abs(c).max(axis=1) < 2.5 * D
    interp = LinearNDInterpolator(c[near], U[near, :2])
    return lambda k, x, y: interp(np.c_[x, y])[:, k]


def run_spec(text):
    """--n item: "N" (uniform D/N core), "N:M" (D/N core, band at D/M) or "N+L" (D/N core refined L levels around
    the cylinder) -> (N, M or None, L)."""
    try:
        if "+" in text:
            n, _, levels = text.partition("+")
            spec = (int(n), None, int(levels))
        else:
            n, _, band = text.partition(":")
            spec = (int(n), int(band) if band else None, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not N, N:M or N+L (cells per diameter, levels: integers)")
    if spec[0] < 4 or (spec[1] is not None and spec[1] < spec[0]) or not 0 <= spec[2] <= 4:
        raise argparse.ArgumentTypeError(f"'{text}': need N >= 4, a band M >= N, 0 <= L <= 4")
    return spec


def run_one(out, n, steps_per_period, np_fluid, band_n=None, reuse=False, levels=0, margin=0.2, interval=2):
    """reuse: take the finished run of the same name and steps from an earlier call instead of rerunning it."""
    name = f"oscyl_n{n}" + (f"_band{band_n}" if band_n else "") + (f"_amr{levels}" if levels else "")
    src = os.path.join(out, name + "_src")
    run_dir = os.path.join(out, name)
    done = os.path.join(run_dir, "finished.txt")  # "<steps per period> <wall seconds>", after a complete run
    if reuse and os.path.exists(done) and int(open(done).read().split()[0]) == steps_per_period:
        info = make_case(os.path.join(src, "case"), n, steps_per_period, band_n, levels)
        wall = float(open(done).read().split()[1])
        print(f"{name}: reusing the finished run in {run_dir}", flush=True)
    else:
        shutil.rmtree(src, ignore_errors=True)
        info = make_case(os.path.join(src, "case"), n, steps_per_period, band_n, levels)
        make_config(os.path.join(src, "run.yaml"), name, info["dx"], info["depth"], levels, margin, interval)
        wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, np_fluid)
        open(done, "w").write(f"{steps_per_period} {wall}\n")
    case = os.path.join(run_dir, "case")
    if band_n and not os.path.exists(os.path.join(case, "0", "C")):
        fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", "0")
    ref = reference()
    errors, curves = {}, {}
    for ph, t in zip(PHASES, info["sample_times"]):
        sample = core_sampler(case, info, t)
        for (comp, p, x), data in ref.items():
            if p != ph:
                continue
            k = 0 if comp == "u" else 1
            y = data[:, 0]
            ours = sample(k, np.full_like(y, x * D), y * D) / UM
            peak = np.abs(data[:, 1]).max()
            errors[(comp, ph, x)] = (float(np.abs(ours - data[:, 1]).max() / peak),
                                     float(np.sqrt(np.mean((ours - data[:, 1]) ** 2)) / peak))
            yy = np.linspace(-1.5, 1.5, 121)
            curves[(comp, ph, x)] = (yy, sample(k, np.full_like(yy, x * D), yy * D) / UM, data)
    label = f"D/{n}" + (f", band D/{band_n}" if band_n else "") + (f" + {levels} level{'s' if levels > 1 else ''} (D/{n * 2 ** levels})"
                                                                   if levels else "")
    t_cells, n_cells = fc.cells_over_time(os.path.join(run_dir, "output", f"{name}_coupling.csv"))
    return dict(name=name, n=n, label=label, run_dir=run_dir, cells=int(n_cells.max()), mean_cells=float(n_cells.mean()),
                t_cells=t_cells, n_cells=n_cells, wall_s=wall, cores=np_fluid + 1, errors=errors,
                curves=curves, steps=round(info["t_end"] / info["dt"]))


# ---- body-fitted sharp-interface reference: O-grid translating with the cylinder (OpenFOAM alone) ----------------
AMP = UM / (2 * math.pi * F)  # displacement amplitude: x_c(t) = -AMP sin(2 pi f t)
YY = np.linspace(-1.5, 1.5, 121)  # dense sampling of each line, y / D


def cylinder_x(t):
    return -AMP * math.sin(2 * math.pi * F * t)


def cylinder_u(t):
    return -UM * math.cos(2 * math.pi * F * t)


def grading_ratio(length, first, n):
    """simpleGrading ratio (last / first cell) of n geometric cells on `length` with the first cell `first`."""
    lo, hi = 1.0 + 1e-12, 2.0
    for _ in range(200):  # bisection on the growth rate q: first (q^n - 1) / (q - 1) = length
        q = 0.5 * (lo + hi)
        lo, hi = (q, hi) if first * (q ** n - 1) / (q - 1) < length else (lo, q)
    return q ** (n - 1)


def write_ogrid(case, nt, nr, first, far, depth):
    """blockMeshDict of a polar O-grid between the circle r = D/2 and the circle r = far (4 blocks, arcs on both):
    nt cells per quarter of the circumference, nr radial cells graded geometrically from `first` at the wall."""
    r, c = D / 2, math.sqrt(0.5)
    corners = [(c, -c), (c, c), (-c, c), (-c, -c)]
    pts = [(r * x, r * y) for x, y in corners] + [(far * x, far * y) for x, y in corners]
    verts = " ".join(f"({x} {y} {z})" for z in (0.0, depth) for x, y in pts)
    g = grading_ratio(far - r, first, nr)
    blocks, arcs, wall, farf, fb = [], [], [], [], []
    mids = [(1, 0), (0, 1), (-1, 0), (0, -1)]
    for b in range(4):
        i0, i1, o0, o1 = b, (b + 1) % 4, 4 + b, 4 + (b + 1) % 4
        blocks.append(f"hex ({i0} {o0} {o1} {i1} {i0 + 8} {o0 + 8} {o1 + 8} {i1 + 8}) ({nr} {nt} 1) "
                      f"simpleGrading ({g} 1 1)")
        for z, off in ((0.0, 0), (depth, 8)):
            arcs.append(f"arc {i0 + off} {i1 + off} ({r * mids[b][0]} {r * mids[b][1]} {z})")
            arcs.append(f"arc {o0 + off} {o1 + off} ({far * mids[b][0]} {far * mids[b][1]} {z})")
        wall.append(f"({i0} {i0 + 8} {i1 + 8} {i1})")
        farf.append(f"({o0} {o1} {o1 + 8} {o0 + 8})")
        fb.append(f"({i0} {i1} {o1} {o0})")
        fb.append(f"({i0 + 8} {o0 + 8} {o1 + 8} {i1 + 8})")
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {verts} );
blocks ( {' '.join(blocks)} );
edges ( {' '.join(arcs)} );
boundary
(
    cylinder {{ type wall; faces ( {' '.join(wall)} ); }}
    farfield {{ type patch; faces ( {' '.join(farf)} ); }}
    frontAndBack {{ type empty; faces ( {' '.join(fb)} ); }}
);
""")


def bodyfitted_info(nt, steps_per_period):
    """Radial cells, wall cell, time step and sample steps of the O-grid run with nt cells per quarter circumference."""
    dt = T / steps_per_period
    sample_steps = [round((CYCLE + ph / 360.0) * steps_per_period) for ph in PHASES]
    return dict(nt=nt, nr=2 * nt, first=math.pi * D / (8 * nt),  # half the azimuthal spacing at the wall
                dt=dt, sample_steps=sample_steps, sample_times=[k * dt for k in sample_steps])


def make_bodyfitted_case(case, nt, steps_per_period, far):
    """The moving-mesh case. nt cells per quarter circumference; radial cells and the first cell follow from nt
    (wall cells of aspect ratio about 2); dt from steps_per_period (a multiple of 12: the phases are whole steps)."""
    info = bodyfitted_info(nt, steps_per_period)
    nr, first, dt, sample_steps = info["nr"], info["first"], info["dt"], info["sample_steps"]
    write_ogrid(case, nt, nr, first, far, 0.1 * D)
    fc.write(f"{case}/system/controlDict", fc.HEADER % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {max(sample_steps) * dt};
deltaT {dt}; writeControl timeStep; writeInterval {math.gcd(*sample_steps)}; purgeWrite 0; writeFormat ascii;
writePrecision 12; timeFormat general; timePrecision 10; runTimeModifiable false;
""")
    fc.write(f"{case}/system/fvSchemes", fc.HEADER % ("dictionary", "fvSchemes") + """
ddtSchemes { default backward; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""")
    fc.write(f"{case}/system/fvSolution", fc.HEADER % ("dictionary", "fvSolution") + """
solvers
{
    p { solver GAMG; smoother GaussSeidel; tolerance 1e-9; relTol 0.01; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-10; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 0;
         correctPhi no; moveMeshOuterCorrectors no; pRefCell 0; pRefValue 0; }
""")
    fc.write(f"{case}/constant/dynamicMeshDict", fc.HEADER % ("dictionary", "dynamicMeshDict") + f"""
dynamicFvMesh dynamicMotionSolverFvMesh; motionSolverLibs (fvMotionSolvers); motionSolver solidBody;
solidBodyMotionFunction oscillatingLinearMotion; amplitude ({-AMP} 0 0); omega {2 * math.pi * F};
""")
    fc.write(f"{case}/constant/transportProperties", fc.HEADER % ("dictionary", "transportProperties") +
             f"transportModel Newtonian; nu {NU};\n")
    fc.write(f"{case}/constant/turbulenceProperties", fc.HEADER % ("dictionary", "turbulenceProperties") +
             "simulationType laminar;\n")
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + """
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { cylinder { type movingWallVelocity; value uniform (0 0 0); }
                farfield { type fixedValue; value uniform (0 0 0); } frontAndBack { type empty; } }
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { cylinder { type zeroGradient; } farfield { type zeroGradient; } frontAndBack { type empty; } }
""")
    return info


def bodyfitted_sampler(case, t):
    """Lab-frame velocity (u, v) / u_m at lab points (x, y) at time t: the mesh has moved by x_c(t), so a lab point
    is the mesh-frame point (x - x_c, y); inside the cylinder the velocity is the cylinder's."""
    from scipy.interpolate import LinearNDInterpolator
    c0 = fc.read_vectors(os.path.join(case, "0", "C"))[:, :2]
    u = fc.read_vectors(os.path.join(time_dir(case, t), "U"))[:, :2]
    near = np.abs(c0).max(axis=1) < 3.0 * D
    th = np.linspace(0, 2 * np.pi, 720, endpoint=False)
    wall = np.c_[0.5 * D * np.cos(th), 0.5 * D * np.sin(th)]
    uw = np.tile([cylinder_u(t), 0.0], (len(th), 1))
    interp = LinearNDInterpolator(np.r_[c0[near], wall], np.r_[u[near], uw])
    xc, ub = cylinder_x(t), cylinder_u(t)

    def sample(x, y):
        xm = np.asarray(x, float) - xc
        y = np.asarray(y, float)
        val = interp(np.c_[xm, y])
        inside = np.hypot(xm, y) < 0.5 * D
        val[inside] = [ub, 0.0]
        return val / UM, inside
    return sample


def run_bodyfitted(out, nt, steps_per_period, far, reuse=False):
    """reuse: take the finished run of the same nt and far radius from an earlier call instead of rerunning it."""
    name = f"oscyl_bodyfitted_nt{nt}"
    case = os.path.join(out, name)
    done = os.path.join(case, "finished.txt")  # "<far> <wall seconds>", written after a complete run
    if reuse and os.path.exists(done) and float(open(done).read().split()[0]) == far:
        info = bodyfitted_info(nt, steps_per_period)
        wall = float(open(done).read().split()[1])
        print(f"{name}: reusing the finished run in {case}", flush=True)
    else:
        shutil.rmtree(case, ignore_errors=True)
        info = make_bodyfitted_case(case, nt, steps_per_period, far)
        fc.run_foam(case, "blockMesh")
        fc.run_foam(case, "checkMesh")
        fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", "0")
        t0 = time.time()
        fc.run_foam(case, "pimpleFoam")
        wall = time.time() - t0
    keep = {time_dir(case, t) for t in info["sample_times"]} | {os.path.join(case, "0")}
    for d in os.listdir(case):  # the write interval is the steps' gcd: drop the time folders not sampled
        path = os.path.join(case, d)
        if os.path.isdir(path) and path not in keep and d.replace(".", "", 1).isdigit():
            shutil.rmtree(path)
    open(done, "w").write(f"{far} {wall}\n")
    curves = {}
    ref = reference()
    for ph, t in zip(PHASES, info["sample_times"]):
        sample = bodyfitted_sampler(case, t)
        for (comp, p, x) in ref:
            if p != ph:
                continue
            k = 0 if comp == "u" else 1
            dense, inside = sample(np.full_like(YY, x * D), YY * D)
            at_ref, _ = sample(np.full(len(ref[(comp, p, x)]), x * D), ref[(comp, p, x)][:, 0] * D)
            curves[(comp, ph, x)] = (YY, dense[:, k], ~inside, at_ref[:, k])
    cells = int(open(os.path.join(case, "constant", "polyMesh", "owner")).read().split("nCells:")[1].split()[0])
    return dict(name=name, nt=nt, cells=cells, wall_s=wall, cores=1, curves=curves, info=info,
                steps=round(max(info["sample_times"]) / info["dt"]))


def profile_errors(ours, bf):
    """{line: (max, rms, rms / u_m)} of ours - body-fitted on the dense grid over the fluid points; the first two
    divided by the body-fitted profile's peak there."""
    errs = {}
    for key, (yy, ref_vals, fluid, _) in bf["curves"].items():
        mine = ours(key)
        peak = np.abs(ref_vals[fluid]).max()
        d = (mine - ref_vals)[fluid]
        rms = float(np.sqrt(np.mean(d ** 2)))
        errs[key] = (float(np.abs(d).max() / peak), rms / peak, rms)
    return errs


def summarise(errs):
    """median RMS / peak, median max / peak, worst max / peak, median RMS / u_m over the 16 profiles."""
    e = np.array(list(errs.values()))
    return float(np.median(e[:, 1])), float(np.median(e[:, 0])), float(e[:, 0].max()), float(np.median(e[:, 2]))


def plot_profiles(rows, bf, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 4, figsize=(13, 12), sharey=True)
    xs = (-0.6, 0.0, 0.6, 1.2)
    for col, x in enumerate(xs):
        for row, (comp, ph) in enumerate([("u", 180), ("v", 180), ("u", 210), ("v", 210)]):
            ax = axes[row][col]
            for r in rows:
                yy, ours, data = r["curves"][(comp, ph, x)]
                ax.plot(ours, yy, lw=1, label=f"tfsi {r['label']}")
            if bf:
                yy, vals, _, _ = bf["curves"][(comp, ph, x)]
                ax.plot(vals, yy, "k-", lw=1.4, label=f"body-fitted ({bf['cells']} cells)")
            data = reference()[(comp, ph, x)]
            ax.plot(data[:, 1], data[:, 0], "ko", ms=3, label="Dütsch et al. 1998")
            ax.set_title(f"{comp}/u_m, phase {ph}, x/D = {x}", fontsize=9)
            if row == 0 and col == 0:
                ax.legend(fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("velocity / u_m")
    for ax in axes[:, 0]:
        ax.set_ylabel("y / D")
    fig.tight_layout()
    fig.savefig(path, dpi=70)
    print(f"plot: {path}")


def plot_error_vs_time(rows, bfs, path):
    """Median RMS profile error / peak against wall time: immersed runs vs Dütsch and vs the finest body-fitted run,
    and the coarser body-fitted runs vs the finest (their own convergence)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    rr = sorted(rows, key=lambda r: r["wall_s"])
    ax.loglog([r["wall_s"] for r in rr], [r["rms"] for r in rr], "o-", label="tfsi vs Dütsch (digitised)")
    if bfs:
        ax.loglog([r["wall_s"] for r in rr], [r["bf_rms"] for r in rr], "s-", label="tfsi vs body-fitted")
        ax.loglog([r["wall_s"] for r in rr], [max(e[1] for e in r["bf_errors"].values()) for r in rr], "v:",
                  label="tfsi vs body-fitted, worst profile")
        coarse = [b for b in bfs[:-1]]
        if coarse:
            ax.loglog([b["wall_s"] for b in coarse], [b["self_rms"] for b in coarse], "^--k",
                      label="body-fitted vs finest body-fitted")
        for b in bfs:
            ax.axhline(b["dutsch_rms"], color="0.6", lw=0.6)
        ax.text(rr[0]["wall_s"], bfs[-1]["dutsch_rms"] * 1.05, "body-fitted vs Dütsch", fontsize=7, color="0.4")
    for r in rr:
        ax.annotate(r["label"], (r["wall_s"], r["rms"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(0.05, color="r", ls="--", lw=0.8, label="5 % target")
    ax.set_xlabel("wall time (s), 2 shared cores (body-fitted: 1)")
    ax.set_ylabel("RMS error / peak (median over 16 profiles)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    print(f"plot: {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=run_spec, nargs="*", default=[(10, None, 0), (25, None, 0)],
                    help="runs: N = uniform D/N core (cells and particles per diameter); N:M = D/N core with the band "
                         "around the cylinder's path (|x| <= 1.4 D, |y| <= 0.7 D) at D/M")
    ap.add_argument("--steps-per-period", type=int, default=600, help="time steps per oscillation period")
    ap.add_argument("--amr-margin", type=float, default=0.2,
                    help="N+L runs: refine within this distance of the cylinder's particles, in D (its Stokes layer "
                         "is 0.13 D)")
    ap.add_argument("--amr-interval", type=int, default=2, help="N+L runs: steps between refinement passes")
    ap.add_argument("--reference", choices=["dutsch", "bodyfitted"], default="dutsch",
                    help="bodyfitted: also run the moving body-fitted mesh and compare everything with it")
    ap.add_argument("--bf-nt", type=int, nargs="+", default=[24, 36, 54],
                    help="body-fitted O-grids: cells per quarter circumference (2 nt radial); the last is the "
                         "reference")
    ap.add_argument("--reuse", action="store_true",
                    help="reuse the runs an earlier call finished in --out (same mesh, steps and, for body-fitted "
                         "runs, far radius) instead of rerunning them")
    ap.add_argument("--bf-far", type=float, default=FAR, help="radius of the body-fitted grid's outer circle, in D")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "oscillating_cylinder"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--plot", default="")
    ap.add_argument("--error-plot", default="", help="PNG of the error against wall time")
    ap.add_argument("--json", default="", help="write the immersed runs' results as JSON")
    ap.add_argument("--assert-rms", type=float, default=None,
                    help="exit 1 unless the median over the profiles of RMS error / profile peak is below this (CI)")
    ap.add_argument("--assert-bf-rms", type=float, nargs="+", default=None,
                    help="with --reference bodyfitted: exit 1 unless every immersed run's median RMS error / peak "
                         "against the finest body-fitted grid is below this (one value for all runs, or one per "
                         "--n run, in order) (CI)")
    a = ap.parse_args()
    if a.assert_bf_rms is not None:
        if a.reference != "bodyfitted":
            ap.error("--assert-bf-rms needs --reference bodyfitted")
        if len(a.assert_bf_rms) not in (1, len(a.n)):
            ap.error(f"--assert-bf-rms takes one bound or one per --n run ({len(a.n)}), not {len(a.assert_bf_rms)}")
        bf_bounds = a.assert_bf_rms * len(a.n) if len(a.assert_bf_rms) == 1 else a.assert_bf_rms
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':18s} {'cells':>7s} {'steps':>6s} {'median max-err':>14s} {'max err':>8s} {'median rms':>10s} "
          f"{'wall s':>7s} {'cores':>5s}   (vs Dütsch et al., at the digitised points)")
    for n, band, levels in a.n:
        r = run_one(a.out, n, a.steps_per_period, a.np_fluid, band, a.reuse, levels, a.amr_margin, a.amr_interval)
        e = np.array(list(r["errors"].values()))
        r["median"], r["max"], r["rms"] = float(np.median(e[:, 0])), float(e[:, 0].max()), float(np.median(e[:, 1]))
        rows.append(r)
        print(f"{r['name']:18s} {r['cells']:7d} {r['steps']:6d} {r['median']:14.3f} {r['max']:8.3f} {r['rms']:10.3f} "
              f"{r['wall_s']:7.1f} {r['cores']:5d}", flush=True)
        for k in sorted(r["errors"]):
            print(f"    {k[0]} phase {k[1]:3d} x/D = {k[2]:5.2f}: max |err| / peak = {r['errors'][k][0]:.3f}, "
                  f"rms / peak = {r['errors'][k][1]:.3f}")
    bfs = []
    if a.reference == "bodyfitted":
        ref = reference()
        for nt in a.bf_nt:
            steps = 12 * math.ceil(1.75 * nt)  # wall Courant number about 0.5; the phases fall on whole steps
            b = run_bodyfitted(a.out, nt, steps, a.bf_far, a.reuse)
            # the body-fitted solution against the Dütsch digitisation, with the metric of the immersed rows
            e = []
            for key, (_, _, _, at_ref) in b["curves"].items():
                peak = np.abs(ref[key][:, 1]).max()
                d = at_ref - ref[key][:, 1]
                e.append((np.abs(d).max() / peak, np.sqrt(np.mean(d ** 2)) / peak))
            e = np.array(e)
            b["dutsch_rms"], b["dutsch_max"] = float(np.median(e[:, 1])), float(np.median(e[:, 0]))
            bfs.append(b)
        best = bfs[-1]
        print(f"\nbody-fitted reference: O-grid to r = {a.bf_far} D, pimpleFoam alone, 1 core; errors on the dense "
              f"lines |y| <= 1.5 D over the fluid points, / peak of the finest body-fitted profile ({best['name']})")
        print(f"{'case':22s} {'cells':>7s} {'steps':>6s} {'median rms':>10s} {'median max':>10s} {'worst max':>9s} "
              f"{'rms / u_m':>9s} {'vs Dütsch rms':>13s} {'wall s':>7s}")
        for b in bfs:
            if b is not best:
                errs = profile_errors(lambda k, b=b: b["curves"][k][1], best)
                b["self_rms"], b["self_max"], b["self_worst"], b["self_um"] = summarise(errs)
                rms, mx, worst = f"{b['self_rms']:10.4f}", f"{b['self_max']:10.4f}", f"{b['self_worst']:9.4f}"
                um = f"{b['self_um']:9.4f}"
            else:
                rms, mx, worst, um = f"{'(ref)':>10s}", f"{'':10s}", f"{'':9s}", f"{'':9s}"
            print(f"{b['name']:22s} {b['cells']:7d} {b['steps']:6d} {rms} {mx} {worst} {um} {b['dutsch_rms']:13.3f} "
                  f"{b['wall_s']:7.1f}")
        for r in rows:
            errs = profile_errors(lambda k, r=r: r["curves"][k][1], best)
            r["bf_errors"] = errs
            r["bf_rms"], r["bf_max"], r["bf_worst"], r["bf_um"] = summarise(errs)
            print(f"{r['name']:22s} {r['cells']:7d} {r['steps']:6d} {r['bf_rms']:10.4f} {r['bf_max']:10.4f} "
                  f"{r['bf_worst']:9.4f} {r['bf_um']:9.4f} {r['rms']:13.3f} {r['wall_s']:7.1f}")
            for k in sorted(errs):
                print(f"    {k[0]} phase {k[1]:3d} x/D = {k[2]:5.2f}: max |err| / peak = {errs[k][0]:.3f}, "
                      f"rms / peak = {errs[k][1]:.3f}")
    if a.json:
        import json
        keep = ("name", "label", "cells", "mean_cells", "rms", "median", "bf_rms", "bf_worst", "wall_s", "cores",
                "steps", "run_dir")
        json.dump([{k: r.get(k) for k in keep} for r in rows], open(a.json, "w"), indent=1)
    if a.plot:
        plot_profiles(rows, bfs[-1] if bfs else None, a.plot)
    if a.error_plot and rows:
        plot_error_vs_time(rows, bfs, a.error_plot)
    if a.assert_rms is not None or a.assert_bf_rms is not None:
        bad = []
        for i, r in enumerate(rows):
            if a.assert_rms is not None and not r["rms"] < a.assert_rms:
                bad.append(f"{r['name']}: median RMS profile error vs Dütsch {r['rms']:.3f} >= {a.assert_rms}")
            if a.assert_bf_rms is not None and not r["bf_rms"] < bf_bounds[i]:
                bad.append(f"{r['name']}: median RMS profile error vs body-fitted {r['bf_rms']:.4f} >= "
                           f"{bf_bounds[i]}")
        print("\n".join(bad) if bad else "all bounds hold")
        failed = len({b.split(":")[0] for b in bad})
        print(f"{len(rows) - failed} passed, {failed} failed")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
