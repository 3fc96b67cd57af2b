#!/usr/bin/python3
"""Error against wall time from a table of docs/validation.md, as a log-log PNG.

The table is the record (every row says how it was run); this redraws its plot from it, so the committed
PNG always matches the committed numbers.

usage: table_plot.py --section "Drag of a static cylinder" --group "^(Re \\d+)" --label "(D/\\d+)"
                     --error "rel. error" --time "wall time (s)" --out docs/validation/cylinder_drag_error_time.png
"""
import argparse
import os
import re
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def read_table(md, section):
    """Header and rows of the first table after the heading that contains `section`."""
    lines = open(md).read().splitlines()
    start = next((i for i, l in enumerate(lines) if l.startswith("#") and section in l), None)
    if start is None:
        sys.exit(f"table_plot: no heading containing '{section}' in {md}")
    rows, header = [], None
    for l in lines[start + 1:]:
        if l.startswith("#"):
            break
        if not l.startswith("|"):
            if header:
                break
            continue
        cells = [c.strip() for c in l.strip().strip("|").split("|")]
        if header is None:
            header = cells
        elif not set(l) <= set("|-: "):
            rows.append(dict(zip(header, cells)))
    if not header:
        sys.exit(f"table_plot: no table under '{section}' in {md}")
    return header, rows


def number(text):
    m = re.search(r"[-+]?\d[\d,]*\.?\d*(?:e[-+]?\d+)?", text.replace("−", "-"))
    return float(m.group(0).replace(",", "")) if m else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--md", default=os.path.join(REPO, "docs", "validation.md"))
    ap.add_argument("--section", required=True, help="text of the heading above the table")
    ap.add_argument("--case", default="case", help="column naming the case")
    ap.add_argument("--group", default="^(.*)$", help="regex on the case column: group 1 names the curve")
    ap.add_argument("--label", default="", help="regex on the case column: group 1 labels the point")
    ap.add_argument("--error", required=True, help="column of the relative error (per cent)")
    ap.add_argument("--time", required=True, help="column of the wall time (s)")
    ap.add_argument("--target", type=float, default=None, help="target error in per cent (dashed line)")
    ap.add_argument("--title", default="")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    header, rows = read_table(a.md, a.section)
    for col in (a.case, a.error, a.time):
        if col not in header:
            sys.exit(f"table_plot: no column '{col}' in the table under '{a.section}' (columns: {header})")
    curves = {}
    for r in rows:
        g = re.search(a.group, r[a.case])
        if not g:
            continue
        lab = re.search(a.label, r[a.case]) if a.label else None
        curves.setdefault(g.group(1), []).append(
            (number(r[a.time]), abs(number(r[a.error])), lab.group(1) if lab else ""))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for k, (name, pts) in enumerate(curves.items()):
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{k}", label=name)
        for t, e, lab in pts:
            ax.annotate(lab, (t, e), textcoords="offset points", xytext=(3, 3), fontsize=6)
    if a.target:
        ax.axhline(a.target, color="k", ls="--", lw=0.8, label=f"{a.target:g} % target")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(f"{a.time}")
    ax.set_ylabel(f"|{a.error}| (%)")
    ax.set_title(a.title or f"{a.section} (docs/validation.md table)", fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(f"plot: {a.out} ({sum(len(p) for p in curves.values())} rows)")


if __name__ == "__main__":
    main()
