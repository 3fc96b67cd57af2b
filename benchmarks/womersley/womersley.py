#!/usr/bin/python3
"""Womersley flow through immersed walls: pulsatile flow in a straight tube whose wall is a static particle cloud
on a Cartesian mesh, against the analytic solution, with a body-fitted tube as the sharp-wall reference.

The tube (radius R = 10 mm, axis x) is periodic along x (cyclic ends, --nx 2 cells long, each R / N long up to
N = 16, R / 16 up to N = 64 and 4 R / N beyond: the flow does not depend on x). It is driven by a uniform body force, the pressure gradient -1/rho dp/dx = K0 + K1 cos(omega t) with period
T = 1 s, applied with OpenFOAM's own tabulatedAccelerationSource fvOption (a table of the acceleration of the frame,
a = -K(t) x). K0 makes a Poiseuille centreline velocity U0 = 0.1 m/s and K1 a Womersley centreline amplitude of
U0 as well, so the velocity ranges from about 0 to 2 U0 with reversal near the wall. nu = omega R^2 / Wo^2.

  immersed:    a Cartesian box |y|, |z| <= R + 3 dx, N = R / dx cells per radius, dx = d_p (the mesh aligned with
               the particle lattice); the wall is a static cloud filling everything outside r = R (a square minus
               a circle, from an STL written here), the box sides are no-slip. Run coupled (build/bin/tfsi).
  bodyfitted:  the same tube as a blockMesh O-grid (a square core and four arc blocks, as in tobin.py), n = round(pi
               N / 2) cells per quarter circumference (the wall-tangential size R / N), no-slip wall; pimpleFoam
               alone. The sharp-wall reference at the same cell size.

Both start from the analytic solution at t = 0 (in the cells whose centre is inside r < R, zero elsewhere), run
backward (second-order) time stepping with --steps per cycle (default 200, times N / 32 beyond N = 32), 3 cycles
at Wo <= 5 and 6 above, and are compared over the last cycle (20 phases):
error = max over the fluid cell centres (r < R) and the phases of |u_x - u_exact| over the peak velocity (the
largest |u_exact| over the cycle); also its RMS. The flow rate Q(t) (every step, volIntegrate of U / L) gives the
amplitude and the phase lag of its first harmonic against the pressure gradient's, against the analytic ones, and
the cycle-to-cycle change (periodicity). Womersley: u = K0 (R^2 - r^2) / (4 nu) + Re{K1 / (i omega) [1 - J0(L r / R)
/ J0(L)] e^(i omega t)}, L = i^(3/2) Wo; Q_1 = K1 pi R^2 / (i omega) [1 - 2 J1(L) / (L J0(L))]
(Womersley 1955; J0, J1 from scipy.special, or their power series if scipy is missing).

The immersed runs take --wall-offset (the cloud's inner surface at R - offset dx; 0: on the wall) and --dp-ratio
(d_p = dx / ratio) series. --reuse evaluates runs an earlier call finished in --out with the same set-up.

usage: womersley.py [--wo 4 10] [--n 8 16 32] [--n-per-wo 10:8,16,32] [--wall-offset 0 0.5] [--reference
                    bodyfitted|none] [--cycles 3] [--steps 200] [--out DIR] [--reuse] [--plot FILE.png] [--json FILE]
                    [--assert-err 0.175] [--assert-q 0.155] [--assert-phase 2.5] [--assert-bf-err 0.0075]
"""
import argparse
import json
import math
import os
import re
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402
from foamcase import HEADER, REPO, write  # noqa: E402

R = 0.01            # tube radius, m
PERIOD = 1.0        # s
U0 = 0.1            # Poiseuille centreline velocity and Womersley centreline amplitude, m/s
NX = 2              # cells along the (periodic) axis (--nx; 2 and 4 give the same errors)
WALL = 3            # immersed wall thickness on the axes, in cells
N_PHASES = 20       # samples of the last cycle
OMEGA = 2 * math.pi / PERIOD
P_SOLVER = "pcg"    # --p-solver (GAMG did not reach 1e-10 on the immersed case within 1000 cycles)
TOL = 1e-10         # --tolerance, of U
P_TOL = 1e-9        # of p
NON_ORTHOGONAL = {True: 0, False: 1}   # non-orthogonal correctors: immersed (Cartesian box), body-fitted (O-grid)


# ------------------------------------------------------------------------------------------------ analytic
def bessel(n, z):
    """J_n(z) for complex z (n = 0, 1): scipy if present, else the power series (|z| <= 15 here)."""
    try:
        from scipy.special import jv
        return jv(n, z)
    except ImportError:
        z = np.asarray(z, dtype=complex)
        s = np.zeros_like(z)
        term = (z / 2) ** n / math.factorial(n)
        for k in range(80):
            s = s + term
            term = term * (-(z / 2) ** 2) / ((k + 1) * (k + 1 + n))
        return s


