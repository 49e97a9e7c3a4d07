#!/usr/bin/env python3
"""Corner recall of gestalt's junctions against the cube corners of the synthetic ground truth.

Usage:
  corner_recall.py --gt GT_DIR RESULT_DIR [RESULT_DIR ...] [--tol 3] [--min-visible 0.9]
                   [--types L] [--json OUT] [--breakdown] [-q]

GT_DIR holds one ground-truth JSON per image (shared/eval/README.md format); each RESULT_DIR
holds the `gestalt detect --out` files of one run (<stem>.json, junctions in
gestalts.junctions).  Files whose name starts with '_' are skipped in both.

Counted corners: for every GT object of type "cube" with visible_fraction >= --min-visible,
every corner whose entry is [x, y, true] with x, y not null.  A counted corner is recalled
when some junction whose type is in --types (comma-separated, default "L") has its point
within --tol pixels (Euclidean, <=).  Several corners may be recalled by the same junction.

"L near corner" (precision-like, NOT a true precision): the fraction of all L-junctions that
lie within --tol of some GT cube corner of the same image -- any cube (whatever its
visible_fraction), any corner with x, y not null, visible or not.  L-junctions on cylinders,
cones, distractors or texture count against it, so it is a lower bound of how many Ls are
"right"; it ignores --types.

A missing result file counts as an image with no junctions (warning, no elapsed_ms).  The run
label is budget_cycles when the result files carry a non-null budget_cycles, else budget_ms
(the most common value in the folder).  Rows are sorted by budget (ms runs first, then cycle
runs).  Exit status 2 on malformed input or bad usage, naming the file and the field.

--breakdown also prints recall per corner class: bottom (corners 0-3, on the floor) vs top
(4-7); on the convex hull of the cube's 8 projected corners (silhouette) vs inside it; and
the recall when a junction of any type counts.
"""

import argparse
import collections
import json
import math
import os
import sys


class InputError(Exception):
    pass


def fail(path, field, what):
    raise InputError("%s: field '%s': %s" % (path, field, what))


def is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputError("%s: field '(file)': not valid JSON: %s" % (path, e))
    except OSError as e:
        raise InputError("%s: field '(file)': cannot read: %s" % (path, e.strerror))


def json_files(folder):
    if not os.path.isdir(folder):
        raise InputError("%s: field '(folder)': not a directory" % folder)
    return sorted(f for f in os.listdir(folder) if f.endswith(".json") and not f.startswith("_"))


def cross(o, a, b):
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def hull_indices(points):
    """Indices of the convex-hull vertices of {index: (x, y)} (monotone chain, collinear out)."""
    items = sorted(points.items(), key=lambda kv: (kv[1][0], kv[1][1]))
    if len(items) <= 2:
        return {k for k, _ in items}

    def half(seq):
        out = []
        for k, p in seq:
            while len(out) >= 2 and cross(out[-2][1], out[-1][1], p) <= 0:
                out.pop()
            out.append((k, p))
        return out

    lower, upper = half(items), half(list(reversed(items)))
    return {k for k, _ in lower[:-1] + upper[:-1]}


def load_gt(gt_dir, min_visible):
    """{stem: {"counted": [(x, y, k, on_hull)], "all": [(x, y)]}} per GT image."""
    gt = {}
    for name in json_files(gt_dir):
        path = os.path.join(gt_dir, name)
        d = load_json(path)
        if not isinstance(d, dict):
            fail(path, "(root)", "expected a JSON object")
        objs = d.get("objects")
        if not isinstance(objs, list):
            fail(path, "objects", "expected a list")
        counted, every = [], []
        for i, o in enumerate(objs):
            if not isinstance(o, dict):
                fail(path, "objects[%d]" % i, "expected an object")
            if not isinstance(o.get("type"), str):
                fail(path, "objects[%d].type" % i, "expected a string")
            if o["type"] != "cube":
                continue
            vf = o.get("visible_fraction")
            if not is_num(vf):
                fail(path, "objects[%d].visible_fraction" % i, "expected a finite number")
            corners = o.get("corners")
            if not isinstance(corners, list) or len(corners) != 8:
                fail(path, "objects[%d].corners" % i, "expected a list of 8 [x, y, visible]")
            pts = {}
            vis = {}
            for k, c in enumerate(corners):
                field = "objects[%d].corners[%d]" % (i, k)
                if not isinstance(c, list) or len(c) != 3:
                    fail(path, field, "expected [x, y, visible]")
                x, y, v = c
                if not isinstance(v, bool):
                    fail(path, field + "[2]", "expected true or false")
                if x is None or y is None:
                    if x is not None or y is not None:
                        fail(path, field, "x and y must both be numbers or both null")
                    continue
                if not is_num(x) or not is_num(y):
                    fail(path, field, "x, y: expected finite numbers or null")
                pts[k] = (float(x), float(y))
                vis[k] = v
            every.extend(pts.values())
            if vf >= min_visible:
                hull = hull_indices(pts)
                for k, p in pts.items():
                    if vis[k]:
                        counted.append((p[0], p[1], k, k in hull))
        gt[os.path.splitext(name)[0]] = {"counted": counted, "all": every}
    if not gt:
        raise InputError("%s: field '(folder)': no ground-truth JSON files" % gt_dir)
    return gt


