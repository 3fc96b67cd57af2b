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
add_test(NAME integration.skeleton.regroup_every_step
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/regroup run -n 2 -m 2 --regroup-every-step)
add_test(NAME integration.deformable.engine_count_independence
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/deformable deformable)
add_test(NAME integration.deformable.transport
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/transport transport)
add_test(NAME integration.skeleton.engine_count_independence
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/compare compare -n 2)
foreach(side engine fluid)
  add_test(NAME integration.failure.${side}_fatal
           COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/fail fail --side ${side})
  add_test(NAME integration.failure.${side}_killed
           COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/kill kill --side ${side})
endforeach()
add_test(NAME integration.launch.cluster_forms COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/cluster cluster)
add_test(NAME integration.forcing.sharpening
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/sharpening sharpening)
add_test(NAME integration.deformable.fluid_count_independence
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/fluid_ranks fluid_ranks)
add_test(NAME integration.restart.bitwise
         COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/restart restart --solid-force reaction)
add_test(NAME integration.failure.guards COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/guards guards)
add_test(NAME integration.failure.bad_config COMMAND ${py} ${script} --tfsi ${tfsi} --work ${work}/bad badconfig)
add_test(NAME integration.sweep.skeleton
         COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/sweep_skeleton.py ${tfsi} ${work}/sweep)
# Adaptive refinement that follows a prescribed body across a coarse mesh (refinement_test.py): about 10 s each.
foreach(scenario follow restart static check)
  add_test(NAME integration.refinement.${scenario}
           COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/refinement_test.py --tfsi ${tfsi} --work ${work}/refinement_${scenario}
                   ${scenario})
