#!/usr/bin/env python3
"""Breaks an ellipse result folder down the way docs/RESULTS.md ("Ellipses") reports it.

  python3 bench/ellipse_breakdown.py --gt GT_DIR [--theta-degrees] RESULTS_DIR

Matches detections to ground truth exactly as shared/eval/evaluate_ellipses.py does (greedy,
file order, overlap >= 0.8; synth "ignore" caps neither hit nor miss) and prints:
  * recall by the ground truth's semi-minor axis b (synth sets: the flat caps);
  * true and false positives by detected perimeter (the minimum-perimeter threshold);
  * the median support of true and false positives, when the results carry
    summary.ellipse_details (bench/peer_ellipses --detector gestalt writes it);
  * the mean centre offset GT - detection over detections overlapping a GT ellipse by >= 0.5.
"""
import argparse
import glob
import json
import math
import os
import statistics
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..', '..', 'shared', 'eval'))
import evaluate_ellipses as ev  # noqa: E402
from evaluate import iou  # noqa: E402


def perimeter(a, b):
    return math.pi * (3 * (a + b) - math.sqrt((3 * a + b) * (a + 3 * b)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--gt', required=True)
    ap.add_argument('--theta-degrees', action='store_true')
    ap.add_argument('results')
    args = ap.parse_args()
    synth = bool(glob.glob(os.path.join(args.gt, '*.json')))
    if synth:
        gt = ev.read_synth_gt(args.gt, 0.5)
    else:
        gt = ev.read_text_gt(args.gt, args.theta_degrees)
    gt_b = {}  # stem -> semi-minor axes of the kept GT ellipses, in keep order
    if synth:
        for stem in gt:
            doc = json.load(open(os.path.join(args.gt, stem + '.json')))
            gt_b[stem] = [min(o['ellipses'][1][2:4]) for o in doc.get('objects', [])
                          if o.get('type') == 'cylinder' and o.get('subtype') == 'standing'
                          and o.get('ellipses') and len(o['ellipses']) > 1 and o['ellipses'][1]
                          and o.get('visible_fraction', 0) >= 0.5 and not o.get('truncated')]
    bins = [(0, 2), (2, 3), (3, 6), (6, 1e9)]
    b_hit = {k: [0, 0] for k in bins}
    per_bins = [(0, 45), (45, 70), (70, 120), (120, 1e9)]
    per_count = {k: {'TP': 0, 'FP': 0} for k in per_bins}
    support = {'TP': [], 'FP': []}
    dx, dy = [], []
    for stem, (keep, ignore) in sorted(gt.items()):
        path = os.path.join(args.results, stem + '.json')
        if not os.path.exists(path):
            continue
        doc = json.load(open(path))
        dets = doc['gestalts']['ellipses']
        details = doc.get('summary', {}).get('ellipse_details')
        used = [False] * len(keep)
        for n, d in enumerate(dets):
            poly = ev.ellipse_poly(d[0], d[1], abs(d[2]), abs(d[3]), math.radians(d[4]))
            overlaps = [iou(poly, g) for g in keep]
            free = [(v, i) for i, v in enumerate(overlaps) if not used[i]]
            best, best_i = max(free) if free else (0.0, -1)
            if best >= 0.8:
                used[best_i] = True
                label = 'TP'
            elif any(iou(poly, g) >= 0.8 for g in ignore):
                continue
            else:
                label = 'FP'
            p = perimeter(abs(d[2]), abs(d[3]))
            for k in per_bins:
                if k[0] <= p < k[1]:
                    per_count[k][label] += 1
            if details:
                support[label].append(details[n][0])
            if overlaps and max(overlaps) >= 0.5:
                i = overlaps.index(max(overlaps))
                x0, y0, x1, y1 = keep[i].bbox  # an ellipse's box is centred on it
                cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
                dx.append(cx - d[0])
                dy.append(cy - d[1])
        if synth:
            for b, hit in zip(gt_b.get(stem, []), used):
                for k in bins:
                    if k[0] <= b < k[1]:
                        b_hit[k][0] += hit
                        b_hit[k][1] += 1
    if synth:
        for k in bins:
            print('GT b in [%g, %g): %d of %d found' % (k[0], k[1], b_hit[k][0], b_hit[k][1]))
    for k in per_bins:
        print('detected perimeter in [%g, %g): TP %d, FP %d' % (k[0], k[1], per_count[k]['TP'],
                                                               per_count[k]['FP']))
    for label in ('TP', 'FP'):
        if support[label]:
            print('median support of %s: %.2f' % (label, statistics.median(support[label])))
    if dx:
        print('mean centre offset GT - detection over %d overlaps >= 0.5: dx %.2f, dy %.2f'
              % (len(dx), sum(dx) / len(dx), sum(dy) / len(dy)))


if __name__ == '__main__':
    main()
