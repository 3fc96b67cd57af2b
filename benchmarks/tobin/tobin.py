#!/usr/bin/python3
"""Embolization of a pre-formed clot in a tube (paper Section 3.6, Tobin et al. 2023; Figs. 10 and 13).

Tube of diameter D = 12.7 mm from x = -D to x = 3 D (Fig. 10(a), a = 1, b = 3), PBS (rho = 1000 kg/m^3,
nu = 1e-6 m^2/s), uniform inflow of flow rate phi(t), outlet at p = 0, no-slip wall. The clot is the
intersection of the tube with a cylinder across it (axis along y) whose arc has chord L = 14.2 mm and
height H = 2.5 mm (Fig. 10(b); about 154 uL on a fine lattice against the experiment's 160 uL), on the
wall at the bottom (z < 0) with its leading edge at x = 0. First-order Ogden (45): mu = 360 Pa, beta = 7,
kappa = 10 kPa, neutrally buoyant. Adhesion (46)-(49) to the wall anchors (the lattice points just outside
the tube) with s1a = 1.03, s2a = 1.05 and k_a per run; collision (50) with r_c = 0.55 d_p, k_b = 100 kappa.

Flow: `ramp` is (51): 4 L/min until 0.2 s, then +0.25 L/min per 0.1 s to 5.5 L/min at 0.8 s; a number is
a constant flow rate in L/min; `waveform` is a pulsatile table (--waveform, default the carotid-like shape in
benchmarks/reference, scaled to --waveform-mean 5 L/min at --waveform-period 0.92 s), imposed by
flowRateInletVelocity with that table. Every flow starts from rest over the first `--startup` seconds (a linear
rise; the paper states none).

Outputs per run (RUN/output): <name>.h5/.xdmf (positions, velocity, damage, von Mises stress, surface
damage d_G(x_P) and detachment time per particle), <name>_coupling.csv (d_G(t) in column surface_damage),
and from --plot: d_G(t) (Fig. 10(d) / 13(a)), detachment time along the clot's axis (Fig. 13(b)).

usage: tobin.py [--ka 60e3] [--flow ramp|waveform|Q] [--waveform FILE] [--dp 0.5e-3] [--n 16] [--t-end 1.0] [--out DIR] [--plot PREFIX]
       tobin.py --paper --write-only --out DIR     # the paper's resolution (d_p = 0.2 mm), for big machines
"""
import argparse
import itertools
import json
import re
import math
import os
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import foamcase as fc  # noqa: E402

D = 12.7e-3
R = D / 2
X0, X1 = -D, 3 * D          # tube ends
# Collision radius r_c / d_p of (50). The paper's 0.55 lets a particle pass between the anchors: they sit on
# the particle lattice, and the gap at the centre of a lattice face is 0.707 d_p (0.866 d_p at a cell centre);
# with the reaction force the detached coarse clot went through the upper wall at t = 0.07 s. 0.9 closes the gaps
# (and stays below the d_p spacing of an adhering particle to its nearest anchor, so nothing overlaps at t = 0).
COLLISION_RADIUS = 0.9
L_CLOT, H_CLOT = 14.2e-3, 2.5e-3
R_CUT = (L_CLOT ** 2 / 4 + H_CLOT ** 2) / (2 * H_CLOT)  # radius of the cross cylinder (chord L, height H)
NU, RHO = 1e-6, 1000.0
LPM = 1e-3 / 60.0           # 1 L/min in m^3/s
# The main job: a weakly adhering coarse clot that embolizes and leaves through the outlet within 0.1 s (the run
# ends when it has gone: run.stop_when bodies_left; DEMO_T_END is the bound if it does not).
DEMO_KA, DEMO_T_END = 4e3, 0.15


# The pulsatile inflow (issue 20): a normalised carotid-like waveform (benchmarks/reference/README.md: synthetic,
# grade C), scaled to a mean flow rate and a period.
WAVEFORM = os.path.join(fc.REFERENCE, "pulsatile_carotid_waveform.csv")
WAVEFORM_MEAN, WAVEFORM_PERIOD = 5.0, 0.92   # L/min, s


def read_waveform(path):
    """(t/T, q/q_mean) of a waveform CSV (two columns, '#' comments, a header line), normalised to mean 1."""
    rows = [l.split(",") for l in open(path) if l.strip() and not l.startswith("#")]
    data = np.array([[float(a), float(b)] for a, b in rows[1:]])
    ph, q = data[:, 0], data[:, 1]
    if not (ph[0] == 0.0 and abs(ph[-1] - 1.0) < 1e-12 and np.all(np.diff(ph) > 0)):
        sys.exit(f"{path}: t_over_T must rise from 0 to 1")
    return ph, q / np.trapz(q, ph)


def flow_table(flow, t_end, startup, waveform=None, mean=None, period=None):
    """(t, phi [m^3/s]) points of the inflow; (51) for 'ramp'; for 'waveform' the cycles of the waveform file
    (default WAVEFORM) at a mean of `mean` L/min and the period `period` s."""
    if flow == "ramp":
        pts = [(0.0, 4.0), (0.2, 4.0), (0.8, 5.5), (max(t_end, 1.0) + 1.0, 5.5)]
    elif flow == "waveform":
        ph, q = read_waveform(waveform or WAVEFORM)
        mean, period = mean or WAVEFORM_MEAN, period or WAVEFORM_PERIOD
        cycles = int(math.ceil((max(t_end, 1.0) + 1.0) / period))
        pts = [(0.0, mean * q[0])] + [((c + f) * period, mean * v) for c in range(cycles)
                                      for f, v in zip(ph[1:], q[1:])]
    else:
        q = float(flow)
        pts = [(0.0, q), (max(t_end, 1.0) + 1.0, q)]
    if startup > 0:
        q_s = float(np.interp(startup, [p[0] for p in pts], [p[1] for p in pts]))
        pts = [(0.0, 0.0), (startup, q_s)] + [p for p in pts if p[0] > startup]
    return [(t, q * LPM) for t, q in pts]


def flow_at(table, t):
    return float(np.interp(t, [p[0] for p in table], [p[1] for p in table]))


