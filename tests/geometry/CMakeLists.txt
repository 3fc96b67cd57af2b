# tests for geometry: shapes, the lattice and closed surfaces (tfsi_geometry). Label: geometry.
foreach(t test_geometry_surface test_geometry_lattice test_geometry_wall_layer)
  string(REPLACE "test_geometry_" "test_" src ${t})
  add_executable(${t} ${src}.cpp)
  target_link_libraries(${t} PRIVATE tfsi_geometry tfsi_catch_main tfsi_warnings)
  string(REPLACE "test_geometry_" "geometry." name ${t})
  add_test(NAME ${name} COMMAND ${t})
  set_tests_properties(${name} PROPERTIES LABELS geometry)
endforeach()
