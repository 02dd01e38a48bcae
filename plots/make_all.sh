#!/usr/bin/env bash
# Every figure of the project from the output folder of `hexshape reproduce --out OUT`, plus the
# experiments the figures need that the reproductions do not run, into subfolders of OUT:
#   OUT/plots-histograms/   hexshape run experiments/plots-histograms.json (meshes before and after)
#   OUT/compare-metrics/    hexshape run experiments/compare-metrics.json  (~1.5 min on 2 cores)
#   OUT/figures/            every PNG and SVG, the compare-metrics tables, the real-mesh study's
#                           figures and independent check (from OUT/real-meshes/), and (from
#                           plots/make_figures.sh) the level sets, convexity study and hex gallery
#   OUT/figures.md          a Markdown section linking each PNG with a caption and its command
# usage: plots/make_all.sh OUT
# Each figure is made independently: a missing or broken input costs that figure (one line on
# stderr saying which and why), the others are still made, figures.md lists what exists, and the
# script exits 1 at the end. It exits 2 at once when nothing can be made (no report.json, no
# hexshape binary, no matplotlib).
# Environment: QUICK=1 passes on to make_figures.sh (a 12-trial convexity study); REUSE=1 keeps an
# experiment folder whose results.json says "complete" instead of running it again;
# HEXSHAPE=path/to/hexshape (default build/bin/hexshape). The reproductions' outputs read here
# (override if they move): REPORT_JSON (default OUT/report.json, its reproductions.table4) and
# TABLE3_RESULTS (default OUT/table3-meshes/results.json, with trace-<run>.csv beside it).
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
python=/usr/bin/python3
die() { echo "make_all.sh: error: $*" >&2; exit 2; }

[[ $# -eq 1 ]] || die "usage: plots/make_all.sh OUT (the output folder of hexshape reproduce)"
[[ -d "$1" ]] || die "$1: no such folder (run: hexshape reproduce --out $1)"
out="$(cd "$1" && pwd)" || die "$1: cannot enter the folder"
hexshape="${HEXSHAPE:-$root/build/bin/hexshape}"
[[ -x "$hexshape" ]] || die "$hexshape: no hexshape binary (build first, or set HEXSHAPE)"
[[ -x "$python" ]] || die "$python: no such interpreter (apt-get install python3-matplotlib)"
"$python" -c "import matplotlib, numpy" 2>/dev/null || die "$python lacks matplotlib or numpy (apt-get install python3-matplotlib)"
report="${REPORT_JSON:-$out/report.json}"
table3="${TABLE3_RESULTS:-$out/table3-meshes/results.json}"
[[ -f "$report" ]] || die "$report: no such file (run: $hexshape reproduce --out $out)"
figures="$out/figures"
mkdir -p "$figures" || die "$figures: cannot create the folder"

failed=()
step() {  # name, command...: runs it; on failure records the name and goes on
  local name="$1"
  shift
  if ! "$@"; then
    echo "make_all.sh: $name: failed (see the message above); going on with the other figures" >&2
    failed+=("$name")
  fi
}
complete() {
  [[ -f "$1/results.json" ]] &&
    "$python" -c 'import json,sys; sys.exit(json.load(open(sys.argv[1])).get("status") != "complete")' "$1/results.json" 2>/dev/null
}
run_experiment() {  # spec, folder
  if [[ "${REUSE:-0}" == 1 ]] && complete "$2"; then
    echo "make_all.sh: reusing $2"
    return 0
  fi
  local start=$SECONDS
  "$hexshape" run "$1" --out "$2" --quiet || return 1
  echo "make_all.sh: $(basename "$1") took $((SECONDS - start)) s"
}
histograms() {
  run_experiment experiments/plots-histograms.json "$out/plots-histograms" &&
    "$python" plots/quality_histograms.py "$out/plots-histograms/results.json" --hexshape "$hexshape" --out "$figures"
}
real_meshes() {
  [[ -f "$out/real-meshes/results.json" ]] ||
    { echo "make_all.sh: $out/real-meshes/results.json: no such file (hexshape reproduce runs the study)" >&2; return 1; }
  "$python" plots/real_meshes.py "$out/real-meshes/results.json" --out "$figures"
}
compare() {
  run_experiment experiments/compare-metrics.json "$out/compare-metrics" &&
    "$python" plots/compare_metrics.py "$out/compare-metrics/results.json" --out "$figures"
}

cd "$root" || die "$root: cannot enter"
start_all=$SECONDS

# Table IV: CPU seconds against nodes, log-log, our fits and the paper's 0.01 N^1.2.
step "Table IV" "$python" plots/table4_scaling.py "$report" --out "$figures"
# Table III trace on every run of table3-meshes (cube_subdiv, the paper's stand-in, first).
step "Table III" "$python" plots/table3_trace.py "$table3" --runs all --out "$figures"
# Quality histograms before and after, per optimizer.
step "quality histograms" histograms
# The real-mesh study (issue 12): min SJ and worst kappa/3 per mesh and method, per-cell SJ
# histograms, and the independent check of its headline figures.
step "real-mesh study" real_meshes
# Metric x optimizer comparison: chart, Markdown table, CSV.
step "compare-metrics" compare
# Level sets (Figs. 2-3), convexity study, counterexample segments, hex gallery (Fig. 1 / Table II).
step "level sets, convexity, hex gallery" env HEXSHAPE="$hexshape" plots/make_figures.sh "$figures"

if "$python" plots/figures_md.py "$out" --figures figures > "$out/figures.md.tmp"; then
  mv "$out/figures.md.tmp" "$out/figures.md"
  echo "make_all.sh: wrote $out/figures.md ($((SECONDS - start_all)) s)"
else
  rm -f "$out/figures.md.tmp"
  failed+=("figures.md")
fi
if (( ${#failed[@]} )); then
  echo "make_all.sh: error: not made: $(IFS=,; echo "${failed[*]}" | sed 's/,/, /g')" >&2
  exit 1
fi