class Womersley:
    def __init__(self, wo):
        self.wo = wo
        self.nu = OMEGA * R * R / wo ** 2
        self.lam = (1j) ** 1.5 * wo
        self.k0 = 4 * self.nu * U0 / R ** 2
        self.k1 = U0 * OMEGA / abs(1 - 1 / bessel(0, self.lam))
        self.q0 = math.pi * R ** 4 * self.k0 / (8 * self.nu)
        self.q1 = self.k1 * math.pi * R * R / (1j * OMEGA) * (1 - 2 * bessel(1, self.lam) / (self.lam * bessel(0, self.lam)))
        tt = np.linspace(0, PERIOD, 721)
        self.peak = float(np.abs(self.u(np.zeros(1), tt[:, None])).max())

    def u(self, r, t):
        r = np.asarray(r, dtype=float)
        uh = self.k1 / (1j * OMEGA) * (1 - bessel(0, self.lam * r / R) / bessel(0, self.lam))
        return self.k0 * (R * R - r * r) / (4 * self.nu) + np.real(uh * np.exp(1j * OMEGA * np.asarray(t)))

    def force(self, t):
        return self.k0 + self.k1 * np.cos(OMEGA * t)

    def phase_lag_deg(self):
        """How far the flow rate's first harmonic lags the pressure gradient's (degrees)."""
        return -math.degrees(np.angle(self.q1))


# ------------------------------------------------------------------------------------------------ case files
def accel_table(case, w, t_end, dt):
    """constant/womersley_acceleration.dat for tabulatedAccelerationSource: a = -K(t) x (the body force is -a)."""
    ts = np.arange(0.0, t_end + 10 * dt, PERIOD / 400)
    rows = "\n".join(f"({t:.9g} (({-w.force(t):.12g} 0 0) (0 0 0) (0 0 0)))" for t in ts)
    write(f"{case}/constant/womersley_acceleration.dat", f"{len(ts)}\n(\n{rows}\n)\n")


def fv_options(case, coupled):
    drive = ('womersleyDrive { type tabulatedAccelerationSource; active yes; '
             'timeDataFileName "$FOAM_CASE/constant/womersley_acceleration.dat"; }\n')
    tfsi = 'tfsiForcing { type tfsiDirectForcing; libs ("libtfsiFoamAdapter.so"); fields (U); }\n' if coupled else ""
    write(f"{case}/constant/fvOptions", HEADER % ("dictionary", "fvOptions") + drive + tfsi)


