#!/usr/bin/env python3
"""Where cylinders and cones are lost (issue 6): for every counted ground-truth cylinder and
cone (visible_fraction >= 0.5) of a rendered set, is it detected (a shape of its class at
IoU >= 0.5, as shared/eval/evaluate.py matches), and did the ellipse stage find one of its caps
(an unmasked ellipse in gestalts.stage_ellipses near a GT cap: centre within max(2, 0.3 b + 0.1 a) px,
a within 25 %, b within 40 % + 1 px)? Or, failing that, one of the cap candidates in
gestalts.cap_ellipses (laxer ellipses that only the cylinder formers use)? Cylinders and cones
are found through their caps, so these columns bound the first for the ellipse-based ways.

Usage: python3 bench/curved_misses.py --gt GT_DIR RESULTS_DIR
  GT_DIR       e.g. ../shared/data/synth/playground-seq
  RESULTS_DIR  gestalt detect --out of the same images
Prints one row per (object id, type, subtype) and a total per subtype.
"""
import argparse
import collections
import glob
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gt", required=True)
    ap.add_argument("results")
    args = ap.parse_args()
    here = os.path.dirname(os.path.abspath(__file__))
    sys.path.insert(0, os.path.join(here, "..", "..", "shared", "eval"))
    try:
        import evaluate as ev
    except ImportError:
        print("curved_misses: ../shared/eval/evaluate.py not found", file=sys.stderr)
        return 2
    rows = collections.defaultdict(collections.Counter)
    for gt_path in sorted(glob.glob(os.path.join(args.gt, "*.json"))):
        if os.path.basename(gt_path).startswith("_"):
            continue
        gt = json.load(open(gt_path))
        res_path = os.path.join(args.results, os.path.basename(gt_path))
        if not os.path.exists(res_path):
            continue
        res = json.load(open(res_path))
        g = res.get("gestalts", {})
        ellipses = g.get("stage_ellipses", g.get("ellipses", []))
        caps = res.get("gestalts", {}).get("cap_ellipses", [])
        for o in gt["objects"]:
            if o["type"] not in ("cylinder", "cone") or o["visible_fraction"] < 0.5:
                continue
            truth = ev.convex_hull([tuple(p) for p in o["outline"]])
            dets = [s for s in res["shapes"] if s["type"] == o["type"]]
            best = max([ev.iou(ev.convex_hull([tuple(p) for p in d["outline"]]), truth)
                        for d in dets] + [0.0])
            def near(found):
                for g in o.get("ellipses") or []:
                    if g is None:
                        continue
                    cx, cy, a, b, _ = g
                    if any(math.hypot(e[0] - cx, e[1] - cy) < max(2, 0.3 * b + 0.1 * a)
                           and abs(e[2] - a) < 0.25 * a and abs(e[3] - b) < 0.4 * b + 1
                           for e in found):
                        return True
                return False
            cap = near(ellipses)
            candidate = not cap and near(caps)
            key = (o["id"], o["type"], o.get("subtype", ""))
            rows[key]["views"] += 1
            rows[key]["detected"] += best >= 0.5
            rows[key]["cap found"] += cap
            rows[key]["candidate"] += candidate
            rows[key]["detected, no cap"] += best >= 0.5 and not cap and not candidate
    print("| object | type | views | detected | a cap found | else a cap candidate | "
          "detected without either |")
    print("|---:|---|---:|---:|---:|---:|---:|")
    totals = collections.defaultdict(collections.Counter)
    for (oid, typ, sub), c in sorted(rows.items()):
        print(f"| {oid} | {typ} {sub} | {c['views']} | {c['detected']} | {c['cap found']} | "
              f"{c['candidate']} | {c['detected, no cap']} |")
        totals[f"{typ} {sub}"].update(c)
    for name, c in sorted(totals.items()):
        print(f"| all | {name} | {c['views']} | {c['detected']} | {c['cap found']} | "
              f"{c['candidate']} | {c['detected, no cap']} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
