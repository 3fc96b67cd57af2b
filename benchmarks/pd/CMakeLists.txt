# PD benchmarks (opt-in executables; timing never asserted). Run: bench_pd_step [n_side ...];
# mpiexec -np M bench_pd_mpi [n_side ...]
add_executable(bench_pd_step bench_pd_step.cpp)
target_link_libraries(bench_pd_step PRIVATE tfsi_pd tfsi_warnings)
if(TARGET tfsi_pd_mpi)
  add_executable(bench_pd_mpi bench_pd_mpi.cpp)
  target_link_libraries(bench_pd_mpi PRIVATE tfsi_pd_mpi MPI::MPI_C tfsi_warnings)
endif()
# How conservative the elastic sub-step limit is on a config's deformable body: substep_limit RUN.yaml [s ...]
add_executable(substep_limit substep_limit.cpp)
target_link_libraries(substep_limit PRIVATE tfsi_engine_core tfsi_warnings)
# Bending stiffness of the Section 3.5 beam without fluid: cantilever DP [consistent|printed|none] [scale] [F]
add_executable(cantilever cantilever.cpp)
target_link_libraries(cantilever PRIVATE tfsi_pd tfsi_warnings)
