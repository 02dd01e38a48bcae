# The paper's numbers, the known failures, each reproduction's experiments.json and report.md
# template, and the experiment files the reproductions run are compiled in (embedded_files.cpp is
# regenerated whenever one of them changes), so the binary runs from any folder.
set(reproduction_ids real-meshes section5 table3 table4)
set(embedded
  reproductions/paper/laplace.json
  reproductions/paper/peers.json
  reproductions/paper/section5.json
  reproductions/paper/table3.json
  reproductions/paper/table4.json
  reproductions/known_failures.json
  reproductions/report.md
  experiments/real-meshes.json
  experiments/section5-perturbed.json
  experiments/section5-uniform.json
  experiments/table3-converged.json
  experiments/table3-laplace.json
  experiments/table3-meshes.json
  experiments/table3-optimizers.json
  experiments/table3-readings.json
  experiments/table3-worst.json
  experiments/table4-amplitudes.json
  experiments/table4-fast.json
  experiments/table4-paper.json)
foreach(id ${reproduction_ids})
  list(APPEND embedded reproductions/${id}/experiments.json reproductions/${id}/report.md)
endforeach()
set(embedded_paths)
foreach(file ${embedded})
  list(APPEND embedded_paths "${PROJECT_SOURCE_DIR}/${file}")
endforeach()
string(REPLACE ";" "," embedded_arg "${embedded}")
set(generated "${CMAKE_CURRENT_BINARY_DIR}/embedded_files.cpp")
add_custom_command(OUTPUT "${generated}"
  COMMAND "${CMAKE_COMMAND}" "-DOUTPUT=${generated}" "-DROOT=${PROJECT_SOURCE_DIR}" "-DFILES=${embedded_arg}"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake"
  DEPENDS ${embedded_paths} "${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake"
  COMMENT "Embedding the reproduction data"
  VERBATIM)

add_library(hexshape_reproductions
  check.cpp
  embedded.cpp
  experiment_set.cpp
  real-meshes/real-meshes.cpp
  report.cpp
  reproduction.cpp
  shared_meshes.cpp
  template.cpp
  table4_fit.cpp
  section5/section5.cpp
  table3/checks.cpp
  table3/facts.cpp
  table3/findings.cpp
  table3/runs.cpp
  table3/table3.cpp
  table4/checks.cpp
  table4/past.cpp
  table4/table4.cpp
  "${generated}")
target_link_libraries(hexshape_reproductions PUBLIC hexshape_experiments)
