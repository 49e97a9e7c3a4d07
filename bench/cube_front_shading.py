#!/usr/bin/env python3
"""The front shading of two-face cube hypotheses (docs/RESULTS.md, "Thin tops inside the silhouette").

  python3 bench/cube_front_shading.py --gt GT_DIR RESULT_DIR [RESULT_DIR ...] [--bound 55]

Every two-face hypothesis in gestalts.cubes whose flap has no bend carries `front_shading`
(engine/cubes.cc, FrontShading: the mean |gradient| over the middle of its thicker face),
masked or not. Each is labelled by the ground-truth object its outline overlaps most: that
object's type when the IoU is at least --min-iou, "nothing" when it is under 0.2 with every
object, "partial" otherwise. Prints, per label, how many, their percentiles, and how many
read at or above --bound (`cubes.max_front_shading`, which keeps such a cube invalid).
Several result folders (one per set) are pooled.
"""
import argparse
import os
import statistics
import sys

import result_pairs

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..', '..', 'shared', 'eval'))
import evaluate as ev  # noqa: E402


def percentile(values, q):
    """The q-th percentile (0-100) of sorted `values`, by the nearest rank."""
    if not values:
        return float('nan')
    k = max(0, min(len(values) - 1, round(q / 100 * (len(values) - 1))))
    return values[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--gt', required=True, action='append',
                    help='ground-truth folder, once per result folder, in the same order')
    ap.add_argument('results', nargs='+')
    ap.add_argument('--bound', type=float, default=55)
    ap.add_argument('--min-iou', type=float, default=0.5)
    args = ap.parse_args()
    if len(args.gt) != len(args.results):
        ap.error('give one --gt per result folder')
    by_label = {}
    for gt_dir, results in zip(args.gt, args.results):
        for _, gt, res in result_pairs.frames(gt_dir, results, 'cube_front_shading'):
            objects = [(ev.Poly(o['outline']), o['type']) for o in gt['objects'] if o.get('outline')]
            for c in res['gestalts']['cubes']:
                if c['kind'] != 'two_faces' or c.get('front_shading') is None:
                    continue
                p = ev.Poly(c['vertices'] + [c['hidden_vertex']])
                best, kind = max([(ev.iou(p, o), t) for o, t in objects] + [(0.0, 'nothing')])
                label = kind if best >= args.min_iou else 'nothing' if best < 0.2 else 'partial'
                by_label.setdefault(label, []).append(c['front_shading'])
    print(f'{"label":10} {"count":>6} {"p10":>6} {"p25":>6} {"median":>7} {"p75":>6} {"p90":>6}'
          f'  >= {args.bound:g}')
    for label in sorted(by_label):
        v = sorted(by_label[label])
        above = sum(1 for x in v if x >= args.bound)
        print(f'{label:10} {len(v):6d} {percentile(v, 10):6.1f} {percentile(v, 25):6.1f} '
              f'{statistics.median(v):7.1f} {percentile(v, 75):6.1f} {percentile(v, 90):6.1f}  {above}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
