# tests for pd: one executable per area, each registered with LABELS pd.
set(TFSI_PD_TESTS
  test_pd_patch
  test_pd_laws
  test_pd_uniaxial
  test_pd_dynamics
  test_pd_fracture
  test_pd_adhesion
  test_pd_heterogeneity
  test_pd_checkpoint
  test_pd_influence
  test_pd_pull_off
)
foreach(t ${TFSI_PD_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE tfsi_pd tfsi_catch_main tfsi_warnings)
  target_compile_definitions(${t} PRIVATE TFSI_REFERENCE_DIR="${TFSI_REFERENCE_DIR}")
  add_test(NAME ${t} COMMAND ${t})
  set_tests_properties(${t} PROPERTIES LABELS pd)
endforeach()

# Distributed model (engine/pd_mpi): M = 1, 2, 3 ranks against the serial Model. Own MPI main.
if(TARGET tfsi_pd_mpi)
  add_executable(test_pd_mpi test_pd_mpi.cpp)
  target_link_libraries(test_pd_mpi PRIVATE tfsi_pd_mpi Catch2::Catch2 MPI::MPI_C tfsi_warnings)
  foreach(np 1 2 3)
    add_test(NAME test_pd_mpi_np${np} COMMAND ${TFSI_MPIEXEC} -np ${np} $<TARGET_FILE:test_pd_mpi>)
    set_tests_properties(test_pd_mpi_np${np} PROPERTIES LABELS pd PROCESSORS ${np})
  endforeach()
endif()
