# The numerical core of GSPH (kernel, MLS, Voronoi smoothing, materials):
# plain C++ with Eigen and voro++, no LAMMPS headers, so unit tests link it alone.
if(TARGET gsph_core)
  return()
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(VORO_INCLUDE_DIR voro++.hh PATH_SUFFIXES voro++ REQUIRED)
find_library(VORO_LIBRARY NAMES voro++ REQUIRED)
get_filename_component(GSPH_PKG_DIR ${CMAKE_CURRENT_LIST_DIR}/../src/USER-GSPH ABSOLUTE)
file(GLOB GSPH_CORE_SOURCES CONFIGURE_DEPENDS ${GSPH_PKG_DIR}/gsph_*.cpp)
add_library(gsph_core STATIC ${GSPH_CORE_SOURCES})
set_target_properties(gsph_core PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_STANDARD 17
                                           CXX_STANDARD_REQUIRED ON)
target_include_directories(gsph_core PUBLIC ${GSPH_PKG_DIR} ${VORO_INCLUDE_DIR})
target_link_libraries(gsph_core PUBLIC Eigen3::Eigen ${VORO_LIBRARY})
if(NOT CMAKE_BUILD_TYPE OR CMAKE_BUILD_TYPE MATCHES "Rel")
  target_compile_options(gsph_core PRIVATE -O3)
endif()
