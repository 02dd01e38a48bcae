add_library(hexshape_mesh
  atomic_file.cpp
  base64.cpp
  byte_reader.cpp
  element_geometry.cpp
  generators.cpp
  medit.cpp
  obj_off.cpp
  mesh_file.cpp
  openmesh_bridge.cpp
  topology.cpp
  vtk_legacy.cpp
  vtu.cpp)
target_link_libraries(hexshape_mesh PUBLIC Eigen3::Eigen OpenMeshCore OpenMP::OpenMP_CXX)
target_compile_definitions(hexshape_mesh PUBLIC _USE_MATH_DEFINES)
