#!/usr/bin/env bash
# Working size (`gestalt detect --max-size`) on the HOPE photos (1920 x 1080, hand-drawn box
# and can outlines): links the photos into one flat folder as their ground truth's README
# says, runs `gestalt detect --threads 1 -q` at each working size with a cycle budget and a
# millisecond budget, scores each run with shared/eval/evaluate.py and prints a markdown
# table (docs/RESULTS.md, "Working size").
#
# Usage, from the repository root:
#   bench/run_working_size.sh [BUILD_DIR]
#     BUILD_DIR  build folder holding tools/gestalt (default build/release)
#   Environment: OUT (default out/working_size), SIZES (default "0 640 800 960 1280 1600"),
#                CYCLES (default 100000), BUDGET_MS (default 100).
# Writes OUT/flat (links), OUT/<cyc|ms><size>/<stem>.json and OUT/table.md. Exits 0 with a
# message, doing nothing, when the photos or their ground truth are absent.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
build_dir="$(abspath "${1:-$root/build/release}")"
out_dir="$(abspath "${OUT:-$root/out/working_size}")"
read -r -a sizes <<< "${SIZES:-0 640 800 960 1280 1600}"
cycles="${CYCLES:-100000}"
budget_ms="${BUDGET_MS:-100}"
hope="$root/../shared/data/photos/hope"
evaluator="$root/../shared/eval/evaluate.py"
gestalt="$build_dir/tools/gestalt"

if [[ ! -d "$hope/gt" || ! -f "$evaluator" ]]; then
  echo "run_working_size: skipped: $hope/gt or $evaluator is absent"
  exit 0
fi
if [[ ! -x "$gestalt" ]]; then
  echo "run_working_size: $gestalt not found; build first (cmake --build $build_dir)" >&2
  exit 1
fi

mkdir -p "$out_dir/flat"
linked=0
for img in "$hope"/scene_*/*_rgb.jpg; do
  [[ -e "$img" ]] || continue
  scene="$(basename "$(dirname "$img")")"
  flat="$out_dir/flat/${scene}_$(basename "$img")"
  [[ -e "$flat" ]] || ln -s "$img" "$flat"
  linked=$((linked + 1))
done
if [[ "$linked" -eq 0 ]]; then
  echo "run_working_size: skipped: no photos under $hope/scene_*"
  exit 0
fi

# One row: cube TP / FP, cylinder TP / FP, overall F1 and AP, mean elapsed ms.
row() {
  python3 "$evaluator" --gt "$hope/gt" "$1" | awk '
    $1 == "cube" { cube = $3 " / " $5 }
    $1 == "cylinder" { cyl = $3 " / " $5 }
    $1 == "overall" { f1 = $7; ap = $8 }
    /elapsed_ms: mean/ { ms = $3; sub(",", "", ms) }
    END { printf "%s | %s | %s | %s | %s", cube, cyl, f1, ap, ms }'
}

table="$out_dir/table.md"
{
  echo "| --max-size | budget | boxes TP / FP | cans TP / FP | F1 (all) | AP (all) | mean ms |"
  echo "|---:|---|---:|---:|---:|---:|---:|"
} > "$table"
for size in "${sizes[@]}"; do
  for mode in cyc ms; do
    dir="$out_dir/$mode$size"
    if [[ "$mode" == cyc ]]; then
      budget=(--budget-cycles "$cycles")
      label="$cycles cycles"
    else
      budget=(--budget-ms "$budget_ms")
      label="$budget_ms ms"
    fi
    "$gestalt" detect --threads 1 -q --max-size "$size" "${budget[@]}" --out "$dir" "$out_dir/flat"
    echo "| $size | $label | $(row "$dir") |" >> "$table"
  done
done
cat "$table"
