# tfsi_coupling: the fluid <-> engine wire protocol (plain MPI), linked by the engine and the OpenFOAM adapter.
add_library(tfsi_coupling STATIC src/protocol.cpp src/cell_fields.cpp src/fluid_endpoint.cpp)
target_include_directories(tfsi_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tfsi_coupling PUBLIC MPI::MPI_C PRIVATE tfsi_warnings)
target_compile_definitions(tfsi_coupling PUBLIC OMPI_SKIP_MPICXX=1)
