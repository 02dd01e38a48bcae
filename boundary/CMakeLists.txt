# The boundary surface a sliding boundary node moves on, and surface deviation. CGAL (header-only,
# Debian libcgal-dev) provides the AABB trees; it stays inside the .cpp files.
find_package(CGAL REQUIRED)
add_library(hexshape_boundary surface_model.cpp surface_deviation.cpp)
target_link_libraries(hexshape_boundary PUBLIC hexshape_mesh PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
