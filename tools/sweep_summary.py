#!/usr/bin/env python3
"""Prints the anytime sweep of one dataset as a Markdown table (called by anytime_sweep.sh).

For each budget: recall and precision of every class (or one class's recall, precision and AP)
from evaluate.py's --json output, and how well the budget was kept -- the overshoot of
elapsed_ms over budget_ms (median and max over the images) read from the result files
themselves.

Usage: sweep_summary.py CURVE_JSON RUN_DIR... [--class all|cube|cylinder|cone|overall]
"""
import argparse
import glob
import json
import os
import statistics
import sys


def overshoot(run_dir):
    over = []
    for path in sorted(glob.glob(os.path.join(run_dir, "*.json"))):
        if os.path.basename(path).startswith("_"):
            continue
        with open(path) as f:
            doc = json.load(f)
        if doc.get("budget_ms") is None:
            continue
        over.append(doc["elapsed_ms"] - doc["budget_ms"])
    return over


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("curve")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--class", dest="cls", default="all",
                    help="cube, cylinder, cone, overall, or all (one R / P column per class)")
    args = ap.parse_args()
    try:
        with open(args.curve) as f:
            curve = json.load(f)
    except (OSError, ValueError) as e:
        print(f"sweep_summary: error: {args.curve}: {e}", file=sys.stderr)
        return 2
    by_dir = {os.path.normpath(r.get("results_dir", "")): r for r in curve.get("runs", [])}
    classes = ["cube", "cylinder", "cone"] if args.cls == "all" else [args.cls]
    fmt = lambda v: "-" if v is None else f"{v:.3f}"
    if len(classes) == 1:
        print(f"| budget ms | {args.cls} recall | precision | AP | overshoot median ms | max ms |")
        print("|---:|---:|---:|---:|---:|---:|")
    else:
        print("| budget ms | " + " | ".join(f"{c} R / P" for c in classes) +
              " | overshoot median ms | max ms |")
        print("|---:|" + "---:|" * (len(classes) + 2))
    for run_dir in args.runs:
        run = by_dir.get(os.path.normpath(run_dir))
        if run is None:
            # evaluate.py may store the folder as given; fall back to the order of the runs.
            run = curve["runs"][args.runs.index(run_dir)]
        over = overshoot(run_dir)
        med = f"{statistics.median(over):.1f}" if over else "-"
        mx = f"{max(over):.1f}" if over else "-"
        metric = lambda c: run["overall"] if c == "overall" else run["per_class"][c]
        if len(classes) == 1:
            m = metric(classes[0])
            cells = f"{fmt(m['recall'])} | {fmt(m['precision'])} | {fmt(m['ap'])}"
        else:
            cells = " | ".join(f"{fmt(metric(c)['recall'])} / {fmt(metric(c)['precision'])}"
                               for c in classes)
        print(f"| {run['timing']['budget_ms']:g} | {cells} | {med} | {mx} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
