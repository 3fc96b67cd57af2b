# The OpenFOAM side: the adapter library (function object + fvOption) and the app-world libPstream.
# Both compile against the OpenFOAM v1912 headers unpacked by setup.sh, with Debian's build defines.
if(NOT TFSI_OPENFOAM_SRC OR NOT EXISTS "${TFSI_OPENFOAM_SRC}/src/OpenFOAM/lnInclude")
  message(FATAL_ERROR "TFSI_OPENFOAM_SRC='${TFSI_OPENFOAM_SRC}' holds no OpenFOAM headers: run ./setup.sh "
                      "(or configure with -DTFSI_BUILD_FOAM_ADAPTER=OFF)")
endif()
set(OF ${TFSI_OPENFOAM_SRC}/src)
find_library(OPENFOAM_LIB OpenFOAM PATHS /usr/lib NO_DEFAULT_PATH REQUIRED)
find_library(FINITEVOLUME_LIB finiteVolume PATHS /usr/lib NO_DEFAULT_PATH REQUIRED)
find_library(MESHTOOLS_LIB meshTools PATHS /usr/lib NO_DEFAULT_PATH REQUIRED)

# Debian's OpenFOAM build: double precision, 32-bit labels; -DNoRepository is mandatory.
add_library(tfsi_openfoam_flags INTERFACE)
target_compile_definitions(tfsi_openfoam_flags INTERFACE OPENFOAM=1912 WM_DP WM_LABEL_SIZE=32 NoRepository
                           OMPI_SKIP_MPICXX=1)
target_compile_options(tfsi_openfoam_flags INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-ftemplate-depth-100>)
target_include_directories(tfsi_openfoam_flags SYSTEM INTERFACE
  ${OF}/OpenFOAM/lnInclude ${OF}/OSspecific/POSIX/lnInclude ${OF}/finiteVolume/lnInclude
  ${OF}/meshTools/lnInclude)

set(TFSI_FOAM_LIBDIR ${CMAKE_BINARY_DIR}/lib)

add_library(tfsiFoamAdapter SHARED src/tfsiCoupling.C src/tfsiAdapter.C src/tfsiDirectForcing.C)
set_source_files_properties(src/tfsiCoupling.C src/tfsiAdapter.C src/tfsiDirectForcing.C PROPERTIES LANGUAGE CXX)
target_link_libraries(tfsiFoamAdapter PRIVATE tfsi_openfoam_flags tfsi_coupling tfsi_warnings
                      ${FINITEVOLUME_LIB} ${MESHTOOLS_LIB} ${OPENFOAM_LIB} MPI::MPI_C ${CMAKE_DL_LIBS})
set_target_properties(tfsiFoamAdapter PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TFSI_FOAM_LIBDIR})

# libPstream rebuilt from Debian's source with MPI_COMM_WORLD -> the MPMD app communicator
# (pstream_appworld/tfsi_app_world.h). It replaces /usr/lib/libPstream.so for the fluid program only, through
# LD_LIBRARY_PATH set by bin/tfsi.
set(PS ${TFSI_OPENFOAM_SRC}/src/Pstream/mpi)
set(pstream_sources ${PS}/UOPwrite.C ${PS}/UIPread.C ${PS}/UPstream.C ${PS}/PstreamGlobals.C)
set_source_files_properties(${pstream_sources} PROPERTIES LANGUAGE CXX)
add_library(tfsiPstream SHARED ${pstream_sources} pstream_appworld/tfsi_app_world.c)
target_include_directories(tfsiPstream PRIVATE ${PS} ${CMAKE_CURRENT_SOURCE_DIR}/pstream_appworld)
target_compile_options(tfsiPstream PRIVATE
  "$<$<COMPILE_LANGUAGE:CXX>:SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/pstream_appworld/tfsi_app_world.h>"
  $<$<COMPILE_LANGUAGE:CXX>:-w>)
target_link_libraries(tfsiPstream PRIVATE tfsi_openfoam_flags MPI::MPI_C)
set_target_properties(tfsiPstream PROPERTIES OUTPUT_NAME Pstream
                      LIBRARY_OUTPUT_DIRECTORY ${TFSI_FOAM_LIBDIR}/pstream-appworld)
