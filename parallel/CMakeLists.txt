# Partitioning for distributed runs: METIS (Debian libmetis-dev, which ships no CMake config).
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
add_library(hexshape_parallel partition.cpp)
target_include_directories(hexshape_parallel PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(hexshape_parallel PUBLIC hexshape_mesh PRIVATE ${METIS_LIBRARY})
