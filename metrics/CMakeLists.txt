add_library(hexshape_metrics
  condition_number.cpp
  element_objective.cpp
  inverse_condition.cpp
  mean_ratio.cpp
  modified_winslow.cpp
  quality.cpp
  registry.cpp)
target_link_libraries(hexshape_metrics PUBLIC hexshape_mesh nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
