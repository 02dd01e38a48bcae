add_library(hexshape_metrics
  condition_number.cpp
  element_objective.cpp
  inverse_condition.cpp
  scaled_jacobian_metric.cpp
  mean_ratio.cpp
  modified_winslow.cpp
  quality.cpp
  registry.cpp)
target_link_libraries(hexshape_metrics PUBLIC hexshape_mesh nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# GCC 12 reports lanes of Eigen's AVX-512 sqrt/log/exp as used uninitialized once a kernel's mu3 is
# inlined into KernelMetric::hex_corners: a false positive (every lane is written; the tests check
# every value), silenced for the kernels that use those functions only.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(inverse_condition.cpp mean_ratio.cpp modified_winslow.cpp scaled_jacobian_metric.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-uninitialized)
endif()
