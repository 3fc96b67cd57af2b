# tfsi_interp: pMesh and interpolation operators (no MPI, OpenFOAM or I/O inside).
add_library(tfsi_interp STATIC
  src/lattice.cpp
  src/pmesh.cpp
  src/weights.cpp
  src/gather_simd.cpp
  src/particles.cpp)
target_include_directories(tfsi_interp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_interp PRIVATE tfsi_warnings)