def load_result(path):
    """(junctions [(type, x, y)], elapsed_ms, budget label tuple)."""
    d = load_json(path)
    if not isinstance(d, dict):
        fail(path, "(root)", "expected a JSON object")
    el = d.get("elapsed_ms")
    if not is_num(el) or el < 0:
        fail(path, "elapsed_ms", "expected a number >= 0")
    if "budget_ms" not in d:
        fail(path, "budget_ms", "required key is missing")
    bms = d["budget_ms"]
    if bms is not None and (not is_num(bms) or bms < 0):
        fail(path, "budget_ms", "expected a number >= 0 or null")
    bcy = d.get("budget_cycles")
    if bcy is not None and (not is_num(bcy) or bcy < 0):
        fail(path, "budget_cycles", "expected a number >= 0 or null")
    label = ("cycles", bcy) if bcy is not None else ("ms", bms)
    g = d.get("gestalts")
    if not isinstance(g, dict):
        fail(path, "gestalts", "expected an object")
    js = g.get("junctions")
    if not isinstance(js, list):
        fail(path, "gestalts.junctions", "expected a list")
    out = []
    for i, j in enumerate(js):
        field = "gestalts.junctions[%d]" % i
        if not isinstance(j, dict):
            fail(path, field, "expected an object")
        if not isinstance(j.get("type"), str):
            fail(path, field + ".type", "expected a string")
        p = j.get("point")
        if not isinstance(p, list) or len(p) != 2 or not all(is_num(v) for v in p):
            fail(path, field + ".point", "expected [x, y] finite numbers")
        out.append((j["type"], float(p[0]), float(p[1])))
    return out, float(el), label


def near(x, y, pts, tol2):
    return any((px - x) ** 2 + (py - y) ** 2 <= tol2 for px, py in pts)


def ratio(a, b):
    return a / b if b else None


def evaluate(gt, result_dir, tol, types, warn):
    tol2 = tol * tol
    labels = collections.Counter()
    type_counts = collections.Counter()
    elapsed = []
    missing = 0
    n_l = n_l_near = 0
    cls = collections.defaultdict(lambda: [0, 0])  # class -> [corners, recalled]
    corners = recalled = recalled_any = 0
    for stem in sorted(gt):
        path = os.path.join(result_dir, stem + ".json")
        if os.path.exists(path):
            js, el, label = load_result(path)
            elapsed.append(el)
            labels[label] += 1
        else:
            js = []
            missing += 1
        for t, _, _ in js:
            type_counts[t] += 1
        sel = [(x, y) for t, x, y in js if t in types]
        every = [(x, y) for _, x, y in js]
        for t, x, y in js:
            if t == "L":
                n_l += 1
                if near(x, y, gt[stem]["all"], tol2):
                    n_l_near += 1
        for x, y, k, on_hull in gt[stem]["counted"]:
            hit = near(x, y, sel, tol2)
            corners += 1
            recalled += hit
            recalled_any += near(x, y, every, tol2)
            for c in ("bottom" if k < 4 else "top", "hull" if on_hull else "inner"):
                cls[c][0] += 1
                cls[c][1] += hit
    if missing:
        warn("warning: %s: %d of %d result files missing (counted as no junctions)"
             % (result_dir, missing, len(gt)))
    if len(labels) > 1:
        warn("warning: %s: mixed budgets %s; labelled with the most common"
             % (result_dir, dict(labels)))
    kind, value = labels.most_common(1)[0][0] if labels else ("ms", None)
    n_img = len(gt)
    jtypes = sorted(set(type_counts) | {"L", "T", "collinear"})
    return {
        "results": result_dir,
        "budget_kind": kind,
        "budget": value,
        "images": n_img,
        "result_files": n_img - missing,
        "corners": corners,
        "recalled": recalled,
        "recall": ratio(recalled, corners),
        "junctions_per_image": {t: type_counts[t] / n_img for t in jtypes},
        "mean_elapsed_ms": (sum(elapsed) / len(elapsed)) if elapsed else None,
        "l_junctions": n_l,
        "l_near_any_cube_corner": n_l_near,
        "l_near_fraction": ratio(n_l_near, n_l),
        "recall_any_type": ratio(recalled_any, corners),
        "by_class": {c: {"corners": v[0], "recalled": v[1], "recall": ratio(v[1], v[0])}
                     for c, v in sorted(cls.items())},
    }


