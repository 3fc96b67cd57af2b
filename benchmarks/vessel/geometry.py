"""The vessel of benchmarks/vessel: a curved artery with a 50 % stenosis, as a centreline, a radius along it and a
closed triangulated surface (inlet, outlet, wall), and the clot on its wall as a gmsh OpenCASCADE script.

Lengths in mm (the meshes are scaled to m after meshing, the clot STL by the config's `scale`).

Centreline in the plane z = 0 (the plane of curvature): a straight inlet along +x from the origin, a 90 degree bend
of radius RC about the axis through (L_IN, -RC) parallel to z (it turns the flow from +x to -y), a straight outlet
along -y. Arc length s from the inlet (0) to the outlet (S). The radius is R except over the stenosis, a cosine
narrowing centred on s = S_STEN over L_STEN that halves the diameter at its throat (50 % by diameter, 75 % by
area), inside the bend. The in-plane normal n = e_z x t points away from the bend's centre: +n is the outer wall.
"""
import math

import numpy as np

D = 6.0                     # vessel diameter
R = D / 2
L_IN, RC, L_OUT = 6.0, 15.0, 8.0
ARC = 0.5 * math.pi * RC
S = L_IN + ARC + L_OUT      # centreline length, 37.56 mm
S_STEN, L_STEN = 11.0, 8.0  # stenosis centre and length (s = 7 .. 15 mm, in the bend)
STENOSIS = 0.5              # diameter reduction at the throat
EZ = np.array([0.0, 0.0, 1.0])


