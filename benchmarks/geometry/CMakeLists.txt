# Geometry benchmarks (opt-in executables; timing never asserted).
#   bench_geometry_surface [n_triangles] [n_points]   the surface inside test against a brute-force peer
add_executable(bench_geometry_surface surface_bench.cpp)
target_link_libraries(bench_geometry_surface PRIVATE tfsi_geometry tfsi_warnings)
#   bench_geometry_wall [n_faces] [d_p]                wall anchors from wall faces against the analytic rule
add_executable(bench_geometry_wall wall_bench.cpp)
target_link_libraries(bench_geometry_wall PRIVATE tfsi_engine_core tfsi_warnings)