def tube_mesh(case, n, dx_target):
    """O-grid tube along x: a square core (half-width R/2) and four arc blocks; n cells per quarter of the
    circumference; three stacks along x: graded upstream, uniform dx around the clot, graded downstream."""
    a, c = 0.5 * R, R / math.sqrt(2)
    nr = max(3, round((R - a) / (0.5 * math.pi * R / n)))
    xs = [X0, -3e-3, L_CLOT + 8e-3, X1]
    nx_mid = round((xs[2] - xs[1]) / dx_target)
    dx_mid = (xs[2] - xs[1]) / nx_mid
    # graded stacks: first cell next to the uniform stack about dx_mid, growth up to 4x
    nx_up, g_up = max(4, round((xs[1] - xs[0]) / (2.2 * dx_mid))), 0.25
    nx_dn, g_dn = max(6, round((xs[3] - xs[2]) / (2.2 * dx_mid))), 4.0
    sec = [(-a, -a), (a, -a), (a, a), (-a, a), (-c, -c), (c, -c), (c, c), (-c, c)]  # (y, z): core, outer
    verts = []
    for x in xs:
        verts += [(x, y, z) for (y, z) in sec]
    v = lambda k, i: 8 * k + i  # noqa: E731  (x station k, section point i)
    quads = {"core": (0, 1, 2, 3), "bottom": (4, 5, 1, 0), "right": (5, 6, 2, 1), "top": (6, 7, 3, 2),
             "left": (7, 4, 0, 3)}
    cells = {"core": (n, n), "bottom": (n, nr), "right": (n, nr), "top": (n, nr), "left": (n, nr)}
    blocks, arcs = [], []
    for k, (nxk, g) in enumerate([(nx_up, g_up), (nx_mid, 1.0), (nx_dn, g_dn)]):
        for name, q in quads.items():
            ids = [v(k, i) for i in q] + [v(k + 1, i) for i in q]
            c1, c2 = cells[name]
            blocks.append(f"hex ({' '.join(map(str, ids))}) ({c1} {c2} {nxk}) simpleGrading (1 1 {g})")
    for k, x in enumerate(xs):
        for (i, j, (ym, zm)) in [(4, 5, (0, -R)), (5, 6, (R, 0)), (6, 7, (0, R)), (7, 4, (-R, 0))]:
            arcs.append(f"arc {v(k, i)} {v(k, j)} ({x} {ym} {zm})")
    outer = [(4, 5), (5, 6), (6, 7), (7, 4)]
    wall = [f"({v(k, i)} {v(k, j)} {v(k + 1, j)} {v(k + 1, i)})" for k in range(3) for (i, j) in outer]
    inlet = [f"({' '.join(str(v(0, i)) for i in reversed(q))})" for q in quads.values()]
    outlet = [f"({' '.join(str(v(3, i)) for i in q)})" for q in quads.values()]
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( {' '.join(f'({x} {y} {z})' for x, y, z in verts)} );
blocks ( {' '.join(blocks)} );
edges ( {' '.join(arcs)} );
boundary
(
    inlet {{ type patch; faces ( {' '.join(inlet)} ); }}
    outlet {{ type patch; faces ( {' '.join(outlet)} ); }}
    wall {{ type wall; faces ( {' '.join(wall)} ); }}
);
""")
    return dict(cells=(n * n + 4 * n * nr) * (nx_up + nx_mid + nx_dn), dx_mid=dx_mid, dx_wall=0.5 * math.pi * R / n)


# Fluids (issue 20). pbs: the paper's (rho 1000, nu 1e-6). blood: Newtonian blood at the high-shear viscosity of the
# Carreau fit below (3.45 mPa s), rho 1060. carreau: shear-thinning blood, OpenFOAM's BirdCarreau
# nu = nuInf + (nu0 - nuInf) (1 + (k gamma_dot)^2)^((n - 1)/2) with Cho & Kensey's (1991) parameters for human
# blood: mu0 = 0.056 Pa s, muInf = 0.00345 Pa s, lambda = 3.313 s, n = 0.3568 (Biorheology 28, 241-262), divided by
# rho 1060 (kinematic, as OpenFOAM's incompressible solvers take them).
BLOOD_RHO = 1060.0
CARREAU = dict(mu0=0.056, mu_inf=0.00345, lam=3.313, n=0.3568)
FLUIDS = ("pbs", "blood", "carreau")


def fluid_rho(fluid):
    return RHO if fluid == "pbs" else BLOOD_RHO


def transport_text(fluid):
    if fluid == "pbs":
        return f"transportModel Newtonian; nu {NU};\n"
    nu_inf = CARREAU["mu_inf"] / BLOOD_RHO
    if fluid == "blood":
        return f"transportModel Newtonian; nu {nu_inf:.6g};\n"
    return (f"transportModel BirdCarreau;\nnu {nu_inf:.6g};  // not read by BirdCarreau\n"
            f"BirdCarreauCoeffs\n{{\n    nu0 [0 2 -1 0 0 0 0] {CARREAU['mu0'] / BLOOD_RHO:.6g};\n"
            f"    nuInf [0 2 -1 0 0 0 0] {nu_inf:.6g};\n    k [0 0 1 0 0 0 0] {CARREAU['lam']};\n"
            f"    n [0 0 0 0 0 0 0] {CARREAU['n']};\n}}\n")


# Turbulence (issue 20): laminar (the paper's), LES (WALE or Smagorinsky, the cube-root-volume filter width) or RANS
# k-omega SST, all OpenFOAM v1912's own models in constant/turbulenceProperties; wall functions at the tube wall.
TURBULENCE = ("laminar", "wale", "smagorinsky", "komegasst")


def turbulence_files(case, model, table, nu):
    """constant/turbulenceProperties and the model's fields in 0/ (nut; k and omega for SST)."""
    hdr = fc.HEADER % ("dictionary", "turbulenceProperties")
    if model == "laminar":
        fc.write(f"{case}/constant/turbulenceProperties", hdr + "simulationType laminar;\n")
        return
    if model in ("wale", "smagorinsky"):
        les = "WALE" if model == "wale" else "Smagorinsky"
        fc.write(f"{case}/constant/turbulenceProperties", hdr + f"""
simulationType LES;
LES
{{
    LESModel {les}; turbulence on; printCoeffs on;
    delta cubeRootVol; cubeRootVolCoeffs {{ deltaCoeff 1; }}
}}
""")
    else:
        fc.write(f"{case}/constant/turbulenceProperties", hdr + """
simulationType RAS;
RAS { RASModel kOmegaSST; turbulence on; printCoeffs on; }
""")
    wall_nut = "nutUSpaldingWallFunction" if model != "komegasst" else "nutkWallFunction"
    fc.write(f"{case}/0/nut", fc.HEADER % ("volScalarField", "nut") + f"""
dimensions [0 2 -1 0 0 0 0]; internalField uniform 0;
boundaryField {{ inlet {{ type calculated; value uniform 0; }} outlet {{ type calculated; value uniform 0; }}
                wall {{ type {wall_nut}; value uniform 0; }} }}
""")
    if model == "komegasst":
        # Inlet turbulence: 5 % intensity of the mean velocity at the largest flow rate of the table, mixing
        # length 0.07 D; k and omega start there everywhere.
        u = max(q for _, q in table) / (math.pi * R * R)
        k = 1.5 * (0.05 * u) ** 2
        om = math.sqrt(k) / (0.09 ** 0.25 * 0.07 * D)
        for name, val, dim, wall in (("k", k, "[0 2 -2 0 0 0 0]", "kqRWallFunction"),
                                     ("omega", om, "[0 0 -1 0 0 0 0]", "omegaWallFunction")):
            fc.write(f"{case}/0/{name}", fc.HEADER % ("volScalarField", name) + f"""
dimensions {dim}; internalField uniform {val:.6g};
boundaryField {{ inlet {{ type fixedValue; value uniform {val:.6g}; }}
                outlet {{ type inletOutlet; inletValue uniform {val:.6g}; value uniform {val:.6g}; }}
                wall {{ type {wall}; value uniform {val:.6g}; }} }}
""")


# The wall shear stress on the tube wall (OpenFOAM's wallShearStress function object, kinematic: times rho for Pa),
# written with the fields at every write time.
WALL_SHEAR_FO = ('wallShearStress { type wallShearStress; libs ("libfieldFunctionObjects.so"); patches (wall); '
                 'writeControl writeTime; log false; } ')


