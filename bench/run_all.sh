#!/usr/bin/env bash
# Runs every benchmark program with JSON output, plus end-to-end CLI timings (file reading and
# writing included, peak memory from /usr/bin/time) on the benchmark grids, into OUT (default
# results/bench). Needs a release build (scripts/build.sh). Takes several minutes.
#   bench/run_all.sh [OUT] [--quick]   (--quick: grids up to 40^3 only)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/bench}"
sizes=(10 20 40 60 100)
if [[ "${2:-}" == "--quick" ]]; then sizes=(10 20 40); fi
mkdir -p "$out"
bin=build/bin

"$bin/bench_metric_kernels" --benchmark_format=json --benchmark_out="$out/metric_kernels.json" >/dev/null
"$bin/bench_objective" --benchmark_format=json --benchmark_out="$out/objective.json" >/dev/null
filter="/($(IFS='|'; echo "${sizes[*]}"))/"
"$bin/bench_whole_runs" --benchmark_filter="$filter" --benchmark_format=json --benchmark_out="$out/whole_runs.json" >/dev/null

# End to end through the CLI, 2 threads: generate the grid, then optimize to kappa/3 < 2 and to
# convergence (kappa/3 < 1.0001), timing the whole command.
csv="$out/cli_timings.csv"
echo "n,hexes,target,wall_seconds,peak_rss_mb,iterations,evaluations,worst_after" > "$csv.tmp"
for n in "${sizes[@]}"; do
  grid="$out/grid-$n.vtk"
  "$bin/hexshape" generate "$grid" --cells "$n" --perturb 0.35 --seed 1 --quiet
  for target in 2 1.0001; do
    /usr/bin/time -f "%e %M" -o "$out/.time" "$bin/hexshape" optimize "$grid" "$out/out-$n.vtk" --p "$target" \
      --threads 2 --json > "$out/.run.json"
    read -r wall rss < "$out/.time"
    /usr/bin/python3 - "$n" "$target" "$wall" "$rss" "$out/.run.json" >> "$csv.tmp" <<'PY'
import json, sys
n, target, wall, rss, path = sys.argv[1:]
j = json.load(open(path))
print(f"{n},{int(n)**3},{target},{wall},{int(rss)/1024:.0f},{j['iterations']},{j['evaluations']},{j['after']['condition']['max']:.6f}")
PY
  done
  rm -f "$grid" "$out/out-$n.vtk"
done
rm -f "$out/.time" "$out/.run.json"
mv "$csv.tmp" "$csv"
nproc > "$out/machine.txt"
grep -m1 "model name" /proc/cpuinfo >> "$out/machine.txt"
echo "benchmarks written to $out"
