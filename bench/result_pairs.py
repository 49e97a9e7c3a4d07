"""The (ground truth, result) JSON pairs of one `gestalt detect --out` run, for the bench scripts.

  for stem, gt, res in result_pairs.frames(GT_DIR, RESULT_DIR, 'tool_name'): ...

Frames in name order; GT files whose name starts with "_" (summaries) are skipped, and a frame
without a result is skipped with a warning on stderr naming the tool.
"""
import glob
import json
import os
import sys


def frames(gt_dir, results_dir, tool):
    for gf in sorted(glob.glob(os.path.join(gt_dir, '*.json'))):
        stem = os.path.basename(gf)[:-5]
        if stem.startswith('_'):
            continue
        rf = os.path.join(results_dir, stem + '.json')
        if not os.path.exists(rf):
            print(f'{tool}: warning: no result for {stem}', file=sys.stderr)
            continue
        with open(gf) as f:
            gt = json.load(f)
        with open(rf) as f:
            res = json.load(f)
        yield stem, gt, res