def make_case(case, n, dx_target, t_end, dt, write_interval, table, gmax=None, fluid="pbs", turbulence="laminar",
              wall_shear=False, les_schemes=None):
    info = tube_mesh(case, n, dx_target)
    fc.control_dict(case, t_end, dt, "runTime", write_interval, WALL_SHEAR_FO if wall_shear else "")
    fc.write_common(case, NU)
    fc.write(f"{case}/constant/transportProperties", fc.HEADER % ("dictionary", "transportProperties") +
             transport_text(fluid))
    turbulence_files(case, turbulence, table, NU)
    if gmax is not None:
        fc.write(f"{case}/constant/fvOptions", fc.HEADER % ("dictionary", "fvOptions") +
                 f'tfsiForcing {{ type tfsiDirectForcing; libs ("libtfsiFoamAdapter.so"); fields (U); gMax {gmax}; }}\n')
    # Re = 4 phi / (pi D nu) is about 8,000 at 5 L/min: a bounded second-order convection scheme.
    # LES: the usual OpenFOAM LES choice, backward in time and LUST (75 % linear, 25 % linearUpwind) for the
    # convection, less dissipative than the laminar runs' linearUpwind, so that resolved fluctuations can survive.
    les = turbulence in ("wale", "smagorinsky") if les_schemes is None else les_schemes
    ddt, conv = ("backward", "LUST grad(U)") if les else ("Euler", "linearUpwind grad(U)")
    fc.write(f"{case}/system/fvSchemes", fc.HEADER % ("dictionary", "fvSchemes") + f"""
ddtSchemes {{ default {ddt}; }}
gradSchemes {{ default Gauss linear; grad(U) cellLimited Gauss linear 1; }}
divSchemes {{ default none; div(phi,U) Gauss {conv}; div((nuEff*dev2(T(grad(U))))) Gauss linear;
             div(phi,k) bounded Gauss upwind; div(phi,omega) bounded Gauss upwind; }}
laplacianSchemes {{ default Gauss linear limited corrected 0.5; }}
interpolationSchemes {{ default linear; }}
snGradSchemes {{ default limited corrected 0.5; }}
wallDist {{ method meshWave; }}
""")
    # The linear solvers: the fastest measured at the paper's 677,120 cells, to the same tolerances
    # (benchmarks/performance/solvers.py, docs/performance.md): GAMG with the DIC smoother for p (0.55x the time of
    # PCG, 0.37x of GAMG with GaussSeidel) and PBiCGStab for U.
    fc.write(f"{case}/system/fvSolution", fc.HEADER % ("dictionary", "fvSolution") + """
solvers
{
    p { solver GAMG; smoother DIC; nPreSweeps 1; nPostSweeps 2; tolerance 1e-7; relTol 0.01; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver PBiCGStab; preconditioner DILU; tolerance 1e-9; relTol 0; }
    "(k|omega)(|Final)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-9; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 1; pRefCell 0; pRefValue 0; }
""")
    fc.write_flow_rate_fields(case, table)
    return info


# Fig. 14: the soft, non-adhering trailing region (blue). The paper sets the stiff region's k_a = 200 kPa "such
# that the area averaged k_a ~ 60 kPa": the stiff region holds 30 % of the wall footprint, which on this
# geometry is x < 4.82 mm (footprint area fraction integrated on the tube wall).
# collision_stiffness: the paper's k_b = 100 kappa_c of the clot (1 MPa); the default 100 kappa of the soft
# region itself (200 kPa) let its particles be pressed through the anchor layer at 5 L/min.
SOFT = "{law: ogden, mu: 250, beta: 2, kappa: 2.0e3, rho: 1000, adhesion: 0, collision_stiffness: 1.0e6}"
X_SPLIT = 4.82e-3


# The paper's k_a through its pull-off equivalence (issue 16, docs/pd.md 'Interface strength'): the clots of its
# ref. [30] held about k_a / 187 in pull-off tests (Kannojiya et al. 2024), so --adhesion-reading strength gives a
# paper k_a value K as adhesion_strength = K / 187 (our reading), converted by the engine for this lattice.
PAPER_KA_PER_STRENGTH = 187.0


def make_config(path, name, dp, ka, output_interval, stability, hetero=False, solid_force="auto",
                stab_scale=None, region_anchors=True, anchor_layers=None, damping=0.0, contact_damping=None,
                relaxation=None, internal_fluid=None, stop_when="end_time", wall_patches=False, clot_stl=None,
                reaction_time=None,
                reading="ka", influence=None, rho=RHO, extra=""):
    # Anchors on the whole tube wall from just upstream of the clot to the outlet: the clot adheres there and,
    # once detached, collides with the wall (50) wherever the flow carries it (with the reaction force it
    # lifts to the top of the tube); the wall upstream of the clot is out of its reach.
    region = (f"    region: {{type: box, min: [{-3 * dp - 1e-3}, {-R - 4 * dp}, {-R - 4 * dp}], "
              f"max: [{X1}, {R + 4 * dp}, {R + 4 * dp}]}}\n") if region_anchors else ""
    stab = "" if stab_scale is None else f", stabilisation_scale: {stab_scale}"
    stab += "" if influence is None else f", influence: {influence}"
    adh = f"adhesion: {ka}" if reading == "ka" else f"adhesion_strength: {ka / PAPER_KA_PER_STRENGTH:.6g}"
    cdamp = "" if contact_damping is None else f", contact_damping: {contact_damping}"
    relax = "" if relaxation is None else f", reaction_relaxation: {relaxation}"
    if reaction_time is not None:
        relax += f", reaction_time: {reaction_time}"
    relax += "" if internal_fluid is None else f", internal_fluid: {internal_fluid}"
    # Anchor layer thickness (default: the horizon, 3 layers); the paper's Fig. 10(a) may show a single layer.
    thick = "" if anchor_layers is None else f"    thickness: {anchor_layers * dp * 1.0001:.6g}\n"
    # The wall and the clot, each from an analytic shape or (--wall-from-mesh, --clot-stl) from the mesh's wall patch
    # and a surface file.
    wall_text = ("    patches: [wall]" if wall_patches else
                 f"    fluid_region: {{type: cylinder, base: [{X0 - 1e-3}, 0, 0], axis: [{X1 - X0 + 2e-3}, 0, 0], radius: {R}}}")
    shape_text = (f"    shape: {{type: surface, file: {clot_stl}, scale: 1.0e-3}}" if clot_stl else f"""    shape:
      type: intersection
      of:
        - {{type: cylinder, base: [-1.0e-3, 0, 0], axis: [{L_CLOT + 2e-3}, 0, 0], radius: {R}}}
        - {{type: cylinder, base: [{L_CLOT / 2}, {-R - 1e-3}, {-(R + R_CUT - H_CLOT)}], axis: [0, {D + 2e-3}, 0], radius: {R_CUT}}}""")
    fc.write(path, f"""# Tobin et al. (2023) clot embolization (paper Section 3.6), written by benchmarks/tobin/tobin.py.
version: 1
run: {{name: {name}, output_dir: output, progress: plain, output_interval: {output_interval}, stop_when: {stop_when}}}
fluid: {{rho: {rho}}}
particles: {{spacing: {dp}}}
pd: {{damping: {damping}, courant: 0.01, collision_radius: {COLLISION_RADIUS}, stability: {stability}{stab}{cdamp}}}
coupling: {{active_margin: {max(3 * dp, 1.5e-3)}, solid_force: {solid_force}{relax}}}
{extra}walls:
  - name: tube
{wall_text}
{thick}{region}bodies:
  - name: clot
    kind: deformable
{shape_text}
    material: {{law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, {adh}, adhesion_onset: 1.03,
               adhesion_break: 1.05}}
""" + (f"""    regions:
      - name: soft_downstream
        shape: {{type: box, min: [{X_SPLIT}, {-R}, {-R}], max: [{L_CLOT + 1e-3}, {R}, 0]}}
        material: {SOFT}
""" if hetero else ""))


