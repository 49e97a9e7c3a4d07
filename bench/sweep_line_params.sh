#!/usr/bin/env bash
# Sweeps gestalt's low-level parameters on the York Urban train split, one at a time around
# the defaults, and prints precision / recall / F per setting (the sweep in docs/RESULTS.md).
# Usage, from the repository root: bench/sweep_line_params.sh [BUILD_DIR]
# Exits 0 with a message when ../shared is absent.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${1:-$root/build/release}"
shared="$root/../shared"
images="$shared/data/york_urban/images"
gt="$shared/data/york_urban/gt_dense"
if [[ ! -d "$images" || ! -d "$gt" ]]; then
  echo "sweep_line_params: skipped: $shared/data/york_urban is absent"
  exit 0
fi
peer="$build_dir/bench/peer_lines"
out="${OUT:-$root/out/sweep}"
settings=(
  "defaults|"
  "reference thresholds (high 1.0, low 0.1)|--high-factor 1.0 --low-ratio 0.1"
  "high 0.5|--high-factor 0.5" "high 1.0|--high-factor 1.0"
  "low 0.3|--low-ratio 0.3" "low 0.7|--low-ratio 0.7"
  "no noise floor|--noise-sigmas 0" "noise floor 4|--noise-sigmas 4"
  "split 0.7 px|--split-tolerance 0.7" "split 1.9 px (reference)|--split-tolerance 1.9"
  "min length 7 px|--min-length 7" "min length 15 px|--min-length 15"
)
echo "| setting | precision | recall | F |"
echo "|---|---:|---:|---:|"
for entry in "${settings[@]}"; do
  name="${entry%%|*}"
  args="${entry#*|}"
  rm -rf "$out/run"
  # shellcheck disable=SC2086
  "$peer" --detector gestalt --repeat 1 --out "$out/run" $args "$images" > /dev/null
  read -r p r f < <(python3 "$shared/eval/evaluate_lines.py" --gt-dir "$gt" --gt-one-based \
    "$out/run" | tail -n 1 | awk '{print $4, $5, $6}')
  echo "| $name | $p | $r | $f |"
done
