include(GoogleTest)

if(NOT EXISTS "${HEXSHAPE_SHARED_DIR}/meshes")
  message(WARNING "HEXSHAPE_SHARED_DIR (${HEXSHAPE_SHARED_DIR}) has no meshes/ folder: tests that need the shared meshes will fail")
endif()

add_library(hexshape_test_support STATIC support/test_support.cpp)
target_link_libraries(hexshape_test_support PUBLIC GTest::gtest hexshape_mesh)
target_compile_definitions(hexshape_test_support PUBLIC
  HEXSHAPE_SHARED_DIR="${HEXSHAPE_SHARED_DIR}"
  HEXSHAPE_BINARY="$<TARGET_FILE:hexshape>"
  HEXSHAPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every tests/<folder>/test_*.cpp is one test program; each of its test cases is one ctest test
# carrying the folder's labels.
function(hexshape_tests folder labels)
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/test_*.cpp")
  foreach(source ${sources})
    get_filename_component(name "${source}" NAME_WE)
    set(target "${folder}_${name}")
    add_executable(${target} "${source}")
    target_link_libraries(${target} PRIVATE hexshape_test_support GTest::gtest_main ${ARGN})
    add_dependencies(${target} hexshape)
    # Labels are set after discovery (a list passed through gtest_discover_tests' PROPERTIES
    # loses its separators, so a second label would be read as a property name).
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_LIST ${target}_tests)
    set(label_file "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
    file(WRITE "${label_file}"
         "if(${target}_tests)\n  set_tests_properties(\${${target}_tests} PROPERTIES LABELS \"${labels}\")\nendif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${label_file}")
  endforeach()
endfunction()

hexshape_tests(mesh "unit" hexshape_mesh)
hexshape_tests(boundary "unit" hexshape_boundary)
hexshape_tests(parallel "unit" hexshape_parallel)
hexshape_tests(metrics "unit" hexshape_metrics)
hexshape_tests(optimizers "unit" hexshape_optimizers hexshape_parallel)
hexshape_tests(cli "unit;cli" hexshape_experiments)
# The startup environment is a header of the CLI (cli/startup_environment.hpp), tested on its own.
target_include_directories(cli_test_startup_environment PRIVATE "${HEXSHAPE_ROOT_cli}")
hexshape_tests(experiments "unit" hexshape_experiments)
hexshape_tests(reproductions "reproduction" hexshape_reproductions)

# The plot scripts (plots/*.py), each on a tiny synthetic input, with Debian's Python (the one the
# scripts run with): a PNG is written, and a missing input is one line. Skipped (exit 77) when that
# Python or its matplotlib is missing.
set(HEXSHAPE_PLOTS_PYTHON /usr/bin/python3)
foreach(plot table4 table3 histograms compare real_meshes figures_md)
  if(EXISTS "${HEXSHAPE_PLOTS_PYTHON}")
    add_test(NAME Plots.${plot}
             COMMAND "${HEXSHAPE_PLOTS_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/plots/test_plots.py"
                     "${PROJECT_SOURCE_DIR}/plots" ${plot})
  else()
    add_test(NAME Plots.${plot}
             COMMAND sh -c "echo 'SKIP: no ${HEXSHAPE_PLOTS_PYTHON} (apt-get install python3-matplotlib)'; exit 77")
  endif()
  set_tests_properties(Plots.${plot} PROPERTIES LABELS "unit;plots" SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# The Python module (python/) with Debian's Python, one ctest per test class of
# tests/python/test_hexshape.py, against the CLI; label `python`. Only when the module is built.
if(HEXSHAPE_PYTHON_MODULE)
  foreach(suite MeshArrays AgreesWithTheCli NumpyMetric Interrupt)
    add_test(NAME Python.${suite}
             COMMAND ${HEXSHAPE_PYTHON} -m unittest -v test_hexshape.${suite}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${suite} PROPERTIES LABELS "python" TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;HEXSHAPE_BINARY=$<TARGET_FILE:hexshape>;HEXSHAPE_SHARED_DIR=${HEXSHAPE_SHARED_DIR}")
  endforeach()
endif()

# Distributed checks under mpirun (label mpi), when MPI is found. Open MPI refuses root without
# --allow-run-as-root (CI runs as root); --oversubscribe lets np exceed the cores.
if(TARGET hexshape_mpi)
  add_executable(mpi_halo_check mpi/halo_check.cpp)
  target_link_libraries(mpi_halo_check PRIVATE hexshape_mpi)
  foreach(np 1 2 3 4)
    add_test(NAME Mpi.halo_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
                     $<TARGET_FILE:mpi_halo_check>)
    set_tests_properties(Mpi.halo_np${np} PROPERTIES LABELS "mpi" TIMEOUT 120 PROCESSORS ${np}
                         ENVIRONMENT "OMPI_MCA_btl_vader_single_copy_mechanism=none")
  endforeach()
  # `mpirun -np N hexshape optimize` against the single process (tests/mpi/distributed_optimize.py).
  set(distributed_check /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/mpi/distributed_optimize.py"
      "$<TARGET_FILE:hexshape>" "${MPIEXEC_EXECUTABLE}")
  # Mpi.<name>_np<N> for each N given: distributed_optimize.py's <check> under mpirun -np N.
  function(add_distributed_check name check)
    foreach(np ${ARGN})
      add_test(NAME Mpi.${name}_np${np} COMMAND ${distributed_check} ${check} ${np})
      set_tests_properties(Mpi.${name}_np${np} PROPERTIES LABELS "mpi" TIMEOUT 300 PROCESSORS ${np}
                           ENVIRONMENT "HEXSHAPE_SHARED_DIR=${HEXSHAPE_SHARED_DIR}")
    endforeach()
  endfunction()
  add_distributed_check(optimize_matches_single_process match 1 2 3 4)
  add_distributed_check(optimize_per_rank_pieces pieces 1 2 3)
  add_distributed_check(run_experiment run 2 3)
  add_distributed_check(run_experiment_slide run-slide 2 3)
  add_distributed_check(optimize_untangles untangle 1 2 3)
  add_distributed_check(optimize_slide_matches_single_process slide 1 2 3)
  # dragon_in (84 tangled hexes) untangled, optimized and polished with slide under np 2, against
  # the single process's run (the same file): ~20 s of CPU, 45–70 s wall on the loaded 2-core
  # machine (the single process's run included).
  add_test(NAME Mpi.optimize_slide_untangles_dragon_np2 COMMAND ${distributed_check} slide-untangle 2)
  set_tests_properties(Mpi.optimize_slide_untangles_dragon_np2 PROPERTIES LABELS "mpi" TIMEOUT 900 PROCESSORS 2
                       ENVIRONMENT "HEXSHAPE_SHARED_DIR=${HEXSHAPE_SHARED_DIR}")
  add_test(NAME Mpi.optimize_refuses_nlopt COMMAND ${distributed_check} nlopt)
  add_test(NAME Mpi.optimize_killed_rank_ends_cleanly COMMAND ${distributed_check} kill)
  set_tests_properties(Mpi.optimize_refuses_nlopt Mpi.optimize_killed_rank_ends_cleanly
                       PROPERTIES LABELS "mpi" TIMEOUT 120 PROCESSORS 2)
endif()

# hexshape's quality figures against an independent numpy implementation (scripts/), on every
# shared mesh and on an optimized one. Skipped (exit 77) without Debian's numpy and meshio.
add_test(NAME Independent.quality
         COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/independent/check_quality.py"
                 "$<TARGET_FILE:hexshape>" "${PROJECT_SOURCE_DIR}" "${HEXSHAPE_SHARED_DIR}")
set_tests_properties(Independent.quality PROPERTIES LABELS "unit;independent" SKIP_RETURN_CODE 77 TIMEOUT 300)

# The default optimize on a real polycube mesh (screw2, boundary fixed), judged independently:
# min SJ well above the input's and the peers', worst kappa/3 no higher (check_real_polish.py).
add_test(NAME Independent.real_polish
         COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/independent/check_real_polish.py"
                 "$<TARGET_FILE:hexshape>" "${PROJECT_SOURCE_DIR}" "${HEXSHAPE_SHARED_DIR}")
set_tests_properties(Independent.real_polish PROPERTIES LABELS "unit;independent" SKIP_RETURN_CODE 77 TIMEOUT 300)

# The boundary deviation (Hausdorff, mean) of `quality --reference` and of a slide run against an
# independent numpy computation that bounds every choice of quad diagonal (check_deviation.py).
add_test(NAME Independent.deviation
         COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/independent/check_deviation.py"
                 "$<TARGET_FILE:hexshape>" "${PROJECT_SOURCE_DIR}" "${HEXSHAPE_SHARED_DIR}")
set_tests_properties(Independent.deviation PROPERTIES LABELS "unit;independent" SKIP_RETURN_CODE 77 TIMEOUT 300)
