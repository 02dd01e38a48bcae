add_library(hexshape_optimizers
  feasible_line_search.cpp
  iteration_monitor.cpp
  optimize.cpp
  optimizer.cpp
  paper_cg.cpp
  problem.cpp
  registry.cpp
  untangle.cpp
  untangle_knupp.cpp
  untangle_lbfgs.cpp
  untangle_optimizer.cpp
  untangle_problem.cpp
  untangle_regularized.cpp)
target_link_libraries(hexshape_optimizers PUBLIC hexshape_metrics ${HEXSHAPE_NLOPT} OpenMP::OpenMP_CXX)
