#!/usr/bin/env bash
# The main job: installs what is missing, builds, reproduces the paper and writes the report
# and plots under results/ (or the folder given as the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results}"
scripts/install-deps.sh
scripts/build.sh
mkdir -p "$out"
report="$out/report.md"
tmp="$out/.report.md.tmp"
{
  echo "# hexshape quality report"
  echo
  echo "Quality of every mesh in the shared folder (\`hexshape quality\`)."
  echo
  echo "| mesh | cells | nodes | tangled | worst κ/n max | mean | shape f min | mean | SJ min | F |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for mesh in ../shared/meshes/*/*.vtk ../shared/meshes/*/*/*.vtk; do
    [[ -f "$mesh" ]] || continue
    build/bin/hexshape quality "$mesh" --json > "$out/.quality.json"
    /usr/bin/python3 - "$mesh" "$out/.quality.json" <<'PY'
import json, sys
q = json.load(open(sys.argv[2]))
f = lambda v: "–" if v is None else f"{v:.4g}"
print(f"| {sys.argv[1].split('meshes/')[-1]} | {q['cells']} | {q['nodes']} | {q['tangled']} | "
      f"{f(q['condition']['max'])} | {f(q['condition']['mean'])} | {f(q['shape']['min'])} | "
      f"{f(q['shape']['mean'])} | {f(q['scaled_jacobian']['min'])} | {f(q['objective'])} |")
PY
  done
  rm -f "$out/.quality.json"
} > "$tmp"
mv "$tmp" "$report"
echo "reproduce: report written to $report"
