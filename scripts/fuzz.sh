#!/usr/bin/env bash
# Builds the libFuzzer targets (preset `fuzz`: clang, ASan + UBSan) and runs each for a bounded
# time on a seed corpus made from ../shared/meshes plus small VTU, MEDIT, OBJ/OFF and binary
# VTK seeds converted from them with `hexshape convert`; experiments/*.json seed the spec parser. Prints executions and seconds per
# target. Usage: scripts/fuzz.sh [SECONDS per target, default 60] [TARGET...]
# Inputs that crash land in build-fuzz/fuzzing/findings/<target>/ (turn each into a regression
# test in tests/mesh/); the corpus grows in build-fuzz/fuzzing/corpus/<target>/ across runs.
# One target runs at a time, on one core. FUZZ_MAX_LEN (default 16384) bounds the input size.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-60}"
max_len="${FUZZ_MAX_LEN:-16384}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_vtk_legacy fuzz_vtu fuzz_medit fuzz_obj_off fuzz_msh_header fuzz_experiment_spec)
shared="${HEXSHAPE_SHARED_DIR:-$(pwd)/../shared}/meshes"
[ -d "$shared" ] || { echo "fuzz.sh: no shared meshes at $shared (set HEXSHAPE_SHARED_DIR)" >&2; exit 1; }

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j2 >/dev/null

work=build-fuzz/fuzzing
bin=build-fuzz/bin
# The instrumented CLI makes the seeds; leaks at exit are not what is being tested here.
export ASAN_OPTIONS="detect_leaks=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"

make_seeds() {
  local seeds="$work/seeds"
  rm -rf "$seeds"
  mkdir -p "$seeds"/{fuzz_vtk_legacy,fuzz_vtu,fuzz_medit,fuzz_obj_off,fuzz_msh_header,fuzz_experiment_spec}
  # The experiment files of the project are the spec parser's seeds.
  cp experiments/*.json "$seeds/fuzz_experiment_spec/"
  local i=0
  while IFS= read -r mesh; do
    i=$((i + 1))
    local name; name="$(basename "$mesh" .vtk)"
    cp "$mesh" "$seeds/fuzz_vtk_legacy/$name.vtk"
    # Converted seeds only from the small meshes: libFuzzer works best on small inputs.
    [ "$(stat -c %s "$mesh")" -le 16384 ] || continue
    "$bin/hexshape" convert "$mesh" "$seeds/fuzz_vtk_legacy/$name.bin.vtk" --quiet
    "$bin/hexshape" convert "$mesh" "$seeds/fuzz_vtu/$name.vtu" --quiet
    "$bin/hexshape" convert "$mesh" "$seeds/fuzz_vtu/$name.ascii.vtu" --ascii --quiet
    "$bin/hexshape" convert "$mesh" "$seeds/fuzz_medit/$name.mesh" --quiet
    if "$bin/hexshape" convert "$mesh" "$seeds/fuzz_obj_off/$name.obj" --kind quad --quiet 2>/dev/null; then
      "$bin/hexshape" convert "$mesh" "$seeds/fuzz_obj_off/$name.off" --kind quad --quiet
    fi
  done < <(find "$shared" -name '*.vtk' | sort)
  # A tiny box in every format, so that the smallest complete files are in every corpus.
  local box="$work/box.vtk"
  "$bin/hexshape" generate "$box" --cells 2 --perturb 0.3 --ascii --quiet
  "$bin/hexshape" convert "$box" "$seeds/fuzz_vtk_legacy/box.bin.vtk" --quiet
  cp "$box" "$seeds/fuzz_vtk_legacy/box.vtk"
  "$bin/hexshape" convert "$box" "$seeds/fuzz_vtu/box.vtu" --quiet
  "$bin/hexshape" convert "$box" "$seeds/fuzz_medit/box.mesh" --quiet
  "$bin/hexshape" convert "$box" "$seeds/fuzz_msh_header/box.msh" --ascii --quiet
  "$bin/hexshape" convert "$box" "$seeds/fuzz_msh_header/box.bin.msh" --quiet
  "$bin/hexshape" generate "$work/square.obj" --quad --cells 2 --quiet
  cp "$work/square.obj" "$seeds/fuzz_obj_off/square.obj"
  "$bin/hexshape" convert "$work/square.obj" "$seeds/fuzz_obj_off/square.off" --quiet
}
make_seeds

printf '%-18s %14s %10s %8s %s\n' target executions seconds exec/s result
status=0
for target in "${targets[@]}"; do
  corpus="$work/corpus/$target"
  findings="$work/findings/$target"
  log="$work/$target.log"
  mkdir -p "$corpus" "$findings"
  dict="fuzz/${target#fuzz_}.dict"
  start=$(date +%s)
  result=ok
  # -max_len keeps the inputs small (seeds longer than this are cut); -timeout flags a hang.
  if ! "$bin/$target" -max_total_time="$seconds" -max_len="$max_len" -timeout=10 -rss_limit_mb=2048 \
      -dict="$dict" -artifact_prefix="$findings/" -print_final_stats=1 \
      "$corpus" "$work/seeds/$target" >"$log" 2>&1; then
    result="FINDING (see $log and $findings/)"
    status=1
  fi
  elapsed=$(( $(date +%s) - start ))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  runs="${runs:-?}"
  rate=$([ "$runs" != "?" ] && [ "$elapsed" -gt 0 ] && echo $((runs / elapsed)) || echo "?")
  printf '%-18s %14s %10s %8s %s\n' "$target" "$runs" "$elapsed" "$rate" "$result"
done
exit $status
