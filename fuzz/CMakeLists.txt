# libFuzzer targets, one per reader: each feeds the input bytes to a parse_* function; an
# InputError is a correct rejection, anything else (a crash, a sanitizer report, a leak, a
# timeout, a mesh that breaks the readers' guarantees) is a finding. Built only with
# -DHEXSHAPE_FUZZ=ON, as the `fuzz` preset does: clang, with every object compiled with
# -fsanitize=fuzzer-no-link,address,undefined (CMAKE_CXX_FLAGS in the preset) and the targets
# linked with -fsanitize=fuzzer. scripts/fuzz.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HEXSHAPE_FUZZ needs clang's libFuzzer: configure with `cmake --preset fuzz`")
endif()

function(hexshape_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

# Mesh readers (mesh/).
hexshape_fuzzer(fuzz_vtk_legacy hexshape_mesh)
hexshape_fuzzer(fuzz_vtu hexshape_mesh)
hexshape_fuzzer(fuzz_medit hexshape_mesh)
hexshape_fuzzer(fuzz_obj_off hexshape_mesh)
# gmsh parses .msh files; hexshape reads only the header's version itself (Exodus: netCDF parses).
hexshape_fuzzer(fuzz_msh_header hexshape_mesh)

# Experiment specs (experiments/): parse_experiment on JSON inputs.
hexshape_fuzzer(fuzz_experiment_spec hexshape_experiments)
