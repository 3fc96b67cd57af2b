#!/usr/bin/python3
"""A vessel that no primitive describes (issue 15): a curved artery with a 50 % stenosis, meshed by gmsh or
snappyHexMesh, a clot seated on its wall downstream of the stenosis, run to detachment and out of the outlet.

Geometry (benchmarks/vessel/geometry.py; mm): diameter 6 mm; a 6 mm straight inlet, a 90 degree bend of centreline
radius 15 mm in the plane z = 0, an 8 mm straight outlet (centreline 37.6 mm). A smooth cosine stenosis in the
bend, 8 mm long, halves the diameter at its throat (50 % by diameter, 75 % by area) 11 mm from the inlet. Its
surface is written by this script: a triangulated tube (rings along the centreline) and two flat caps, the patches
inlet, outlet and wall (vessel.stl, one solid per patch).

Mesh (--mesher): gmsh (default): tetrahedra inside that surface (gmsh meshes the volume of the given triangles),
gmshToFoam, the wall patch made type wall; snappy: snappyHexMesh on a uniform background grid (hex-dominant,
snapped to the same STL, with the rims as feature edges). checkMesh on either.

Clot (clot.stl, written by gmsh's OpenCASCADE kernel): the vessel's bend (a torus of the lumen's radius, inscribed
in the faceted wall) intersected with a sphere centred outside the outer wall, 10 mm downstream of the throat: a
lens 1.5 mm high with a footprint about 5 mm long. Ogden clot as in benchmarks/tobin (mu 360 Pa, beta 7,
kappa 10 kPa, rho 1000), adhesion k_a (46)-(49) to anchors from the mesh's own wall patch (walls[].patches).

Flow: blood-like nu 3.5e-6 m^2/s, rho 1000; a uniform inflow of mean velocity --u (0.25 m/s, Re 430; about 1 m/s in
the throat), rising from rest over the first 10 ms; p = 0 at the outlet; no-slip wall. The run ends when the clot
has left through the outlet (run.stop_when: bodies_left), or at --t-end.

Outputs (--out DIR, default build/benchmarks/vessel): DIR/src (the surface, the meshing inputs, the case, the
config, clot.stl), DIR/run (the run folder of tfsi run), DIR/vessel_side.png (the clot in the plane of curvature at
four instants, the vessel outline drawn, coloured by damage), DIR/vessel_geometry.png, DIR/vessel_result.json and
a result table on stdout.

usage: vessel.py [--out DIR] [--mesher gmsh|snappy] [--h MM] [--surface-h MM] [--dp M] [--ka PA] [--u M/S]
                 [--t-end S] [--no-wall-region] [--check-only | --write-only | --post-only] [--expect left|seated]
                 [--docs]

Defaults: gmsh tetrahedra of edge 0.7 mm (13,439 cells), d_p 0.35 mm (270 particles), k_a 1 kPa: detached at
0.07 s, out of the outlet from 0.15 s, about 5 min on 2 cores (docs/validation.md, "A vessel that no primitive
describes").
"""
import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "common"))
sys.path.insert(0, HERE)
import foamcase as fc  # noqa: E402
import geometry as g  # noqa: E402

NU, RHO = 3.5e-6, 1000.0
MM = 1e-3
# Collision radius r_c / d_p of (50): 0.9 as in benchmarks/tobin (0.55 lets particles pass between anchors).
COLLISION_RADIUS = 0.9
CLOT_S, CLOT_H, CLOT_L = 21.0, 1.5, 5.0   # clot centre (arc length), height, footprint length (mm)
STARTUP = 0.01


def log(msg):
    print(msg, flush=True)


# ------------------------------------------------------------------------------------------------ the surface
def write_surface(src, h):
    x, patches, nt = g.surface(h)
    g.write_stl(os.path.join(src, "vessel.stl"), x, patches)
    g.write_msh(os.path.join(src, "vessel_surface.msh"), x, patches, {"inlet": 1, "outlet": 2, "wall": 3})
    return dict(nodes=len(x), triangles={k: len(v) for k, v in patches.items()}, nt=nt,
                volume_mm3=g.enclosed_volume(x, patches))


