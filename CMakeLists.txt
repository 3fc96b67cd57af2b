cmake_minimum_required(VERSION 3.20)
project(tfsi VERSION 0.1.0 LANGUAGES C CXX)

# ThrombusFSI: NOSB peridynamics + pMesh engine coupled to OpenFOAM (see docs/architecture.md).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(TFSI_BUILD_TESTS "Build the Catch2 test suite" ON)
option(TFSI_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(TFSI_BUILD_FOAM_ADAPTER "Build the OpenFOAM adapter (needs headers from setup.sh)" ON)
set(TFSI_OPENFOAM_SRC "" CACHE PATH "Unpacked OpenFOAM v1912 source tree (headers) made by setup.sh")

# Warnings for our own targets only (applied PRIVATE through this interface target).
add_library(tfsi_warnings INTERFACE)
target_compile_options(tfsi_warnings INTERFACE -Wall -Wextra -Wpedantic)

find_package(MPI REQUIRED COMPONENTS C)
# The C API only, everywhere (the C++ bindings are deprecated and need libmpi_cxx).
add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "HDF5 found at ${HDF5_INCLUDE_DIRS} is not parallel; install libhdf5-openmpi-dev")
endif()

add_subdirectory(geometry)
add_subdirectory(pd)
add_subdirectory(interp)
add_subdirectory(engine)
if(TFSI_BUILD_FOAM_ADAPTER)
  add_subdirectory(foam_adapter)
endif()
if(TFSI_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TFSI_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
