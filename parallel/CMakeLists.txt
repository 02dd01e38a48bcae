# Partitioning for distributed runs: METIS (Debian libmetis-dev, which ships no CMake config).
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
add_library(hexshape_parallel partition.cpp partitioned_io.cpp)
target_include_directories(hexshape_parallel PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(hexshape_parallel PUBLIC hexshape_mesh PRIVATE ${METIS_LIBRARY})

# The MPI transport (Debian libopenmpi-dev), built when MPI is found; its checks run under mpirun
# (ctest label mpi).
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(hexshape_mpi communicator.cpp)
  target_link_libraries(hexshape_mpi PUBLIC hexshape_parallel MPI::MPI_CXX)
endif()
