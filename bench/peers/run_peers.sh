#!/usr/bin/env bash
# Builds the peer smoothers from source trees the user provides and runs them beside hexshape on
# the same meshes, judging every result with `hexshape quality --json` (worst corner kappa/3,
# min scaled Jacobian, tangled hexes). Nothing is downloaded: SOURCES must hold
#   SOURCES/mesquite       a checkout of https://github.com/trilinos/mesquite
#   SOURCES/hexsmoothing   a checkout of https://github.com/fprotais/hexsmoothing
# (either may be missing: that peer is skipped). Needs a release build of hexshape (build/bin).
#   bench/peers/run_peers.sh SOURCES [OUT]     (OUT defaults to results/peers)
# Environment: PEER_MESHES (files; default the shared real, Mesquite and gmsh hex meshes),
# PEER_GRIDS (benchmark grid sizes, default "40 60"), PEER_TIME_LIMIT (seconds per run, default
# 300), PEER_THREADS (default 2), PEER_METHODS (default "hexshape hexshape-converged hexsmoothing
# mesquite-laplace mesquite-shape mesquite-condition-cg").
# Writes OUT/peers.csv: mesh,hexes,method,status,wall_s,peak_mb,worst_kappa,min_sj,tangled.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
[[ $# -ge 1 ]] || { sed -n '2,16p' "$0"; exit 2; }
sources="$(cd "$1" && pwd)"
out="$(mkdir -p "${2:-$root/results/peers}" && cd "${2:-$root/results/peers}" && pwd)"
hexshape="$root/build/bin/hexshape"
[[ -x "$hexshape" ]] || { echo "run_peers.sh: no $hexshape (build hexshape first)" >&2; exit 1; }
shared="$root/../shared/meshes"
threads="${PEER_THREADS:-2}"
limit="${PEER_TIME_LIMIT:-300}"
# hexshape stops itself a little before the hard limit, so that it still writes its best mesh.
own_limit=$(( limit > 20 ? limit - 10 : limit ))
methods="${PEER_METHODS:-hexshape hexshape-converged hexsmoothing mesquite-laplace mesquite-shape mesquite-condition-cg}"
jobs="${PEER_BUILD_JOBS:-2}"

# --- builds (out of the source trees, into OUT/build) ------------------------------------------
hexsmoothing_bin=""
if [[ -f "$sources/hexsmoothing/CMakeLists.txt" ]]; then
  b="$out/build/hexsmoothing"
  if [[ ! -x "$b/parallelMixedSmoothing" ]]; then
    echo "building hexsmoothing in $b" >&2
    mkdir -p "$b"
    # Static libraries throughout: its bundled ultimaille turns shared libraries on, and a shared
    # libhexsmoothing cannot link the static, non-PIC stlbfgs.
    cmake -S "$sources/hexsmoothing" -B "$b" -DCMAKE_BUILD_TYPE=Release -DPARALLEL_MIXED_SMOOTHING=ON \
      -DBUILD_SHARED_LIBS=OFF -DCMAKE_POSITION_INDEPENDENT_CODE=ON > "$b.cmake.log" 2>&1 \
      || { echo "hexsmoothing failed to configure: see $b.cmake.log" >&2; exit 1; }
    cmake --build "$b" -j "$jobs" --target parallelMixedSmoothing > "$b.build.log" 2>&1 \
      || { echo "hexsmoothing failed to build: see $b.build.log" >&2; exit 1; }
  fi
  hexsmoothing_bin="$b/parallelMixedSmoothing"
else
  echo "no $sources/hexsmoothing: hexsmoothing skipped" >&2
fi

mesquite_bin=""
if [[ -f "$sources/mesquite/CMakeLists.txt" ]]; then
  b="$out/build/mesquite" prefix="$out/build/mesquite-install"
  if [[ ! -x "$out/build/mesquite_peer" ]]; then
    echo "building Mesquite in $b (several minutes)" >&2
    mkdir -p "$b"
    # Its standalone CMake build calls one TriBITS command; the shim defines it. C++14: it uses std::shared_ptr and std::auto_ptr.
    cmake -S "$sources/mesquite" -B "$b" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
      -DCMAKE_PROJECT_INCLUDE="$root/bench/peers/mesquite_shim.cmake" -DCMAKE_CXX_FLAGS="-std=gnu++14 -w" \
      > "$b.cmake.log" 2>&1 || { echo "Mesquite failed to configure: see $b.cmake.log" >&2; exit 1; }
    cmake --build "$b" -j "$jobs" --target mesquite > "$b.build.log" 2>&1 \
      || { echo "Mesquite failed to build: see $b.build.log" >&2; exit 1; }
    # The library and the generated headers, found where the build put them.
    lib="$(find "$b" -name 'libmesquite.a' | head -1)"
    includes=()
    while IFS= read -r d; do includes+=("-I$d"); done < <(
      { find "$sources/mesquite/src" -type d; find "$b" -name 'Mesquite_all_headers.hpp' -printf '%h\n';
        find "$b" -name 'mesquite_config.h' -printf '%h\n'; find "$b" -name 'mesquite_version.h' -printf '%h\n'; } | sort -u)
    c++ -O2 -std=gnu++14 -w "${includes[@]}" "$root/bench/peers/mesquite_peer.cpp" "$lib" -o "$out/build/mesquite_peer" \
      > "$b.peer.log" 2>&1 || { echo "mesquite_peer failed to build: see $b.peer.log" >&2; exit 1; }
  fi
  mesquite_bin="$out/build/mesquite_peer"
else
  echo "no $sources/mesquite: Mesquite skipped" >&2
fi

# --- inputs: each mesh as ASCII legacy VTK (Mesquite reads only that) and as MEDIT with its ----
# boundary faces listed as quadrilaterals (what hexsmoothing keeps fixed)
inputs="$out/inputs"
mkdir -p "$inputs"
names=()
if [[ -n "${PEER_MESHES:-}" ]]; then
  meshes=($PEER_MESHES)
else
  meshes=("$shared"/real/*.mesh "$shared"/mesquite/*.vtk "$shared"/gmsh/*.vtk)
fi
for m in "${meshes[@]}"; do
  name="$(basename "${m%.*}")"
  name="${name%.e}"
  "$hexshape" convert "$m" "$inputs/$name.vtk" --ascii --kind hex --quiet 2>/dev/null || continue
  "$hexshape" convert "$m" "$inputs/$name.hexes.mesh" --kind hex --quiet
  /usr/bin/python3 "$root/bench/peers/add_boundary_quads.py" "$inputs/$name.hexes.mesh" "$inputs/$name.mesh"
  names+=("$name")
done
for n in ${PEER_GRIDS-40 60}; do
  "$hexshape" generate "$inputs/grid$n.vtk" --cells "$n" --perturb 0.35 --seed 1 --ascii --quiet
  "$hexshape" convert "$inputs/grid$n.vtk" "$inputs/grid$n.hexes.mesh" --quiet
  /usr/bin/python3 "$root/bench/peers/add_boundary_quads.py" "$inputs/grid$n.hexes.mesh" "$inputs/grid$n.mesh"
  names+=("grid$n")
done

# --- runs ---------------------------------------------------------------------------------------
runs="$out/runs"
mkdir -p "$runs"
csv="$out/peers.csv"
echo "mesh,hexes,method,status,wall_s,peak_mb,worst_kappa,min_sj,tangled" > "$csv.tmp"

# judge NAME METHOD STATUS RESULT_FILE: one CSV line from hexshape's quality of the result.
judge() {
  local name="$1" method="$2" status="$3" result="$4" wall="" rss=""
  # The last line (a failed command's time output begins with "Command exited with ...").
  read -r wall rss < <(tail -1 "$runs/.time") || true
  if [[ "$status" == ok ]] && "$hexshape" quality "$result" --kind hex --json > "$runs/.q.json" 2>/dev/null; then
    /usr/bin/python3 - "$name" "$method" "$wall" "$rss" "$runs/.q.json" >> "$csv.tmp" <<'PY'
import json, sys
name, method, wall, rss, path = sys.argv[1:]
q = json.load(open(path))
print(f"{name},{q['cells']},{method},ok,{wall},{int(rss) / 1024:.0f},{q['condition']['max']:.6g},"
      f"{q['scaled_jacobian']['min']:.6g},{q['tangled']}")
PY
  else
    echo "$name,,$method,$status,$wall,$((${rss:-0} / 1024)),,," >> "$csv.tmp"
  fi
}

timed() { /usr/bin/time -f "%e %M" -o "$runs/.time" timeout "$limit" "$@"; }

for name in "${names[@]}"; do
  vtk="$inputs/$name.vtk" mesh="$inputs/$name.mesh"
  for method in $methods; do
    result="$runs/$name.$method.vtk" log="$runs/$name.$method.log" status=ok
    case "$method" in
      hexshape)
        timed "$hexshape" optimize "$vtk" "$result" --threads "$threads" --time-limit "$own_limit" --quiet --json > "$log" 2>&1 \
          || status=failed ;;
      hexshape-converged)
        # kappa/3 < 1.0001 is reachable only where the optimum is the uniform grid.
        [[ "$name" == grid* ]] || continue
        timed "$hexshape" optimize "$vtk" "$result" --threads "$threads" --p 1.0001 --time-limit "$own_limit" --quiet --json \
          > "$log" 2>&1 || status=failed ;;
      hexsmoothing)
        [[ -n "$hexsmoothing_bin" ]] || continue
        result="$runs/$name.$method.mesh"
        raw="$runs/$name.$method.raw.mesh"
        (cd "$runs" && OMP_NUM_THREADS="$threads" timed "$hexsmoothing_bin" "$mesh" "$raw") > "$log" 2>&1 || status=failed
        if [[ -s "$raw" ]]; then /usr/bin/python3 "$root/bench/peers/add_boundary_quads.py" --hexes-only "$raw" "$result"; fi ;;
      mesquite-*)
        [[ -n "$mesquite_bin" ]] || continue
        timed "$mesquite_bin" "${method#mesquite-}" "$vtk" "$result" "$limit" > "$log" 2>&1 || status=failed ;;
      *) echo "run_peers.sh: unknown method $method" >&2; exit 2 ;;
    esac
    [[ -s "$result" ]] || status=failed
    judge "$name" "$method" "$status" "$result"
    echo "$(tail -1 "$csv.tmp")" >&2
  done
done
rm -f "$runs/.time" "$runs/.q.json"
mv "$csv.tmp" "$csv"
{ nproc; grep -m1 "model name" /proc/cpuinfo; } > "$out/machine.txt"
echo "peer results written to $csv" >&2
