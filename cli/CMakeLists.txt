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

# The program is hexshape-core; `hexshape` is a launcher beside it that sets the startup
# environment (startup_environment.hpp) and runs it, so that the program's many shared libraries
# are loaded once, not twice (launcher.cpp).
add_executable(hexshape_core main.cpp)
set_target_properties(hexshape_core PROPERTIES OUTPUT_NAME hexshape-core)
target_link_libraries(hexshape_core PRIVATE hexshape_cli)
target_compile_definitions(hexshape_core PRIVATE HEXSHAPE_VERSION="${PROJECT_VERSION}")
add_executable(hexshape launcher.cpp)
target_include_directories(hexshape PRIVATE "${HEXSHAPE_ROOT_cli}")
add_dependencies(hexshape hexshape_core)
