#!/usr/bin/python3
"""Thick elastic beam in a channel (paper Section 3.5, Fig. 9): steady displacement of a probe point.

Richter (2012) as modified by Gillebaart et al. (2016): a neo-Hookean beam (E = 1e4 Pa, nu = 0.4,
rho_s = 1000) clamped to the floor of a channel (rho = 1000, nu = 1e-3) with the paraboloid inflow (44) of
peak 0.3 m/s. Two-way coupled: the beam is a deformable NOSB-PD body under the fluid force (32), scaled
by the paper's ramp (0 before t_s, a raised cosine over 1 s, then 1; `forcing.ramp`).

Geometry (default `--geometry solids4foam`, the set-up of Tukovic et al. 2018 whose steady displacement
the paper compares with; `benchmarks/reference/beam_in_crossflow_3d.csv`): channel x 0..1.5, y 0..0.4,
z -0.4..0.4 (the full width: a symmetry plane would truncate the PD families), beam x 0.45..0.55,
y 0..0.2, z -0.2..0.2. The probe (0.45, 0.15, 0.15) then lies on the beam's upstream face, where the
paper and Tukovic put it. `--geometry paper` takes the paper's text instead (channel 1.25 long, front face
0.4 from the inlet); its probe is the same material point, the upstream face at (0.40, 0.15, 0.15)
(the paper's literal (0.45, ...) would be mid-thickness there, where bending gives almost no y
displacement, at odds with the 4.74 mm it reports; the table prints both points).

Clamp: the beam is extended 3 d_p (one horizon) below the floor y = 0, out of the fluid mesh; those
particles are `clamp`ed (held at rest, no force evaluation, bonds kept). The whole 0.2 m of the beam is
free and every particle near the floor has a full family: the PD form of u = 0 on y = 0. Outside the mesh
the clamped layer exchanges nothing with the fluid (zero overlap with the pMesh).

Mesh: hexahedra of d_p (aligned with the particle lattice) on the core x 0.35..0.70 (solids4foam), y 0..0.3,
z -0.3..0.3, graded geometrically (ratio <= 1.1 per cell) to the walls, inlet and outlet. The initial field
is the inflow profile everywhere (the fully developed flow without the beam); before t_s the beam is a
rigid obstacle for the fluid (no force on it). PD damping theta = 10 1/s: the paper's gamma = 0.005
(Section 2.5) at its dt = 1e-3 s, gamma = theta dt / 2 (22); the steady state does not depend on it.

Outputs: the probe displacement (linear least-squares fit of the particle displacements around the probe's
reference position, evaluated there), the mean particle speed (steady state: < 1e-5 m/s), the fluid-side
and solid-side forces on the beam (momentum balance), a table and a plot.

Particle force: `--solid-force slip` (the default of coupling.solid_force) feeds (32) the forced fluid
velocity, which equals U_s inside the beam, so the particles feel about 0.4 of the force the forcing takes
from the fluid; `--solid-force reaction --gmax 0.9` makes them feel minus the forcing (momentum balance to
0.3 %); gMax above 0.9 lets the interior pressure of the deforming beam feed back unstably at d_p = 0.025.

usage: beam.py [--dp 0.025] [--ts 0.5] [--t-end 6] [--dt 1e-3] [--solid-force slip|reaction] [--gmax G]
               [--stabilisation-scale S] [--influence constant|conical|gaussian] [--out DIR] [--plot FILE.png]
"""
import argparse
import json
import os
import re
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import foamcase as fc  # noqa: E402

E, POISSON, RHO_S = 1.0e4, 0.4, 1000.0
G = E / (2 * (1 + POISSON))          # shear modulus: neo_hookean's mu
K = E / (3 * (1 - 2 * POISSON))      # bulk modulus: kappa
RHO_F, NU_F, U_PEAK = 1000.0, 1.0e-3, 0.3
H, ZW = 0.4, 0.4                     # channel height (y 0..H) and half width (z -ZW..ZW)
BEAM_Y, BEAM_Z = (0.0, 0.2), (-0.2, 0.2)
GEOMETRY = {
    "solids4foam": dict(length=1.5, beam_x=(0.45, 0.55), core_x=(0.35, 0.70)),
    "paper": dict(length=1.25, beam_x=(0.40, 0.50), core_x=(0.30, 0.65)),
}
CORE_Y, CORE_Z = (0.0, 0.3), (-0.3, 0.3)
PROBE_YZ = (0.15, 0.15)
REFS = {"paper (Karmakar et al.)": (14.51, 4.74), "Tukovic et al. 2018": (14.63, 5.0)}
GROWTH = 1.1


