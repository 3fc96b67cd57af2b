# tests for interp: registered here (label interp).
add_subdirectory(support)

add_executable(test_interp_kernels test_interp_cartesian.cpp test_interp_particles.cpp)
target_link_libraries(test_interp_kernels PRIVATE tfsi_interp tfsi_catch_main tfsi_warnings)
add_test(NAME interp_kernels COMMAND test_interp_kernels)
set_tests_properties(interp_kernels PROPERTIES LABELS interp)

# Real OpenFOAM meshes of the unit cube, generated once into the build folder (a few seconds).
set(interp_mesh_dir ${CMAKE_CURRENT_BINARY_DIR}/meshes)
set(interp_meshes
  "hex\;hex\;10\;10\;10"
  "hexref\;hexref\;8"
  "tet\;tet\;0.1"
  "poly\;poly\;0.1"
  "halftorus\;halftorus\;16\;12\;150")
foreach(spec IN LISTS interp_meshes)
  list(GET spec 0 name)
  list(SUBLIST spec 1 -1 args)
  add_test(NAME interp_mesh_${name} COMMAND ${TFSI_INTERP_MAKE_MESH} ${interp_mesh_dir}/${name} ${args})
  set_tests_properties(interp_mesh_${name} PROPERTIES LABELS interp FIXTURES_SETUP interp_meshes)
endforeach()

add_executable(test_interp_foam test_interp_foam.cpp)
target_link_libraries(test_interp_foam PRIVATE tfsi_interp tfsi_polymesh_reader tfsi_catch_main tfsi_warnings)
target_compile_definitions(test_interp_foam PRIVATE TFSI_INTERP_MESH_DIR="${interp_mesh_dir}")
add_test(NAME interp_foam COMMAND test_interp_foam)
set_tests_properties(interp_foam PROPERTIES LABELS interp FIXTURES_REQUIRED interp_meshes)