endforeach()
get_property(itests DIRECTORY PROPERTY TESTS)
set_tests_properties(${itests} PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Paper 3.2 at coarse resolution (N = 40 cells across, Re = 100): the immersed walls hold the flow and the
# centreline profiles follow Ghia et al. (measured: max |err| 0.042, leakage 4.7e-9 m^3/s).
add_test(NAME integration.cavity.re100_coarse
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/cavity/cavity.py --re 100 --n 40
                 --out ${work}/cavity --assert-max-err 0.06 --assert-leak 1e-7)
set_tests_properties(integration.cavity.re100_coarse PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                     ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")

# Paper 3.3 at coarse resolution: prescribed-motion cylinder in fluid at rest, uniform D/10 and D/10 with the band
# along the cylinder's path at D/20, against Dütsch et al. (median over the 16 profiles of RMS error / profile
# peak, measured 0.178 / 0.135) and against the body-fitted moving-mesh run nt 24 computed by the benchmark
# (measured 0.060 / 0.028; the bounds are per run). About 2 min.
add_test(NAME integration.oscillating_cylinder.coarse
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/oscillating_cylinder/oscillating_cylinder.py --n 10 10:20
                 --out ${work}/oscillating_cylinder --reference bodyfitted --bf-nt 24 --assert-rms 0.25
                 --assert-bf-rms 0.08 0.04)
set_tests_properties(integration.oscillating_cylinder.coarse PROPERTIES LABELS integration RUN_SERIAL TRUE
                     TIMEOUT 900 ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")

# Paper 3.4 at coarse resolution (D/10, Re = 100, t = 150 D/U): mean drag and shedding frequency from the
# forcing (43). Measured: Cd 1.301 (paper 1.39, literature 1.35-1.45), St 0.170 (0.164-0.17).
add_test(NAME integration.cylinder_drag.re100_coarse
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/cylinder_drag/cylinder_drag.py --re 100 --n 10
                 --out ${work}/cylinder_drag --assert-cd 1.25 1.45 --assert-st 0.155 0.185)
set_tests_properties(integration.cylinder_drag.re100_coarse PROPERTIES LABELS integration RUN_SERIAL TRUE
                     TIMEOUT 600 ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
# Paper 3.6 at coarse resolution (d_p = 0.8 mm, 5,760 cells, 5 L/min for 0.06 s): a weakly adhering clot
# (k_a = 1 kPa) detaches and is carried downstream inside the tube (collision with the wall anchors, 50);
# a strongly adhering one (k_a = 200 kPa) stays on the wall. Measured: k_a = 1 kPa detaches at t = 0.025 s.
foreach(case IN ITEMS "detached;1e3" "attached;200e3")
  list(GET case 0 expect)
  list(GET case 1 ka)
  add_test(NAME integration.tobin.coarse_${expect}
           COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/tobin/tobin.py --ka ${ka} --flow 5 --dp 0.8e-3 --n 8
                   --dx 1e-3 --courant 0.8 --t-end 0.06 --output-interval 0.02 --out ${work}/tobin_${expect}
                   --expect ${expect})
  set_tests_properties(integration.tobin.coarse_${expect} PROPERTIES LABELS integration RUN_SERIAL TRUE
                       TIMEOUT 300 ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
endforeach()
add_subdirectory(sphere)
add_subdirectory(beam)
# Paper 3.6, the main job's case: the embolized clot leaves through the outlet; exit 0, the exits recorded, the
# outputs before the exit unchanged (run.stop_when bodies_left against a run to the end time). About 1 min.
add_test(NAME integration.tobin.outflow
         COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/outflow_test.py --tfsi ${CMAKE_BINARY_DIR}/bin/tfsi
                 --work ${work}/outflow)
set_tests_properties(integration.tobin.outflow PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
# The same clot pushed through the upper wall (anchors on the lower half only): exit 7 naming the particle. 40 s.
add_test(NAME integration.tobin.through_wall
         COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/outflow_test.py --tfsi ${CMAKE_BINARY_DIR}/bin/tfsi
                 --work ${work}/through_wall --through-wall)
set_tests_properties(integration.tobin.through_wall PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Issue 18: the launcher as users and schedulers drive it (force safety, option errors, SIGINT / SIGTERM, restart,
# naming, the memory limit, cases that are not pimpleFoam cases), and the size estimate against the engine's counts.
foreach(scenario force arguments signals restart naming memory case wall_patches surface_paths)
  add_test(NAME integration.launcher.${scenario}
           COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.py --tfsi ${tfsi} --work ${work}/launcher ${scenario})
  set_tests_properties(integration.launcher.${scenario} PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)
endforeach()
add_test(NAME integration.estimate.counts
         COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/estimate_test.py --tfsi ${tfsi} --work ${work}/estimate)
set_tests_properties(integration.estimate.counts PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300)

# Issue 15, a vessel that no primitive describes (benchmarks/vessel): the curved, stenosed artery's surface written by
# the script, its gmsh tetrahedral mesh (checkMesh), the clot STL, the case and config (tfsi check), then a 10 ms
# coupled run: anchors from the mesh's wall patch, no anchor site on a clot particle, every particle in the vessel and
# the clot still attached (seated). And the snappyHexMesh variant of the same case up to tfsi check. About 1 min.
add_test(NAME integration.vessel.seated
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/vessel/vessel.py --out ${work}/vessel --t-end 0.01
                 --output-interval 0.005 --expect seated)
add_test(NAME integration.vessel.snappy_case
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/vessel/vessel.py --mesher snappy --out ${work}/vessel_snappy
                 --check-only)
set_tests_properties(integration.vessel.seated integration.vessel.snappy_case PROPERTIES LABELS integration
                     RUN_SERIAL TRUE TIMEOUT 300 ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
# Issue 20: Womersley flow (Wo 4) in a tube whose wall is a static particle cloud on a Cartesian mesh, N = 8 cells
# per radius, against the analytic solution, and the body-fitted O-grid at the same cell size. Measured: max
# velocity error 16.9 % of the peak (first order: the no-slip sits at the first solid cell centres, about 0.4 dx
# outside the cloud), flow-rate amplitude +14.9 %, phase lag +2.2 deg; body-fitted 0.69 %. About 15 s.
add_test(NAME integration.womersley.coarse
         COMMAND ${py} ${CMAKE_SOURCE_DIR}/benchmarks/womersley/womersley.py --wo 4 --n 8 --out ${work}/womersley
                 --assert-err 0.175 --assert-q 0.155 --assert-phase 2.5 --assert-bf-err 0.0075)
set_tests_properties(integration.womersley.coarse PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                     ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
# The demo clot under the pulsatile waveform (table-driven flowRateInletVelocity, 0.04 s) and in shear-thinning
# blood (BirdCarreau, with wallShearStress, 0.02 s): the coupling runs, the force diagnostics stay finite.
foreach(scenario pulsatile carreau)
  add_test(NAME integration.blood.${scenario}
           COMMAND ${py} ${CMAKE_CURRENT_SOURCE_DIR}/blood_flow_test.py --work ${work}/blood_${scenario} ${scenario})
  set_tests_properties(integration.blood.${scenario} PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 300
                       ENVIRONMENT "TFSI=${CMAKE_BINARY_DIR}/bin/tfsi")
endforeach()