def write_clot_stl(folder):
    """The clot as an STL (in mm, 0.25 mm triangles) written by gmsh (clot_stl.py); its path."""
    import clot_stl
    os.makedirs(folder, exist_ok=True)
    return clot_stl.write_stl(folder, 0.25)[0]


def read_csv(run_dir, name):
    return np.genfromtxt(os.path.join(run_dir, "output", f"{name}_coupling.csv"), delimiter=",", names=True)


def last_seen(run_dir, name, fields):
    """Per particle, by id: the named fields at the last output that holds it (particles that left through the
    outlet drop out of later outputs). Returns (ids ascending, {field: array})."""
    import h5py
    latest = {}
    with h5py.File(os.path.join(run_dir, "output", f"{name}.h5"), "r") as f:
        for k in sorted(f["steps"].keys()):
            st = f["steps"][k]
            if not all(x in st for x in fields):
                return np.zeros(0, dtype=int), {}
            ids = st["id"][:].ravel()
            data = {x: st[x][:] for x in fields}
            for row, i in enumerate(ids):
                latest[int(i)] = {x: data[x][row] for x in fields}
    ids = np.array(sorted(latest), dtype=int)
    return ids, {x: np.array([latest[i][x] for i in ids]) for x in fields}


def detachment_along_axis(run_dir, name, dp):
    """(x0, detach time) of the wall particles on the clot's mid-plane y = 0 (Fig. 13(b)), each from the last
    output that holds it."""
    ids, d = last_seen(run_dir, name, ["position", "displacement", "detach_time", "surface_damage"])
    if not len(ids):
        return np.zeros(0), np.zeros(0)
    pos0 = d["position"] - d["displacement"]
    td = d["detach_time"].ravel()
    sd = d["surface_damage"].ravel()
    # wall particles (they carry a surface damage field; off-wall particles never detach) nearest y = 0
    mid = np.abs(pos0[:, 1]) < 0.51 * dp
    lowest = {}
    for i in np.where(mid)[0]:
        key = round(pos0[i, 0] / dp)
        if key not in lowest or pos0[i, 2] < pos0[lowest[key], 2]:
            lowest[key] = i
    idx = np.array(sorted(lowest.values(), key=lambda i: pos0[i, 0]), dtype=int)
    return pos0[idx, 0], np.where(sd[idx] >= 0.0, td[idx], np.nan)


def containment(run_dir, name):
    """Largest distance of a particle from the tube axis over all outputs; mean x displacement of the particles at
    their last output."""
    import h5py
    r_max = 0.0
    with h5py.File(os.path.join(run_dir, "output", f"{name}.h5"), "r") as f:
        for k in sorted(f["steps"].keys()):
            x = f["steps"][k]["position"][:]
            if len(x):
                r_max = max(r_max, float(np.hypot(x[:, 1], x[:, 2]).max()))
    _, d = last_seen(run_dir, name, ["displacement"])
    return r_max, float(d["displacement"][:, 0].mean()) if d else 0.0


def lift_off(run_dir, name, dp):
    """Lift-off along the clot (Fig. 15): for the particles of the lowest layer on y = 0, the first output time
    at which the particle is more than d_p / 2 further from the wall than at t = 0. Also the particle count
    and reference volume of each material region at the first and last output (Lagrangian: unchanged), over the
    outputs that still hold every particle (before any left through the outlet)."""
    import h5py
    with h5py.File(os.path.join(run_dir, "output", f"{name}.h5"), "r") as f:
        steps = sorted(f["steps"].keys())
        s0 = f["steps"][steps[0]]
        ids0 = s0["id"][:].ravel()
        order0 = np.argsort(ids0)
        x0 = s0["position"][:][order0]
        mid = np.where(np.abs(x0[:, 1]) < 0.51 * dp)[0]
        gap0 = R - np.hypot(x0[:, 1], x0[:, 2])
        low = {}
        for i in mid:
            key = round(x0[i, 0] / dp)
            if key not in low or gap0[i] < gap0[low[key]]:
                low[key] = i
        idx = np.array(sorted(low.values(), key=lambda i: x0[i, 0]), dtype=int)
        watched = ids0[order0][idx]
        t_lift = np.full(len(idx), np.nan)
        # Each region's deformed volume sum J V (J = det F) at every output time: kappa (2-10 kPa) is 8x the
        # shear modulus and the pressure differences over the clot are ~ rho U^2 ~ 1 kPa, so the volume may
        # change by a few per cent while the flow starts, not more.
        with_volume = "deformed_volume" in s0 and "region" in s0
        reg0 = s0["region"][:].ravel()[order0] if with_volume else None
        volumes = {}
        complete = [k for k in steps if f["steps"][k]["id"].shape[0] == len(ids0)]
        for n, k in enumerate(steps):
            st = f["steps"][k]
            ids = st["id"][:].ravel()
            if n > 0 and len(ids):
                row = {int(i): r for r, i in enumerate(ids)}
                x = st["position"][:]
                for j, pid in enumerate(watched):
                    if pid in row and np.isnan(t_lift[j]):
                        gap = R - np.hypot(x[row[pid], 1], x[row[pid], 2])
                        if gap - gap0[idx[j]] > 0.5 * dp:
                            t_lift[j] = float(st.attrs["time"])
            if with_volume and k in complete:
                jv = st["deformed_volume"][:].ravel()[np.argsort(ids)]
                volumes.setdefault("time", []).append(float(st.attrs["time"]))
                for r in np.unique(reg0):
                    volumes.setdefault(int(r), []).append(float(jv[reg0 == r].sum()))
        regions = {}
        for label, k in (("start", steps[0]), ("end", complete[-1])):
            st = f["steps"][k]
            if "region" in st:
                reg = st["region"][:].ravel()
                regions[label] = {int(r): int((reg == r).sum()) for r in np.unique(reg)}
    return x0[idx, 0], t_lift, regions, volumes


def volume_changes(r):
    """Per region: the deformed volume sum J V at the first and last output and its largest relative change."""
    vol = r.get("volumes") or {}
    out = {}
    for reg, v in vol.items():
        if reg == "time":
            continue
        v = np.asarray(v)
        rel = v / v[0] - 1.0
        i = int(np.argmax(np.abs(rel)))
        out[reg] = dict(v0=float(v[0]), v1=float(v[-1]), max_rel=float(rel[i]), t_max=float(vol["time"][i]))
    return out