def fmt(v, spec="%.3f"):
    return "-" if v is None else spec % v


def budget_str(r):
    if r["budget"] is None:
        return "none"
    v = r["budget"]
    v = int(v) if float(v).is_integer() else v
    return ("%s ms" % v) if r["budget_kind"] == "ms" else ("%s cyc" % v)


def sort_key(r):
    none = r["budget"] is None
    return (0 if r["budget_kind"] == "ms" else 1, none, r["budget"] if not none else 0)


def table(rows, types, tol):
    jtypes = sorted({t for r in rows for t in r["junctions_per_image"]},
                    key=lambda t: ({"L": 0, "T": 1, "collinear": 2}.get(t, 3), t))
    head = (["budget", "images", "corners", "recalled", "recall (%s)" % ",".join(sorted(types))]
            + ["%s/img" % t for t in jtypes]
            + ["L near cube corner (precision-like, %g px)" % tol, "mean elapsed ms"])
    lines = ["| " + " | ".join(head) + " |",
             "|---" + "|---:" * (len(head) - 1) + "|"]
    for r in rows:
        cells = ([budget_str(r), str(r["images"]), str(r["corners"]), str(r["recalled"]),
                  fmt(r["recall"])]
                 + [fmt(r["junctions_per_image"].get(t, 0.0), "%.1f") for t in jtypes]
                 + ["%s (%d/%d)" % (fmt(r["l_near_fraction"]), r["l_near_any_cube_corner"],
                                    r["l_junctions"]),
                    fmt(r["mean_elapsed_ms"], "%.2f")])
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def breakdown_table(rows):
    classes = ["bottom", "top", "hull", "inner"]
    head = (["budget"] + ["%s recall (n)" % c for c in classes] + ["recall, any junction type"])
    lines = ["| " + " | ".join(head) + " |", "|---" + "|---:" * (len(head) - 1) + "|"]
    for r in rows:
        cells = [budget_str(r)]
        for c in classes:
            b = r["by_class"].get(c, {"corners": 0, "recall": None})
            cells.append("%s (%d)" % (fmt(b["recall"]), b["corners"]))
        cells.append(fmt(r["recall_any_type"]))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


class Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print("%s: error: %s" % (self.prog, message), file=sys.stderr)
        sys.exit(2)


def main(argv=None):
    ap = Parser(description="Recall of cube corners by gestalt junctions (see module doc).")
    ap.add_argument("--gt", required=True, help="ground-truth folder")
    ap.add_argument("results", nargs="+", metavar="RESULT_DIR", help="gestalt --out folders")
    ap.add_argument("--tol", type=float, default=3.0, help="match distance in px (default 3)")
    ap.add_argument("--min-visible", type=float, default=0.9,
                    help="count cubes with visible_fraction >= this (default 0.9)")
    ap.add_argument("--types", default="L",
                    help="comma-separated junction types that may recall a corner (default L)")
    ap.add_argument("--json", metavar="OUT", help="also write all figures to this file")
    ap.add_argument("--breakdown", action="store_true",
                    help="also print recall by corner class (bottom/top, hull/inner)")
    ap.add_argument("-q", "--quiet", action="store_true", help="no warnings")
    a = ap.parse_args(argv)
    if not (a.tol >= 0):
        ap.error("--tol must be >= 0")
    types = {t.strip() for t in a.types.split(",") if t.strip()}
    if not types:
        ap.error("--types is empty")
    warn = (lambda m: None) if a.quiet else (lambda m: print(m, file=sys.stderr))
    try:
        gt = load_gt(a.gt, a.min_visible)
        rows = []
        for d in a.results:
            json_files(d)  # folder check
            rows.append(evaluate(gt, d, a.tol, types, warn))
    except InputError as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    rows.sort(key=sort_key)
    print("corner recall: %s, cubes with visible_fraction >= %g, tol %g px, junction types %s"
          % (a.gt, a.min_visible, a.tol, ",".join(sorted(types))))
    print()
    print(table(rows, types, a.tol))
    if a.breakdown:
        print()
        print(breakdown_table(rows))
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump({"gt": a.gt, "tol": a.tol, "min_visible": a.min_visible,
                       "types": sorted(types), "runs": rows}, f, indent=1)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