def write_clot(src, nt, size, side):
    """clot.stl (mm) by gmsh; its wall face on the torus inscribed in the nt-gon wall (chord midpoints), so that no
    clot particle lies beyond the mesh's faceted wall."""
    c, rho = g.clot_sphere(CLOT_S, CLOT_H, CLOT_L, side)
    s_lo, s_hi = CLOT_S - rho, CLOT_S + rho
    if s_lo < g.S_STEN + g.L_STEN / 2 or s_lo < g.L_IN or s_hi > g.L_IN + g.ARC:
        sys.exit(f"vessel: the clot (s = {s_lo:.2f} .. {s_hi:.2f} mm) must lie in the bend, downstream of the stenosis")
    r_wall = g.R * math.cos(math.pi / nt) - 1e-3
    geo = os.path.join(src, "clot.geo")
    with open(geo, "w") as f:
        f.write(g.clot_geo(CLOT_S, CLOT_H, CLOT_L, side, r_wall, size))
    stl = os.path.join(src, "clot.stl")
    run(["gmsh", geo, "-2", "-format", "stl", "-o", stl, "-v", "2"], src, "gmsh_clot")
    return dict(stl=stl, r_wall=r_wall, sphere_radius=rho, centre=c.tolist(), triangles=count_facets(stl))


def count_facets(stl):
    return sum(1 for line in open(stl) if line.lstrip().startswith("facet"))


def run(cmd, cwd, tag):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    with open(os.path.join(cwd, f"log.{tag}"), "w") as f:
        f.write(p.stdout + p.stderr)
    if p.returncode != 0:
        sys.exit(f"vessel: {' '.join(cmd)} failed ({p.returncode}), log {cwd}/log.{tag}:\n{(p.stdout + p.stderr)[-2000:]}")
    return p.stdout + p.stderr


# ------------------------------------------------------------------------------------------------ the meshes
def boundary_fix(case, wall_patches=("wall",)):
    """constant/polyMesh/boundary: the wall patch(es) type wall; patches without faces removed."""
    path = os.path.join(case, "constant", "polyMesh", "boundary")
    text = open(path).read()
    head, body = text.split("(", 1) if text.lstrip().startswith("(") else (None, None)
    m = re.search(r"\n(\d+)\s*\n\(\s*\n(.*)\n\)\s*\n", text, re.S)
    entries = re.findall(r"(\w+)\s*\{([^}]*)\}", m.group(2))
    kept = []
    for name, inner in entries:
        nfaces = int(re.search(r"nFaces\s+(\d+);", inner).group(1))
        if nfaces == 0:
            continue
        if name in wall_patches:
            inner = re.sub(r"type\s+\w+;", "type wall;", inner)
            inner = re.sub(r"physicalType\s+\w+;", "physicalType wall;", inner)
            inner = re.sub(r"\s*inGroups\s+[^;]*;", "", inner)
        kept.append((name, inner))
    out = text[:m.start()] + f"\n{len(kept)}\n(\n" + "".join(
        f"    {n}\n    {{{inner}}}\n" for n, inner in kept) + ")\n" + text[m.end():]
    with open(path, "w") as f:
        f.write(out)
    return [n for n, _ in kept]


def mesh_gmsh(src, case, h):
    geo = os.path.join(src, "vessel_mesh.geo")
    with open(geo, "w") as f:
        f.write(f"""// Tetrahedra inside the vessel surface written by benchmarks/vessel (mm); the surface triangles are kept.
Merge "vessel_surface.msh";
Surface Loop(1) = {{1, 2, 3}};
Volume(1) = {{1}};
Physical Surface("inlet") = {{1}};
Physical Surface("outlet") = {{2}};
Physical Surface("wall") = {{3}};
Physical Volume("fluid") = {{1}};
Mesh.MeshSizeMax = {h};
Mesh.Optimize = 1;
""")
    t0 = time.time()
    run(["gmsh", geo, "-3", "-format", "msh2", "-o", "vessel.msh", "-v", "3"], src, "gmsh_mesh")
    fc.run_foam(case, "gmshToFoam", os.path.join(src, "vessel.msh"))
    patches = boundary_fix(case)
    fc.run_foam(case, "transformPoints", "-scale", "0.001")
    return dict(mesher="gmsh", kind="tetrahedral", patches=patches, mesh_s=time.time() - t0)


