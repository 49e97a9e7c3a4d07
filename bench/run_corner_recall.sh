#!/usr/bin/env bash
# Cube-corner recall of gestalt's L-junctions against budget, on the synthetic tiers playground
# and clutter: runs `gestalt detect --threads 1 -q` at time budgets (ms) and cycle budgets, then
# scores each run with bench/corner_recall.py and prints one markdown table per tier and mode.
#
# Usage, from the repository root:
#   bench/run_corner_recall.sh [BUILD_DIR]
#     BUILD_DIR  build folder holding tools/gestalt (default build/release; e.g. build/dev)
#   Environment: OUT (default out/corners), DATA (default ../shared/data/synth),
#                CORNER_ARGS (extra corner_recall.py options, e.g. "--tol 2 --breakdown").
# Writes OUT/<tier>/ms<B>/<stem>.json, OUT/<tier>/cyc<N>/<stem>.json, OUT/<tier>/{ms,cyc}.json
# (figures) and OUT/<tier>/{ms,cyc}.md (tables).  A tier whose folder is absent is skipped.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Arguments are relative to the caller's folder, defaults to the repository root.
abspath() { case "$1" in /*) printf '%s\n' "$1" ;; *) printf '%s\n' "$PWD/$1" ;; esac; }
build_dir="$(abspath "${1:-$root/build/release}")"
data_dir="$(abspath "${DATA:-$root/../shared/data/synth}")"
out_dir="$(abspath "${OUT:-$root/out/corners}")"
scorer="$root/bench/corner_recall.py"
tiers=(playground clutter)
budgets_ms=(5 10 20 50 100)
budgets_cycles=(2000 5000 10000 20000 50000)
read -r -a extra <<< "${CORNER_ARGS:-}"

if [[ ! -d "$data_dir" ]]; then
  echo "run_corner_recall: skipped: $data_dir (synthetic data) is absent"
  exit 0
fi
gestalt="$build_dir/tools/gestalt"
if [[ ! -x "$gestalt" ]]; then
  echo "run_corner_recall: error: $gestalt not found; build first:" \
       "cmake --preset release && cmake --build --preset release" >&2
  exit 2
fi

# The ms budgets are wall clock: run on an otherwise idle machine.  A binary rebuilt during the
# run would mix two detectors, so its checksum is compared at the end.
sum_before="$(cksum < "$gestalt")"
echo "run_corner_recall: $gestalt ($(git -C "$root" describe --always --dirty 2>/dev/null || echo '?'))," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?')"
ran=0
for tier in "${tiers[@]}"; do
  gt="$data_dir/$tier"
  if [[ ! -d "$gt" ]]; then
    echo "run_corner_recall: skipped tier $tier: $gt is absent"
    continue
  fi
  for mode in ms cyc; do
    dirs=()
    if [[ $mode == ms ]]; then budgets=("${budgets_ms[@]}"); else budgets=("${budgets_cycles[@]}"); fi
    for b in "${budgets[@]}"; do
      dir="$out_dir/$tier/$mode$b"
      mkdir -p "$dir"
      rm -f "$dir"/*.json
      if [[ $mode == ms ]]; then flag=(--budget-ms "$b"); else flag=(--budget-cycles "$b"); fi
      "$gestalt" detect --threads 1 -q "${flag[@]}" --out "$dir" "$gt"
      dirs+=("$dir")
    done
    echo
    echo "## $tier, budget in $mode"
    echo
    python3 "$scorer" --gt "$gt" ${extra[@]+"${extra[@]}"} --json "$out_dir/$tier/$mode.json" "${dirs[@]}" \
      | tee "$out_dir/$tier/$mode.md"
  done
  ran=1
done
if [[ $ran == 0 ]]; then
  echo "run_corner_recall: skipped: no tier folder (${tiers[*]}) under $data_dir"
fi
if [[ "$(cksum < "$gestalt")" != "$sum_before" ]]; then
  echo "run_corner_recall: error: $gestalt changed during the run; the tables mix two builds" >&2
  exit 1
fi
