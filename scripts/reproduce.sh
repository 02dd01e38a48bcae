#!/usr/bin/env bash
# The main job: installs what is missing, builds, reproduces the paper (`hexshape reproduce`: every
# reproduction at full size, with checks against the paper's numbers) and writes the report, with
# the quality table of every shared mesh, to results/report.md (or the folder given as the first
# argument). Exits non-zero when a check fails, after saying where the report is.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
scripts/install-deps.sh
scripts/build.sh
status=0
build/bin/hexshape reproduce --out "$out" || status=$?
echo "reproduce: report written to $out/report.md (checks and data: $out/report.json)"
exit "$status"
