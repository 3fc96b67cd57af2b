#!/bin/bash
# A real velocity field on the half torus (paper 3.1): laminar flow, nu = 0.01 m^2/s, 5 m/s into
# the inlet band 2.5 < distance from the torus axis < 3.5 (the paper's red section, Fig. 4(a)) and 0 on
# the rest of the inlet (blue), pressure 0 at the outlet.
#   halftorus_flow.sh MESH_CASE FLOW_CASE [ITERATIONS = 300] [SOLVER = simpleFoam | pimpleFoam]
# simpleFoam: steady SIMPLE, at most ITERATIONS iterations (stops early once converged).
# pimpleFoam (the paper's solver): transient PIMPLE from rest, Euler in time, dt = $PIMPLE_DT (default
#   0.025 s, Courant number 1.4 mean, 3.1 max), 2 outer and 2 pressure correctors, run to t = $PIMPLE_END
#   (default 10 s, 3.6 flow-through times of the 9.4 m centreline at the mean |u| of 3.4 m/s); U is also
#   written every 2 s (FLOW_CASE/<time>/U) to check that the flow has become steady (between t = 8 and
#   10 s U changes by at most 2.8e-4 of max |u|, 9.5e-5 in RMS).
# MESH_CASE is made by tests/interp/support/make_mesh.sh ... halftorus 16 12 150. The final U (ASCII)
# is copied to FLOW_CASE/U_final. Reuses an existing result.
set -euo pipefail
mesh=$1; flow=$2; iters=${3:-300}; solver=${4:-simpleFoam}
pdt=${PIMPLE_DT:-0.025}; pend=${PIMPLE_END:-10}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
if [[ -f "$flow/U_final" ]]; then exit 0; fi
rm -rf "$flow"; mkdir -p "$flow/constant" "$flow/system" "$flow/0"
cp -r "$mesh/constant/polyMesh" "$flow/constant/"
cd "$flow"
cat > constant/transportProperties <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object transportProperties; }
transportModel Newtonian; nu 0.01;
EOD
cat > constant/turbulenceProperties <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object turbulenceProperties; }
simulationType laminar;
EOD
if [[ $solver == pimpleFoam ]]; then
cat > system/controlDict <<EOD
FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime $pend; deltaT $pdt;
writeControl adjustableRunTime; writeInterval 2; writeFormat ascii; writePrecision 10; writeCompression off;
timeFormat general; timePrecision 6; runTimeModifiable false; adjustTimeStep no;
EOD
cat > system/fvSchemes <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }
ddtSchemes { default Euler; } gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linearUpwind grad(U); div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; } interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOD
cat > system/fvSolution <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }
solvers {
  p { solver GAMG; smoother GaussSeidel; tolerance 1e-6; relTol 0.05; }
  pFinal { $p; relTol 0; }
  U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-7; relTol 0.1; }
  UFinal { $U; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 2; nCorrectors 2; nNonOrthogonalCorrectors 0; }
EOD
else
cat > system/controlDict <<EOD
FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime $iters; deltaT 1;
writeControl timeStep; writeInterval $iters; writeFormat ascii; writePrecision 10; writeCompression off;
timeFormat general; timePrecision 6; runTimeModifiable false;
EOD
cat > system/fvSchemes <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }
ddtSchemes { default steadyState; } gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) bounded Gauss linearUpwind grad(U); div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; } interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOD
cat > system/fvSolution <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }
solvers {
  p { solver GAMG; smoother GaussSeidel; tolerance 1e-6; relTol 0.05; }
  U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-7; relTol 0.1; }
}
SIMPLE { nNonOrthogonalCorrectors 0; consistent yes; residualControl { p 1e-5; U 1e-6; } }
relaxationFactors { equations { U 0.9; ".*" 0.9; } }
EOD
fi
# Inlet ("back", x = 0, y < 0): face centres -> 5 m/s along +x where 2.5 < -y < 3.5.
/usr/bin/python3 - > 0/inletU <<'EOD'
import re
d = "constant/polyMesh/"
def body(f):
    t = open(d + f).read()
    return t[t.index("}", t.index("FoamFile")) + 1:]
b = body("boundary")
m = re.search(r"back\s*\{[^}]*nFaces\s+(\d+);\s*startFace\s+(\d+);", b)
n, start = int(m.group(1)), int(m.group(2))
pts = [tuple(map(float, p)) for p in re.findall(r"\(([-\d.eE+]+) ([-\d.eE+]+) ([-\d.eE+]+)\)", body("points"))]
faces = re.findall(r"\d+\(([\d ]+)\)", body("faces"))
print("nonuniform List<vector> %d (" % n)
for f in faces[start:start + n]:
    ids = [int(x) for x in f.split()]
    y = sum(pts[i][1] for i in ids) / len(ids)
    print("(5 0 0)" if 2.5 < -y < 3.5 else "(0 0 0)")
print(")")
EOD
cat > 0/U <<'EOD'
FoamFile { version 2.0; format ascii; class volVectorField; object U; }
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField {
  back { type fixedValue; value #include "inletU"; }
  front { type inletOutlet; inletValue uniform (0 0 0); value uniform (0 0 0); }
  walls { type noSlip; }
}
EOD
cat > 0/p <<'EOD'
FoamFile { version 2.0; format ascii; class volScalarField; object p; }
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { back { type zeroGradient; } front { type fixedValue; value uniform 0; } walls { type zeroGradient; } }
EOD
$solver > log.$solver 2>&1
last=$(ls -d [0-9]* | sort -n | tail -1)
cp "$last/U" U_final
grep -E "converged|^Time = " log.$solver | tail -1
