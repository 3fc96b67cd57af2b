# tfsi_output: parallel HDF5 (MPI-IO, collective) particle output + XDMF sidecar, and a serial reader
add_library(tfsi_output STATIC
  src/particle_writer.cpp
  src/reader.cpp
  src/checkpoint.cpp)
add_library(tfsi::output ALIAS tfsi_output)
target_include_directories(tfsi_output PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(tfsi_output SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(tfsi_output PRIVATE ${HDF5_C_DEFINITIONS})
target_link_libraries(tfsi_output PUBLIC MPI::MPI_C PRIVATE ${HDF5_C_LIBRARIES} tfsi_warnings)