def patch_vectors(path, patch):
    """The values of one boundary patch of an ASCII vol field (nonuniform List<vector>, or uniform)."""
    text = open(path).read()
    b = text[text.index(patch, text.index("boundaryField")):]
    m = re.search(r"value\s+(nonuniform\s+List<vector>\s*(\d+)\s*\(|uniform\s+\(([^)]*)\))", b)
    if m.group(3) is not None:
        return None
    n = int(m.group(2))
    vals = re.findall(r"\(([^()]*)\)", b[m.end():])[:n]
    return np.array([[float(x) for x in v.split()] for v in vals])


def wall_shear(run_dir, rho, dx_mid):
    """|tau_w| [Pa] on the tube wall at each write time, from wallShearStress (kinematic, times rho): means over the
    faces of the uniform stack upstream of the clot (-3 mm < x < 0), over the free wall above the clot (0 < x <
    L_CLOT, z > 0) and downstream of it (L_CLOT < x < L_CLOT + 8 mm; equal face areas there), and the largest
    value over the whole wall. Returns {time: (up, above, down, max)}."""
    case = os.path.join(run_dir, "case")
    fc.run_foam(case, "postProcess", "-func", "writeCellCentres", "-time", "0")
    xc = patch_vectors(os.path.join(case, "0", "C"), "wall")
    out = {}
    for d in sorted((d for d in os.listdir(case) if re.fullmatch(r"[0-9.eE+-]+", d) and float(d) > 0), key=float):
        f = os.path.join(case, d, "wallShearStress")
        if not os.path.exists(f):
            continue
        tau = patch_vectors(f, "wall")
        if tau is None:
            continue
        mag = rho * np.linalg.norm(tau, axis=1)
        x, z = xc[:, 0], xc[:, 2]
        up = (x > -3e-3) & (x < 0)
        above = (x > 0) & (x < L_CLOT) & (z > 0)
        down = (x > L_CLOT) & (x < L_CLOT + 8e-3)
        out[float(d)] = tuple(float(mag[m].mean()) for m in (up, above, down)) + (float(mag.max()),)
    return out


def run_one(a, ka, flow):
    tag = (f"hetero_ka{ka / 1e3:g}k_{flow}" if a.hetero else f"ka{ka / 1e3:g}k_{flow}").replace(".", "p")
    if a.solid_force != "auto":
        tag += f"_{a.solid_force}"
    if a.stabilisation_scale is not None:
        tag += f"_s{a.stabilisation_scale:g}".replace(".", "p")
    if a.anchor_layers is not None:
        tag += f"_al{a.anchor_layers:g}".replace(".", "p")
    if a.damping:
        tag += f"_d{a.damping:g}".replace(".", "p")
    if a.w is not None:
        tag += f"_w{a.w:g}".replace(".", "p")
    if a.contact_damping is not None:
        tag += f"_cd{a.contact_damping:g}".replace(".", "p")
    if a.internal_fluid is not None:
        tag += f"_if{a.internal_fluid}"
    if a.wall_from_mesh:
        tag += "_meshwall"
    if a.clot_stl:
        tag += "_stl"
    if a.fluid != "pbs":
        tag += f"_{a.fluid}"
    if a.turbulence != "laminar":
        tag += f"_{a.turbulence}"
    if a.reaction_time is not None:
        tag += f"_rt{a.reaction_time:g}".replace(".", "p")
    if a.les_schemes:
        tag += "_lust"
    if a.adhesion_reading != "ka":
        tag += "_str"
    if a.influence is not None:
        tag += "_" + a.influence
    if a.amr:
        tag += f"_amr{a.amr}" + (f"b{a.amr_buffer}" if a.amr_buffer != 2 else "")
    name = "demo" if a.demo else f"tobin_{tag}"
    src = os.path.join(a.out, "src" if a.demo else name + "_src")
    shutil.rmtree(src, ignore_errors=True)
    table = flow_table(flow, a.t_end, a.startup, a.waveform, a.waveform_mean, a.waveform_period)
    u_peak = 2.0 * max(q for _, q in table) / (math.pi * R * R)  # about twice the mean in the jet over the clot
    dx_wall = 0.5 * math.pi * R / a.n
    dt = a.dt if a.dt else min(5e-4, a.courant * min(dx_wall, a.dx or a.dp) / u_peak)
    dt = float(f"{dt:.2g}")
    # --amr L: --n and --dx are the finest cells; the base mesh has 2^L times fewer per direction (the step stays
    # that of the finest cells, so that the detachment time is compared at the same dt).
    info = make_case(os.path.join(src, "case"), a.n // 2 ** a.amr, (a.dx or a.dp) * 2 ** a.amr, a.t_end, dt,
                     a.output_interval, table, a.gmax, a.fluid, a.turbulence, a.wall_shear,
                     True if a.les_schemes else None)
    make_config(os.path.join(src, "run.yaml"), name, a.dp, ka, a.output_interval, a.stability, a.hetero,
                a.solid_force, a.stabilisation_scale, anchor_layers=a.anchor_layers, damping=a.damping,
                contact_damping=a.contact_damping,
                relaxation=a.w, internal_fluid=a.internal_fluid, stop_when=a.stop_when, reaction_time=a.reaction_time,
                wall_patches=a.wall_from_mesh, clot_stl=write_clot_stl(src) if a.clot_stl else None,
                reading=a.adhesion_reading, influence=a.influence, rho=fluid_rho(a.fluid),
                extra=fc.refinement_yaml(a.amr, interval=a.amr_interval, buffer_layers=a.amr_buffer))
    run_dir = a.out if a.demo else os.path.join(a.out, name)
    if a.write_only:
        print(f"{name}: wrote {src} ({info['cells']} cells, dt = {dt:g} s); run with\n"
              f"  build/bin/tfsi run {src}/case {src}/run.yaml -n N -m M -o {run_dir}")
        return None
    t0 = time.time()
    fc.run_tfsi(os.path.join(src, "case"), os.path.join(src, "run.yaml"), run_dir, a.np_fluid, a.np_engine,
                live=a.demo)
    wall = time.time() - t0
    d = read_csv(run_dir, name)
    d = d[d["dt"] > 0]
    summary = json.load(open(os.path.join(run_dir, "output", f"{name}_summary.json")))
    t_det = summary["detach_time"]
    # The engine's per-step cost split (printed at the stop and by the guards): fluid / transfer / PD / other.
    cost = fc.engine_cost(open(os.path.join(run_dir, "log.tfsi")).read())
    x_ax, t_ax = detachment_along_axis(run_dir, name, a.dp)
    r_max, ux_mean = containment(run_dir, name)
    x_lift, t_lift, regions, volumes = lift_off(run_dir, name, a.dp)
    wss = wall_shear(run_dir, fluid_rho(a.fluid), a.dx or a.dp) if a.wall_shear else {}
    return dict(name=name, ka=ka, flow=flow, cells=int(d["fluid_cells"].max()) if len(d) else info["cells"],
                mean_cells=float(d["fluid_cells"].mean()) if len(d) else float(info["cells"]),
                t_cells=d["fluid_cells"], particles=summary["particles"], dt=dt,
                steps=summary["steps"], t_detach=t_det, q_detach=flow_at(table, t_det) / LPM if t_det > 0 else float("nan"),
                phase=(t_det / a.waveform_period) % 1.0 if flow == "waveform" and t_det > 0 else float("nan"),
                q_max=max(flow_at(table, t) for t in d["time"]) / LPM if len(d) else float("nan"),
                dg_final=summary["surface_damage_final"], wall_s=wall, cores=a.np_fluid + a.np_engine,
                t=d["time"], dg=d["surface_damage"], q=np.array([flow_at(table, t) / LPM for t in d["time"]]),
                fx=d["solid_fx"], x_axis=x_ax, t_axis=t_ax, run_dir=run_dir,
                r_max=r_max, ux_mean=ux_mean, x_lift=x_lift, t_lift=t_lift, regions=regions, volumes=volumes,
                relaxation=a.w, wss=wss, fluid=a.fluid, turbulence=a.turbulence,
                fy=d["solid_fy"], fz=d["solid_fz"], ffx=d["fluid_fx"], ffz=d["fluid_fz"],
                hetero=a.hetero,
                cost=cost)


