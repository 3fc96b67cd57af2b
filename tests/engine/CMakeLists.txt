# tests for engine: run config (tfsi_config) and particle output (tfsi_output). Label: engine.

# --- config -------------------------------------------------------------------------------------
add_executable(test_engine_config test_config.cpp)
target_link_libraries(test_engine_config PRIVATE tfsi_config yaml-cpp tfsi_catch_main tfsi_warnings)
target_compile_definitions(test_engine_config PRIVATE TFSI_ENGINE_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_test(NAME engine.config COMMAND test_engine_config)

# docs/config.md must equal the text generated from the schema.
add_test(NAME engine.config_doc COMMAND tfsi-config-doc --check ${CMAKE_SOURCE_DIR}/docs/config.md)

# --- output -------------------------------------------------------------------------------------
# Own main (MPI_Init/Finalize), so no tfsi_catch_main.
add_executable(test_engine_output test_output.cpp)
target_link_libraries(test_engine_output PRIVATE tfsi_output Catch2::Catch2 MPI::MPI_C tfsi_warnings)
add_test(NAME engine.output_np1 COMMAND ${TFSI_MPIEXEC} -np 1 $<TARGET_FILE:test_engine_output>)
add_test(NAME engine.output_np2 COMMAND ${TFSI_MPIEXEC} -np 2 $<TARGET_FILE:test_engine_output>)
add_test(NAME engine.output_np3 COMMAND ${TFSI_MPIEXEC} -np 3 $<TARGET_FILE:test_engine_output>)

# Durability: 3 outputs, then SIGKILL; the file and the XDMF sidecar must hold all 3 intact.
add_executable(engine_sigkill_writer sigkill_writer.cpp)
target_link_libraries(engine_sigkill_writer PRIVATE tfsi_output MPI::MPI_C tfsi_warnings)
foreach(np 1 2)
  add_test(NAME engine.output_sigkill_np${np}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_output.py
                   --h5 ${CMAKE_CURRENT_BINARY_DIR}/sigkill_np${np}/kill.h5 --ranks ${np} --outputs 3 --expect-killed
                   -- ${TFSI_MPIEXEC} -np ${np} $<TARGET_FILE:engine_sigkill_writer>
                      ${CMAKE_CURRENT_BINARY_DIR}/sigkill_np${np}/kill.h5)
endforeach()

set_tests_properties(engine.config engine.config_doc engine.output_np1 engine.output_np2 engine.output_np3
                     engine.output_sigkill_np1 engine.output_sigkill_np2
                     PROPERTIES LABELS engine)
# The multi-rank tests use both cores; do not run them alongside each other.
set_tests_properties(engine.output_np2 engine.output_np3 engine.output_sigkill_np2 PROPERTIES RESOURCE_LOCK engine_mpi PROCESSORS 2)
# A rank failing alone can leave the others waiting in a collective: fail fast instead of hanging.
set_tests_properties(engine.output_np1 engine.output_np2 engine.output_np3 engine.output_sigkill_np1
                     engine.output_sigkill_np2 PROPERTIES TIMEOUT 120)

# --- checkpoint files (serial) ---------------------------------------------------------------------
add_executable(test_engine_checkpoint test_checkpoint.cpp)
target_link_libraries(test_engine_checkpoint PRIVATE tfsi_output tfsi_catch_main tfsi_warnings)
add_test(NAME engine.checkpoint COMMAND test_engine_checkpoint)
set_tests_properties(engine.checkpoint PROPERTIES LABELS engine)

# --- rigid clouds and their transfer (engine core) ------------------------------------------------
add_executable(test_engine_rigid_cloud test_rigid_cloud.cpp)
target_link_libraries(test_engine_rigid_cloud PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.rigid_cloud COMMAND test_engine_rigid_cloud)
set_tests_properties(engine.rigid_cloud PROPERTIES LABELS engine)

# --- rigid part of a velocity-increment field (engine core: the reaction force's inner-fluid inertia) -------
add_executable(test_engine_rigid_projection test_rigid_projection.cpp)
target_link_libraries(test_engine_rigid_projection PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.rigid_projection COMMAND test_engine_rigid_projection)
set_tests_properties(engine.rigid_projection PROPERTIES LABELS engine)

# --- wall anchors (engine core) ----------------------------------------------------------------------
add_executable(test_engine_wall_anchors test_wall_anchors.cpp)
target_link_libraries(test_engine_wall_anchors PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.wall_anchors COMMAND test_engine_wall_anchors)
set_tests_properties(engine.wall_anchors PROPERTIES LABELS engine)

# --- the engine's stages as pure functions, and the fluid side's formulas --------------------------
add_executable(test_engine_fluid_force test_fluid_force.cpp)
target_link_libraries(test_engine_fluid_force PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.fluid_force COMMAND test_engine_fluid_force)
add_executable(test_coupling_cell_fields test_cell_fields.cpp)
target_link_libraries(test_coupling_cell_fields PRIVATE tfsi_coupling tfsi_catch_main tfsi_warnings)
add_test(NAME engine.cell_fields COMMAND test_coupling_cell_fields)
set_tests_properties(engine.fluid_force engine.cell_fields PROPERTIES LABELS engine)

# --- tfsi check's scene report (engine core) --------------------------------------------------------
add_executable(test_engine_scene_check test_scene_check.cpp)
target_link_libraries(test_engine_scene_check PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.scene_check COMMAND test_engine_scene_check)
set_tests_properties(engine.scene_check PROPERTIES LABELS engine)

# --- the Tobin clot twice: analytic intersection and gmsh's STL of it (benchmarks/tobin/clot_stl.py) -------
add_executable(tobin_stl_compare tobin_stl_compare.cpp)
target_link_libraries(tobin_stl_compare PRIVATE tfsi_engine_core tfsi_warnings)
add_test(NAME engine.tobin_stl COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/benchmarks/tobin/clot_stl.py
         --out ${CMAKE_CURRENT_BINARY_DIR}/tobin_stl --compare $<TARGET_FILE:tobin_stl_compare>)
set_tests_properties(engine.tobin_stl PROPERTIES LABELS engine TIMEOUT 300)

# --- size and memory estimate before anything is built (engine core) -------------------------------------
add_executable(test_engine_estimate test_estimate.cpp)
target_link_libraries(test_engine_estimate PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.estimate COMMAND test_engine_estimate)
set_tests_properties(engine.estimate PROPERTIES LABELS engine)

# --- interface strength and the virtual pull-off test (engine core) -------------------------------------
add_executable(test_engine_adhesion test_adhesion_calibration.cpp)
target_link_libraries(test_engine_adhesion PRIVATE tfsi_engine_core tfsi_catch_main tfsi_warnings)
add_test(NAME engine.adhesion_calibration COMMAND test_engine_adhesion)
set_tests_properties(engine.adhesion_calibration PROPERTIES LABELS engine)

# --- tfsi sweep on a fake runner (no coupled runs) ---------------------------------------------------------
add_test(NAME engine.sweep COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep/test_sweep.py
                                   ${CMAKE_BINARY_DIR}/bin/tfsi_sweep.py ${CMAKE_CURRENT_BINARY_DIR}/sweep_work)
set_tests_properties(engine.sweep PROPERTIES LABELS engine TIMEOUT 120)

# --- the step model behind `tfsi info --cores` (engine/launcher/tfsi_split.py) -----------------------------
add_test(NAME engine.split_model COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_split_model.py
         ${CMAKE_SOURCE_DIR}/engine/launcher)
set_tests_properties(engine.split_model PROPERTIES LABELS engine)
