# Coupled MPMD job tests: they launch pimpleFoam : tfsi-engine through build/bin/tfsi.
if(NOT TFSI_BUILD_FOAM_ADAPTER)
  return()
endif()
set(py /usr/bin/python3)
set(script ${CMAKE_CURRENT_SOURCE_DIR}/skeleton_test.py)
set(tfsi ${CMAKE_BINARY_DIR}/bin/tfsi)
set(work ${CMAKE_CURRENT_BINARY_DIR}/runs)
foreach(nm 1 2)
  add_test(NAME integration.skeleton.n2_m${nm}
           COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/n2_m${nm} run -n 2 -m ${nm})
endforeach()
add_test(NAME integration.skeleton.n1_m1 COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/n1_m1 run -n 1 -m 1)
add_test(NAME integration.skeleton.engine_count_independence
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/compare compare -n 2)
foreach(side engine fluid)
  add_test(NAME integration.failure.${side}_fatal
           COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/fail fail --side ${side})
  add_test(NAME integration.failure.${side}_killed
           COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/kill kill --side ${side})
endforeach()
add_test(NAME integration.failure.bad_config COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/bad badconfig)
get_property(itests DIRECTORY PROPERTY TESTS)
set_tests_properties(${itests} PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
