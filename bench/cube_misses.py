#!/usr/bin/env python3
"""Why cubes are missed or wrong: a breakdown of one `gestalt detect --out` run.

Usage: cube_misses.py --gt GT_DIR RESULT_DIR [--iou 0.5] [--min-visible 0.5]

For every counted GT cuboid (type "cube", visible_fraction >= --min-visible) that no output
shape matches at IoU >= --iou, it says what the detector's own hypotheses (gestalts.cubes,
masked ones included) had: none at that IoU, or one that is invalid, or one masked by a
stronger cube of which kind.  For every output shape that is no true positive (same greedy
matching as shared/eval/evaluate.py, by score) it says whether it lies on an object already
matched (duplicate), overlaps some object at IoU >= 0.2 (badly placed: which type), or on
nothing.  Polygon IoU comes from shared/eval/evaluate.py (found next to GT_DIR's
shared/ folder or through --eval-dir).
"""
import argparse
import collections
import os
import sys

import result_pairs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gt", required=True)
    ap.add_argument("results")
    ap.add_argument("--iou", type=float, default=0.5)
    ap.add_argument("--min-visible", type=float, default=0.5)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--eval-dir", default=os.path.join(here, "..", "..", "shared", "eval"))
    args = ap.parse_args()
    sys.path.insert(0, args.eval_dir)
    try:
        import evaluate as ev
    except ImportError:
        print(f"cube_misses: error: no evaluate.py in {args.eval_dir}", file=sys.stderr)
        return 2
    hull = ev.convex_hull
    misses, wrong = collections.Counter(), collections.Counter()
    counted = 0
    for _, gt, res in result_pairs.frames(args.gt, args.results, "cube_misses"):
        objects = [(hull(o["outline"]), o) for o in gt["objects"]]
        cubes = res.get("gestalts", {}).get("cubes", [])
        cube_polys = [hull(c["vertices"] + [c["hidden_vertex"]]) for c in cubes]
        shapes = sorted((s for s in res["shapes"] if s["type"] == "cube"),
                        key=lambda s: -s["score"])
        taken = set()
        for s in shapes:
            p = hull(s["outline"])
            ious = [(ev.iou(p, gp), i) for i, (gp, _) in enumerate(objects)]
            free = [(v, i) for v, i in ious if objects[i][1]["type"] == "cube" and i not in taken]
            best = max(free + [(0.0, -1)])
            if best[0] >= args.iou:
                taken.add(best[1])
                continue
            top = max(ious + [(0.0, -1)])
            kind = s.get("kind", "?")
            if top[0] >= args.iou and top[1] in taken:
                wrong[f"{kind}: duplicate of a matched object"] += 1
            elif top[0] >= 0.2:
                wrong[f"{kind}: badly placed on a {objects[top[1]][1]['type']}"] += 1
            else:
                wrong[f"{kind}: on nothing"] += 1
        for i, (gp, o) in enumerate(objects):
            if o["type"] != "cube" or o["visible_fraction"] < args.min_visible:
                continue
            counted += 1
            if i in taken:
                continue
            good = [k for k, cp in enumerate(cube_polys) if ev.iou(gp, cp) >= args.iou]
            if not good:
                part = " (visible_fraction < 0.9)" if o["visible_fraction"] < 0.9 else ""
                misses["no hypothesis at that IoU" + part] += 1
                continue
            c = cubes[good[0]]
            if not c["valid"]:
                misses[f"{c['kind']} hypothesis failed the geometry tests"] += 1
            elif c["masked_by"] is None:
                misses[f"{c['kind']} hypothesis unmasked but not matched (taken by another)"] += 1
            else:
                m = cubes[c["masked_by"]]
                iou_m = ev.iou(gp, hull(m["vertices"] + [m["hidden_vertex"]]))
                misses[f"{c['kind']} hypothesis masked by a {m['kind']} at IoU "
                       f"{'>= 0.2' if iou_m >= 0.2 else '< 0.2'}"] += 1
    print(f"counted cuboids: {counted}, missed: {sum(misses.values())}")
    for k, v in misses.most_common():
        print(f"  {v:5d}  {k}")
    print(f"false positives: {sum(wrong.values())}")
    for k, v in wrong.most_common():
        print(f"  {v:5d}  {k}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
