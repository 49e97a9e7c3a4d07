#!/usr/bin/env bash
# Ablations of the cylinder and cone thresholds (issue 6): runs `gestalt detect` on one
# rendered set at a fixed cycle budget (deterministic: the same figures on any machine) with
# the defaults and with one `--set NAME=VALUE` changed per row, scores every run with
# shared/eval/evaluate.py and prints a markdown table of cylinder and cone recall / precision
# (and cube, which the curved branch must leave alone).
#
# Usage, from the repository root:
#   bench/run_curved_ablation.sh [SET]    SET: a folder name under ../shared/data/synth
#                                         (default playground-seq)
#   Environment: GESTALT (default build/release/tools/gestalt), CYCLES (default 35000),
#   OUT (default out/curved_ablation).
# Exits 0 with a message, doing nothing, when the data set is absent.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
set_name="${1:-playground-seq}"
data="$root/../shared/data/synth/$set_name"
gestalt="${GESTALT:-$root/build/release/tools/gestalt}"
cycles="${CYCLES:-35000}"
out="${OUT:-$root/out/curved_ablation}/$set_name"
evaluate="$root/../shared/eval/evaluate.py"
if [ ! -d "$data" ]; then
  echo "run_curved_ablation: $data not found; nothing to do"
  exit 0
fi
[ -x "$gestalt" ] || { echo "run_curved_ablation: $gestalt not built" >&2; exit 2; }

# label | --set arguments (empty: the defaults)
rows=(
  "defaults|"
  "cylinders: reference only (no one-cap way)|cylinders.one_cap=0"
  "cylinders: no bound on the summed angles|cylinders.max_one_cap_geometry=100"
  "cylinders: far-rim support 0.3|cylinders.min_far_support=0.3"
  "cylinders: far-rim support 0.7|cylinders.min_far_support=0.7"
  "cylinders: polarity 0.8|cylinders.min_polarity=0.8"
  "cones: no polarity test|cones.min_polarity=0"
  "cones: polarity 0.8|cones.min_polarity=0.8"
  "cones: base support 0.6|cones.min_base_support=0.6"
  "cones: base support 0.9|cones.min_base_support=0.9"
  "cones: straight bases allowed (depth 0)|cones.min_base_depth_px=0"
  "E-junctions: behind 0 (no overshoot)|ejunctions.max_behind=0"
  "E-junctions: gap 0.5 a|ejunctions.max_gap=0.5"
)

mkdir -p "$out"
echo "| change ($set_name, $cycles cycles) | cube R / P | cylinder R / P | cone R / P |"
echo "|---|---:|---:|---:|"
for i in "${!rows[@]}"; do
  label="${rows[$i]%%|*}"
  sets="${rows[$i]#*|}"
  args=()
  for s in $sets; do args+=(--set "$s"); done
  dir="$out/row$i"
  rm -rf "$dir"
  "$gestalt" detect "$data" --out "$dir" --threads 1 -q --budget-cycles "$cycles" "${args[@]}"
  python3 "$evaluate" --gt "$data" "$dir" --quiet --json "$dir.json" >/dev/null
  python3 - "$dir.json" "$label" <<'EOF'
import json, sys
run = json.load(open(sys.argv[1]))["runs"][0]["per_class"]
cell = lambda c: "%.3f / %s" % (run[c]["recall"], "-" if run[c]["precision"] is None else "%.3f" % run[c]["precision"])
print("| %s | %s | %s | %s |" % (sys.argv[2], cell("cube"), cell("cylinder"), cell("cone")))
EOF
done
