#!/usr/bin/env bash
# Compares gestalt's line segments with the OpenCV peers LSD, EDLines and FastLineDetector on
# the York Urban train split: runs bench/peer_lines for each detector (one thread, median of
# REPEAT timed runs per image), scores the results with shared/eval/evaluate_lines.py against
# the dense ground truth, and prints a markdown table.
#
# Usage, from the repository root:
#   bench/run_line_comparison.sh [BUILD_DIR [IMAGE_DIR]]
#     BUILD_DIR  build folder holding bench/peer_lines (default build/release)
#     IMAGE_DIR  images to run on (default ../shared/data/york_urban/images)
#   Environment: REPEAT (timed runs per image, default 5), OUT (default out/lines).
# Writes OUT/<detector>/<stem>.json, OUT/figures.json and OUT/table.md.
# Exits 0 with a message, doing nothing, when ../shared is absent.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Arguments are relative to the caller's folder, defaults to the repository root.
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
build_dir="$(abspath "${1:-$root/build/release}")"
image_dir="$(abspath "${2:-$root/../shared/data/york_urban/images}")"
out_dir="$(abspath "${OUT:-$root/out/lines}")"
repeat="${REPEAT:-5}"
shared="$root/../shared"
gt_dir="$shared/data/york_urban/gt_dense"
evaluator="$shared/eval/evaluate_lines.py"
detectors=(gestalt lsd edlines fld)

if [[ ! -d "$shared" ]]; then
  echo "run_line_comparison: skipped: $shared (shared data and evaluator) is absent"
  exit 0
fi
for need in "$gt_dir" "$evaluator" "$image_dir"; do
  if [[ ! -e "$need" ]]; then
    echo "run_line_comparison: skipped: $need is absent"
    exit 0
  fi
done
peer="$build_dir/bench/peer_lines"
if [[ ! -x "$peer" ]]; then
  echo "run_line_comparison: error: $peer not found; build first:" \
       "cmake --preset release && cmake --build --preset release" >&2
  exit 2
fi

result_dirs=()
for det in "${detectors[@]}"; do
  dir="$out_dir/$det"
  mkdir -p "$dir"
  rm -f "$dir"/*.json
  "$peer" --detector "$det" --out "$dir" --repeat "$repeat" "$image_dir"
  result_dirs+=("$dir")
done

python3 "$evaluator" --gt-dir "$gt_dir" --gt-one-based --json "$out_dir/figures.json" \
  "${result_dirs[@]}"

python3 - "$out_dir/figures.json" "$out_dir/table.md" "${detectors[@]}" <<'PY'
import json, os, statistics, sys

figures_path, table_path, names = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = json.load(open(figures_path))
medians = {}
for name, row in zip(names, rows):
    ms = []
    for f in sorted(os.listdir(row['results'])):
        if f.endswith('.json') and not f.startswith('_'):
            ms.append(json.load(open(os.path.join(row['results'], f)))['elapsed_ms'])
    medians[name] = statistics.median(ms) if ms else float('nan')
base = medians.get('edlines', float('nan'))
fmt = lambda v: '-' if v is None else '%.3f' % v
lines = ['| detector | precision | recall | F | median ms/image | time / EDLines |',
         '|---|---:|---:|---:|---:|---:|']
for name, row in zip(names, rows):
    ratio = medians[name] / base if base and base == base else float('nan')
    lines.append('| %s | %s | %s | %s | %.2f | %.2f |' % (
        name, fmt(row['precision']), fmt(row['recall']), fmt(row['F']), medians[name], ratio))
table = '\n'.join(lines)
print()
print(table)
with open(table_path, 'w') as out:
    out.write(table + '\n')
PY
