# tfsi_interp: pMesh and interpolation operators (no MPI, OpenFOAM or I/O inside).
add_library(tfsi_interp INTERFACE)
