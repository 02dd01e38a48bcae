#!/usr/bin/env bash
# Every figure of the project from the output folder of `hexshape reproduce --out OUT`, plus the
# experiments the figures need that the reproductions do not run, into subfolders of OUT:
#   OUT/plots-histograms/   hexshape run experiments/plots-histograms.json (meshes before and after)
#   OUT/compare-metrics/    hexshape run experiments/compare-metrics.json  (~5 min on 2 cores)
#   OUT/figures/            every PNG and SVG, the compare-metrics tables, and (from
#                           plots/make_figures.sh) the level sets, convexity study and hex gallery
#   OUT/figures.md          a Markdown section linking each PNG with a caption and its command
# usage: plots/make_all.sh OUT
# Environment: QUICK=1 passes on to make_figures.sh (a 12-trial convexity study); REUSE=1 keeps an
# experiment folder whose results.json says "complete" instead of running it again;
# HEXSHAPE=path/to/hexshape (default build/bin/hexshape).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
python=/usr/bin/python3
die() { echo "make_all.sh: error: $*" >&2; exit 1; }

[[ $# -eq 1 ]] || die "usage: plots/make_all.sh OUT (the output folder of hexshape reproduce)"
out="$(mkdir -p "$1" && cd "$1" && pwd)"
hexshape="${HEXSHAPE:-$root/build/bin/hexshape}"
[[ -x "$hexshape" ]] || die "$hexshape: no hexshape binary (build first, or set HEXSHAPE)"
"$python" -c "import matplotlib, numpy" 2>/dev/null || die "$python lacks matplotlib or numpy (apt-get install python3-matplotlib)"
[[ -f "$out/report.json" ]] || die "$out/report.json: no such file (run: $hexshape reproduce --out $out)"
figures="$out/figures"
mkdir -p "$figures"

complete() {
  [[ -f "$1/results.json" ]] && "$python" -c 'import json,sys; sys.exit(json.load(open(sys.argv[1])).get("status") != "complete")' "$1/results.json"
}
run_experiment() {  # spec, folder
  if [[ "${REUSE:-0}" == 1 ]] && complete "$2"; then
    echo "make_all.sh: reusing $2"
    return
  fi
  local start=$SECONDS
  "$hexshape" run "$1" --out "$2" --quiet
  echo "make_all.sh: $(basename "$1") took $((SECONDS - start)) s"
}

cd "$root"

# Table IV (needs the table4 reproduction in the report).
if "$python" -c 'import json,sys; sys.exit("table4" not in json.load(open(sys.argv[1]))["reproductions"])' "$out/report.json"; then
  "$python" plots/table4_scaling.py "$out/report.json" --out "$figures"
else
  echo "make_all.sh: report.json has no table4 reproduction: no Table IV figure" >&2
fi

# Table III trace, on every mesh of table3-meshes (cube_subdiv first: the paper's stand-in).
if [[ -f "$out/table3-meshes/results.json" ]]; then
  runs="$("$python" -c 'import json,sys; print(",".join(r["id"] for r in json.load(open(sys.argv[1]))["runs"]))' "$out/table3-meshes/results.json")"
  "$python" plots/table3_trace.py "$out/table3-meshes/results.json" --runs "$runs" --out "$figures"
else
  echo "make_all.sh: $out/table3-meshes/results.json missing: no Table III figure" >&2
fi

# Quality histograms before and after, per optimizer.
run_experiment experiments/plots-histograms.json "$out/plots-histograms"
"$python" plots/quality_histograms.py "$out/plots-histograms/results.json" --hexshape "$hexshape" --out "$figures"

# Metric x optimizer comparison: chart, Markdown table, CSV.
run_experiment experiments/compare-metrics.json "$out/compare-metrics"
"$python" plots/compare_metrics.py "$out/compare-metrics/results.json" --out "$figures"

# Level sets (Figs. 2-3), convexity study, counterexample segments, hex gallery (Fig. 1 / Table II).
HEXSHAPE="$hexshape" plots/make_figures.sh "$figures"

"$python" plots/figures_md.py "$out" --figures figures > "$out/figures.md.tmp"
mv "$out/figures.md.tmp" "$out/figures.md"
echo "make_all.sh: wrote $out/figures.md"
