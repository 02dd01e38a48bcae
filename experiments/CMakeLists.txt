add_library(hexshape_experiments
  convexity.cpp
  experiment_file.cpp
  experiment_types.cpp
  file_name.cpp
  hex_gallery.cpp
  json_reader.cpp
  level_sets.cpp
  mesh_source.cpp
  mesh_study.cpp
  node_patch.cpp
  provenance.cpp
  runner.cpp
  spec.cpp
  spec_fields.cpp
  sweep.cpp)
target_link_libraries(hexshape_experiments PUBLIC hexshape_optimizers hexshape_metrics hexshape_mesh nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
target_compile_definitions(hexshape_experiments PRIVATE
  HEXSHAPE_VERSION="${PROJECT_VERSION}"
  HEXSHAPE_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
  HEXSHAPE_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  HEXSHAPE_DEFAULT_SHARED_DIR="${HEXSHAPE_SHARED_DIR}")
