add_library(hexshape_mesh
  atomic_file.cpp
  base64.cpp
  byte_reader.cpp
  element_geometry.cpp
  format_plugins.cpp
  generators.cpp
  gmsh_msh_header.cpp
  medit.cpp
  obj_off.cpp
  mesh_file.cpp
  openmesh_bridge.cpp
  pvtu.cpp
  topology.cpp
  vtk_legacy.cpp
  vtu.cpp)
target_link_libraries(hexshape_mesh PUBLIC Eigen3::Eigen OpenMeshCore OpenMP::OpenMP_CXX)
target_compile_definitions(hexshape_mesh PUBLIC _USE_MATH_DEFINES)

# Exodus II through Debian's libexodusii-dev (no CMake config or pkg-config file: the header and
# the C library, on netCDF) and gmsh through libgmsh-dev (gmsh.h and libgmsh.so).
find_path(EXODUS_INCLUDE_DIR exodusII.h REQUIRED)
find_library(EXODUS_LIBRARY NAMES exoIIv2c exodus REQUIRED)
find_library(NETCDF_LIBRARY NAMES netcdf REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
# Each is a plugin that hexshape_mesh loads when a file of its format is read or written
# (format_plugins.hpp): their ~130 shared libraries then cost nothing to a run that does not use them.
set(HEXSHAPE_PLUGIN_DIR ${CMAKE_BINARY_DIR}/lib)
set_target_properties(hexshape_mesh PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(hexshape_mesh PRIVATE HEXSHAPE_PLUGIN_DIR="${HEXSHAPE_PLUGIN_DIR}")
target_link_libraries(hexshape_mesh PUBLIC ${CMAKE_DL_LIBS})
add_library(hexshape_gmsh MODULE gmsh_msh.cpp)
target_include_directories(hexshape_gmsh SYSTEM PRIVATE ${GMSH_INCLUDE_DIR})
target_link_libraries(hexshape_gmsh PRIVATE hexshape_mesh ${GMSH_LIBRARY})
add_library(hexshape_exodus MODULE exodus.cpp)
target_include_directories(hexshape_exodus SYSTEM PRIVATE ${EXODUS_INCLUDE_DIR})
target_link_libraries(hexshape_exodus PRIVATE hexshape_mesh ${EXODUS_LIBRARY} ${NETCDF_LIBRARY})
set_target_properties(hexshape_gmsh hexshape_exodus PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HEXSHAPE_PLUGIN_DIR}
                      PREFIX "lib" CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Whatever reads or writes meshes needs the plugins built.
function(hexshape_needs_format_plugins target)
  add_dependencies(${target} hexshape_gmsh hexshape_exodus)
endfunction()
