# Stability sweep (issue 8): the PD fracture driver; the sweep itself is benchmarks/stability/sweep.py.
add_executable(fracture_stability fracture_stability.cpp)
target_link_libraries(fracture_stability PRIVATE tfsi_pd tfsi_warnings)