def mesh_snappy(src, case, h):
    """snappyHexMesh on a background grid of cube cells of edge h (mm) whose planes x = 0 and y = y_outlet are the
    inlet and outlet planes, snapped to vessel.stl; the rims (90 degree edges) are feature edges."""
    tri = os.path.join(case, "constant", "triSurface")
    os.makedirs(tri, exist_ok=True)
    shutil.copy(os.path.join(src, "vessel.stl"), tri)
    y_out = -g.RC - g.L_OUT
    lo = [-2 * h, y_out - 2 * h, -(math.ceil(g.R / h) + 2) * h]
    hi = [math.ceil((g.L_IN + g.RC + g.R) / h + 2) * h, math.ceil(g.R / h + 2) * h, (math.ceil(g.R / h) + 2) * h]
    n = [int(round((b - a) / h)) for a, b in zip(lo, hi)]
    hi = [a + k * h for a, k in zip(lo, n)]
    fc.write(f"{case}/system/blockMeshDict", fc.HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ( ({lo[0]} {lo[1]} {lo[2]}) ({hi[0]} {lo[1]} {lo[2]}) ({hi[0]} {hi[1]} {lo[2]}) ({lo[0]} {hi[1]} {lo[2]})
           ({lo[0]} {lo[1]} {hi[2]}) ({hi[0]} {lo[1]} {hi[2]}) ({hi[0]} {hi[1]} {hi[2]}) ({lo[0]} {hi[1]} {hi[2]}) );
blocks ( hex (0 1 2 3 4 5 6 7) ({n[0]} {n[1]} {n[2]}) simpleGrading (1 1 1) );
boundary ( background {{ type patch; faces ( (0 3 2 1) (4 5 6 7) (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2) ); }} );
""")
    fc.write(f"{case}/system/surfaceFeatureExtractDict", fc.HEADER % ("dictionary", "surfaceFeatureExtractDict") + """
vessel.stl
{
    extractionMethod extractFromSurface;
    extractFromSurfaceCoeffs { includedAngle 150; }
    subsetFeatures { nonManifoldEdges no; openEdges yes; }
    writeObj no;
}
""")
    p_in, _, _ = g.frame(0.37 * g.L_IN)
    inside = p_in + np.array([0.0123, 0.0371, 0.0217])
    fc.write(f"{case}/system/snappyHexMeshDict", fc.HEADER % ("dictionary", "snappyHexMeshDict") + f"""
castellatedMesh true; snap true; addLayers false;
geometry
{{
    vessel.stl {{ type triSurfaceMesh; name vessel; regions {{ inlet {{ name inlet; }} outlet {{ name outlet; }} wall {{ name wall; }} }} }}
}}
castellatedMeshControls
{{
    maxLocalCells 2000000; maxGlobalCells 4000000; minRefinementCells 0; maxLoadUnbalance 0.1; nCellsBetweenLevels 2;
    features ( {{ file "vessel.eMesh"; level 0; }} );
    refinementSurfaces
    {{
        vessel
        {{
            level (0 0);
            regions
            {{
                inlet {{ level (0 0); patchInfo {{ type patch; }} }}
                outlet {{ level (0 0); patchInfo {{ type patch; }} }}
                wall {{ level (0 0); patchInfo {{ type wall; }} }}
            }}
        }}
    }}
    resolveFeatureAngle 30;
    refinementRegions {{ }}
    locationInMesh ({inside[0]:.6g} {inside[1]:.6g} {inside[2]:.6g});
    allowFreeStandingZoneFaces true;
}}
snapControls
{{
    nSmoothPatch 3; tolerance 2.0; nSolveIter 100; nRelaxIter 5;
    nFeatureSnapIter 10; implicitFeatureSnap false; explicitFeatureSnap true; multiRegionFeatureSnap false;
}}
addLayersControls
{{
    relativeSizes true; layers {{ }} expansionRatio 1.0; finalLayerThickness 0.3; minThickness 0.1; nGrow 0;
    featureAngle 60; nRelaxIter 3; nSmoothSurfaceNormals 1; nSmoothNormals 3; nSmoothThickness 10;
    maxFaceThicknessRatio 0.5; maxThicknessToMedialRatio 0.3; minMedialAxisAngle 90; nBufferCellsNoExtrude 0;
    nLayerIter 50;
}}
meshQualityControls
{{
    maxNonOrtho 65; maxBoundarySkewness 20; maxInternalSkewness 4; maxConcave 80; minVol 1e-13;
    minTetQuality 1e-15; minArea -1; minTwist 0.02; minDeterminant 0.001; minFaceWeight 0.05; minVolRatio 0.01;
    minTriangleTwist -1; nSmoothScale 4; errorReduction 0.75;
    relaxed {{ maxNonOrtho 75; }}
}}
mergeTolerance 1e-6;
""")
    t0 = time.time()
    fc.run_foam(case, "blockMesh")
    fc.run_foam(case, "surfaceFeatureExtract")
    fc.run_foam(case, "snappyHexMesh", "-overwrite")
    patches = boundary_fix(case)
    fc.run_foam(case, "transformPoints", "-scale", "0.001")
    return dict(mesher="snappy", kind="hex-dominant", patches=patches, mesh_s=time.time() - t0)


def check_mesh(case):
    out = fc.run_foam(case, "checkMesh")
    num = lambda pat, cast=float: cast(re.search(pat, out).group(1)) if re.search(pat, out) else None  # noqa: E731
    types = {k: num(rf"\s{k}:\s+(\d+)", int) for k in ("hexahedra", "prisms", "tetrahedra", "polyhedra")}
    return dict(cells=num(r"cells:\s+(\d+)", int), faces=num(r"faces:\s+(\d+)", int), types=types,
                max_non_orth=num(r"Mesh non-orthogonality Max:\s*([\d.eE+-]+)"),
                avg_non_orth=num(r"Mesh non-orthogonality Max:\s*[\d.eE+-]+\s+average:\s*([\d.eE+-]+)"),
                max_skewness=num(r"Max skewness = ([\d.eE+-]+)"),
                max_aspect=num(r"Max aspect ratio = ([\d.eE+-]+)"),
                volume=num(r"Total volume = ([\d.eE+-]*\d)"),
                ok="Mesh OK." in out, failed=num(r"Failed (\d+) mesh checks", int) or 0)


# ------------------------------------------------------------------------------------------------ the case
def write_case(case, t_end, dt, write_interval, u_mean):
    fc.control_dict(case, t_end, dt, "runTime", write_interval)
    fc.write_common(case, NU)
    # Tetrahedra and snapped cells are not orthogonal: limited corrections and one non-orthogonal corrector.
    fc.write(f"{case}/system/fvSchemes", fc.HEADER % ("dictionary", "fvSchemes") + """
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; grad(U) cellLimited Gauss linear 1; }
divSchemes { default none; div(phi,U) Gauss linearUpwind grad(U); div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear limited corrected 0.5; }
interpolationSchemes { default linear; }
snGradSchemes { default limited corrected 0.5; }
""")
    fc.write(f"{case}/system/fvSolution", fc.HEADER % ("dictionary", "fvSolution") + """
