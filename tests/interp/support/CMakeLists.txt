# ASCII OpenFOAM polyMesh reader for the interp tests and benchmarks (not part of the kernels).
add_library(tfsi_polymesh_reader STATIC polymesh_reader.cpp)
target_include_directories(tfsi_polymesh_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tfsi_polymesh_reader PUBLIC tfsi_interp PRIVATE tfsi_warnings)
set(TFSI_INTERP_MAKE_MESH ${CMAKE_CURRENT_SOURCE_DIR}/make_mesh.sh CACHE INTERNAL "interp mesh generator script")
