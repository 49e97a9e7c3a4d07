#!/usr/bin/env python3
"""Re-mask the cube hypotheses of one `gestalt detect --out` run offline (docs/RESULTS.md, "Masking by overlap").

  python3 bench/cube_remask.py --gt GT_DIR RESULT_DIR [--rules radius,cover:0.3,iou:0.5]

Takes every hypothesis in gestalts.cubes with its `valid` flag, and masks it again by each
rule: cube i is masked by a valid cube j that is stronger (more evidence by kind, three_flaps
> closed_flap > two_faces = silhouette, then a higher sig: engine/cubes.h, Evidence) and
  radius         whose outline centre lies within i's radius (the reference: the mean of the
                 6 outline vertices, and their largest distance from it);
  cover:F        whose outline (the hull of the 8 vertices) covers at least F of i's
                 (`cubes.mask_overlap` F, the code's rule -- except for the cubes of way 6,
                 which the code measures on their three seen faces, not in the JSON);
  iou:F          whose outline's IoU with i's is at least F;
  radius+cover:F both of the first two;
  faces:F        as cover:F, but the share of a two-face or closed-flap cube is measured on
                 its flap's two faces, not on its outline;
  greedy:F       as cover:F, but in order of strength, and only by cubes not masked
                 themselves (masked cubes mask nobody).
The unmasked valid cubes that no cylinder claims (as the run says) are then scored as
shared/eval/evaluate.py does (greedy by strength, IoU >= 0.5 with a not yet matched cuboid;
matches of cuboids under --min-visible are ignored). Prints cube TP / FP per rule. A cube
that a rule frees may be claimed by a cylinder in the code; this cannot see that.
"""
import argparse
import math
import os
import sys

import result_pairs

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, '..', '..', 'shared', 'eval'))
import evaluate as ev  # noqa: E402

EVIDENCE = {'three_flaps': 2, 'closed_flap': 1, 'two_faces': 0, 'silhouette': 0}


def area(poly):
    return abs(ev.polygon_area(poly)) if poly and len(poly) >= 3 else 0.0


def intersection(a, b):
    return area(ev.clip_convex(a, b))


def masked_flags(cubes, rule):
    kind, _, value = rule.partition(':')
    if kind not in ('radius', 'cover', 'iou', 'radius+cover', 'faces', 'greedy'):
        raise ValueError(f'unknown rule {rule!r}')
    bound = float(value) if value else 0.0
    outline = [ev.convex_hull([tuple(map(float, p)) for p in c['vertices'] + [c['hidden_vertex']]])
               for c in cubes]
    areas = [area(h) for h in outline]
    centre, radius = [], []
    for c in cubes:
        v = c['vertices'][1:7]
        cx, cy = sum(p[0] for p in v) / 6, sum(p[1] for p in v) / 6
        centre.append((cx, cy))
        radius.append(max(math.hypot(p[0] - cx, p[1] - cy) for p in v))
    strength = [(EVIDENCE[c['kind']], c['sig']) for c in cubes]

    def masks(j, i):
        near = math.hypot(centre[j][0] - centre[i][0], centre[j][1] - centre[i][1]) < radius[i]
        if kind == 'radius':
            return near
        if kind == 'radius+cover' and not near:
            return False
        if kind == 'faces' and cubes[i]['kind'] in ('two_faces', 'closed_flap'):
            v = [tuple(map(float, p)) for p in cubes[i]['vertices']]
            if cubes[i]['kind'] == 'two_faces':
                faces = [[v[1], v[2], v[4], v[3]], [v[1], v[2], v[6], v[5]]]
            else:  # C, V1, F12, V2 and C, V3, F31, V1: the flap's faces (engine/cubes.h)
                faces = [[v[0], v[1], v[4], v[2]], [v[0], v[3], v[6], v[1]]]
            total = sum(area(f) for f in faces)
            return total > 0 and sum(intersection(f, outline[j]) for f in faces) / total >= bound
        inter = intersection(outline[i], outline[j])
        if kind == 'iou':
            union = areas[i] + areas[j] - inter
            return union > 0 and inter / union >= bound
        return areas[i] > 0 and inter / areas[i] >= bound

    valid = [k for k, c in enumerate(cubes) if c['valid']]
    flags = [True] * len(cubes)
    if kind == 'greedy':  # strongest first; a cube is masked only by cubes kept before it
        kept = []
        for i in sorted(valid, key=lambda k: strength[k], reverse=True):
            flags[i] = any(masks(j, i) for j in kept)
            if not flags[i]:
                kept.append(i)
        return flags, outline, strength
    for i in valid:
        flags[i] = any(strength[j] > strength[i] and masks(j, i) for j in valid if j != i)
    return flags, outline, strength


def score(gt, cubes, rule, min_visible):
    flags, outline, strength = masked_flags(cubes, rule)
    shown = [k for k, c in enumerate(cubes) if not flags[k] and c.get('claimed_by_cylinder') is None]
    boxes = [(ev.convex_hull([tuple(map(float, p)) for p in o['outline']]), o)
             for o in gt['objects'] if o.get('type') == 'cube' and o.get('outline')]
    taken, tp, fp = set(), 0, 0
    for k in sorted(shown, key=lambda k: strength[k], reverse=True):
        best, at = 0.0, None
        for b, (poly, _) in enumerate(boxes):
            if b not in taken:
                v = ev.iou(outline[k], poly)
                if v > best:
                    best, at = v, b
        if best < 0.5:
            fp += 1
            continue
        taken.add(at)
        if boxes[at][1].get('visible_fraction', 1.0) >= min_visible:
            tp += 1
    return tp, fp


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--gt', required=True)
    ap.add_argument('results')
    ap.add_argument('--rules', default='radius,cover:0.3,cover:0.5,iou:0.5,radius+cover:0.3')
    ap.add_argument('--min-visible', type=float, default=0.5)
    args = ap.parse_args()
    rules = args.rules.split(',')
    totals = {r: [0, 0] for r in rules}
    for _, gt, res in result_pairs.frames(args.gt, args.results, 'cube_remask'):
        cubes = res['gestalts']['cubes']
        for r in rules:
            tp, fp = score(gt, cubes, r, args.min_visible)
            totals[r][0] += tp
            totals[r][1] += fp
    for r in rules:
        print(f'{r:18} cube TP / FP {totals[r][0]} / {totals[r][1]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
