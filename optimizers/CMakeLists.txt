add_library(hexshape_optimizers
  feasible_line_search.cpp
  iteration_monitor.cpp
  lbfgs.cpp
  laplace.cpp
  nlopt_optimizer.cpp
  optimize.cpp
  optimizer.cpp
  paper_cg.cpp
  problem.cpp
  registry.cpp
  smart_laplace.cpp
  worst_cg.cpp)
target_link_libraries(hexshape_optimizers PUBLIC hexshape_metrics ${HEXSHAPE_NLOPT} OpenMP::OpenMP_CXX)