solvers
{
    p { solver GAMG; smoother GaussSeidel; tolerance 1e-7; relTol 0.01; }
    pFinal { $p; relTol 0; }
    "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-9; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2; nNonOrthogonalCorrectors 1; pRefCell 0; pRefValue 0; }
""")
    q = u_mean * math.pi * (g.R * MM) ** 2
    fc.write_flow_rate_fields(case, [(0.0, 0.0), (STARTUP, q), (max(t_end, 1.0) + 1.0, q)])
    return q


def write_config(path, dp, ka, output_interval, clot_stl, wall_region=True):
    # Anchors only up to the inlet plane (x = 0) and the outlet plane: beyond an opening the layer wraps round its
    # rim, an annulus of anchors across the outlet's mouth that holds back a clot wider than its hole
    # (docs/validation.md, the vessel; --no-wall-region shows it).
    region = (f"""    # anchors up to the inlet plane x = 0 and the outlet plane y = {-(g.RC + g.L_OUT) * MM:g} m only: beyond an
    # opening the anchor layer would wrap round its rim and narrow the outlet for the clot
    region: {{type: box, min: [0.0, {-(g.RC + g.L_OUT) * MM:.6g}, -1.0], max: [1.0, 1.0, 1.0]}}
""" if wall_region else "")
    fc.write(path, f"""# A vessel that no primitive describes (issue 15), written by benchmarks/vessel/vessel.py: a curved artery
# with a 50 % stenosis, the clot from an STL (mm), the wall anchors from the mesh's own wall patch.
version: 1
run: {{name: vessel, output_dir: output, progress: plain, output_interval: {output_interval}, stop_when: bodies_left}}
fluid: {{rho: {RHO}}}
particles: {{spacing: {dp}}}
pd: {{damping: 0.0, courant: 0.01, collision_radius: {COLLISION_RADIUS}, stability: 1.0}}
coupling: {{active_margin: {max(3 * dp, 1.5e-3)}}}
walls:
  - name: wall
    patches: [wall]
{region}bodies:
  - name: clot
    kind: deformable
    shape: {{type: surface, file: {clot_stl}, scale: 1.0e-3}}
    material: {{law: ogden, mu: 360, beta: 7, kappa: 1.0e4, rho: 1000, adhesion: {ka}, adhesion_onset: 1.03,
               adhesion_break: 1.05}}
""")


# ------------------------------------------------------------------------------------------------ results
def read_outputs(h5):
    import h5py
    out = []
    with h5py.File(h5, "r") as f:
        for k in sorted(f["steps"].keys()):
            st = f["steps"][k]
            d = st["damage"][:].ravel()
            if "surface_damage" in st:
                d = np.maximum(d, st["surface_damage"][:].ravel())
            out.append((float(st.attrs["time"]), st["position"][:], d))
        anchors = f["anchors"]["position"][:] if "anchors" in f else np.zeros((0, 3))
    return out, anchors


def side_view(outputs, instants, labels, path, title):
    """The clot in the plane of curvature (x, y; z projected out) at the given instants, the vessel outline drawn,
    coloured by damage; the clot centroid's path over every output in grey."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    outer, inner = g.outline()
    cen = np.array([o[1].mean(axis=0) for o in outputs if len(o[1])]) / MM
    fig, axes = plt.subplots(2, 2, figsize=(10, 9.2), sharex=True, sharey=True)
    sc = None
    for ax, t, lab in zip(axes.ravel(), instants, labels):
        o = min(outputs, key=lambda o: abs(o[0] - t))
        for w in (outer, inner):
            ax.plot(w[:, 0], w[:, 1], "k-", lw=1)
        for s in (0.0, g.S):
            p, _, n = g.frame(s)
            r = g.radius(s)
            a, b = p - r * n, p + r * n
            ax.plot([a[0], b[0]], [a[1], b[1]], "k:", lw=1)
        ax.plot(cen[:, 0], cen[:, 1], "-", color="0.6", lw=0.8)
        x = o[1] / MM
        if len(x):
            order = np.argsort(x[:, 2])
            sc = ax.scatter(x[order, 0], x[order, 1], c=o[2][order], s=6, cmap="viridis", vmin=0, vmax=1)
        ax.set_title(f"t = {o[0] * 1e3:.1f} ms: {lab} ({len(x)} particles)", fontsize=9)
        ax.set_aspect("equal")
    for ax in axes[1]:
        ax.set_xlabel("x [mm]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y [mm]")
    axes[0, 0].text(0.5, 1.5, "inlet", fontsize=8)
    axes[0, 0].text(g.L_IN + g.RC + 0.3, -g.RC - g.L_OUT + 1.0, "outlet", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 0.92, 0.95))
    if sc is not None:
        cax = fig.add_axes([0.93, 0.25, 0.015, 0.5])
        fig.colorbar(sc, cax=cax, label="damage: max(bond, adhesive d_G)")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def geometry_view(src, outputs, anchors, path, mesh_info):
    """The wall surface (the triangles the mesher was given) and the clot at t = 0, the anchors near it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    x, patches, _ = g.surface(mesh_info["h"])
    fig = plt.figure(figsize=(10, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    w = patches["wall"]
    back = x[w].mean(axis=1)[:, 2] < 0.3  # the far half of the wall only: the clot stays visible
    poly = Poly3DCollection(x[w[back]], facecolor=(0.85, 0.85, 0.9, 0.35), edgecolor=(0.3, 0.3, 0.4, 0.3), lw=0.2)
    ax.add_collection3d(poly)
    p0 = outputs[0][1] / MM
    ax.scatter(p0[:, 0], p0[:, 1], p0[:, 2], s=3, c="C3")
    ax.set_xlim(-1, 25)
    ax.set_ylim(-24, 2)
    ax.set_zlim(-3.2, 3.2)
    ax.set_box_aspect((26, 26, 6.4))
    ax.view_init(elev=40, azim=-65)
    ax.set_title(f"wall surface ({len(w)} triangles, rear half) and the clot ({len(p0)} particles)", fontsize=8)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax2 = fig.add_subplot(1, 2, 2)
    c = p0.mean(axis=0)
    a = anchors / MM
    near = np.linalg.norm(a - c, axis=1) < 5.0
    sl = np.abs(a[:, 2]) < 0.6 * mesh_info["dp"] / MM
    ax2.scatter(a[near & sl, 0], a[near & sl, 1], s=8, c="0.5", marker="s", label="wall anchors (|z| < d_p/2)")
    sp = np.abs(p0[:, 2]) < 0.6 * mesh_info["dp"] / MM
    ax2.scatter(p0[sp, 0], p0[sp, 1], s=8, c="C3", label="clot particles (|z| < d_p/2)")
    outer, inner = g.outline()
    ax2.plot(outer[:, 0], outer[:, 1], "k-", lw=1, label="wall (z = 0)")
    ax2.set_xlim(c[0] - 5, c[0] + 5)
    ax2.set_ylim(c[1] - 5, c[1] + 5)
    ax2.set_aspect("equal")
    ax2.legend(fontsize=7, loc="lower left")
    ax2.set_title("the clot on the outer wall, mid-plane slice", fontsize=8)
    ax2.set_xlabel("x [mm]")
    ax2.set_ylabel("y [mm]")
    fig.tight_layout()
    fig.subplots_adjust(top=0.9)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def tfsi_check(case, config, out):
    p = subprocess.run([fc.TFSI, "check", "-o", out, case, config], capture_output=True, text=True)
    return p.returncode, p.stdout + p.stderr


# ------------------------------------------------------------------------------------------------ main
def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(fc.REPO, "build", "benchmarks", "vessel"))
    ap.add_argument("--mesher", choices=["gmsh", "snappy"], default="gmsh")
    ap.add_argument("--h", type=float, default=0.0,
                    help="mesh size in mm (default: gmsh 0.7 mm tetrahedron edges, snappy 0.45 mm cubes)")
    ap.add_argument("--surface-h", type=float, default=0.0,
                    help="edge of the surface triangles in mm (default: gmsh --h, snappy 0.5 mm)")
    ap.add_argument("--dp", type=float, default=0.35e-3, help="particle spacing [m]")
    ap.add_argument("--ka", type=float, default=1e3, help="adhesive constant k_a [Pa]")
    ap.add_argument("--u", type=float, default=0.25, help="mean inflow velocity [m/s]")
    ap.add_argument("--side", choices=["outer", "inner"], default="outer", help="the wall of the bend the clot sits on")
    ap.add_argument("--t-end", type=float, default=0.2, help="bound on the run; it ends when the clot has left")
    ap.add_argument("--dt", type=float, default=0.0, help="time step (default: Courant ~0.5 in the throat jet)")
    ap.add_argument("--output-interval", type=float, default=0.0025)
    ap.add_argument("--np-fluid", type=int, default=1)
    ap.add_argument("--np-engine", type=int, default=1)
    ap.add_argument("--no-wall-region", action="store_true",
                    help="anchors along the whole wall patch, also past the openings' rims (the clot then sticks in "
                         "the outlet's mouth)")
    ap.add_argument("--check-only", action="store_true",
                    help="write the surface, mesh, checkMesh, clot, case and config and run tfsi check; no run")
    ap.add_argument("--write-only", action="store_true", help="as --check-only without tfsi check")
    ap.add_argument("--expect", choices=["left", "seated"], default=None,
                    help="CI: exit 1 unless the clot detached and left through the outlet (left), or, for a short run "
                         "(--t-end), it ran to the end with anchors from the wall patch, none dropped, every particle "
                         "in the vessel and still attached (seated)")
    ap.add_argument("--post-only", action="store_true",
                    help="only the table and the PNGs of the run already in --out (same options as that run)")
    ap.add_argument("--docs", action="store_true", help="also copy the PNGs to docs/validation/")
    a = ap.parse_args()
    h = a.h or (0.7 if a.mesher == "gmsh" else 0.45)
    hs = a.surface_h or (h if a.mesher == "gmsh" else 0.5)
    side = 1.0 if a.side == "outer" else -1.0
    src = os.path.join(a.out, "src")
    case = os.path.join(src, "case")
    run_dir = os.path.join(a.out, "run")
    prepared = os.path.join(src, "prepared.json")
    if a.post_only:
        ctx = json.load(open(prepared))
        info, cm, dt = ctx["info"], ctx["cm"], ctx["dt"]
        wall = json.load(open(os.path.join(a.out, "wall_time.json")))["wall_s"]
        return post(a, h, hs, src, run_dir, info, cm, dt, wall, ctx["prepare_s"])
    shutil.rmtree(src, ignore_errors=True)
    os.makedirs(src)
    t0 = time.time()
    surf = write_surface(src, hs)
    log(f"vessel: surface {src}/vessel.stl: {surf['nodes']} nodes, triangles {surf['triangles']}, "
        f"{surf['nt']} around, enclosed volume {surf['volume_mm3']:.1f} mm^3")
    # Time step: half a cell per step for the jet (about 1.6 u / (1 - stenosis)^2 at its core); a tetrahedron's
    # cell length taken as a third of its edge. Measured max Courant numbers: gmsh 1.5 (a few cells in the throat,
    # mean 0.1), snappy 0.5.
    u_jet = 1.6 * a.u / (1.0 - g.STENOSIS) ** 2
    cell = (h * MM / 3.0) if a.mesher == "gmsh" else h * MM
    dt = a.dt or float(f"{0.5 * cell / u_jet:.2g}")
    write_case(case, a.t_end, dt, max(a.output_interval, 0.02), a.u)
    info = (mesh_gmsh if a.mesher == "gmsh" else mesh_snappy)(src, case, h)
    cm = check_mesh(case)
    log(f"vessel: {info['mesher']} mesh ({info['kind']}): {cm['cells']} cells {cm['types']}, non-orthogonality max "
        f"{cm['max_non_orth']} (average {cm['avg_non_orth']}), skewness max {cm['max_skewness']}, aspect ratio max "
        f"{cm['max_aspect']}, volume {cm['volume'] * 1e9:.1f} mm^3, checkMesh {'OK' if cm['ok'] else 'FAILED ' + str(cm['failed'])}"
        f" (meshing {info['mesh_s']:.1f} s; log {case}/log.checkMesh)")
    clot = write_clot(src, surf["nt"], 0.25, side)
    log(f"vessel: clot {clot['stl']}: {clot['triangles']} triangles (sphere radius {clot['sphere_radius']:.3f} mm, "
        f"wall face on the inscribed torus r = {clot['r_wall']:.4f} mm)")
    config = os.path.join(src, "vessel.yaml")
    # The clot's absolute path: tfsi run and tfsi check read the config as it will lie in the run folder, where a
    # path relative to the config's own folder no longer leads to clot.stl (docs/validation.md, the vessel).
    write_config(config, a.dp, a.ka, a.output_interval, os.path.abspath(clot["stl"]), not a.no_wall_region)
    prep = time.time() - t0
    json.dump(dict(info=info, cm=cm, surf=surf, clot=clot, dt=dt, prepare_s=prep), open(prepared, "w"), indent=1)
    if a.write_only:
        log(f"vessel: wrote {src}; run with\n  {fc.TFSI} run -o {run_dir} {case} {config}")
        return 0
    rc, text = tfsi_check(case, config, run_dir)
    sys.stdout.write("".join("  | " + line + "\n" for line in text.splitlines()))
    if rc != 0:
        sys.exit(f"vessel: tfsi check failed ({rc})")
    if not cm["ok"]:
        sys.exit("vessel: checkMesh failed")
    if a.check_only:
        log(f"vessel: case and config valid ({prep:.1f} s)")
        return 0
    log(f"vessel: running the coupled job (dt = {dt:g} s, until the clot has left, at most {a.t_end} s): {run_dir}")
    t1 = time.time()
    cmd = [fc.TFSI, "run", "-n", str(a.np_fluid), "-m", str(a.np_engine), "-o", run_dir, "--force", case, config]
    p = subprocess.run(cmd)
    wall = time.time() - t1
    json.dump(dict(wall_s=wall, returncode=p.returncode), open(os.path.join(a.out, "wall_time.json"), "w"))
    if p.returncode != 0:
        logf = os.path.join(run_dir, "log.tfsi")
        tail = "\n".join(open(logf).read().splitlines()[-30:]) if os.path.exists(logf) else ""
        sys.exit(f"vessel: the coupled job failed ({p.returncode}); log {logf}:\n{tail}")
    return post(a, h, hs, src, run_dir, info, cm, dt, wall, prep)


def post(a, h, hs, src, run_dir, info, cm, dt, wall, prep):
    """The result table, vessel_result.json and the PNGs of a finished run."""
    logf = os.path.join(run_dir, "log.tfsi")
    logtext = open(logf).read() if os.path.exists(logf) else ""
    summary = json.load(open(os.path.join(run_dir, "output", "vessel_summary.json")))
    outputs, anchors = read_outputs(os.path.join(run_dir, "output", "vessel.h5"))
    body = summary["exits"]["bodies"][0] if summary.get("exits") else {}
    dropped = re.search(r"(\d+) anchor site\(s\) hold particles", logtext)
    n_anchor = re.search(r"wall 'wall': (\d+) anchor particles", logtext)
    wallp = re.search(r"(\d+) wall particles", logtext)
    courant = [float(c) for c in re.findall(r"Courant Number mean: \S+ max: (\S+)", logtext)]
    t_det = summary["detach_time"]
    t_first = body.get("first_exit_time")
    t_left = body.get("left_at")
    res = dict(mesher=info["mesher"], mesh_kind=info["kind"], h_mm=h, surface_h_mm=hs, dp=a.dp, ka=a.ka, u=a.u,
               cells=cm["cells"], cell_types=cm["types"], max_non_orth=cm["max_non_orth"],
               max_skewness=cm["max_skewness"], max_aspect=cm["max_aspect"], checkmesh_ok=cm["ok"],
               mesh_volume_mm3=cm["volume"] * 1e9, particles=summary["particles"],
               anchors=int(n_anchor.group(1)) if n_anchor else len(anchors),
               anchor_sites_dropped=int(dropped.group(1)) if dropped else 0,
               wall_particles=int(wallp.group(1)) if wallp else -1, dt=dt, steps=summary["steps"],
               max_courant=max(courant) if courant else None, t_detach=t_det, t_first_exit=t_first, t_left=t_left, end_time=summary["end_time"],
               stopped_by=summary.get("stopped_by"), wall_s=wall, prepare_s=prep,
               cores=a.np_fluid + a.np_engine)
    # Exit progress from the outputs: when half and 90 % of the particles had left, how many had by the end.
    n0 = summary["particles"]
    gone = [(t, n0 - len(x)) for t, x, _ in outputs]
    res["t_half_left"] = next((t for t, k in gone if k >= 0.5 * n0), None)
    res["t_90_left"] = next((t for t, k in gone if k >= 0.9 * n0), None)
    res["left_by_end"] = body.get("left", 0)
    json.dump(res, open(os.path.join(a.out, "vessel_result.json"), "w"), indent=1)
    # PNGs: four instants (start, detachment, half-way to the outlet, half of the clot gone).
    instants = [0.0]
    labels = ["seated"]
    if t_det > 0:
        instants.append(t_det)
        labels.append("detached (d_G >= 0.9)")
    if t_first is not None:
        if t_det > 0:
            instants.append(0.5 * (t_det + t_first))
            labels.append("carried downstream")
        instants.append(res["t_half_left"] if res["t_half_left"] is not None else t_first)
        labels.append("leaving through the outlet")
    while len(instants) < 4:
        instants.append(outputs[-1][0])
        labels.append("last output")
    title = (f"clot in a curved artery with a 50 % stenosis, seen in the plane of curvature (z projected out)\n"
             f"{info['mesher']} mesh, {cm['cells']} cells; {summary['particles']} particles, d_p {a.dp * 1e3:g} mm; "
             f"k_a {a.ka / 1e3:g} kPa; mean inflow {a.u} m/s; grey: the clot centroid's path")
    pngs = [side_view(outputs, instants[:4], labels[:4], os.path.join(a.out, "vessel_side.png"), title),
            geometry_view(src, outputs, anchors, os.path.join(a.out, "vessel_geometry.png"),
                          dict(h=hs, dp=a.dp))]
    post = os.path.join(fc.REPO, "engine", "launcher", "tfsi_post.py")
    pp = subprocess.run(["/usr/bin/python3", post, run_dir, "--axial", "x", "--normal", "y"], capture_output=True,
                        text=True)
    if pp.returncode != 0:
        log(f"vessel: tfsi post failed ({pp.returncode}): {pp.stderr[-500:]}")
    if a.docs:
        dd = os.path.join(fc.REPO, "docs", "validation")
        suffix = "" if a.mesher == "gmsh" else "_snappy"
        for png in pngs if a.mesher == "gmsh" else pngs[:1]:
            base = os.path.basename(png).replace(".png", f"{suffix}.png")
            shutil.copy(png, os.path.join(dd, base))
    fmt = lambda v, f="{:.4f}": "-" if v is None or (isinstance(v, float) and v < 0) else f.format(v)  # noqa: E731
    log("\n| mesher | cells | max non-orth | max skew | particles | anchors (dropped) | wall particles | dt (s), max Co "
        "| steps | detached (s) | first exit (s) | 50 % / 90 % left (s) | all left (s) | left by the end | wall time (s) "
        "| cores |")
    log("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    log(f"| {info['mesher']} ({info['kind']}) | {cm['cells']} | {cm['max_non_orth']:.1f} | {cm['max_skewness']:.2f} | "
        f"{summary['particles']} | {res['anchors']} ({res['anchor_sites_dropped']}) | {res['wall_particles']} | "
        f"{dt:g}, {fmt(res['max_courant'], '{:.2f}')} | {summary['steps']} | {fmt(t_det)} | {fmt(t_first)} | "
        f"{fmt(res['t_half_left'])} / {fmt(res['t_90_left'])} | {fmt(t_left)} | {res['left_by_end']} of {n0} "
        f"(t = {summary['end_time']:.3g} s) | {wall:.0f} | {res['cores']} |")
    log(f"vessel: stopped by {summary.get('stopped_by')} at t = {summary['end_time']:.4g} s; PNGs: {', '.join(pngs)}; "
        f"tfsi post: {run_dir}/output/vessel_side.gif; result {a.out}/vessel_result.json")
    if a.expect:
        bad = []
        if a.expect == "left":
            if not t_det > 0:
                bad.append("the clot did not detach")
            if t_left is None:
                bad.append("the clot did not leave through the outlet")
        else:
            if summary.get("stopped_by") != "end_time":
                bad.append(f"stopped by {summary.get('stopped_by')}, not at the end time")
            if not res["anchors"] > 0:
                bad.append("no anchors from the wall patch")
            if res["anchor_sites_dropped"]:
                bad.append(f"{res['anchor_sites_dropped']} anchor sites held clot particles (the clot pierces the wall)")
            if len(outputs[-1][1]) != summary["particles"]:
                bad.append(f"{summary['particles'] - len(outputs[-1][1])} particles left the vessel")
            if not res["wall_particles"] > 0:
                bad.append("no clot particle is bonded to the wall")
            if t_det > 0:
                bad.append(f"the clot detached at {t_det:g} s")
        print("\n".join(bad) if bad else f"expected: {a.expect}")
        return 1 if bad else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
