# The engine: config, output, coupling protocol and the executable that orchestrates pd/ and interp/.
add_subdirectory(coupling)
add_subdirectory(config)
add_subdirectory(output)
add_subdirectory(pd_mpi)

# The engine executable: orchestrates config, coupling, particles and output.
add_library(tfsi_engine_core STATIC
  src/rigid_cloud.cpp src/wall_anchors.cpp src/pmesh_transfer.cpp src/pd_material.cpp src/adhesion_calibration.cpp src/rigid_projection.cpp
  src/scene.cpp src/fluid_link.cpp src/fluid_force.cpp src/guards.cpp src/detachment.cpp src/particle_output.cpp
  src/engine_checkpoint.cpp src/run_log.cpp src/domain_exits.cpp src/scene_check.cpp src/estimate.cpp
  src/inspect.cpp src/interrupt.cpp src/coupled_run.cpp)
target_include_directories(tfsi_engine_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tfsi_engine_core PUBLIC tfsi_config tfsi_output tfsi_coupling tfsi_interp tfsi_pd tfsi_pd_mpi PRIVATE tfsi_warnings)

add_executable(tfsi-engine src/main.cpp)
target_compile_definitions(tfsi-engine PRIVATE TFSI_VERSION="${PROJECT_VERSION}")
target_link_libraries(tfsi-engine PRIVATE tfsi_engine_core tfsi_warnings)
set_target_properties(tfsi-engine PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The launcher, bin/tfsi (run, check, info, prepare, post), and its helpers: hides the MPMD launch details.
configure_file(launcher/tfsi.in ${CMAKE_BINARY_DIR}/bin/tfsi COPYONLY)
file(CHMOD ${CMAKE_BINARY_DIR}/bin/tfsi PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
foreach(helper tfsi_post.py tfsi_case.py tfsi_restart.py tfsi_calibrate_plot.py tfsi_sweep.py tfsi_split.py tfsi_refine.py)
  configure_file(launcher/${helper} ${CMAKE_BINARY_DIR}/bin/${helper} COPYONLY)
endforeach()
