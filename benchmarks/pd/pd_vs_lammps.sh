#!/usr/bin/env bash
# Side by side in one run: our full NOSB-PD step (bench_pd_step) and LAMMPS peri/lps (Debian's `lammps`)
# on the same simple cubic lattice, the same particle count and the same horizon (delta = 3 d_p, 92
# neighbours in the interior), one core each. Prints a table with the time per step, the bond updates per
# second and the ratio ours / LAMMPS.
#
# usage: benchmarks/pd/pd_vs_lammps.sh [BUILD_DIR] [n_side ...]     (default build, 27 58)
# Needs: apt-get install lammps (not part of setup.sh: only this benchmark uses it).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$repo/build}"; shift || true
sides=("$@"); [ ${#sides[@]} -gt 0 ] || sides=(27 58)
command -v lmp >/dev/null || { echo "pd_vs_lammps: needs LAMMPS (apt-get install lammps)" >&2; exit 2; }
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
printf '%10s %8s %14s %14s %14s %14s %8s\n' particles bonds/p ours_ms/step lammps_ms/step ours_upd/s lammps_upd/s ratio
for n in "${sides[@]}"; do
  ours="$("$build/benchmarks/pd/bench_pd_step" "$n" | awk 'NR==2 {print $4, $2}')"
  ours_ms="${ours% *}"; bonds="${ours#* }"
  steps=$(( n > 40 ? 20 : 100 ))
  cat > "$work/in.peri" <<LMP
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc 0.0002
region box block -0.5 $(( n - 1 )).5 -0.5 $(( n - 1 )).5 -0.5 $(( n - 1 )).5
create_box 1 box
create_atoms 1 box
set group all density 1000
set group all volume 8.0e-12
pair_style peri/lps
# bulk, shear, horizon (2.999 a: the 92 neighbours of our family |xi| < 3 d_p), s00, alpha
pair_coeff * * 1.0e4 1260.0 0.0005998 0.5 0.25
velocity all set 0.001 0 0
fix 1 all nve
neighbor 0.00001 bin
timestep 1.0e-6
thermo $steps
run 2
run $steps
LMP
  loop="$(cd "$work" && OMP_NUM_THREADS=1 lmp -in in.peri -log log.lmp -screen none >/dev/null 2>&1; \
          grep '^Loop time' log.lmp | tail -1)"
  [ -n "$loop" ] || { echo "pd_vs_lammps: LAMMPS failed:" >&2; tail -5 "$work/log.lmp" >&2; exit 1; }
  lmp_s="$(echo "$loop" | awk '{print $4}')"
  lmp_ms="$(awk -v s="$lmp_s" -v k="$steps" 'BEGIN {printf "%.3f", 1000 * s / k}')"
  np=$(( n * n * n ))
  awk -v np="$np" -v b="$bonds" -v o="$ours_ms" -v l="$lmp_ms" 'BEGIN {
    printf "%10d %8.1f %14.3f %14.3f %14.3e %14.3e %8.3f\n", np, b, o, l, np * b / (o / 1000), np * b / (l / 1000), o / l }'
done
echo "ours: full NOSB-PD step (shape tensor, F, Ogden stress, stabilisation, forces, damage check, Verlet);"
echo "LAMMPS: peri/lps (linear peridynamic solid), same lattice and neighbours; both one core, one thread."
