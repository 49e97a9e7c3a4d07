#!/usr/bin/env bash
# Compares ellipse detectors -- gestalt's own and the OpenCV peer EDCircles -- on the rendered
# scenes of shared/data/synth and the real photographs of
# shared/data/ellipses: runs bench/peer_ellipses for each detector and data set (one thread,
# median of REPEAT timed runs per image), scores the results with
# shared/eval/evaluate_ellipses.py (filled-ellipse overlap >= 0.8), and prints a markdown table.
#
# Usage, from the repository root:
#   bench/run_ellipse_comparison.sh [BUILD_DIR]
#     BUILD_DIR  build folder holding bench/peer_ellipses (default build/release)
#   Environment: REPEAT (timed runs per image, default 3), OUT (default out/ellipses).
# Writes OUT/<set>/<detector>/<stem>.json, OUT/<set>/figures.json and OUT/table.md.
# Exits 0 with a message, doing nothing, when ../shared is absent; a data set whose images or
# ground truth are absent is skipped with a message.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Arguments are relative to the caller's folder, defaults to the repository root.
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
build_dir="$(abspath "${1:-$root/build/release}")"
out_dir="$(abspath "${OUT:-$root/out/ellipses}")"
repeat="${REPEAT:-3}"
shared="$root/../shared"
data="$shared/data"
evaluator="$shared/eval/evaluate_ellipses.py"
detectors=(gestalt edcircles)

# One row per data set: name, image folder, ground-truth folder, extra evaluator flags. The
# synth folders hold the images and their scene JSON (the ground truth) side by side.
sets=(
  "playground-seq|$data/synth/playground-seq|$data/synth/playground-seq|"
  "clutter|$data/synth/clutter|$data/synth/clutter|"
  "prasad|$data/ellipses/prasad/images|$data/ellipses/prasad/gt|"
  "smartphone_dataset2|$data/ellipses/smartphone_dataset2/images|$data/ellipses/smartphone_dataset2/gt|--theta-degrees"
)

if [[ ! -d "$shared" ]]; then
  echo "run_ellipse_comparison: skipped: $shared (shared data and evaluator) is absent"
  exit 0
fi
if [[ ! -e "$evaluator" ]]; then
  echo "run_ellipse_comparison: skipped: $evaluator is absent"
  exit 0
fi
peer="$build_dir/bench/peer_ellipses"
if [[ ! -x "$peer" ]]; then
  echo "run_ellipse_comparison: error: $peer not found; build first:" \
       "cmake --preset release && cmake --build --preset release --target peer_ellipses" >&2
  exit 2
fi

figures=()
for row in "${sets[@]}"; do
  IFS='|' read -r set_name image_dir gt_dir flags <<<"$row"
  if [[ ! -d "$image_dir" || ! -d "$gt_dir" ]]; then
    echo "run_ellipse_comparison: skipped $set_name: $image_dir or $gt_dir is absent"
    continue
  fi
  result_dirs=()
  for det in "${detectors[@]}"; do
    dir="$out_dir/$set_name/$det"
    mkdir -p "$dir"
    rm -f "$dir"/*.json
    echo "== $set_name: $det"
    "$peer" --detector "$det" --out "$dir" --repeat "$repeat" "$image_dir"
    result_dirs+=("$dir")
  done
  # $flags is empty or one flag: unquoted on purpose, so that empty adds no argument.
  # shellcheck disable=SC2086
  python3 "$evaluator" --gt "$gt_dir" $flags --json "$out_dir/$set_name/figures.json" \
    "${result_dirs[@]}"
  figures+=("$set_name=$out_dir/$set_name/figures.json")
done

if [[ ${#figures[@]} -eq 0 ]]; then
  echo "run_ellipse_comparison: skipped: no data set present"
  exit 0
fi

python3 - "$out_dir/table.md" "${#detectors[@]}" "${detectors[@]}" "${figures[@]}" <<'PY'
import json, os, statistics, sys

table_path, n = sys.argv[1], int(sys.argv[2])
names, sets = sys.argv[3:3 + n], sys.argv[3 + n:]
fmt = lambda v: '-' if v is None else '%.3f' % v
lines = ['| set | detector | GT | TP | FP | precision | recall | F | median ms/image | '
         'median curve ms |',
         '|---|---|---:|---:|---:|---:|---:|---:|---:|---:|']
for entry in sets:
    set_name, figures_path = entry.split('=', 1)
    rows = json.load(open(figures_path))
    for name, row in zip(names, rows):
        ms, curves = [], []
        for f in sorted(os.listdir(row['results'])):
            if f.endswith('.json') and not f.startswith('_'):
                doc = json.load(open(os.path.join(row['results'], f)))
                ms.append(doc['elapsed_ms'])
                # gestalt: arcs + groups + ellipses alone (summary.curves_ms, last timed run)
                if 'curves_ms' in doc.get('summary', {}):
                    curves.append(doc['summary']['curves_ms'])
        median = '%.2f' % statistics.median(ms) if ms else '-'
        curve = '%.2f' % statistics.median(curves) if curves else '-'
        lines.append('| %s | %s | %d | %d | %d | %s | %s | %s | %s | %s |' % (
            set_name, name, row['GT'], row['TP'], row['FP'], fmt(row['precision']),
            fmt(row['recall']), fmt(row['F']), median, curve))
table = '\n'.join(lines)
print()
print(table)
with open(table_path, 'w') as out:
    out.write(table + '\n')
PY
