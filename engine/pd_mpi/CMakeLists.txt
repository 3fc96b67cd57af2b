# tfsi_pd_mpi: distribution of PD particles over engine ranks (slabs + 2 delta ghosts). See docs/pd.md.
add_library(tfsi_pd_mpi STATIC src/distributed_model.cpp)
target_include_directories(tfsi_pd_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_pd_mpi PUBLIC tfsi_pd MPI::MPI_C PRIVATE tfsi_warnings)
