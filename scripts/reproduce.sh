#!/usr/bin/env bash
# The main job: installs what is missing, builds, reproduces the paper (`hexshape reproduce`: every
# reproduction at full size, with checks against the paper's numbers), writes the report, with
# the quality table of every shared mesh, to results/report.md (or the folder given as the first
# argument), then every figure (plots/make_all.sh: results/figures/ and results/figures.md, which
# report.md links). The figures are made even when a check fails, as long as report.json exists.
# Exits with hexshape reproduce's status (non-zero when a check fails), or, when every check
# passes, 1 if a figure could not be made; 130 at once on Ctrl-C. Safe to run again: each run
# overwrites the previous one's outputs.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
scripts/install-deps.sh
scripts/build.sh
status=0
build/bin/hexshape reproduce --out "$out" || status=$?
if [[ $status -eq 130 ]]; then
  echo "reproduce: interrupted; what finished is in $out/report.md" >&2
  exit 130
fi
plots_status=0
if [[ -f "$out/report.json" ]]; then
  plots/make_all.sh "$out" || plots_status=$?
else
  echo "reproduce: no $out/report.json (hexshape reproduce exited $status before writing it): no figures" >&2
  plots_status=1
fi
echo "reproduce: report written to $out/report.md (checks and data: $out/report.json)"
if [[ -f "$out/figures.md" ]]; then
  echo "reproduce: figures: $out/figures.md (PNG and SVG in $out/figures/)"
fi
if [[ $status -ne 0 ]]; then
  exit "$status"
fi
exit "$plots_status"
