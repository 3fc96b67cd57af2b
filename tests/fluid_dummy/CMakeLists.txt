# The fluid dummy (a stand-in for pimpleFoam speaking the protocol) and the engine tests that run on it: no
# OpenFOAM needed.
add_executable(tfsi-fluid-dummy fluid_dummy.cpp)
target_link_libraries(tfsi-fluid-dummy PRIVATE tfsi_coupling tfsi_warnings)
set_target_properties(tfsi-fluid-dummy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

foreach(scenario ranks reaction restart regroup guards faults outflow wall bodies interrupt patch_walls remesh)
  add_test(NAME engine_dummy.${scenario}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dummy_test.py --bin ${CMAKE_BINARY_DIR}/bin
                   --work ${CMAKE_CURRENT_BINARY_DIR}/runs/${scenario} ${scenario})
  set_tests_properties(engine_dummy.${scenario} PROPERTIES LABELS engine_dummy TIMEOUT 300 PROCESSORS 2)
endforeach()
