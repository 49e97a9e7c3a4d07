#!/usr/bin/env bash
# Anytime sweep (issue 4): runs `gestalt detect` on each dataset at each time budget, scores all
# budgets of a dataset at once with shared/eval/evaluate.py, and draws the curve (recall and
# precision vs. budget) as a PNG with gestalt_plot_curve.
#
# Usage: tools/anytime_sweep.sh [options] DATASET_DIR...
#   --gestalt PATH    the gestalt binary (default: build/release/tools/gestalt, from the repo root)
#   --plot PATH       gestalt_plot_curve (default: next to the gestalt binary)
#   --evaluate PATH   evaluate.py (default: <repo>/../shared/eval/evaluate.py)
#   --budgets "B..."  budgets in ms (default: "5 10 20 50 100 200 350")
#   --threads N       worker threads for gestalt detect (default: 1)
#   --class C         class plotted: cube, cylinder, cone or overall (default: cube)
#   --out DIR         output folder (default: out/sweep, from the repo root)
#
# Writes, per dataset (named after the last component of DATASET_DIR):
#   OUT/<name>/b<B>/<stem>.json  detector results at budget B (old *.json there are removed)
#   OUT/<name>/curve.json        evaluate.py --json over all budgets
#   OUT/<name>/curve.png         the anytime curve
#   OUT/<name>/summary.md        per budget: recall and precision of each class, budget overshoot
#                                (median, max)
# and, with two or more datasets, OUT/curve.png with all of them in one plot.
# Exit status: 0 success, 2 bad usage or missing tool / dataset, 1 when a step fails.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
gestalt="$repo/build/release/tools/gestalt"
plot=""
evaluate="$repo/../shared/eval/evaluate.py"
budgets="5 10 20 50 100 200 350"
threads=1
cls=cube
out="$repo/out/sweep"
datasets=()

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d' | sed 's/^# \{0,1\}//'
}
die() {  # die STATUS MESSAGE
  echo "anytime_sweep: error: $2" >&2
  exit "$1"
}
need_value() {  # need_value OPTION ARGC
  [ "$2" -ge 2 ] || die 2 "$1 needs a value (see --help)"
}

while [ $# -gt 0 ]; do
  case "$1" in
    --gestalt) need_value "$1" $#; gestalt="$2"; shift 2 ;;
    --plot) need_value "$1" $#; plot="$2"; shift 2 ;;
    --evaluate) need_value "$1" $#; evaluate="$2"; shift 2 ;;
    --budgets) need_value "$1" $#; budgets="$2"; shift 2 ;;
    --threads) need_value "$1" $#; threads="$2"; shift 2 ;;
    --class) need_value "$1" $#; cls="$2"; shift 2 ;;
    --out) need_value "$1" $#; out="$2"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    --) shift; datasets+=("$@"); break ;;
    -*) die 2 "unknown option '$1' (see --help)" ;;
    *) datasets+=("$1"); shift ;;
  esac
done

