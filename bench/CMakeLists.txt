# Google Benchmark programs (built by default, never run by the tests). Run them with
#   build/bin/bench_objective --benchmark_format=json --benchmark_out=objective.json
foreach(name bench_metric_kernels bench_objective bench_whole_runs)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hexshape_optimizers benchmark::benchmark)
endforeach()
add_executable(bench_io bench_io.cpp)
target_link_libraries(bench_io PRIVATE hexshape_mesh benchmark::benchmark)

add_executable(bench_surface bench_surface.cpp)
target_link_libraries(bench_surface PRIVATE hexshape_boundary benchmark::benchmark)
target_compile_definitions(bench_surface PRIVATE HEXSHAPE_SHARED_DIR="${HEXSHAPE_SHARED_DIR}")

# The halo exchange and reductions under mpirun, each rank reading its own .pvtu piece (the
# weak-scaling study, bench/weak_scaling.py); only with MPI.
if(TARGET hexshape_mpi)
  add_executable(bench_halo_mpi bench_halo_mpi.cpp)
  target_link_libraries(bench_halo_mpi PRIVATE hexshape_mpi)
endif()