def finish_axes(ax, xlabel, ylabel, title):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def save(fig, path):
    import matplotlib.pyplot as plt
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot(rows, prefix):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax1 = plt.subplots(figsize=(7, 4))
    ax2 = ax1.twinx()
    for k, r in enumerate(rows):
        ax1.plot(r["t"], r["dg"], color=f"C{k}", label=f"k_a = {r['ka'] / 1e3:g} kPa, flow {r['flow']}")
        ax2.plot(r["t"], r["q"], color=f"C{k}", ls=":", lw=0.8)
    ax1.axhline(0.9, color="k", ls="--", lw=0.8, label="detachment, d_G = 0.9")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("surface damage d_G (52)")
    ax2.set_ylabel("flow rate [L/min] (dotted)")
    ax1.set_ylim(0, 1.02)
    ax1.legend(fontsize=7, loc="center right")
    ax1.set_title("clot surface damage (paper Fig. 10(d), 13(a))")
    names = [save(fig, prefix + "_dG.png")]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for k, r in enumerate(rows):
        if len(r["x_axis"]):
            ax.plot(r["x_axis"] * 1e3, r["t_axis"], "o-", ms=3, color=f"C{k}",
                    label=f"k_a = {r['ka'] / 1e3:g} kPa, flow {r['flow']}")
    for k, r in enumerate(rows):
        if len(r["x_lift"]):
            ax.plot(r["x_lift"] * 1e3, r["t_lift"], "s--", ms=3, mfc="none", color=f"C{k}",
                    label=f"lift-off, {'heterogeneous' if r['hetero'] else 'homogeneous'} k_a = {r['ka'] / 1e3:g} kPa")
    finish_axes(ax, "initial x of the wall particle on y = 0 [mm] (flow: +x)", "detachment time [s]",
                "detachment (d_G >= 0.9, o) and lift-off (> d_p/2, s) along the clot")
    names.append(save(fig, prefix + "_detach_x.png"))
    ramp = [r for r in rows if r["flow"] == "ramp" and not r["hetero"]]
    wave = [r for r in rows if r["flow"] == "waveform" and not r["hetero"]]
    if len(ramp) >= 2 or wave:  # Fig. 13(a): the flow rate at detachment against k_a
        fig, ax = plt.subplots(figsize=(6, 3.5))
        ws = sorted({r.get("relaxation") or 0.0 for r in ramp}, reverse=True)
        for k, w in enumerate(ws):
            mine = [r for r in ramp if (r.get("relaxation") or 0.0) == w]
            wl = f"w = {w:g}" if w else "w = engine default"
            det = [r for r in mine if r["t_detach"] > 0]
            held = [r for r in mine if not r["t_detach"] > 0]
            ax.plot([r["ka"] / 1e3 for r in det], [r["q_detach"] for r in det], "o-", color=f"C{k}",
                    label=f"ours, {wl}: detached under the ramp (51)")
            if held:
                ax.plot([r["ka"] / 1e3 for r in held], [r["q"][-1] for r in held], "^", color=f"C{k}", mfc="none",
                        label=f"ours, {wl}: attached to the end (flow rate reached)")
        if wave:
            det = [r for r in wave if r["t_detach"] > 0]
            held = [r for r in wave if not r["t_detach"] > 0]
            ax.plot([r["ka"] / 1e3 for r in det], [r["q_detach"] for r in det], "D-", color="C4",
                    label="ours: detached under the pulsatile waveform (5 L/min mean)")
            if held:
                ax.plot([r["ka"] / 1e3 for r in held], [r["q_max"] for r in held], "v", color="C4", mfc="none",
                        label="ours, waveform: attached to the end (its peak flow rate)")
        ax.plot([60], [5.0], "s", color="C3", label="paper: k_a = 60 kPa at about 5 L/min (Fig. 13(a))")
        ax.set_xscale("log")
        ticks = [2, 4, 6, 8, 10, 20, 40, 60, 100]
        ax.set_xticks(ticks)
        ax.set_xticklabels([str(t) for t in ticks])
        finish_axes(ax, "adhesive constant k_a [kPa]", "flow rate at detachment [L/min]",
                    "detachment flow rate against k_a (paper Fig. 13(a))")
        names.append(save(fig, prefix + "_qdet_ka.png"))
    print("plots: " + ", ".join(names))


