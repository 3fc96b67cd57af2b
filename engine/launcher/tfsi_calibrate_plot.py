#!/usr/bin/python3
"""Force-displacement curves of `tfsi calibrate adhesion`: one PNG beside each adhesion_<material>.csv of DIR.

Usage: tfsi_calibrate_plot.py DIR
Each figure: traction / k_a against displacement / d_p, normal pull-off (left) and shear (right), the uniform
flat-wall law (a rigid half-space, the lattice sum) and the deformable patch of the configured material.
"""
import csv
import glob
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot(path):
    curves = {}
    title = ""
    with open(path) as f:
        first = f.readline()
        title = first.lstrip("# ").strip()
        for row in csv.DictReader(f):
            c = curves.setdefault(row["test"], ([], []))
            c[0].append(float(row["u_over_dp"]))
            c[1].append(float(row["stress_over_ka"]))
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, mode in zip(axes, ("normal", "shear")):
        for kind, style in (("lattice", "-"), ("patch", "--")):
            key = f"{kind}_{mode}"
            if key in curves:
                u, s = curves[key]
                label = "flat wall, uniform (lattice sum)" if kind == "lattice" else "deformable patch"
                ax.plot(u, s, style, label=f"{label}: peak {max(s):.4f} k_a")
        ax.set_xlabel("displacement / d_p")
        ax.set_ylabel("traction / k_a")
        ax.set_title('normal (pull-off)' if mode == 'normal' else 'shear (in the wall plane)')
        ax.set_xlim(left=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=8)
    fig.tight_layout()
    out = os.path.splitext(path)[0] + ".png"
    fig.savefig(out, dpi=120)
    plt.close(fig)
    print(f"plot: {out}")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    files = sorted(glob.glob(os.path.join(sys.argv[1], "adhesion_*.csv")))
    if not files:
        sys.exit(f"tfsi_calibrate_plot.py: no adhesion_*.csv in {sys.argv[1]}")
    for p in files:
        plot(p)


if __name__ == "__main__":
    main()
