cmake_minimum_required(VERSION 3.25)
project(hexshape VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

set(HEXSHAPE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "The shared folder with the paper, the reproduction notes and the test meshes")
option(HEXSHAPE_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(HEXSHAPE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HEXSHAPE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HEXSHAPE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HEXSHAPE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(HEXSHAPE_NLOPT NLopt::nlopt_cxx)
else()
  set(HEXSHAPE_NLOPT NLopt::nlopt)
endif()
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_compile_options(-Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports uninitialized vector lanes inside Eigen's AVX-512 reductions (maxCoeff and
  # friends) that are never read: a known false positive that would otherwise bury real warnings.
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(HEXSHAPE_NATIVE)
  add_compile_options(-march=native)
endif()
if(HEXSHAPE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every module includes others as "mesh/...", "metrics/..." from the project root.
include_directories(${PROJECT_SOURCE_DIR})

# Each module sees only the modules before it: mesh <- metrics <- optimizers <- experiments <-
# reproductions. The CLI (cli/) sits on top of all of them.
add_subdirectory(mesh)
add_subdirectory(metrics)
add_subdirectory(optimizers)
add_subdirectory(experiments)
add_subdirectory(reproductions)
add_subdirectory(cli)

if(HEXSHAPE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HEXSHAPE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(HEXSHAPE_FUZZ)
  add_subdirectory(fuzz)
endif()