# --- checks, before anything runs ---
[ ${#datasets[@]} -gt 0 ] || die 2 "no DATASET_DIR given (see --help)"
[ -n "$plot" ] || plot="$(dirname "$gestalt")/gestalt_plot_curve"
[ -e "$gestalt" ] || die 2 "gestalt binary not found: $gestalt (build it, or pass --gestalt PATH)"
{ [ -f "$gestalt" ] && [ -x "$gestalt" ]; } || die 2 "gestalt binary is not an executable file: $gestalt"
[ -e "$plot" ] || die 2 "plot tool not found: $plot (build target gestalt_plot_curve, or pass --plot PATH)"
{ [ -f "$plot" ] && [ -x "$plot" ]; } || die 2 "plot tool is not an executable file: $plot"
[ -f "$evaluate" ] || die 2 "evaluate.py not found: $evaluate (pass --evaluate PATH)"
command -v python3 >/dev/null || die 2 "python3 not found (needed for evaluate.py)"
[[ "$threads" =~ ^[0-9]+$ ]] || die 2 "--threads: expected a non-negative integer, got '$threads'"
case "$cls" in cube | cylinder | cone | overall) ;; *) die 2 "--class: expected cube, cylinder, cone or overall, got '$cls'" ;; esac
read -r -a budget_list <<<"$budgets"
[ ${#budget_list[@]} -gt 0 ] || die 2 "--budgets: no budget given"
for b in "${budget_list[@]}"; do
  [[ "$b" =~ ^([0-9]+\.?[0-9]*|\.[0-9]+)$ ]] || die 2 "--budgets: '$b' is not a non-negative number of ms"
done
if [ "$(printf '%s\n' "${budget_list[@]}" | sort | uniq -d)" != "" ]; then
  die 2 "--budgets: a budget is given twice ($budgets)"
fi

names=()
for d in "${datasets[@]}"; do
  [ -e "$d" ] || die 2 "dataset not found: $d"
  [ -d "$d" ] || die 2 "dataset is not a folder: $d"
  [ -n "$(find "$d" -maxdepth 1 -type f -name '*.json' ! -name '_*' -print -quit)" ] ||
    die 2 "dataset has no ground-truth JSON files (<stem>.json): $d"
  name="$(basename "$(cd "$d" && pwd)")"
  for n in "${names[@]+"${names[@]}"}"; do
    [ "$n" != "$name" ] || die 2 "two datasets share the name '$name' (their outputs would collide)"
  done
  names+=("$name")
done

mkdir -p "$out" || die 1 "cannot create the output folder $out"

curves=()
for i in "${!datasets[@]}"; do
  d="${datasets[$i]}"
  name="${names[$i]}"
  images="$(find "$d" -maxdepth 1 -type f \( -iname '*.jpg' -o -iname '*.jpeg' -o -iname '*.png' \) | wc -l)"
  echo "== $name: $images images, budgets ${budget_list[*]} ms, $threads thread(s) -> $out/$name"
  run_dirs=()
  n=0
  for b in "${budget_list[@]}"; do
    n=$((n + 1))
    run="$out/$name/b$b"
    mkdir -p "$run" || die 1 "cannot create $run"
    find "$run" -maxdepth 1 -type f -name '*.json' -delete  # No stale results from older runs.
    printf '[%s] budget %s ms (%d/%d) ... ' "$name" "$b" "$n" "${#budget_list[@]}"
    start=$(date +%s.%N)
    status=0
    "$gestalt" detect "$d" --out "$run" --budget-ms "$b" --threads "$threads" -q || status=$?
    if [ $status -ne 0 ]; then
      echo "failed"
      die 1 "gestalt detect exited with status $status on $d at budget $b ms (command: $gestalt detect $d --out $run --budget-ms $b --threads $threads -q)"
    fi
    written="$(find "$run" -maxdepth 1 -type f -name '*.json' | wc -l)"
    echo "$written results in $(awk -v s="$start" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f", e - s }') s"
    run_dirs+=("$run")
  done

  echo "[$name] scoring with evaluate.py"
  status=0
  python3 "$evaluate" --gt "$d" "${run_dirs[@]}" --json "$out/$name/curve.json" --quiet || status=$?
  [ $status -eq 0 ] || die 1 "evaluate.py exited with status $status on $d"
  status=0
  "$plot" "$out/$name/curve.json" --out "$out/$name/curve.png" --class "$cls" \
    --title "Anytime curve: $name, $cls" || status=$?
  [ $status -eq 0 ] || die 1 "gestalt_plot_curve exited with status $status on $out/$name/curve.json"
  status=0
  python3 "$repo/tools/sweep_summary.py" "$out/$name/curve.json" "${run_dirs[@]}" --class all \
    >"$out/$name/summary.md" || status=$?
  [ $status -eq 0 ] || die 1 "sweep_summary.py exited with status $status on $out/$name/curve.json"
  cat "$out/$name/summary.md"
  echo "[$name] wrote $out/$name/curve.json $out/$name/curve.png and $out/$name/summary.md"
  curves+=("$out/$name/curve.json")
done

if [ ${#curves[@]} -gt 1 ]; then
  status=0
  "$plot" "${curves[@]}" --out "$out/curve.png" --class "$cls" || status=$?
  [ $status -eq 0 ] || die 1 "gestalt_plot_curve exited with status $status on the combined plot"
  echo "wrote $out/curve.png (all datasets)"
fi
