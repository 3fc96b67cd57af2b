# One Catch2 main shared by all test executables.
add_library(tfsi_catch_main STATIC catch_main.cpp)
target_link_libraries(tfsi_catch_main PUBLIC Catch2::Catch2)

set(TFSI_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The project's shared/ folder (paper, reference data)")
set(TFSI_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root)

add_subdirectory(pd)
add_subdirectory(interp)
add_subdirectory(engine)
add_subdirectory(integration)
