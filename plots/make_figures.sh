#!/usr/bin/env bash
# Regenerates the metric-only figures and studies of the "figures and studies" issue into one
# folder (default results/figures): level sets of the quad objective (paper Figs. 2-3), the
# convexity study (hundreds of random configurations; a few minutes on 2 cores), the re-run
# counterexample segments, and the hex gallery (paper Fig. 1 / Table II).
# Needs a built build/bin/hexshape (scripts/build.sh; HEXSHAPE=path overrides) and Debian's python3-matplotlib.
# Set QUICK=1 to run the convexity study with 12 trials (the paper's "dozen") instead of 200.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/figures}"
hexshape="${HEXSHAPE:-build/bin/hexshape}"
python=/usr/bin/python3
mkdir -p "$out/data" "$out/segments"

for spec in experiments/levelset-fig2.json experiments/levelset-fig3.json experiments/levelset-regular.json; do
  "$hexshape" levelset "$spec" --out "$out/data" --quiet
done
"$python" plots/level_sets.py "$out"/data/levelset-{fig2,fig3,regular}.json --out "$out"

spec=experiments/convexity.json
if [[ "${QUICK:-0}" == 1 ]]; then
  spec="$out/data/convexity-dozen.json"
  "$python" - experiments/convexity.json "$spec" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
s["trials"] = 12
json.dump(s, open(sys.argv[2], "w"), indent=1)
PY
fi
"$hexshape" levelset "$spec" --out "$out/data"
"$python" plots/convexity.py "$out/data/convexity.json" --out "$out"
shopt -s nullglob
examples=("$out"/data/convexity-counterexample-*.json "$out"/data/convexity-lowest-*.json)
if (( ${#examples[@]} )); then
  for example in "${examples[@]}"; do "$hexshape" levelset "$example" --out "$out/segments" --quiet; done
  "$python" plots/segment.py "$out"/segments/*.json --out "$out"
fi

"$hexshape" gallery --out "$out/data" --quiet
"$hexshape" gallery --out "$out/data" --family shear-pinch --name hex-gallery-shear-pinch --quiet
"$python" plots/hex_gallery.py "$out/data/hex-gallery.json" --out "$out"
"$python" plots/hex_gallery.py "$out/data/hex-gallery-shear-pinch.json" --out "$out"
echo "figures written to $out"
