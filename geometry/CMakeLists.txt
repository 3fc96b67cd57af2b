# tfsi_geometry: shapes, the particle lattice and closed surfaces (no MPI, YAML, HDF5 or OpenFOAM inside).
# Surfaces and nearest-point search use CGAL (libcgal-dev, header-only with GMP/MPFR), private to their sources.
find_package(CGAL REQUIRED)
add_library(tfsi_geometry STATIC
  src/shape.cpp
  src/lattice.cpp
  src/surface.cpp
  src/nearest.cpp
  src/wall_layer.cpp
)
add_library(tfsi::geometry ALIAS tfsi_geometry)
target_include_directories(tfsi_geometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_geometry PRIVATE CGAL::CGAL tfsi_warnings)
