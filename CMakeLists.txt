# GSPH: Galerkin SPH for large-deformation solids, built into LAMMPS.
#
# Builds LAMMPS from an unmodified source tree (LAMMPS_SOURCE_DIR) with the out-of-tree package
# src/USER-GSPH compiled in, plus MACHDYN, SPH and EXTRA-DUMP for side-by-side comparisons.
cmake_minimum_required(VERSION 3.20)

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS source tree (the folder holding src/ and cmake/)")
if(NOT LAMMPS_SOURCE_DIR OR NOT EXISTS "${LAMMPS_SOURCE_DIR}/cmake/CMakeLists.txt")
  message(FATAL_ERROR "Set -D LAMMPS_SOURCE_DIR=<lammps tree> (tools/setup.sh fetches one); "
                      "'${LAMMPS_SOURCE_DIR}' has no cmake/CMakeLists.txt")
endif()
get_filename_component(LAMMPS_SOURCE_DIR ${LAMMPS_SOURCE_DIR} ABSOLUTE)

project(gsph LANGUAGES C CXX)

# defaults a user of this package wants; each can still be overridden with -D
set(BUILD_SHARED_LIBS ON CACHE BOOL "Build shared library")
set(BUILD_MPI ON CACHE BOOL "Build MPI version")
set(BUILD_OMP OFF CACHE BOOL "Build with OpenMP")
set(LAMMPS_EXCEPTIONS ON CACHE BOOL "")
set(PKG_MACHDYN ON CACHE BOOL "")
set(PKG_SPH ON CACHE BOOL "")
set(PKG_EXTRA-DUMP ON CACHE BOOL "")
set(PKG_PYTHON OFF CACHE BOOL "")
set(DOWNLOAD_EIGEN3 OFF CACHE BOOL "Use Debian's Eigen")
set(DOWNLOAD_POTENTIALS OFF CACHE BOOL "")
set(WITH_JPEG OFF CACHE BOOL "")
set(WITH_PNG OFF CACHE BOOL "")
set(WITH_FFMPEG OFF CACHE BOOL "")
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM} CACHE STRING "")
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM} CACHE STRING "")
endif()

set(GSPH_PKG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/USER-GSPH)
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/gsph_core.cmake)

# Register our styles before LAMMPS's CMake generates its style headers, so the headers are
# generated once and LAMMPS's tree stays untouched.
list(APPEND CMAKE_MODULE_PATH ${LAMMPS_SOURCE_DIR}/cmake/Modules)
include(StyleHeaderUtils)
RegisterStyles(${GSPH_PKG_DIR})
RegisterPackages(${GSPH_PKG_DIR})

add_subdirectory(${LAMMPS_SOURCE_DIR}/cmake ${CMAKE_BINARY_DIR}/lammps)

file(GLOB GSPH_STYLE_SOURCES CONFIGURE_DEPENDS ${GSPH_PKG_DIR}/atom_vec_*.cpp
     ${GSPH_PKG_DIR}/pair_*.cpp ${GSPH_PKG_DIR}/fix_*.cpp ${GSPH_PKG_DIR}/compute_*.cpp)
target_sources(lammps PRIVATE ${GSPH_STYLE_SOURCES})
# our sources build without warnings at -Wall -Wextra: keep it that way (LAMMPS's own flags
# are left as they are)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${GSPH_STYLE_SOURCES} PROPERTIES COMPILE_OPTIONS "-Wall;-Wextra")
endif()
target_include_directories(lammps PRIVATE ${GSPH_PKG_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lammps PRIVATE gsph_core)

# LAMMPS lists only its own packages in installed_packages: add ours to the generated header.
set(_pkgs_h ${CMAKE_BINARY_DIR}/lammps/styles/lmpinstalledpkgs.h)
if(EXISTS ${_pkgs_h})
  file(READ ${_pkgs_h} _pkgs)
  if(NOT _pkgs MATCHES "USER-GSPH")
    string(REPLACE "  NULL\n" "  \"USER-GSPH\",\n  NULL\n" _pkgs "${_pkgs}")
    file(WRITE ${_pkgs_h}.gsph "${_pkgs}")
    execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_pkgs_h}.gsph ${_pkgs_h})
  endif()
else()
  message(WARNING "lmpinstalledpkgs.h not found at ${_pkgs_h}: USER-GSPH will not be listed")
endif()

option(GSPH_ENABLE_TESTS "Build the C++ unit tests (GoogleTest from /usr/src/googletest)" ON)
if(GSPH_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests/unit)
endif()
