# Benchmarks: opt-in executables, run with one command each (see docs/benchmarks.md).
add_subdirectory(geometry)
add_subdirectory(pd)
add_subdirectory(interp)
add_subdirectory(stability)
