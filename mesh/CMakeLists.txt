add_library(hexshape_mesh
  atomic_file.cpp
  base64.cpp
  byte_reader.cpp
  element_geometry.cpp
  exodus.cpp
  generators.cpp
  gmsh_msh.cpp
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
target_include_directories(hexshape_mesh SYSTEM PRIVATE ${EXODUS_INCLUDE_DIR} ${GMSH_INCLUDE_DIR})
target_link_libraries(hexshape_mesh PRIVATE ${EXODUS_LIBRARY} ${NETCDF_LIBRARY} ${GMSH_LIBRARY})