def demo_report(r, run_dir):
    """The main job's result as a user reads it: the side view (four instants and an animation, by tfsi post) and
    one paragraph: lift-off, detachment, exit."""
    import subprocess
    summary = json.load(open(os.path.join(run_dir, "output", "demo_summary.json")))
    body = summary["exits"]["bodies"][0]
    instants = [0.0]
    lift = ""
    if len(r["x_lift"]) and np.isfinite(r["t_lift"]).any():
        i = int(np.nanargmin(r["t_lift"]))
        where = ("leading edge" if r["x_lift"][i] < L_CLOT / 3 else
                 "trailing edge" if r["x_lift"][i] > 2 * L_CLOT / 3 else "middle")
        lift = f"lifted at its {where} at {r['t_lift'][i]:.3g} s, "
        instants.append(float(r["t_lift"][i]))
    if r["t_detach"] > 0:
        instants.append(r["t_detach"])
    if body["first_exit_time"] is not None:
        instants.append(body["first_exit_time"])
    post = os.path.join(fc.REPO, "engine", "launcher", "tfsi_post.py")
    p = subprocess.run(["/usr/bin/python3", post, run_dir, "--wall", str(-R), "--wall", str(R), "--span", str(X0), str(X1),
                        "--times", *map(str, instants)], capture_output=True, text=True)
    sys.stdout.write(p.stdout)
    if p.returncode != 0:
        sys.stderr.write(p.stderr)
        sys.exit(f"demo: tfsi post failed ({p.returncode})")
    detach = f"detached (d_G >= 0.9) at {r['t_detach']:.3g} s, " if r["t_detach"] > 0 else "stayed attached, "
    frags = [f for f in summary["fragments"] if f["left"]]
    if body["left_at"] is not None:
        gone = (f"left through the outlet from {body['first_exit_time']:.3g} s to {body['left_at']:.3g} s as "
                f"{len(frags)} fragment{'s' if len(frags) != 1 else ''} of "
                f"{', '.join(str(f['particles']) for f in frags)} particles")
    else:
        gone = f"{body['left']} of {body['free_particles']} particles left through the outlet by {summary['end_time']:.3g} s"
    out = os.path.join(run_dir, "output")
    print(f"\ndemo: the clot {lift}{detach}{gone}.\n"
          f"demo: outputs: {out}/demo_side.png and demo_side.gif (side view), {run_dir}/demo_dG.png (d_G(t)), "
          f"{out}/demo.xdmf (ParaView), {out}/demo_summary.json (with the exits), log {run_dir}/log.tfsi")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ka", type=float, nargs="+", default=[60e3], help="adhesive constants k_a [Pa]")
    ap.add_argument("--flow", nargs="+", default=["ramp"],
                    help="'ramp' (51), 'waveform' (pulsatile: --waveform) or constant flow rates in L/min")
    ap.add_argument("--waveform", default=WAVEFORM,
                    help="CSV of t/T, q/q_mean for --flow waveform (default: the carotid-like shape in "
                         "benchmarks/reference, synthetic, grade C)")
    ap.add_argument("--waveform-mean", type=float, default=WAVEFORM_MEAN, help="mean flow rate of the waveform [L/min]")
    ap.add_argument("--waveform-period", type=float, default=WAVEFORM_PERIOD, help="period of the waveform [s]")
    ap.add_argument("--adhesion-reading", choices=["ka", "strength"], default="ka",
                    help="ka: --ka is our k_a; strength: --ka is the paper's k_a, given to the engine as the pull-off "
                         "strength k_a / 187 (adhesion_strength; docs/pd.md 'Interface strength')")
    ap.add_argument("--influence", choices=["constant", "conical", "gaussian"], default=None,
                    help="pd.influence (default: the engine's, constant)")
    ap.add_argument("--dp", type=float, default=0.5e-3, help="particle spacing [m] (paper: 0.2e-3)")
    ap.add_argument("--n", type=int, default=16, help="CFD cells per quarter circumference")
    ap.add_argument("--dx", type=float, default=0.0, help="axial CFD cell size around the clot (default d_p)")
    ap.add_argument("--dt", type=float, default=0.0, help="time step (default from --courant)")
    ap.add_argument("--amr", type=int, default=0, metavar="L",
                    help="adaptive refinement: a base mesh of --n / 2^L cells per quarter circumference and 2^L --dx "
                         "axially, refined L levels around the clot as it moves (docs/refinement.md)")
    ap.add_argument("--amr-interval", type=int, default=2, help="--amr: fluid steps between refinement passes")
    ap.add_argument("--amr-buffer", type=int, default=2, help="--amr: cells of 2:1 buffer around the refined region")
    ap.add_argument("--courant", type=float, default=0.6, help="Courant number of the default time step")
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--stability", type=float, default=1.0,
                    help="pd.stability: the clot's thin edges make the default 0.25 about 20x too cautious (docs/pd.md)")
    ap.add_argument("--startup", type=float, default=0.02,
                    help="linear rise of the flow from rest [s]; the result depends on it: with 0.02 s the "
                         "heterogeneous clot detaches at 15-20 kPa in the rise, with 0.2 s it holds from 10 kPa "
                         "(docs/validation.md)")
    ap.add_argument("--output-interval", type=float, default=0.02)
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--np-engine", type=int, default=1)
    ap.add_argument("--solid-force", choices=["auto", "slip", "reaction"], default="auto",
                    help="coupling.solid_force (default auto: reaction for the deformable clot; docs/architecture.md)")
    ap.add_argument("--stabilisation-scale", type=float, default=None,
                    help="pd.stabilisation_scale (default: the engine's, 1/3; docs/pd.md)")
    ap.add_argument("--gmax", type=float, default=None,
                    help="gMax of the forcing fvOption (default: 0.9 with the reaction force, 1 - 1e-6 with slip)")
    ap.add_argument("--damping", type=float, default=0.0, help="pd.damping theta [1/s] (the paper's gamma = theta dt / 2)")
    ap.add_argument("--reaction-time", type=float, default=None,
                    help="coupling.reaction_time: relax the reaction force with this time constant [s] instead of a "
                         "weight per step (a lag independent of dt; docs/performance.md)")
    ap.add_argument("--relaxation", type=float, nargs="+", default=None,
                    help="coupling.reaction_relaxation w of the reaction force, one run per value (default: the "
                         "engine's, 0.1)")
    ap.add_argument("--internal-fluid", choices=["rigid", "particle", "none"], default=None,
                    help="coupling.internal_fluid (default: the engine's, rigid)")
    ap.add_argument("--contact-damping", type=float, default=None,
                    help="pd.contact_damping, the damping ratio of the wall collision springs (50) (default: the engine's)")
    ap.add_argument("--anchor-layers", type=float, default=None,
                    help="thickness of the wall anchor layer in d_p (default: the horizon, 3 layers)")
    ap.add_argument("--hetero", action="store_true",
                    help="heterogeneous clot (Fig. 14): x > 4.82 mm soft (mu 250, beta 2, kappa 2 kPa, k_a 0); use --ka 200e3")
    ap.add_argument("--wall-from-mesh", action="store_true",
                    help="the wall anchors from the mesh's wall patch (walls[].patches) instead of the analytic cylinder")
    ap.add_argument("--clot-stl", action="store_true",
                    help="the clot from an STL of the same intersection of two cylinders (gmsh) instead of the shapes")
    ap.add_argument("--fluid", choices=FLUIDS, default="pbs",
                    help="pbs (the paper's: rho 1000, nu 1e-6), blood (Newtonian, 3.45 mPa s, rho 1060) or carreau "
                         "(shear-thinning blood, BirdCarreau, Cho & Kensey 1991)")
    ap.add_argument("--turbulence", choices=TURBULENCE, default="laminar",
                    help="laminar (the paper's), LES wale / smagorinsky, or RANS komegasst (constant/turbulenceProperties)")
    ap.add_argument("--les-schemes", action="store_true",
                    help="backward + LUST (the LES runs' schemes) whatever the model: a laminar run to compare an LES with")
    ap.add_argument("--wall-shear", action="store_true",
                    help="write OpenFOAM's wallShearStress on the tube wall at every output; tabulate it")
    ap.add_argument("--stop-when", choices=["end_time", "bodies_left"], default="end_time",
                    help="run.stop_when: bodies_left ends a run once the clot has left through the outlet")
    ap.add_argument("--demo", action="store_true",
                    help="the main job (README): the coarse clot at 5 L/min with k_a = DEMO_KA, run into --out itself")
    ap.add_argument("--paper", action="store_true", help="the paper's resolution: d_p = 0.2 mm, n = 40, dt = 5e-5 (unless --dt)")
    ap.add_argument("--write-only", action="store_true", help="write the case and config, do not run")
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "tobin"))
    ap.add_argument("--plot", default="", help="PNG prefix")
    ap.add_argument("--json", default="", help="write the result table as JSON")
    ap.add_argument("--expect", choices=["detached", "attached"], default=None,
                    help="CI: exit 1 unless every run ends detached (d_G >= 0.9) / attached (d_G < 0.5), every "
                         "particle stayed inside the tube and the clot moved downstream")
    a = ap.parse_args()
    if a.paper:
        a.dp, a.n, a.dt = 0.2e-3, 40, a.dt or 5e-5
    if a.demo:
        a.ka, a.flow, a.dp, a.n, a.dx, a.courant = [DEMO_KA], ["5"], 0.8e-3, 8, 1e-3, 0.8
        a.t_end, a.output_interval, a.stop_when = DEMO_T_END, 0.005, "bodies_left"
        a.plot = a.plot or os.path.join(a.out, "demo")
    if a.amr and (a.n % 2 ** a.amr or a.amr < 0):
        ap.error(f"--amr {a.amr}: --n {a.n} must be a multiple of 2^{a.amr} (it gives the finest cells)")
    os.makedirs(a.out, exist_ok=True)
    rows = []
    print(f"{'case':22s} {'cells':>7s} {'part.':>6s} {'dt':>7s} {'steps':>6s} {'d_G end':>7s} {'t_det s':>7s} "
          f"{'Q_det L/min':>11s} {'wall s':>7s} {'cores':>5s}", flush=True)
    for ka, flow, a.w in itertools.product(a.ka, a.flow, a.relaxation or [None]):
        r = run_one(a, ka, flow)
        if r is None:
            continue
        rows.append(r)
        print(f"{r['name']:22s} {r['cells']:7d} {r['particles']:6d} {r['dt']:7.2g} {r['steps']:6d} "
              f"{r['dg_final']:7.3f} {r['t_detach']:7.3f} {r['q_detach']:11.2f} {r['wall_s']:7.1f} "
              f"{r['cores']:5d}", flush=True)
    if not rows:
        return
    for r in rows:
        for t, (up, above, down, mx) in sorted(r["wss"].items()):
            print(f"{r['name']}: t = {t:.4g} s: wall shear |tau_w| [Pa] upstream {up:.4g}, above the clot {above:.4g}, "
                  f"downstream {down:.4g}, max {mx:.4g}")
        # The load on the clot after the start-up (t > 0.03 s, before any detachment): mean and RMS fluctuation of the
        # particles' force (32), the wake's unsteadiness in the coupling CSV.
        t_stop = r["t_detach"] if r["t_detach"] > 0 else np.inf
        s_ = (r["t"] > 0.03) & (r["t"] < t_stop)
        if s_.sum() > 10:
            fx, fz = r["fx"][s_], r["fz"][s_]
            print(f"{r['name']}: force (32) on the clot over {r['t'][s_][0]:.3f}-{r['t'][s_][-1]:.3f} s: drag "
                  f"{1e3 * fx.mean():.3f} mN (RMS fluctuation {1e3 * fx.std():.3f}), lift {1e3 * fz.mean():.3f} mN (RMS "
                  f"{1e3 * fz.std():.3f}), finite: {bool(np.all(np.isfinite(r['fx'])) and np.all(np.isfinite(r['fz'])))}")
    for r in rows:
        if r["flow"] == "waveform":
            ph, q = read_waveform(a.waveform)
            at = (f"detached at t = {r['t_detach']:.4f} s, cycle {int(r['t_detach'] // a.waveform_period) + 1}, phase "
                  f"t/T = {r['phase']:.3f} (the systolic peak is at t/T = {ph[np.argmax(q)]:.2f}), Q = "
                  f"{r['q_detach']:.2f} L/min" if r["t_detach"] > 0 else
                  f"attached to the end (d_G {r['dg_final']:.3f}; highest flow rate reached {r['q_max']:.2f} L/min)")
            print(f"{r['name']}: waveform mean {a.waveform_mean:g} L/min, period {a.waveform_period:g} s: {at}")
    print("# per-step cost split, engine rank 0 (ms): fluid = waiting for the fluid's step (its solve and its side of"
          "\n# the exchange), transfer = F, F', B', B, the force (32), sends and regroups, PD = the sub-cycled PD solve;"
          "\n# the paper's bar: PD / CFD < 0.5")
    print(f"{'case':22s} {'fluid':>8s} {'transfer':>8s} {'PD':>8s} {'other':>8s} {'PD/fluid':>8s}")
    for r in rows:
        if r["cost"]:
            f, x, pd_, o = r["cost"]
            print(f"{r['name']:22s} {f:8.3g} {x:8.3g} {pd_:8.3g} {o:8.3g} {pd_ / max(f, 1e-12):8.2f}")
    for r in rows:
        if r["regions"]:
            print(f"{r['name']}: particles per region (0: body, 1: regions[0]) at start {r['regions'].get('start')}, "
                  f"end {r['regions'].get('end')}")
        for reg, v in volume_changes(r).items():
            print(f"{r['name']}: region {reg} volume sum J V {v['v0'] * 1e9:.2f} uL at t = 0, {v['v1'] * 1e9:.2f} uL at the "
                  f"end, largest change {100 * v['max_rel']:+.2f} % (t = {v['t_max']:.3f} s)")
        if len(r["x_lift"]) and np.isfinite(r["t_lift"]).any():
            i = int(np.nanargmin(r["t_lift"]))
            print(f"{r['name']}: first lift-off at x0 = {r['x_lift'][i] * 1e3:.2f} mm, t = {r['t_lift'][i]:.4f} s "
                  f"(leading edge x = 0, trailing edge x = {L_CLOT * 1e3:.1f} mm)")
    if a.plot:
        plot(rows, a.plot)
    if a.demo:
        demo_report(rows[0], a.out)
    if a.json:
        keep = ("name", "ka", "flow", "cells", "particles", "dt", "steps", "t_detach", "q_detach", "phase", "q_max",
                "dg_final", "wall_s", "cores", "mean_cells", "run_dir")
        json.dump([{k: r[k] for k in keep} for r in rows], open(a.json, "w"), indent=1)
    if a.expect:
        bad = []
        for r in rows:
            if a.expect == "detached" and not r["t_detach"] > 0:
                bad.append(f"{r['name']}: still attached at the end (d_G = {r['dg_final']:.3f})")
            if a.expect == "attached" and not r["dg_final"] < 0.5:
                bad.append(f"{r['name']}: d_G = {r['dg_final']:.3f} >= 0.5 (detaching)")
            if not r["r_max"] <= R + 0.5 * a.dp:
                bad.append(f"{r['name']}: a particle left the tube (r = {r['r_max'] * 1e3:.3f} mm > R + d_p/2)")
            if not r["ux_mean"] > 0:
                bad.append(f"{r['name']}: the clot did not move downstream (mean u_x = {r['ux_mean']:.3g} m)")
            # kappa / (pressure differences over the clot, ~ rho U^2) ~ 10-20: a few per cent at most
            changes = volume_changes(r)
            for reg, v in changes.items():
                if not abs(v["max_rel"]) < 0.10:
                    bad.append(f"{r['name']}: region {reg} volume changed by {100 * v['max_rel']:+.1f} % "
                               f"(t = {v['t_max']:.3f} s; allowed +-10 %)")
            if not changes:
                bad.append(f"{r['name']}: no deformed_volume in the particle output")
        for r in rows:
            print(f"{r['name']}: d_G end {r['dg_final']:.3f}, t_detach {r['t_detach']:.4f} s, max radius "
                  f"{r['r_max'] * 1e3:.3f} mm (R = {R * 1e3:.3f}), mean displacement x {r['ux_mean'] * 1e3:.3f} mm")
        print("\n".join(bad) if bad else "all bounds hold")
        sys.exit(1 if bad else 0)

if __name__ == "__main__":
    main()
