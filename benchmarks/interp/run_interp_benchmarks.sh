#!/bin/bash
# Reproduce Table 2 of the paper (interpolation timings, one core) and the conservation study of
# Fig. 12 / Appendix A.1 on this machine, with Debian's OpenFOAM v1912 and gmsh.
#   benchmarks/interp/run_interp_benchmarks.sh [BUILD_DIR] [--mapfields] [--mapfields-only] [--flow]
# BUILD_DIR (default: build) must hold the built targets tfsi_interp_bench, tfsi_interp_ec_study and
# tfsi_interp_torus_study. Meshes (hex 50x50x49 blockMesh; tets gmsh -clmax 0.02; polyhedra =
# polyDualMesh of gmsh -clmax 0.025; the half torus; two spheres) are generated once under
# BUILD_DIR/benchmarks/interp/meshes (about a minute) and reused.
# Also: the half torus (paper 3.1) and sphere pMesh volumes (curved walls).
# --mapfields also times OpenFOAM's own mesh-to-mesh mapping from each mesh onto the 100^3 voxel mesh:
#   mapFields -mapMethod M for M in $MAPFIELDS_METHODS (default "mapNearest cellPointInterpolate") and
#   mapFieldsPar -mapMethod cellVolumeWeight (exact intersections), each stopped after
#   $MAPFIELDS_LIMIT seconds (default 300) and then reported as "did not finish".
# --mapfields-only: Table 2 and the OpenFOAM mappers only (no conservation study, no curved walls).
# --flow also solves the half-torus flow with pimpleFoam (the paper's solver; transient from rest to the
#   steady state at t = 10 s, about 6 minutes on one core) and transfers it; FLOW_SOLVER=simpleFoam uses
#   steady SIMPLE instead (about 3 minutes).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=build
mapfields=0
studies=1
flow=0
for arg in "$@"; do
  case "$arg" in
    --mapfields) mapfields=1 ;;
    --mapfields-only) mapfields=1; studies=0 ;;
    --flow) flow=1 ;;
    *) build=$arg ;;
  esac
done
build=$(cd "$build" && pwd)
bin=$build/benchmarks/interp
meshes=$bin/meshes
make_mesh=$here/../../tests/interp/support/make_mesh.sh
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}

echo "# generating meshes in $meshes (cached)"
"$make_mesh" "$meshes/hex" hex 50 50 49
"$make_mesh" "$meshes/tet" tet 0.02
"$make_mesh" "$meshes/poly" poly 0.025
"$make_mesh" "$meshes/halftorus" halftorus 16 12 150
"$make_mesh" "$meshes/spheretet" spheretet 0.05
"$make_mesh" "$meshes/spherepoly" spherepoly 0.05

echo "# Table 2: CFD mesh -> 1,000,000-voxel pMesh, one core (best of 15 for F and B, of 7 for the build)"
rows=()
for m in hex poly tet; do
  out=$("$bin/tfsi_interp_bench" "$meshes/$m" 1000000 15)
  echo "$out" | grep -v '^ROW'
  rows+=("$(echo "$out" | grep '^ROW')")
done

echo
echo "# Summary. Paper (Table 2, np = 1): t_w hex 2.070 s, poly 4.528 s, tet 26.969 s;"
echo "#   t_f 0.068 / 0.099 / 0.338 s; t_b 0.025 / 0.024 / 0.180 s. 'copy' = memcpy moving the same bytes."
echo "#   Times: best of the repeats of this thread's CPU time (the machine is shared; see interp_bench.cpp)."
echo "#   native = the mesh's own cell numbering; sorted = cells renumbered by spatial_order() beforehand."
echo "#   f/copy = apply_F as built (scalar form chosen automatically); gather / scatter = the scalar F forced"
echo "#   to the voxel-row gather or the cell-row slab scatter (native numbering)."
printf "%-5s %8s %8s %8s | %8s %8s %9s | %8s %6s %8s %6s | %6s %6s | %6s %6s\n" mesh N_CFD N_faces N_pMesh t_pmesh t_w paper/t_w \
  t_f f/copy t_b b/copy f/copy b/copy gather scatter
printf "%-5s %8s %8s %8s | %8s %8s %9s | %8s %6s %8s %6s | %6s %6s | %6s %6s\n" "" "" "" "" "(s)" "(s)" "" "(s)" native "(s)" native sorted sorted /copy /copy
for r in "${rows[@]}"; do
  echo "$r" | awk '{
    paper = ($2 == "hex") ? 2.070 : (($2 == "poly") ? 4.528 : 26.969);
    tw = $6 + $7;
    printf "%-5s %8d %8d %8d | %8.3f %8.3f %8.1fx | %8.4f %6.2f %8.4f %6.2f | %6.2f %6.2f | %6.2f %6.2f\n",
      $2, $3, $4, $5, $6, $7, paper / tw, $8, $8 / $9, $10, $10 / $11, $12 / $13, $14 / $15, $19 / $9, $20 / $9 }'
done
echo "# paper/t_w uses t_pmesh + t_w (voxelisation and weights together)."
echo
echo "# np = 2, emulated (each rank's half timed alone on one core; time = the slower rank), native numbering."
echo "# Paper (np = 4): t_w 0.854 / 1.053 / 6.033 s, t_f 0.027 / 0.026 / 0.099 s, t_b 0.012 / 0.008 / 0.05 s."
printf "%-5s %12s %10s %10s\n" mesh "t_pmesh+t_w" t_f t_b
for r in "${rows[@]}"; do
  echo "$r" | awk '{ printf "%-5s %12.3f %10.4f %10.4f\n", $2, $16, $17, $18 }'
