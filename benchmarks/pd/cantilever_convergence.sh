#!/usr/bin/env bash
# Bending convergence of the PD-only cantilever (docs/pd.md, 'Stabilisation and bending'; docs/validation.md):
# the Section 3.5 beam at 4, 8 and 16 particles across its 0.1 m thickness, for each stabilisation setting, against
# the 3-D continuum (benchmarks/pd/cantilever_fe.py, 27-node hexahedra + Richardson: 12.038 mm for the section
# mean at y = 0.15; --fe recomputes it, about 7 minutes) and Timoshenko beam theory (13.762 mm).
# Prints a Markdown table. One core per run; about 15 minutes in all on the shared 2-core machine.
# Usage: benchmarks/pd/cantilever_convergence.sh [BUILD_DIR] [--fe] [--n "4 8 16"] [--settings "constant:0.333 ..."]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../../build"
ref=12.038
ns="4 8 16"
settings="constant:0.333 constant:1 conical:1 gaussian:1"
while [ $# -gt 0 ]; do
  case "$1" in
    --fe) ref="$(/usr/bin/python3 "$here/cantilever_fe.py" | sed -n 's/^result section_mm=\([0-9.]*\).*/\1/p')"; shift ;;
    --n) ns="$2"; shift 2 ;;
    --settings) settings="$2"; shift 2 ;;
    *) build="$1"; shift ;;
  esac
done
bin="$build/benchmarks/pd/cantilever"
[ -x "$bin" ] || { echo "no $bin: build first (./setup.sh)" >&2; exit 2; }
timo=13.762
echo "| influence, stabilisation scale | particles across h | delta / h | particles | section mean u_x at y = 0.15 (mm) | error vs continuum $ref mm | error vs Timoshenko $timo mm | probe u_x (mm) | wall time (s) | cores |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for s in $settings; do
  w="${s%%:*}"; scale="${s##*:}"
  for n in $ns; do
    line="$("$bin" --n "$n" --influence "$w" --scale "$scale" --t-end 3 --stability 2 --damping 13 | grep '^result')"
    get() { echo "$line" | sed -n "s/.* $1=\([^ ]*\).*/\1/p"; }
    sec="$(get section_mm)"; probe="$(get probe_ux_mm)"; wall="$(get wall_s)"; parts="$(get particles)"
    /usr/bin/python3 -c "
sec, ref, timo = $sec, $ref, $timo
print(f'| $w, $scale | $n | {3 / $n:.3f} | $parts | {sec:.3f} | {100 * (sec / ref - 1):+.1f} % | {100 * (sec / timo - 1):+.1f} % | $probe | $wall | 1 |')"
  done
done