def inflow(y, z):
    """Paraboloid inflow, eq. (44): U0 = 0.3 y (0.4 - y) (0.4^2 - z^2) / (0.2^2 0.4^2)."""
    return U_PEAK * y * (H - y) * (ZW ** 2 - z ** 2) / ((H / 2) ** 2 * ZW ** 2)


def graded(length, d, growth=GROWTH):
    """Fewest cells over `length` whose sizes grow geometrically from d with a ratio <= growth per cell.
    Returns (cells, last/first size ratio)."""
    n_max = max(1, round(length / d))
    for n in range(1, n_max + 1):
        lo, hi = 1.0, 10.0
        if d * n >= length:
            return n, 1.0
        for _ in range(200):  # d (g^n - 1) / (g - 1) = length
            g = 0.5 * (lo + hi)
            if d * (g ** n - 1) / (g - 1) < length:
                lo = g
            else:
                hi = g
        if g <= growth:
            return n, g ** (n - 1)
    return n_max, 1.0


def axis_blocks(lo, core_lo, core_hi, hi, d):
    """Lines and (cells, grading) of the intervals lo..core_lo (cells shrink toward the core), the uniform
    core, core_hi..hi (cells grow away from it); an empty outer interval is dropped."""
    lines, cells = [lo], []
    if core_lo > lo + 1e-12:
        n, e = graded(core_lo - lo, d)
        lines.append(core_lo)
        cells.append((n, 1.0 / e))
    lines.append(core_hi)
    cells.append((round((core_hi - core_lo) / d), 1.0))
    if hi > core_hi + 1e-12:
        n, e = graded(hi - core_hi, d)
        lines.append(hi)
        cells.append((n, e))
    return lines, cells


