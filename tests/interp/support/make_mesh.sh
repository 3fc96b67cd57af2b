#!/bin/bash
# Generate an OpenFOAM polyMesh of the unit cube [-0.5, 0.5]^3 with Debian's OpenFOAM v1912 and gmsh.
#   make_mesh.sh CASE_DIR hex NX NY NZ      blockMesh
#   make_mesh.sh CASE_DIR tet CLMAX         gmsh -3 (OpenCASCADE box) + gmshToFoam
#   make_mesh.sh CASE_DIR poly CLMAX        the tet case above + polyDualMesh 70 -concaveMultiCells
#   make_mesh.sh CASE_DIR spheretet CLMAX   tets of the sphere of radius 0.5 at the origin (curved wall)
#   make_mesh.sh CASE_DIR spherepoly CLMAX  its polyhedral dual
#   make_mesh.sh CASE_DIR halftorus N M L   hexahedral half torus (paper 3.1): tube radius 1 about the
#                                            circle of radius 3 in z = 0, x >= 0; O-grid cross-section
#                                            (N x N centre block, 4 N x M outer blocks) extruded by
#                                            extrudeMesh (sector, 180 degrees, L layers); 16 12 150 gives
#                                            153,600 cells
#   make_mesh.sh CASE_DIR hexref NX         blockMesh NX^3, then the cells in x<0, y<0 refined once
#                                            (refineMesh: hanging faces)
# An existing CASE_DIR/constant/polyMesh/owner is reused (meshes are cached between runs).
set -euo pipefail
case_dir=$1; kind=$2; shift 2
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
if [[ -f "$case_dir/constant/polyMesh/owner" ]]; then exit 0; fi
mkdir -p "$case_dir/system"
cd "$case_dir"
cat > system/controlDict <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object controlDict; }
application none; startFrom startTime; startTime 0; stopAt endTime; endTime 1; deltaT 1;
writeControl timeStep; writeInterval 1; writeFormat ascii; writePrecision 17; writeCompression off;
timeFormat general; timePrecision 6; runTimeModifiable false;
EOD
cat > system/fvSchemes <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }
ddtSchemes { default Euler; } gradSchemes { default Gauss linear; } divSchemes { default none; }
laplacianSchemes { default Gauss linear corrected; } interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
EOD
cat > system/fvSolution <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }
solvers { }
EOD
block_mesh() {
  cat > system/blockMeshDict <<EOD
FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
convertToMeters 1;
vertices ( (-0.5 -0.5 -0.5) (0.5 -0.5 -0.5) (0.5 0.5 -0.5) (-0.5 0.5 -0.5)
           (-0.5 -0.5 0.5) (0.5 -0.5 0.5) (0.5 0.5 0.5) (-0.5 0.5 0.5) );
blocks ( hex (0 1 2 3 4 5 6 7) ($1 $2 $3) simpleGrading (1 1 1) );
edges ();
boundary ( walls { type wall; faces ( (0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5) ); } );
EOD
  blockMesh > log.blockMesh 2>&1
}
case "$kind" in
  hex) block_mesh "$1" "$2" "$3" ;;
  hexref)
    block_mesh "$1" "$1" "$1"
    cat > system/topoSetDict <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object topoSetDict; }
actions ( { name c0; type cellSet; action new; source boxToCell; box (-1 -1 -1) (0 0 1); } );
EOD
    cat > system/refineMeshDict <<'EOD'
FoamFile { version 2.0; format ascii; class dictionary; object refineMeshDict; }
set c0; coordinateSystem global; globalCoeffs { tan1 (1 0 0); tan2 (0 1 0); }
directions (tan1 tan2 normal); useHexTopology true; geometricCut false; writeMesh false;
EOD
    topoSet > log.topoSet 2>&1
    refineMesh -dict system/refineMeshDict -overwrite > log.refineMesh 2>&1 ;;
  tet|poly|spheretet|spherepoly)
    if [[ $kind == sphere* ]]; then shape='Sphere(1) = {0, 0, 0, 0.5};'; else shape='Box(1) = {-0.5, -0.5, -0.5, 1, 1, 1};'; fi
    printf 'SetFactory("OpenCASCADE");\n%s\n' "$shape" > box.geo
    gmsh -3 -clmax "$1" -format msh2 box.geo -o box.msh > log.gmsh 2>&1
    gmshToFoam box.msh > log.gmshToFoam 2>&1
    rm -f box.msh
    if [[ $kind == *poly ]]; then
      polyDualMesh 70 -overwrite -concaveMultiCells > log.polyDualMesh 2>&1
    fi ;;
  halftorus)
    /usr/bin/python3 - "$1" "$2" > system/blockMeshDict <<'EOD'
import sys
n, m = sys.argv[1], sys.argv[2]
s, c = 0.35, 0.70710678118654752
v = lambda u, y, w: "(%.17g %.17g %.17g)" % (3 + u, y, w)
pts = []
for y in (-0.1, 0.0):
    pts += [v(-s, y, -s), v(s, y, -s), v(s, y, s), v(-s, y, s), v(-c, y, -c), v(c, y, -c), v(c, y, c), v(-c, y, c)]
print("FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }")
print("convertToMeters 1;\nvertices (\n " + "\n ".join(pts) + "\n);")
print(f"""blocks (
 hex (3 2 1 0 11 10 9 8) ({n} {n} 1) simpleGrading (1 1 1)
 hex (0 1 5 4 8 9 13 12) ({n} {m} 1) simpleGrading (1 1 1)
 hex (1 2 6 5 9 10 14 13) ({n} {m} 1) simpleGrading (1 1 1)
 hex (2 3 7 6 10 11 15 14) ({n} {m} 1) simpleGrading (1 1 1)
 hex (3 0 4 7 11 8 12 15) ({n} {m} 1) simpleGrading (1 1 1)
);
edges (
 arc 4 5 (3 -0.1 -1) arc 5 6 (4 -0.1 0) arc 6 7 (3 -0.1 1) arc 7 4 (2 -0.1 0)
 arc 12 13 (3 0 -1) arc 13 14 (4 0 0) arc 14 15 (3 0 1) arc 15 12 (2 0 0)
);
boundary (
 back {{ type patch; faces ( (0 1 2 3) (0 1 5 4) (1 2 6 5) (2 3 7 6) (3 0 4 7) ); }}
 front {{ type patch; faces ( (8 9 10 11) (8 9 13 12) (9 10 14 13) (10 11 15 14) (11 8 12 15) ); }}
);
defaultPatch {{ name walls; type wall; }}""")
EOD
    cat > system/extrudeMeshDict <<EOD
FoamFile { version 2.0; format ascii; class dictionary; object extrudeMeshDict; }
constructFrom patch; sourceCase "."; sourcePatches (front); exposedPatchName back; flipNormals false;
extrudeModel sector; nLayers $3; expansionRatio 1;
sectorCoeffs { axisPt (0 0 0); axis (0 0 1); angle 180; }
mergeFaces false; mergeTol 0;
EOD
    blockMesh > log.blockMesh 2>&1
    extrudeMesh > log.extrudeMesh 2>&1
    transformPoints -rotate "((0 1 0) (1 0 0))" > log.transformPoints 2>&1 ;;
  *) echo "make_mesh.sh: unknown kind '$kind' (hex, hexref, tet, poly, spheretet, spherepoly, halftorus)" >&2; exit 2 ;;
esac
test -f constant/polyMesh/owner
