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
  distributed.cpp
  distributed_surface.cpp
  help_lists.cpp
  interrupt.cpp
  mesh_input.cpp)
target_link_libraries(hexshape_cli PUBLIC hexshape_parallel hexshape_reproductions hexshape_experiments hexshape_optimizers hexshape_metrics hexshape_mesh)
# `mpirun -np N hexshape optimize` (distributed.hpp) when MPI was found; the same binary runs
# without mpirun as a single process.
if(TARGET hexshape_mpi)
  target_link_libraries(hexshape_cli PRIVATE hexshape_mpi)
  target_compile_definitions(hexshape_cli PRIVATE HEXSHAPE_WITH_MPI)
endif()

add_executable(hexshape main.cpp)
hexshape_needs_format_plugins(hexshape)
target_link_libraries(hexshape PRIVATE hexshape_cli)
target_compile_definitions(hexshape PRIVATE HEXSHAPE_VERSION="${PROJECT_VERSION}")