def blockmesh_3d(case, axes, patches):
    """blockMeshDict of a structured grid of blocks. axes: three (lines, [(cells, grading)]) pairs for x, y,
    z. patches: {name: (type, [sides])} with sides among xmin, xmax, ymin, ymax, zmin, zmax."""
    (xs, cx), (ys, cy), (zs, cz) = axes
    nx, ny, nz = len(xs), len(ys), len(zs)
    vid = lambda i, j, k: i + nx * (j + ny * k)  # noqa: E731
    verts = " ".join(f"({xs[i]} {ys[j]} {zs[k]})" for k in range(nz) for j in range(ny) for i in range(nx))
    blocks, faces = [], {s: [] for s in ("xmin", "xmax", "ymin", "ymax", "zmin", "zmax")}
    for k in range(nz - 1):
        for j in range(ny - 1):
            for i in range(nx - 1):
                v = [vid(i, j, k), vid(i + 1, j, k), vid(i + 1, j + 1, k), vid(i, j + 1, k),
                     vid(i, j, k + 1), vid(i + 1, j, k + 1), vid(i + 1, j + 1, k + 1), vid(i, j + 1, k + 1)]
                blocks.append(f"hex ({' '.join(map(str, v))}) ({cx[i][0]} {cy[j][0]} {cz[k][0]}) "
                              f"simpleGrading ({cx[i][1]:.10g} {cy[j][1]:.10g} {cz[k][1]:.10g})")
                # outward-pointing faces (right-handed from outside)
                if i == 0:
                    faces["xmin"].append(f"({v[0]} {v[4]} {v[7]} {v[3]})")
                if i == nx - 2:
                    faces["xmax"].append(f"({v[1]} {v[2]} {v[6]} {v[5]})")
                if j == 0:
                    faces["ymin"].append(f"({v[0]} {v[1]} {v[5]} {v[4]})")
                if j == ny - 2:
                    faces["ymax"].append(f"({v[3]} {v[7]} {v[6]} {v[2]})")
                if k == 0:
                    faces["zmin"].append(f"({v[0]} {v[3]} {v[2]} {v[1]})")
                if k == nz - 2:
                    faces["zmax"].append(f"({v[4]} {v[5]} {v[6]} {v[7]})")
    boundary = "".join(f"    {name} {{ type {kind}; faces ( {' '.join(f for s in ss for f in faces[s])} ); }}\n"
                       for name, (kind, ss) in patches.items())
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {verts} );
blocks ( {' '.join(blocks)} );
boundary
(
{boundary});
""")
    return int(np.prod([sum(n for n, _ in c) for c in (cx, cy, cz)]))


def read_centres(case):
    """Cell centres and inlet face centres, from postProcess -func writeCellCentres (written to 0/C)."""
    os.makedirs(f"{case}/0", exist_ok=True)
    fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", "0")
    text = open(f"{case}/0/C").read()
    cells = fc.read_vectors(f"{case}/0/C")
    b = text[text.index("inlet", text.index("boundaryField")):]
    head = b.index("List<vector>")
    n = int(b[head + len("List<vector>"):].split("(", 1)[0])
    vals = b[b.index("(", head) + 1:]
    inlet = np.array([[float(x) for x in v.split()] for v in re.findall(r"\(([^()]*)\)", vals)[:n]])
    for f in os.listdir(f"{case}/0"):
        os.remove(f"{case}/0/{f}")
    return cells, inlet


def vector_list(v):
    return f"nonuniform List<vector> {len(v)} (\n" + "\n".join(f"({a:.9g} 0 0)" for a in v) + "\n)"


def make_case(case, dp, geometry, t_end, dt, write_interval, gmax=None):
    g = GEOMETRY[geometry]
    axes = [axis_blocks(0.0, *g["core_x"], g["length"], dp),
            axis_blocks(0.0, *CORE_Y, H, dp),
            axis_blocks(-ZW, *CORE_Z, ZW, dp)]
    cells = blockmesh_3d(case, axes, {"inlet": ("patch", ["xmin"]), "outlet": ("patch", ["xmax"]),
                                      "walls": ("wall", ["ymin", "ymax", "zmin", "zmax"])})
    fc.control_dict(case, t_end, dt, "runTime", write_interval)
    fc.write_common(case, NU_F)
    if gmax is not None:  # cap of g in the forcing coefficient g/(1 - g) (tfsiDirectForcing, default 1 - 1e-6)
        opts = open(f"{case}/constant/fvOptions").read()
        fc.write(f"{case}/constant/fvOptions", opts.replace("fields (U);", f"fields (U); gMax {gmax:.10g};"))
    fc.run_foam(case, "blockMesh")
    centres, inlet = read_centres(case)
    fc.write(f"{case}/0/U", fc.HEADER % ("volVectorField", "U") + f"""
dimensions [0 1 -1 0 0 0 0];
internalField {vector_list(inflow(centres[:, 1], centres[:, 2]))};  // (44) everywhere: developed flow, no beam
boundaryField {{ inlet {{ type fixedValue; value {vector_list(inflow(inlet[:, 1], inlet[:, 2]))}; }}
                 outlet {{ type zeroGradient; }} walls {{ type noSlip; }} }}
""")
    fc.write(f"{case}/0/p", fc.HEADER % ("volScalarField", "p") + """
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { inlet { type zeroGradient; } outlet { type fixedValue; value uniform 0; } walls { type zeroGradient; } }
""")
    return cells


def yaml_vec(v):
    return "[" + ", ".join(f"{x:.10g}" for x in v) + "]"


def make_config(path, name, dp, geometry, ts, ramp, kind, damping, output_interval, solid_force="auto",
                stabilisation_scale=None, influence=None):
    bx = GEOMETRY[geometry]["beam_x"]
    foot = -3 * dp  # one horizon (3 d_p) of clamped particles below the floor, outside the fluid mesh
    body = f"""  - name: beam
    kind: {kind}
    shape: {{type: box, min: {yaml_vec([bx[0], foot, BEAM_Z[0]])}, max: {yaml_vec([bx[1], BEAM_Y[1], BEAM_Z[1]])}}}
