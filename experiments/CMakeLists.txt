add_library(hexshape_experiments
  convexity.cpp
  hex_gallery.cpp
  level_sets.cpp
  node_patch.cpp
  spec_fields.cpp)
target_link_libraries(hexshape_experiments PUBLIC hexshape_metrics hexshape_mesh nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
