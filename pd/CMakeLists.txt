# tfsi_pd: the peridynamics library (no MPI, YAML, HDF5 or OpenFOAM inside).
add_library(tfsi_pd INTERFACE)
