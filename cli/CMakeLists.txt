add_library(hexshape_cli STATIC
  arguments.cpp
  command_convert.cpp
  command_gallery.cpp
  command_generate.cpp
  command_optimize.cpp
  command_partition.cpp
  command_levelset.cpp
  command_quality.cpp
  command_reproduce.cpp
  command_run.cpp
  help_lists.cpp
  interrupt.cpp
  mesh_input.cpp)
target_link_libraries(hexshape_cli PUBLIC hexshape_parallel hexshape_reproductions hexshape_experiments hexshape_optimizers hexshape_metrics hexshape_mesh)

add_executable(hexshape main.cpp)
target_link_libraries(hexshape PRIVATE hexshape_cli)
target_compile_definitions(hexshape PRIVATE HEXSHAPE_VERSION="${PROJECT_VERSION}")
