#!/usr/bin/env python3
"""The two-face cubes' edge steps of one `gestalt detect --out` run (docs/RESULTS.md, "Edge steps").

  python3 bench/cube_edge_steps.py --gt GT_DIR RESULT_DIR [--bound 0.4]

Labels every reported cube shape as shared/eval/evaluate.py matches them (greedy by score,
IoU >= 0.5 with a not yet matched cuboid; a match of a cuboid under --min-visible is "ignored")
and prints, for the two-face cubes among them, the true ones' lowest `edge_step` values and the
false ones' values. Then, over every two-face hypothesis in gestalts.cubes that no other cube
masks and no cylinder claims, those on nothing (box IoU under 0.2 with every object of the
ground truth): how many, and how many read under --bound. The RESULTS figure for those comes
from a run with `--set cubes.min_edge_step=0.8`, where more of them are left unmasked.
"""
import argparse
import os
import sys

import result_pairs

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..', '..', 'shared', 'eval'))
import evaluate as ev  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--gt', required=True)
    ap.add_argument('results')
    ap.add_argument('--bound', type=float, default=0.4)
    ap.add_argument('--min-visible', type=float, default=0.5)
    args = ap.parse_args()
    true_steps, false_steps, nothing = [], [], []
    for _, gt, res in result_pairs.frames(args.gt, args.results, 'cube_edge_steps'):
        cubes = res['gestalts']['cubes']
        boxes = [(ev.Poly(o['outline']), o) for o in gt['objects']
                 if o.get('outline') and o.get('type') == 'cube']
        everything = [ev.Poly(o['outline']) for o in gt['objects'] if o.get('outline')]
        used = set()
        for s in sorted((s for s in res['shapes'] if s['type'] == 'cube'), key=lambda s: -s['score']):
            p = ev.Poly(s['outline'])
            best, at = -1.0, None
            for i, (o, _) in enumerate(boxes):
                v = ev.iou(p, o)
                if i not in used and v > best:
                    best, at = v, i
            label = 'false'
            if best >= 0.5:
                used.add(at)
                label = 'true' if boxes[at][1].get('visible_fraction', 0) >= args.min_visible else 'ignored'
            step = cubes[s['cube_id']].get('edge_step')
            if s['kind'] != 'two_faces' or step is None:
                continue
            if label == 'true':
                true_steps.append(step)
            elif label == 'false':
                false_steps.append(step)
        for c in cubes:
            if (c['kind'] != 'two_faces' or c['masked_by'] is not None or
                    c['claimed_by_cylinder'] is not None or c.get('edge_step') is None):
                continue
            p = ev.Poly(c['vertices'] + [c['hidden_vertex']])
            if max([ev.iou(p, o) for o in everything] + [0]) < 0.2:
                nothing.append(c['edge_step'])
    true_steps.sort()
    false_steps.sort()
    print(f'reported true two-face cubes: {len(true_steps)}, lowest edge steps', true_steps[:8])
    print(f'reported false two-face cubes: {len(false_steps)}, edge steps', false_steps)
    under = sum(1 for v in nothing if v < args.bound)
    print(f'two-face hypotheses on nothing (not masked, not claimed): {len(nothing)}, '
          f'{under} under {args.bound}, lowest', sorted(nothing)[:5])
    return 0


if __name__ == '__main__':
    sys.exit(main())
