# One Catch2 main shared by all test executables.
add_library(tfsi_catch_main STATIC catch_main.cpp)
target_link_libraries(tfsi_catch_main PUBLIC Catch2::Catch2)

# Published reference data the tests compare with (benchmarks/reference/README.md: source and grade of each file).
set(TFSI_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/benchmarks/reference")
set(TFSI_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root)

add_subdirectory(geometry)
add_subdirectory(pd)
add_subdirectory(interp)
add_subdirectory(engine)
add_subdirectory(fluid_dummy)
add_subdirectory(integration)

# The repository is all a user gets: no file may refer to a path outside it (and the checker finds planted ones).
add_test(NAME repo.self_contained COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_self_contained.py
         --root ${CMAKE_SOURCE_DIR})
add_test(NAME repo.self_contained_checker COMMAND /usr/bin/python3
         ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_self_contained.py --self-test)
set_tests_properties(repo.self_contained repo.self_contained_checker PROPERTIES LABELS repo)
