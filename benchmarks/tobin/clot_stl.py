#!/usr/bin/python3
"""The Tobin clot as a closed surface: the intersection of the two cylinders of tobin.py's make_config, written
as an STL (in mm) by gmsh's OpenCASCADE kernel, and, with --compare, the same scene described twice (the
analytic intersection, and the STL with scale 1e-3) with the particle sets of both compared by
tobin_stl_compare (build/tests/engine/tobin_stl_compare).

  benchmarks/tobin/clot_stl.py [--out DIR] [--size MM] [--compare EXE] [--dp MM ...]
"""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tobin  # noqa: E402


def write_stl(out_dir, size_mm):
    """clot.stl in out_dir; returns its path and the largest chordal error of its curved faces in m."""
    mm = 1e3
    a_base, a_len = -1.0e-3, tobin.L_CLOT + 2e-3
    b_base = (tobin.L_CLOT / 2, -tobin.R - 1e-3, -(tobin.R + tobin.R_CUT - tobin.H_CLOT))
    geo = os.path.join(out_dir, "clot.geo")
    with open(geo, "w") as f:
        f.write(f"""SetFactory("OpenCASCADE");
Cylinder(1) = {{{a_base * mm}, 0, 0, {a_len * mm}, 0, 0, {tobin.R * mm}}};
Cylinder(2) = {{{b_base[0] * mm}, {b_base[1] * mm}, {b_base[2] * mm}, 0, {(tobin.D + 2e-3) * mm}, 0, {tobin.R_CUT * mm}}};
BooleanIntersection(3) = {{ Volume{{1}}; Delete; }}{{ Volume{{2}}; Delete; }};
Mesh.MeshSizeMax = {size_mm};
Mesh.MeshSizeMin = {size_mm / 4};
""")
    stl = os.path.join(out_dir, "clot.stl")
    subprocess.run(["gmsh", geo, "-2", "-format", "stl", "-o", stl, "-v", "2"], check=True,
                   stdout=subprocess.DEVNULL)
    # A chord of length h on a circle of radius rho departs from it by at most h^2 / (8 rho); the tube's radius
    # R is the smaller of the two.
    return stl, (size_mm * 1e-3) ** 2 / (8 * tobin.R)


def write_configs(out_dir, dp):
    analytic = os.path.join(out_dir, f"analytic_{dp:g}.yaml")
    tobin.make_config(analytic, "analytic", dp, 1000, 0.01, 1.0)
    text = open(analytic).read()
    start, end = text.index("    shape:\n"), text.index("    material:")
    surface = os.path.join(out_dir, f"surface_{dp:g}.yaml")
    with open(surface, "w") as f:
        f.write(text[:start] + "    shape: {type: surface, file: clot.stl, scale: 1.0e-3}\n" + text[end:])
    return analytic, surface


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="tobin-stl")
    ap.add_argument("--size", type=float, default=0.25, help="largest triangle edge, mm")
    ap.add_argument("--compare", help="the tobin_stl_compare executable")
    ap.add_argument("--dp", type=float, nargs="*", default=[0.8, 0.5, 0.4], help="particle spacings, mm")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    stl, chord = write_stl(a.out, a.size)
    print(f"{stl}: the Tobin clot, triangles of at most {a.size} mm (chordal error <= {chord:.3g} m)")
    if not a.compare:
        return 0
    status = 0
    for dp in a.dp:
        analytic, surface = write_configs(a.out, dp * 1e-3)
        status |= subprocess.run([a.compare, analytic, surface, f"{chord:.6g}"]).returncode
    return status


if __name__ == "__main__":
    sys.exit(main())
