# tfsi_pd: the peridynamics library (no MPI, YAML, HDF5 or OpenFOAM inside). See docs/pd.md.
add_library(tfsi_pd STATIC
  src/model.cpp
  src/model_state.cpp
  src/nosb_kernels.cpp
  src/pull_off.cpp
)
target_include_directories(tfsi_pd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_pd PUBLIC tfsi_geometry PRIVATE tfsi_warnings)