def common(case, w, t_end, dt, coupled):
    # backward in time: the temporal error (omega dt)^2 stays far below the spatial one at 200 steps per cycle
    fc.write_common(case, f"{w.nu:.10g}", with_decompose=False, p_solver=P_SOLVER, ddt="backward")
    fv_options(case, coupled)
    accel_table(case, w, t_end, dt)
    # The O-grid's core corners are non-orthogonal: without a non-orthogonal corrector a cross flow grew there from the
    # first steps at N = 32 (Courant number 0.25) until the run blew up at 0.06 s. The Cartesian mesh needs none.
    # Multigrid for U as well: at N = 64 the viscous number nu dt / dx^2 is about 20 and symGaussSeidel took 200-400
    # sweeps per component and step. The tolerance is tight because OpenFOAM normalises the residual with the whole
    # matrix, whose solid rows carry the forcing's 1e6 A_P: at 1e-8 the immersed N = 8 run's flow-rate amplitude
    # moved by 2.5 % of itself.
    write(f"{case}/system/fvSolution", HEADER % ("dictionary", "fvSolution") + """
solvers
{
    p { %s tolerance %g; relTol 0.01; maxIter 2000; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver GAMG; smoother GaussSeidel; nCellsInCoarsestLevel 50; tolerance %g; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors %d; pRefCell 0; pRefValue 0; }
""" % (fc.P_SOLVERS[P_SOLVER], P_TOL, TOL, NON_ORTHOGONAL[coupled]))
    tfsi_libs = 'libs ("libtfsiFoamAdapter.so");' if coupled else ""
    tfsi_fo = 'tfsi { type tfsiCoupling; libs ("libtfsiFoamAdapter.so"); }' if coupled else ""
    write_interval = PERIOD / N_PHASES
    write(f"{case}/system/controlDict", HEADER % ("dictionary", "controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {t_end:.10g};
deltaT {dt:.12g}; writeControl runTime; writeInterval {write_interval:.10g}; purgeWrite {N_PHASES};
writeFormat ascii; writePrecision 12; timeFormat general; timePrecision 10; runTimeModifiable false;
{tfsi_libs}
functions
{{
    {tfsi_fo}
    flowRate {{ type volFieldValue; libs ("libfieldFunctionObjects.so"); fields (U); operation volIntegrate;
               regionType all; writeFields false; log false; writeControl timeStep; writeInterval 1; }}
}}
""")


def initial_u(case, w, centres):
    r = np.hypot(centres[:, 1], centres[:, 2])
    ux = np.where(r < R, w.u(np.minimum(r, R), 0.0), 0.0)
    vals = "\n".join(f"({v:.12g} 0 0)" for v in ux)
    return f"nonuniform List<vector> {len(ux)}\n(\n{vals}\n)"


def read_centres(case):
    os.makedirs(f"{case}/0", exist_ok=True)
    fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", "0")
    c = fc.read_vectors(f"{case}/0/C")
    for f in os.listdir(f"{case}/0"):
        os.remove(f"{case}/0/{f}")
    return c


def fields_0(case, w, centres, wall_patch, cyc=("left", "right")):
    a, b = cyc
    write(f"{case}/0/U", HEADER % ("volVectorField", "U") + f"""
dimensions [0 1 -1 0 0 0 0]; internalField {initial_u(case, w, centres)};
boundaryField {{ {wall_patch} {{ type noSlip; }} {a} {{ type cyclic; }} {b} {{ type cyclic; }} }}
""")
    write(f"{case}/0/p", HEADER % ("volScalarField", "p") + f"""
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField {{ {wall_patch} {{ type zeroGradient; }} {a} {{ type cyclic; }} {b} {{ type cyclic; }} }}
""")


def cyclic_patches(left_faces, right_faces):
    return (f"    left {{ type cyclic; neighbourPatch right; faces ( {' '.join(left_faces)} ); }}\n"
            f"    right {{ type cyclic; neighbourPatch left; faces ( {' '.join(right_faces)} ); }}\n")


def axial_cells(n):
    """Length of a cell along the axis in cross-section cells: 1 up to N = 16, then N / 16 (axial cells of R / 16),
    so that the axial Courant number stays about 1.4 at 200 steps per cycle: with N / R^-1 cells of R / 64 and a
    Courant number of 5 the body-fitted run blew up (cross flow from the O-grid's non-orthogonality). At most 4:
    the immersed N = 80 run with cells 5 dx long (and 400 steps per cycle) grew a cross flow (Courant number 28)."""
    return min(4, max(1, round(n / 16)))


def box_mesh(case, n):
    """Cartesian box [0, NX dx] x [-W, W]^2, W = R + WALL dx, dx = R / n: one block, aligned with the lattice."""
    dx = R / n
    m = n + WALL
    W = m * dx
    L = NX * axial_cells(n) * dx
    v = [(x, y, z) for z in (-W, W) for y in (-W, W) for x in (0.0, L)]
    # vertex index: 4 k + 2 j + i (x index i, y index j, z index k)
    vid = lambda i, j, k: 4 * k + 2 * j + i  # noqa: E731
    q = lambda *ids: "(" + " ".join(str(vid(*t)) for t in ids) + ")"  # noqa: E731
    walls = [q((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)), q((0, 1, 0), (0, 1, 1), (1, 1, 1), (1, 1, 0)),
             q((0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)), q((0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1))]
    left = [q((0, 0, 0), (0, 0, 1), (0, 1, 1), (0, 1, 0))]
    right = [q((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1))]
    write(f"{case}/system/blockMeshDict", HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {' '.join(f'({x:.10g} {y:.10g} {z:.10g})' for x, y, z in v)} );
blocks ( hex ({vid(0,0,0)} {vid(1,0,0)} {vid(1,1,0)} {vid(0,1,0)} {vid(0,0,1)} {vid(1,0,1)} {vid(1,1,1)} {vid(0,1,1)})
         ({NX} {2 * m} {2 * m}) simpleGrading (1 1 1) );
boundary
(
    box {{ type wall; faces ( {' '.join(walls)} ); }}
{cyclic_patches(left, right)});
""")
    return dict(cells=NX * 4 * m * m, dx=dx, W=W, L=L)


def ogrid_mesh(case, n, L):
    """O-grid tube of radius R and length L along x: square core of half-width R / 2 and four arc blocks; n cells
    per quarter circumference, nr radially (cells about as wide as tall at the wall), NX along x."""
    a, c = 0.5 * R, R / math.sqrt(2)
    nr = max(3, round((R - a) / (0.5 * math.pi * R / n)))
    sec = [(-a, -a), (a, -a), (a, a), (-a, a), (-c, -c), (c, -c), (c, c), (-c, c)]
    verts = [(x, y, z) for x in (0.0, L) for (y, z) in sec]
    v = lambda k, i: 8 * k + i  # noqa: E731
    quads = {"core": (0, 1, 2, 3), "bottom": (4, 5, 1, 0), "right": (5, 6, 2, 1), "top": (6, 7, 3, 2),
             "left": (7, 4, 0, 3)}
    cells = {"core": (n, n), "bottom": (n, nr), "right": (n, nr), "top": (n, nr), "left": (n, nr)}
    blocks, arcs = [], []
    for name, qd in quads.items():
        ids = [v(0, i) for i in qd] + [v(1, i) for i in qd]
        c1, c2 = cells[name]
        blocks.append(f"hex ({' '.join(map(str, ids))}) ({c1} {c2} {NX}) simpleGrading (1 1 1)")
    for k, x in enumerate((0.0, L)):
        for (i, j, (ym, zm)) in [(4, 5, (0, -R)), (5, 6, (R, 0)), (6, 7, (0, R)), (7, 4, (-R, 0))]:
            arcs.append(f"arc {v(k, i)} {v(k, j)} ({x:.10g} {ym:.10g} {zm:.10g})")
    wall = [f"({v(0, i)} {v(0, j)} {v(1, j)} {v(1, i)})" for (i, j) in [(4, 5), (5, 6), (6, 7), (7, 4)]]
    left = [f"({' '.join(str(v(0, i)) for i in reversed(qd))})" for qd in quads.values()]
    right = [f"({' '.join(str(v(1, i)) for i in qd)})" for qd in quads.values()]
    write(f"{case}/system/blockMeshDict", HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {' '.join(f'({x:.10g} {y:.10g} {z:.10g})' for x, y, z in verts)} );
blocks ( {' '.join(blocks)} );
edges ( {' '.join(arcs)} );
boundary
(
    wall {{ type wall; faces ( {' '.join(wall)} ); }}
{cyclic_patches(left, right)});
""")
    return dict(cells=(n * n + 4 * n * nr) * NX, n=n, nr=nr)


def wall_stl(path, W, L, r_in, dp, m=512):
    """Closed surface of the solid outside r = R in the square |y|, |z| <= W, x in [x0, x1] (slightly beyond the
    mesh), as an ASCII STL: the inner circle (m segments, m a multiple of 8 so the square's corners are vertices),
    the outer square through the same rays, and the two annular end caps."""
    x0, x1 = -0.25 * dp, L + 0.25 * dp   # no lattice point (at (i + 1/2) dp) between them and the mesh
    th = 2 * math.pi * np.arange(m) / m
    inner = np.stack([r_in * np.cos(th), r_in * np.sin(th)], 1)
    ray = np.stack([np.cos(th), np.sin(th)], 1)
    outer = ray * (W / np.abs(ray).max(axis=1))[:, None]
    tris = []
    for k in range(m):
        k1 = (k + 1) % m
        i0, i1, o0, o1 = inner[k], inner[k1], outer[k], outer[k1]
        P = lambda x, p: (x, p[0], p[1])  # noqa: E731
        # inner cylinder (normal towards the axis: out of the solid)
        tris += [(P(x0, i0), P(x0, i1), P(x1, i1)), (P(x0, i0), P(x1, i1), P(x1, i0))]
        # outer square (normal outwards)
        tris += [(P(x0, o0), P(x1, o1), P(x0, o1)), (P(x0, o0), P(x1, o0), P(x1, o1))]
        # end caps (x0: normal -x; x1: normal +x)
        tris += [(P(x0, i0), P(x0, o1), P(x0, i1)), (P(x0, i0), P(x0, o0), P(x0, o1))]
        tris += [(P(x1, i0), P(x1, i1), P(x1, o1)), (P(x1, i0), P(x1, o1), P(x1, o0))]
    lines = ["solid tube_wall"]
    for a_, b_, c_ in tris:
        nrm = np.cross(np.subtract(b_, a_), np.subtract(c_, a_))
        nrm = nrm / (np.linalg.norm(nrm) or 1.0)
        lines.append(f"facet normal {nrm[0]:.6e} {nrm[1]:.6e} {nrm[2]:.6e}\nouter loop")
        lines += [f"vertex {p[0]:.10e} {p[1]:.10e} {p[2]:.10e}" for p in (a_, b_, c_)]
        lines.append("endloop\nendfacet")
    lines.append("endsolid tube_wall")
    write(path, "\n".join(lines) + "\n")


def make_config(path, name, dx, t_end, stl, margin):
    # stl: an absolute path (tfsi run copies the YAML into the run folder, and a relative surface path is then
    # looked up beside the copy, where the STL is not)
    write(path, f"""# Womersley flow through immersed walls, written by benchmarks/womersley/womersley.py.
version: 1
run: {{name: {name}, output_dir: output, progress: plain, output_interval: {t_end:.10g}}}
fluid: {{rho: 1000}}
particles: {{spacing: {dx:.10g}}}
forcing: {{sharpening: {{type: power, exponent: 1.2}}}}
coupling: {{active_margin: {margin:.10g}}}
bodies:
  - {{name: tube_wall, kind: static, shape: {{type: surface, file: {stl}}}}}
""")


# ------------------------------------------------------------------------------------------------ run and measure
def read_flow_rate(case, L):
    path = os.path.join(case, "postProcessing", "flowRate", "0", "volFieldValue.dat")
    t, q = [], []
    for line in open(path):
        if line.startswith("#"):
            continue
        m = re.match(r"\s*([-0-9.eE+]+)\s+\(\s*([-0-9.eE+]+)", line)
        if m:
            t.append(float(m.group(1)))
            q.append(float(m.group(2)) / L)
    return np.array(t), np.array(q)


def harmonic(t, q, t0):
    """Mean and complex first-harmonic amplitude of q over one cycle [t0, t0 + T] (trapezoidal on the steps)."""
    s = (t > t0 - 1e-9) & (t <= t0 + PERIOD + 1e-9)
    ts, qs = t[s], q[s]
    mean = np.trapz(qs, ts) / PERIOD
    c1 = 2 * np.trapz(qs * np.exp(-1j * OMEGA * ts), ts) / PERIOD
    return mean, c1


def evaluate(case, w, centres, t_end, L, cells_fluid_mask=None):
    times = sorted((d for d in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", d) and float(d) > 0),
                   key=float)[-N_PHASES:]
    r = np.hypot(centres[:, 1], centres[:, 2])
    fluid = r < R
    errs, sq, prof = [], [], []
    for d in times:
        t = float(d)
        U = fc.read_vectors(os.path.join(case, d, "U"))
        ue = w.u(r[fluid], t)
        e = U[fluid, 0] - ue
        errs.append(np.abs(e).max())
        sq.append(np.mean(e ** 2))
        prof.append((t, U[:, 0]))
    tq, q = read_flow_rate(case, L)
    t_last = t_end - PERIOD
    mean, c1 = harmonic(tq, q, t_last)
    mean_p, c1_p = harmonic(tq, q, t_last - PERIOD)
    return dict(err_max=float(max(errs)) / w.peak, err_rms=float(math.sqrt(np.mean(sq))) / w.peak,
                q_mean=float(mean), q_amp=float(abs(c1)), q_phase=float(-math.degrees(np.angle(c1))),
                q_mean_rel=float(mean / w.q0 - 1), q_amp_rel=float(abs(c1) / abs(w.q1) - 1),
                phase_err=float(-math.degrees(np.angle(c1)) - w.phase_lag_deg()),
                periodicity=float(max(abs(mean - mean_p), abs(c1 - c1_p)) / abs(w.q1)),
                profiles=prof, r=r, centres=centres, tq=tq, q=q)


def run_one(out, wo, n, kind, cycles, steps, np_fluid, offset=0.0, dp_ratio=1, reuse=False):
    w = Womersley(wo)
    # Finer than N = 32 the time step falls with the cell size: at N = 64 with 200 steps per cycle a cross flow grew
    # from round-off after 1.7 s (Courant number 16) in the immersed run.
    steps = round(steps * max(1.0, n / 32))
    # The body-fitted O-grid needs an axial Courant number below about 1 (at N = 16 with 200 steps per cycle, about
    # 1.6, a cross flow grew from the core's non-orthogonal corners and the run blew up at 0.78 s): its steps grow
    # with N from N = 8 on.
    if kind == "bodyfitted":
        steps = steps * max(1, n // 8)
    name = f"wom_wo{wo:g}_{'ib' if kind == 'immersed' else 'bf'}_n{n}"
    if kind == "immersed" and offset:
        name += f"_off{offset:g}".replace(".", "p")
    if kind == "immersed" and dp_ratio != 1:
        name += f"_dp{dp_ratio:d}"
    src = os.path.join(out, name + "_src")
    run_dir = os.path.join(out, name)
    record = os.path.join(run_dir, "womersley_run.json")
    setup = dict(wo=wo, n=n, kind=kind, cycles=cycles, steps=steps, nx=NX, offset=offset, dp_ratio=dp_ratio,
                 p_solver=P_SOLVER, tolerance=TOL)
    if kind == "bodyfitted":
        setup["non_orthogonal_correctors"] = NON_ORTHOGONAL[False]
    if reuse and os.path.exists(record) and json.load(open(record))["setup"] == setup:
        rec = json.load(open(record))
        r = evaluate(os.path.join(run_dir, "case"), w, np.array(rec["centres"]), cycles * PERIOD, rec["L"])
        r.update(rec["row"], w=w)
        return r
    shutil.rmtree(src, ignore_errors=True)
    case = os.path.join(src, "case")
    dt = PERIOD / steps
    t_end = cycles * PERIOD
    coupled = kind == "immersed"
    if coupled:
        info = box_mesh(case, n)
        L = info["L"]
    else:
        L = NX * axial_cells(n) * R / n
        info = ogrid_mesh(case, round(math.pi * n / 2), L)
    common(case, w, t_end, dt, coupled)
    fc.run_foam(case, "blockMesh")
    centres = read_centres(case)
    fields_0(case, w, centres, "box" if coupled else "wall")
    shutil.rmtree(run_dir, ignore_errors=True)
    t0 = time.time()
    if coupled:
        stl = os.path.abspath(os.path.join(src, "wall.stl"))
        wall_stl(stl, info["W"], L, R - offset * info["dx"], info["dx"] / dp_ratio)
        # The margin must cover the longest cell (the axial one, axial_cells(n) dx): with the default 2 d_p the N = 64
        # run lost solid cells (the engine warns) and leaked: max error 38 % instead of about 3 %.
        make_config(os.path.join(src, "run.yaml"), name, info["dx"] / dp_ratio, t_end, stl,
                    max(2.0, 1.5 * axial_cells(n)) * info["dx"])
        fc.run_tfsi(case, os.path.join(src, "run.yaml"), run_dir, np_fluid)
        run_case = os.path.join(run_dir, "case")
        summary = json.load(open(os.path.join(run_dir, "output", f"{name}_summary.json")))
        particles, cores = summary["particles"], np_fluid + 1
        slip = summary.get("solid_slip_final", float("nan"))
    else:
        shutil.copytree(src, run_dir)
        run_case = os.path.join(run_dir, "case")
        fc.run_foam(run_case, "pimpleFoam")
        particles, cores, slip = 0, 1, float("nan")
    wall_s = time.time() - t0
    r = evaluate(run_case, w, centres, t_end, L)
    row = dict(name=name, wo=wo, n=n, kind=kind, offset=offset if coupled else 0.0, dp_ratio=dp_ratio if coupled else 1,
               cells=info["cells"], particles=particles, wall_s=wall_s, cores=cores, steps=int(round(steps * cycles)),
               slip=slip, nu=w.nu)
    json.dump(dict(setup=setup, row=row, L=L, centres=centres.tolist()), open(record, "w"))
    r.update(row, w=w)
    return r


def series_name(r):
    if r["kind"] == "bodyfitted":
        return "body-fitted O-grid"
    return ("immersed walls" + (f", cloud at R - {r['offset']:g} dx" if r["offset"] else "") +
            (f", d_p = dx/{r['dp_ratio']}" if r["dp_ratio"] != 1 else ""))


def order(rows):
    """Observed order of err_max in the cell size over a kind's resolutions (least squares in log-log) and pairwise."""
    rows = sorted(rows, key=lambda r: r["n"])
    if len(rows) < 2:
        return None, []
    h = np.log([1.0 / r["n"] for r in rows])
    e = np.log([r["err_max"] for r in rows])
    p = float(np.polyfit(h, e, 1)[0])
    pair = [float((e[i] - e[i + 1]) / (h[i] - h[i + 1])) for i in range(len(rows) - 1)]
    return p, pair


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    wos = sorted({r["wo"] for r in rows})
    fig, axes = plt.subplots(len(wos), 3, figsize=(15, 4.2 * len(wos)), squeeze=False)
    for row_ax, wo in zip(axes, wos):
        mine = [r for r in rows if r["wo"] == wo]
        series = {}
        for r in sorted(mine, key=lambda r: r["n"]):
            series.setdefault(series_name(r), []).append(r)
        ib = [r for r in mine if r["kind"] == "immersed" and not r["offset"] and r["dp_ratio"] == 1]
        ib = sorted(ib or [r for r in mine if r["kind"] == "immersed"], key=lambda r: r["n"])
        bf = sorted([r for r in mine if r["kind"] == "bodyfitted"], key=lambda r: r["n"])
        w = mine[0]["w"]
        ax = row_ax[0]
        best = ib[-1] if ib else bf[-1]
        rr = np.linspace(0, R, 200)
        c = best["centres"]
        band = (np.abs(c[:, 2]) < 0.51 * R / best["n"]) & (c[:, 1] >= 0)
        for k, (t, ux) in enumerate(best["profiles"][::4]):
            ax.plot(rr / R, w.u(rr, t) / w.peak, color=f"C{k}", lw=1, label=f"t/T = {t % PERIOD:.2f}")
            ax.plot(best["r"][band] / R, ux[band] / w.peak, "o", ms=3, color=f"C{k}", mfc="none")
        ax.set_xlabel("r / R")
        ax.set_ylabel("u_x / u_peak")
        ax.set_title(f"Wo {wo:g}: {best['kind']} N = {best['n']} (o) vs Womersley (lines)", fontsize=9)
        ax.legend(fontsize=7)
        ax = row_ax[1]
        for k, (lab, lst) in enumerate(series.items()):
            mk = "s--" if lst[0]["kind"] == "bodyfitted" else ("o-", "^-", "v-", "d-")[k % 4]
            if lst:
                ax.loglog([r["wall_s"] for r in lst], [100 * r["err_max"] for r in lst], mk, label=f"{lab}, max")
                ax.loglog([r["wall_s"] for r in lst], [100 * r["err_rms"] for r in lst], mk, mfc="none", alpha=0.6,
                          label=f"{lab}, RMS")
                for r in lst:
                    ax.annotate(f"N={r['n']}", (r["wall_s"], 100 * r["err_max"]), fontsize=7)
        ax.axhline(2.0, color="k", ls=":", lw=0.8, label="2 % of the peak")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("velocity error [% of peak]")
        ax.set_title(f"Wo {wo:g}: error against cost", fontsize=9)
        ax.legend(fontsize=7)
        ax = row_ax[2]
        tt = np.linspace(0, PERIOD, 200)
        ax.plot(tt, (w.q0 + np.real(w.q1 * np.exp(1j * OMEGA * tt))) * 6e7, "k-", lw=1.5, label="Womersley")
        for k, r in enumerate([r for lst in series.values() for r in lst]):
            s = r["tq"] > r["tq"][-1] - PERIOD
            # the last cycle ends at t_end = cycles T: t - (t_end - T) is the phase (t mod T would wrap its last point)
            ax.plot(r["tq"][s] - (r["tq"][-1] - PERIOD), r["q"][s] * 6e7, "-" if r["kind"] == "immersed" else "--", color=f"C{k}",
                    lw=0.9, label=f"{series_name(r)} N={r['n']}")
        ax2 = ax.twinx()
        ax2.plot(tt, w.force(tt), color="0.6", lw=0.8, ls=":")
        ax2.set_ylabel("pressure gradient -dp/dx / rho [m/s^2] (dotted)")
        ax.set_xlabel("t / T (last cycle)")
        ax.set_ylabel("flow rate [mL/min]")
        ax.set_title(f"Wo {wo:g}: flow rate, lag {w.phase_lag_deg():.1f} deg behind the gradient", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    print(f"plot: {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--wo", type=float, nargs="+", default=[4, 10])
    ap.add_argument("--n", type=int, nargs="+", default=[8, 16, 32], help="cells per radius")
    ap.add_argument("--n-per-wo", nargs="+", default=[], metavar="WO:N,N,...",
                    help="resolutions for one Wo instead of --n (e.g. 10:8,16,32)")
    ap.add_argument("--reference", choices=["bodyfitted", "none"], default="bodyfitted")
    ap.add_argument("--bf-n", type=int, nargs="+", default=None, help="body-fitted resolutions (default: --n)")
    ap.add_argument("--cycles", type=float, nargs="+", default=None,
                    help="cycles per Wo (default 3 at Wo <= 5, 6 above: the slowest transient decays over "
                         "Wo^2 / (2 pi 5.78) cycles)")
    ap.add_argument("--steps", type=int, default=200,
                    help="time steps per cycle up to N = 32, times N / 32 beyond (200 and 400 agree to 0.01 %% of the peak)")
    ap.add_argument("--dp-ratio", type=int, nargs="+", default=[1],
                    help="immersed runs with d_p = dx / ratio (1: the paper's heuristic; 2: the cut cells get fractional "
                         "alpha_s), one series per value")
    ap.add_argument("--wall-offset", type=float, nargs="+", default=[0.0],
                    help="immersed runs with the cloud's inner surface at r = R - offset dx, one series per value "
                         "(0: the cloud's surface on the wall, as the cavity; 0.5: its first solid cell centres on "
                         "the wall on average)")
    ap.add_argument("--nx", type=int, default=2, help="cells along the periodic axis (the flow does not depend on x)")
    ap.add_argument("--p-solver", choices=["pcg", "gamg"], default=P_SOLVER)
    ap.add_argument("--tolerance", type=float, default=TOL, help="absolute tolerance of the U solve (p: 10 times it)")
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(REPO, "build", "benchmarks", "womersley"))
    ap.add_argument("--reuse", action="store_true",
                    help="evaluate a run that an earlier call finished in --out with the same set-up instead of rerunning it")
    ap.add_argument("--plot", default="")
    ap.add_argument("--json", default="")
    ap.add_argument("--assert-err", type=float, default=None, help="CI: every immersed run's max error / peak below")
    ap.add_argument("--assert-q", type=float, default=None, help="CI: |flow-rate amplitude error| below (relative)")
    ap.add_argument("--assert-phase", type=float, default=None, help="CI: |phase-lag error| below (degrees)")
    ap.add_argument("--assert-bf-err", type=float, default=None,
                    help="CI: every body-fitted run's max error / peak below (checks the analytic solution too)")
    a = ap.parse_args()
    globals()["NX"] = a.nx
    globals()["P_SOLVER"] = a.p_solver
    globals()["TOL"] = a.tolerance
    globals()["P_TOL"] = 10 * a.tolerance
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':22s} {'cells':>7s} {'part.':>6s} {'steps':>6s} {'max err':>8s} {'RMS err':>8s} {'Q mean':>8s} "
          f"{'Q amp':>8s} {'lag deg':>8s} {'lag err':>8s} {'periodic':>8s} {'wall s':>7s} {'cores':>5s}", flush=True)
    for k, wo in enumerate(a.wo):
        cycles = (a.cycles[min(k, len(a.cycles) - 1)] if a.cycles else (3 if wo <= 5 else 6))
        ns = a.n
        for item in a.n_per_wo:
            w_, lst = item.split(":")
            if float(w_) == wo:
                ns = [int(x) for x in lst.split(",")]
        jobs = [("immersed", n, off, q) for q in a.dp_ratio for off in a.wall_offset for n in ns]
        if a.reference == "bodyfitted":
            jobs += [("bodyfitted", n, 0.0, 1) for n in (a.bf_n or ns)]
        for kind, n, off, q in jobs:
            r = run_one(a.out, wo, n, kind, cycles, a.steps, a.np_fluid, off, q, a.reuse)
            rows.append(r)
            print(f"{r['name']:22s} {r['cells']:7d} {r['particles']:6d} {r['steps']:6d} {100 * r['err_max']:7.2f}% "
                  f"{100 * r['err_rms']:7.2f}% {100 * r['q_mean_rel']:+7.2f}% {100 * r['q_amp_rel']:+7.2f}% "
                  f"{r['q_phase']:8.2f} {r['phase_err']:+8.2f} {r['periodicity']:8.1e} {r['wall_s']:7.1f} "
                  f"{r['cores']:5d}", flush=True)
    print("analytic: " + ", ".join(f"Wo {wo:g}: nu {Womersley(wo).nu:.4g} m^2/s, lag {Womersley(wo).phase_lag_deg():.2f} deg, "
                                   f"|Q1|/Q0 {abs(Womersley(wo).q1) / Womersley(wo).q0:.3f}" for wo in a.wo))
    for wo in a.wo:
        for series in sorted({series_name(r) for r in rows if r["wo"] == wo}):
            mine = [r for r in rows if r["wo"] == wo and series_name(r) == series]
            for what, key in (("max error", "err_max"), ("RMS error", "err_rms"), ("|Q amplitude error|", "q_amp_rel"),
                              ("|Q mean error|", "q_mean_rel")):
                p, pair = order([dict(n=r["n"], err_max=abs(r[key])) for r in mine])
                if p is not None:
                    print(f"order of the {what}, Wo {wo:g}, {series}: {p:.2f} (least squares), pairwise "
                          + ", ".join(f"{x:.2f}" for x in pair))
    if a.json:
        keep = ("name", "wo", "n", "kind", "offset", "dp_ratio", "cells", "particles", "steps", "err_max", "err_rms", "q_mean_rel",
                "q_amp_rel", "q_phase", "phase_err", "periodicity", "wall_s", "cores", "slip")
        json.dump([{k: r[k] for k in keep} for r in rows], open(a.json, "w"), indent=1)
    if a.plot:
        plot(rows, a.plot)
    if any(x is not None for x in (a.assert_err, a.assert_q, a.assert_phase, a.assert_bf_err)):
        bad = []
        for r in [r for r in rows if r["kind"] == "bodyfitted" and a.assert_bf_err is not None]:
            if not r["err_max"] < a.assert_bf_err:
                bad.append(f"{r['name']}: max error {100 * r['err_max']:.2f} % >= {100 * a.assert_bf_err:g} %")
        for r in [r for r in rows if r["kind"] == "immersed"]:
            if a.assert_err is not None and not r["err_max"] < a.assert_err:
                bad.append(f"{r['name']}: max error {100 * r['err_max']:.2f} % >= {100 * a.assert_err:g} %")
            if a.assert_q is not None and not abs(r["q_amp_rel"]) < a.assert_q:
                bad.append(f"{r['name']}: flow-rate amplitude error {100 * r['q_amp_rel']:+.2f} %")
            if a.assert_phase is not None and not abs(r["phase_err"]) < a.assert_phase:
                bad.append(f"{r['name']}: phase-lag error {r['phase_err']:+.2f} deg")
            if not math.isfinite(r["err_max"]):
                bad.append(f"{r['name']}: non-finite error")
        print("\n".join(bad) if bad else "all bounds hold")
        sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