done

if (( studies )); then
echo
echo "# Conservation study (53)-(54), local error (A6): E_c over pMesh spacings"
# (A6) per cell for docs/validation/interp_a6.png: dumps (about 36 MB per tet run) under $bin/a6, plotted
# into $bin/interp_a6.png by plot_a6.py, then removed.
mkdir -p "$bin/a6"
for m in tet poly; do
  "$bin/tfsi_interp_ec_study" "$meshes/$m" 16 11.3 8 5.66 4 2.83 2 1.41 1 0.71 0.5
  TFSI_INTERP_A6_DUMP="$bin/a6/${m}_bbox" "$bin/tfsi_interp_ec_study" "$meshes/$m" 8 4 2 1 0.5 | grep "A6 terms"
  TFSI_INTERP_WEIGHTS=volume_scaled TFSI_INTERP_A6_DUMP="$bin/a6/${m}_vs" "$bin/tfsi_interp_ec_study" "$meshes/$m" 16 8 4 2 1 0.5
done
/usr/bin/python3 "$here/plot_a6.py" "$bin/a6" "$bin/interp_a6.png" && echo "# wrote $bin/interp_a6.png"
rm -rf "$bin/a6"

echo
echo "# Curved walls: half torus of paper 3.1 (analytic velocity), and a sphere of radius 0.5"
"$bin/tfsi_interp_torus_study" "$meshes/halftorus" 0.032
for m in spheretet spherepoly; do
  for cov in fraction volume_matched any_overlap; do
    TFSI_INTERP_COVERAGE=$cov "$bin/tfsi_interp_ec_study" "$meshes/$m" 1 0.5 | grep -vE "^# (fitted|coverage)"
  done
done
fi

if (( flow )); then
  echo
  solver=${FLOW_SOLVER:-pimpleFoam}
  echo "# Half torus with a $solver velocity field (halftorus_flow.sh)"
  "$here/halftorus_flow.sh" "$meshes/halftorus" "$meshes/halftorus_flow_$solver" 300 "$solver" > /dev/null
  "$bin/tfsi_interp_torus_study" "$meshes/halftorus" 0.032 "$meshes/halftorus_flow_$solver/U_final" | grep -E "velocity|line"
fi

if (( mapfields )); then
  limit=${MAPFIELDS_LIMIT:-300}
  methods=${MAPFIELDS_METHODS:-mapNearest cellPointInterpolate}
  echo
  echo "# OpenFOAM's mapping of a scalar (internal field; patches not mapped) from each mesh onto the 100^3 voxel"
  echo "# mesh: the whole run (reading both meshes, building the mapping, mapping, writing), wall time and"
  echo "# CPU time (user + sys), limit $limit s wall each; the ratio is CPU time against our"
  echo "# voxelisation + weights (t_pmesh + t_w of Table 2 above, CPU time)."
  target=$meshes/voxels100
  "$make_mesh" "$target" hex 100 100 100
  declare -A tw_ours
  for r in "${rows[@]}"; do tw_ours[$(echo "$r" | awk '{print $2}')]=$(echo "$r" | awk '{print $6 + $7}'); done
  run_mapper() {  # tool method mesh -> prints one line
    local tool=$1 method=$2 m=$3 src=$meshes/$3 log start end rc
    log=$target/log.$tool.$method.$m
    start=$(date +%s.%N)
    set +e
    # CPU time (user + sys) of the mapper from bash's `time` (mapFields prints no ExecutionTime).
    cpu=$( { TIMEFORMAT='%U %S'; time (cd "$target" && timeout "$limit" "$tool" "$src" -sourceTime 0 \
                 -mapMethod "$method" > "$log" 2>&1); } 2>&1 | awk '{ print $1 + $2 }')
    rc=$(grep -q '^End' "$log" && echo 0 || echo 1)
    set -e
    end=$(date +%s.%N)
    if (( rc != 0 )) && awk -v a="$start" -v b="$end" -v l="$limit" 'BEGIN { exit !(b - a >= l - 1) }'; then rc=124; fi
    if (( rc == 124 )); then
      printf "%-13s %-21s %-5s did not finish in %d s (stopped)\n" "$tool" "$method" "$m" "$limit"
    elif (( rc != 0 )); then
      printf "%-13s %-21s %-5s failed (rc %d), see %s\n" "$tool" "$method" "$m" "$rc" "$log"
    else
      awk -v t="$tool" -v me="$method" -v m="$m" -v a="$start" -v b="$end" -v c="$cpu" -v ours="${tw_ours[$m]}" \
        'BEGIN { printf "%-13s %-21s %-5s %8.2f s wall, %8.2f s CPU = %5.0fx our t_pmesh + t_w (%.3f s CPU)\n", t, me, m, b - a, c, c / ours, ours }'
    fi
  }
  for m in hex poly tet; do
    src=$meshes/$m
    mkdir -p "$src/0" "$target/0"
    cat > "$src/0/T" <<'EOD'
FoamFile { version 2.0; format ascii; class volScalarField; object T; }
dimensions [0 0 0 1 0 0 0]; internalField uniform 1;
boundaryField { ".*" { type zeroGradient; } }
EOD
    cp "$src/0/T" "$target/0/T"
    cp "$here/mapFieldsDict" "$target/system/mapFieldsDict"
    for method in $methods; do run_mapper mapFields "$method" "$m"; done
    run_mapper mapFieldsPar cellVolumeWeight "$m"
  done
fi
