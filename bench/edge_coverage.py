#!/usr/bin/env python3
"""How many visible cube edges a `gestalt detect` run has lines along (docs/RESULTS.md, "Edges of boxes on textured floors").

  python3 bench/edge_coverage.py --gt GT_DIR RESULT_DIR [--tol 1.5] [--angle 10] [--share 0.6]

For every cube of the rendered ground truth with visible_fraction >= --min-visible, each of
its 12 edges whose two corners are both visible and which is at least --min-length px long
is sampled at 20 points over its middle 80 %. A sample is covered when a line of
`gestalts.lines` within --angle degrees of the edge's direction passes within --tol px; the
edge is covered when at least --share of its samples are. Prints the covered share over all
edges and per appearance pattern of the box (solid, wood, marble, checker, noise). It bounds
what the junctions and faces above can find: a face needs lines along its sides.
"""
import argparse
import math
import sys

import result_pairs


def segment_distance(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--gt', required=True)
    ap.add_argument('results')
    ap.add_argument('--tol', type=float, default=1.5)
    ap.add_argument('--angle', type=float, default=10.0)
    ap.add_argument('--share', type=float, default=0.6)
    ap.add_argument('--min-length', type=float, default=10.0)
    ap.add_argument('--min-visible', type=float, default=0.9)
    args = ap.parse_args()
    samples = 20
    cos_max = math.cos(math.radians(args.angle))
    by_pattern = {}
    for _, gt, res in result_pairs.frames(args.gt, args.results, 'edge_coverage'):
        lines = res['gestalts']['lines']
        for o in gt['objects']:
            if o.get('type') != 'cube' or o.get('visible_fraction', 0) < args.min_visible:
                continue
            corners = o['corners']
            pattern = o.get('appearance', {}).get('pattern', '?')
            for i in range(8):
                for bit in (1, 2, 4):
                    j = i ^ bit  # box corners are indexed by axis bits: edges differ in one
                    if j < i or not (corners[i][2] and corners[j][2]):
                        continue
                    a, b = corners[i][:2], corners[j][:2]
                    length = math.hypot(b[0] - a[0], b[1] - a[1])
                    if length < args.min_length:
                        continue
                    ux, uy = (b[0] - a[0]) / length, (b[1] - a[1]) / length
                    near = []
                    for l in lines:
                        lx, ly = l[2] - l[0], l[3] - l[1]
                        ll = math.hypot(lx, ly)
                        if ll >= 1 and abs(ux * lx + uy * ly) / ll >= cos_max:
                            near.append(((l[0], l[1]), (l[2], l[3])))
                    hit = 0
                    for k in range(samples):
                        t = 0.1 + 0.8 * k / (samples - 1)
                        p = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
                        if any(segment_distance(p, s, e) <= args.tol for s, e in near):
                            hit += 1
                    counts = by_pattern.setdefault(pattern, [0, 0])
                    counts[0] += 1
                    counts[1] += 1 if hit >= args.share * samples else 0
    total = sum(v[0] for v in by_pattern.values())
    covered = sum(v[1] for v in by_pattern.values())
    print(f'visible cube edges: {total}, covered by lines: {covered} '
          f'({covered / max(total, 1):.3f})')
    for pattern, (n, c) in sorted(by_pattern.items()):
        print(f'  {pattern:8} {n:5d} edges, covered {c / n:.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