"""
    if kind == "deformable":
        body += f"""    clamp: {{type: box, min: {yaml_vec([bx[0], foot, BEAM_Z[0]])}, max: {yaml_vec([bx[1], 0.0, BEAM_Z[1]])}}}
    material: {{law: neo_hookean, mu: {G:.10g}, kappa: {K:.10g}, rho: {RHO_S}}}
"""
    stab = "" if stabilisation_scale is None else f", stabilisation_scale: {stabilisation_scale}"
    stab += "" if influence is None else f", influence: {influence}"
    fc.write(path, f"""version: 1
run: {{name: {name}, output_dir: output, output_interval: {output_interval}, progress: plain}}
fluid: {{rho: {RHO_F}}}
particles: {{spacing: {dp}, horizon_ratio: 3}}
pd: {{damping: {damping}{stab}}}
coupling: {{solid_force: {solid_force}}}
forcing: {{ramp: {{start: {ts}, duration: {ramp}}}, sharpening: {{type: power, exponent: 1.2}}}}
diagnostics: {{reference_velocity: {U_PEAK}, reference_area: {(BEAM_Y[1] - BEAM_Y[0]) * (BEAM_Z[1] - BEAM_Z[0]):.10g}}}
bodies:
{body}""")


def probe_fit(x0, u, p, dp):
    """Displacement at reference point p: weighted linear least squares of u over the particles within
    2.5 d_p of p (reference positions x0), evaluated at p (extrapolates to the surface the probe lies on)."""
    r = np.linalg.norm(x0 - p, axis=1)
    sel = r < 2.5 * dp
    w = np.exp(-(r[sel] / dp) ** 2)
    A = np.hstack([np.ones((sel.sum(), 1)), x0[sel] - p]) * w[:, None]
    coef, *_ = np.linalg.lstsq(A, u[sel] * w[:, None], rcond=None)
    return coef[0]


def read_particles(h5path, probes, dp):
    """Time, probe displacements (one array per probe), mean and max speed of the free (y0 > 0) particles."""
    import h5py
    out = dict(t=[], mean_speed=[], max_speed=[], probe=[[] for _ in probes], nearest=[[] for _ in probes])
    with h5py.File(h5path, "r") as f:
        for k in sorted(f["steps"].keys()):
            s = f["steps"][k]
            x, u, v = s["position"][:], s["displacement"][:], s["velocity"][:]
            x0 = x - u
            free = x0[:, 1] > 0
            speed = np.linalg.norm(v[free], axis=1)
            out["t"].append(float(s.attrs["time"]))
            out["mean_speed"].append(speed.mean())
            out["max_speed"].append(speed.max())
            for i, p in enumerate(probes):
                out["probe"][i].append(probe_fit(x0[free], u[free], np.asarray(p), dp))
                out["nearest"][i].append(u[free][np.argmin(np.linalg.norm(x0[free] - p, axis=1))])
    return {k: np.array(v) for k, v in out.items()}


def run_one(a, dp, ts):
    geometry = a.geometry
    tag = f"{dp:g}".replace("0.", "").replace(".", "")
    short = {"solids4foam": "s4f"}.get(geometry, geometry)
    name = f"beam_{short}_d{tag}_ts{ts:g}".replace(".", "p")
    if a.kind != "deformable":
        name += "_" + a.kind
    if a.solid_force != "auto":
        name += "_" + a.solid_force
    if a.gmax is not None:
        name += f"_g{a.gmax:g}".replace(".", "p")
    if a.stabilisation_scale is not None:
        name += f"_s{a.stabilisation_scale:g}".replace(".", "p")
    if a.influence is not None:
        name += "_" + a.influence
    src = os.path.join(a.out, name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    cells = make_case(os.path.join(src, "case"), dp, geometry, a.t_end, a.dt, a.output_interval, a.gmax)
    make_config(os.path.join(src, "run.yaml"), name, dp, geometry, ts, a.ramp, a.kind, a.damping,
                a.output_interval, a.solid_force, a.stabilisation_scale, a.influence)
    run_dir = os.path.join(a.out, name)
    if a.setup_only:
        print(f"{name}: case and config in {src} ({cells} cells)")
        return None
    wall = fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, a.np_fluid)
    return post(run_dir, name, dp, geometry, ts, cells, wall, a.np_fluid + 1)


def post(run_dir, name, dp, geometry, ts, cells, wall, cores):
    out = os.path.join(run_dir, "output")
    d = np.genfromtxt(os.path.join(out, f"{name}_coupling.csv"), delimiter=",", names=True)
    d = d[d["dt"] > 0]
    bx = GEOMETRY[geometry]["beam_x"]
    probes = [(bx[0], *PROBE_YZ), (0.5 * (bx[0] + bx[1]), *PROBE_YZ)]  # upstream face; mid-thickness
    p = read_particles(os.path.join(out, f"{name}.h5"), probes, dp)
    summary = json.load(open(os.path.join(out, f"{name}_summary.json")))
    late = d["time"] > d["time"][-1] - 0.5
    ff, fs = np.mean(d["fluid_fx"][late]), np.mean(d["solid_fx"][late])
    return dict(name=name, dp=dp, ts=ts, cells=cells, particles=int(d["particles"][0]), steps=len(d),
                t_end=float(d["time"][-1] + d["dt"][-1]), wall_s=wall, cores=cores, t=p["t"],
                u_face=p["probe"][0] * 1e3, u_mid=p["probe"][1] * 1e3, u_near=p["nearest"][0] * 1e3,
                mean_speed=p["mean_speed"], max_speed=p["max_speed"], ct=d["time"], fluid_fx=d["fluid_fx"],
                solid_fx=d["solid_fx"], fluid_fx_late=ff, solid_fx_late=fs, exchanged=summary["exchanged_cells"])


def print_row(r):
    u, um = r["u_face"][-1], r["u_mid"][-1]
    err = [(u[0] - ref[0]) / ref[0] for ref in REFS.values()]
    print(f"{r['name']:28s} {r['particles']:6d} {r['cells']:7d} {r['steps']:6d} {r['t_end']:6.2f} "
          f"{u[0]:7.2f} {u[1]:6.2f} {um[0]:7.2f} {um[1]:6.2f} {100 * err[0]:+7.1f}% {100 * err[1]:+7.1f}% "
          f"{r['mean_speed'][-1]:9.2e} {r['fluid_fx_late']:8.4f} {r['solid_fx_late']:8.4f} "
          f"{r['wall_s']:7.0f} {r['cores']:5d}", flush=True)


def plot(rows, path, title=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 3.8))
    for i, r in enumerate(rows):
        lab = f"d_p = {r['dp']:g} m, t_s = {r['ts']:g} s"
        ax1.plot(r["t"], r["u_face"][:, 0], f"C{i}-", label=lab + ", u_x")
        ax1.plot(r["t"], r["u_face"][:, 1], f"C{i}--", label=lab + ", u_y")
        ax2.semilogy(r["t"], r["mean_speed"], f"C{i}-", label=lab)
        ax3.plot(r["ct"], r["fluid_fx"], f"C{i}-", lw=0.8, label=lab + ", fluid side")
        ax3.plot(r["ct"], r["solid_fx"], f"C{i}:", lw=1.2, label=lab + ", solid side (32)")
    for (lab, ref), ls in zip(REFS.items(), (":", "-.")):
        ax1.axhline(ref[0], color="k", ls=ls, lw=0.8, label=lab)
        ax1.axhline(ref[1], color="k", ls=ls, lw=0.8)
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("probe displacement [mm]")
    ax1.legend(fontsize=6.5)
    ax2.axhline(1e-5, color="k", ls=":", lw=0.8, label="steady-state criterion")
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("mean particle speed [m/s]")
    ax2.legend(fontsize=7)
    fx = np.concatenate([r["fluid_fx"][r["ct"] > 0.05] for r in rows])
    ax3.set_ylim(min(0.0, 1.2 * np.percentile(fx, 1)), 1.5 * np.percentile(fx, 99))
    ax3.set_xlabel("t [s]")
    ax3.set_ylabel("F_x on the beam [N]")
    ax3.legend(fontsize=6.5)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    print(f"plot: {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dp", type=float, nargs="+", default=[0.025], help="particle spacing = core cell size, m")
    ap.add_argument("--ts", type=float, nargs="+", default=[0.5], help="t_s of the force ramp, s")
    ap.add_argument("--ramp", type=float, default=1.0, help="ramp duration (the paper: 1 s)")
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--output-interval", type=float, default=0.02)
    ap.add_argument("--stabilisation-scale", type=float, default=None,
                    help="pd.stabilisation_scale (default: the engine's, 1/3; docs/pd.md, 'Stabilisation and bending')")
    ap.add_argument("--influence", choices=["constant", "conical", "gaussian"], default=None,
                    help="pd.influence (default: the engine's, constant; docs/pd.md, 'Influence functions')")
    ap.add_argument("--damping", type=float, default=10.0,
                    help="pd.damping theta [1/s]: the paper's gamma = 0.005 (Section 2.5) at its dt = 1e-3 s, "
                         "theta = 2 gamma / dt (22)")
    ap.add_argument("--geometry", choices=sorted(GEOMETRY), default="solids4foam")
    ap.add_argument("--kind", choices=["deformable", "static"], default="deformable",
                    help="static: the beam as a rigid obstacle (fluid only)")
    ap.add_argument("--solid-force", choices=["auto", "slip", "reaction"], default="auto",
                    help="coupling.solid_force (default auto: reaction for the deformable beam, with gMax 0.9)")
    ap.add_argument("--gmax", type=float, default=None,
                    help="gMax of the forcing fvOption (default: 0.9 with the reaction force, 1 - 1e-6 with slip)")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "beam"))
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--setup-only", action="store_true", help="write the cases and configs, run nothing")
    ap.add_argument("--plot", default="")
    ap.add_argument("--title", default="", help="title of the plot")
    ap.add_argument("--assert-ux", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                    help="exit 1 unless the final probe u_x [mm] lies in [LO, HI] (CI)")
    ap.add_argument("--assert-force-balance", type=float, default=None, metavar="TOL",
                    help="exit 1 unless |fluid_fx - solid_fx| <= TOL |fluid_fx| over the last 0.5 s (CI)")
    ap.add_argument("--assert-max-speed", type=float, default=None, metavar="V",
                    help="exit 1 if any free particle was faster than V m/s at an output (CI)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':28s} {'parts':>6s} {'cells':>7s} {'steps':>6s} {'t_end':>6s} {'ux_face':>7s} {'uy_face':>6s} "
          f"{'ux_mid':>7s} {'uy_mid':>6s} {'ux/paper':>8s} {'ux/Tuk':>8s} {'mean|v|':>9s} {'Ffluid':>8s} "
          f"{'Fsolid':>8s} {'wall s':>7s} {'cores':>5s}   (displacements in mm, forces in N)")
    for dp in a.dp:
        for ts in a.ts:
            r = run_one(a, dp, ts)
            if r is None:
                continue
            rows.append(r)
            print_row(r)
    for lab, ref in REFS.items():
        print(f"reference {lab}: ({ref[0]}, {ref[1]}) mm")
    if a.plot and rows:
        plot(rows, a.plot, a.title)
    checks = []
    for r in rows:
        if a.assert_ux:
            ux = r["u_face"][-1][0]
            checks.append((a.assert_ux[0] <= ux <= a.assert_ux[1], f"{r['name']}: probe u_x {ux:.3f} mm in {a.assert_ux}"))
        if a.assert_force_balance is not None:
            ff, fs = r["fluid_fx_late"], r["solid_fx_late"]
            ok = abs(ff - fs) <= a.assert_force_balance * abs(ff) and ff > 0
            checks.append((ok, f"{r['name']}: fluid-side F_x {ff:.5f} N vs solid-side {fs:.5f} N "
                               f"(rel. diff {abs(ff - fs) / max(abs(ff), 1e-30):.3g} <= {a.assert_force_balance})"))
        if a.assert_max_speed is not None:
            vmax = float(np.max(r["max_speed"]))
            checks.append((vmax <= a.assert_max_speed, f"{r['name']}: max particle speed {vmax:.3g} m/s <= "
                                                       f"{a.assert_max_speed}"))
    if checks:
        for ok, msg in checks:
            print(("ok   " if ok else "FAIL ") + msg)
        sys.exit(0 if all(ok for ok, _ in checks) else 1)


if __name__ == "__main__":
    main()
