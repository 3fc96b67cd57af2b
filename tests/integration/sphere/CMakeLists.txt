# Paper 3.4, sphere at coarse resolution (D/16, Re = 100, t = 20 D/U, 28k cells): mean drag from the forcing (43)
# within the issue's 5 % of the paper's 1.11 (Table 1). Measured: Cd 1.069 (-3.7 %; Schiller-Naumann 1.092).
set(py /usr/bin/python3)
add_test(NAME integration.sphere_drag.re100_coarse
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/sphere_drag/sphere_drag.py --re 100 --n 16
                 --out ${CMAKE_CURRENT_BINARY_DIR}/runs/sphere_drag --assert-cd 1.0545 1.1655)
set_tests_properties(integration.sphere_drag.re100_coarse PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                     ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