def frame(s):
    """Centreline point p(s), unit tangent t(s) and in-plane normal n(s) = e_z x t (towards the outer wall)."""
    if s <= L_IN:
        p, t = np.array([s, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    elif s <= L_IN + ARC:
        f = (s - L_IN) / RC
        p = np.array([L_IN + RC * math.sin(f), -RC + RC * math.cos(f), 0.0])
        t = np.array([math.cos(f), -math.sin(f), 0.0])
    else:
        p, t = np.array([L_IN + RC, -RC - (s - L_IN - ARC), 0.0]), np.array([0.0, -1.0, 0.0])
    return p, t, np.cross(EZ, t)


def radius(s):
    u = (s - S_STEN) / L_STEN
    if abs(u) >= 0.5:
        return R
    return R * (1.0 - 0.5 * STENOSIS * (1.0 + math.cos(2.0 * math.pi * u)))


def _zipper(inner, outer):
    """Triangles between two closed rings of node ids (each evenly spaced in angle from angle 0, counter-clockwise
    about the axis), inner ring first; a ring of one node is the centre."""
    ni, no = len(inner), len(outer)
    tris, i, k = [], 0, 0
    ang_i = lambda j: 2.0 * math.pi * j / ni if ni > 1 else 0.0  # noqa: E731
    ang_o = lambda j: 2.0 * math.pi * j / no  # noqa: E731
    while k < no or (ni > 1 and i < ni):
        advance_outer = ni == 1 or i >= ni or (k < no and ang_o(k + 1) <= ang_i(i + 1))
        if advance_outer:
            tris.append((inner[i % ni], outer[k % no], outer[(k + 1) % no]))
            k += 1
        else:
            tris.append((inner[i % ni], outer[k % no], inner[(i + 1) % ni]))
            i += 1
    return tris


def surface(h):
    """The closed surface with edges of about h: rings of nt = round(2 pi R / h) nodes every ~h along s (the
    same nt through the stenosis), the flat caps as concentric rings. Returns (nodes [N, 3], {patch: triangles
    [M, 3] of 0-based node ids}, nt), triangles oriented outwards."""
    nt = max(12, int(round(2.0 * math.pi * R / h)))
    ns = max(8, int(round(S / h)))
    nodes, rings = [], []
    for i in range(ns + 1):
        s = S * i / ns
        p, t, n = frame(s)
        r = radius(s)
        ids = []
        for j in range(nt):
            th = 2.0 * math.pi * j / nt
            nodes.append(p + r * (math.cos(th) * n + math.sin(th) * EZ))
            ids.append(len(nodes) - 1)
        rings.append(ids)
    wall = []
    for a, b in zip(rings[:-1], rings[1:]):
        for j in range(nt):
            j1 = (j + 1) % nt
            wall += [(a[j], a[j1], b[j1]), (a[j], b[j1], b[j])]   # (n, e_z, t) right-handed: normal outwards

    def cap(s, ring, outward_is_t):
        p, t, n = frame(s)
        r = radius(s)
        k_max = max(1, int(round(r / h)))
        nodes.append(p.copy())
        prev, tris = [len(nodes) - 1], []
        for k in range(1, k_max + 1):
            if k == k_max:
                ids = ring
            else:
                m = max(6, int(round(nt * k / k_max)))
                ids = []
                for j in range(m):
                    th = 2.0 * math.pi * j / m
                    nodes.append(p + r * k / k_max * (math.cos(th) * n + math.sin(th) * EZ))
                    ids.append(len(nodes) - 1)
            tris += _zipper(prev, ids)
            prev = ids
        # a zipper triangle (centre side, outer k, outer k + 1) has its normal along +t
        return tris if outward_is_t else [(a, c, b) for a, b, c in tris]

    inlet = cap(0.0, rings[0], False)
    outlet = cap(S, rings[-1], True)
    x = np.array(nodes)
    return x, {"inlet": np.array(inlet), "outlet": np.array(outlet), "wall": np.array(wall)}, nt


def enclosed_volume(x, patches):
    v = 0.0
    for tri in patches.values():
        a, b, c = x[tri[:, 0]], x[tri[:, 1]], x[tri[:, 2]]
        v += np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return v


def write_msh(path, x, patches, tags):
    """Gmsh MSH 2.2 (ASCII) of the surface triangles, each patch its own elementary and physical tag."""
    with open(path, "w") as f:
        f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n%d\n" % len(x))
        for i, p in enumerate(x):
            f.write(f"{i + 1} {p[0]:.10g} {p[1]:.10g} {p[2]:.10g}\n")
        f.write("$EndNodes\n$Elements\n%d\n" % sum(len(t) for t in patches.values()))
        e = 0
        for name, tri in patches.items():
            tg = tags[name]
            for a, b, c in tri:
                e += 1
                f.write(f"{e} 2 2 {tg} {tg} {a + 1} {b + 1} {c + 1}\n")
        f.write("$EndElements\n")


def write_stl(path, x, patches, scale=1.0):
    """ASCII STL, one solid per patch (named after it)."""
    with open(path, "w") as f:
        for name, tri in patches.items():
            f.write(f"solid {name}\n")
            for a, b, c in tri:
                pa, pb, pc = x[a] * scale, x[b] * scale, x[c] * scale
                nrm = np.cross(pb - pa, pc - pa)
                nrm /= np.linalg.norm(nrm)
                f.write(f"  facet normal {nrm[0]:.6g} {nrm[1]:.6g} {nrm[2]:.6g}\n    outer loop\n")
                for p in (pa, pb, pc):
                    f.write(f"      vertex {p[0]:.10g} {p[1]:.10g} {p[2]:.10g}\n")
                f.write("    endloop\n  endfacet\n")
            f.write(f"endsolid {name}\n")


def clot_sphere(s_c, height, length, side=1.0):
    """The sphere whose intersection with the vessel is the clot: centred outside the wall on the in-plane normal
    at s_c (side +1: outer wall of the bend, -1: inner wall), reaching `height` into the lumen, with a footprint of
    about `length` (the chord of a flat wall). Returns (centre, radius)."""
    rho = (length ** 2 / 4.0 + height ** 2) / (2.0 * height)
    p, _, n = frame(s_c)
    return p + side * (R + rho - height) * n, rho


def clot_geo(s_c, height, length, side, r_wall, size):
    """gmsh .geo (OpenCASCADE) of the clot: the bend's torus (minor radius r_wall) intersected with the sphere of
    clot_sphere. The clot must lie in the bend, clear of the stenosis (checked by the caller)."""
    c, rho = clot_sphere(s_c, height, length, side)
    return f"""// The clot of benchmarks/vessel (mm): the vessel's bend (a torus of minor radius {r_wall:.6g}, the lumen
// inscribed in the faceted wall) intersected with a sphere of radius {rho:.6g} centred outside the wall.
SetFactory("OpenCASCADE");
Torus(1) = {{{L_IN}, {-RC}, 0, {RC}, {r_wall:.9g}}};
Sphere(2) = {{{c[0]:.9g}, {c[1]:.9g}, {c[2]:.9g}, {rho:.9g}}};
BooleanIntersection(3) = {{ Volume{{1}}; Delete; }}{{ Volume{{2}}; Delete; }};
Mesh.MeshSizeMax = {size};
Mesh.MeshSizeMin = {size / 4};
"""


def outline(n=400):
    """The vessel's outline in its plane of curvature (z = 0): the two walls (outer, inner) as [n, 2] arrays."""
    ss = np.linspace(0.0, S, n)
    outer, inner = [], []
    for s in ss:
        p, _, nn = frame(s)
        r = radius(s)
        outer.append((p + r * nn)[:2])
        inner.append((p - r * nn)[:2])
    return np.array(outer), np.array(inner)


def arc_length_of(points):
    """Centreline arc length s of the nearest centreline point for points [N, 3] (mm), by sampling."""
    ss = np.linspace(0.0, S, 2000)
    cl = np.array([frame(s)[0] for s in ss])
    d = ((points[:, None, :] - cl[None, :, :]) ** 2).sum(axis=2)
    return ss[np.argmin(d, axis=1)]
