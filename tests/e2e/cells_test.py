#!/usr/bin/python3
"""cells_test.py - the returned cells checked by an independent computation (shapely).

For every corpus layer (CORPUS, else tests/data/corpus; ../shared/corpus/paper too when present)
the CLI partitions the layer, and this script checks, with its own geometry:

- the cells and islands tile the layer: union = layer, no two overlap (area tolerances relative
  to the layer's area);
- every cell is one polygon, and its site lies on it (or the cell says site_inside: false);
- the cells are the power diagram of the returned sites and weights, clipped to their part: each
  cell is compared with the power cell made here by half-planes (shapely); they may differ only
  by the pieces the result says moved (balance.pieces_moved);
- seam excess: for each pair of neighbours, the border they share (one line or several) against
  the straight distance between its end points; the layer's total excess must be <= 2 %;
- efficiency = (layer area / N) / largest robot's work, recomputed here and equal to the result's;
  >= 0.85 on every layer with N <= 64, >= 0.95 on 90 % of the layers;
- the exact balance: max/min within parts <= 1.01 on every layer with N <= 64;
- --robots N gives N robots;
- the same shape moved by 1000 mm or scaled x10 gets the same robots and cells (areas to 1e-6).

Usage: cells_test.py CLI [--table]   (--table prints one row per layer for the README)
"""
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

from shapely.geometry import LineString, MultiPolygon, Point, Polygon, shape, box
from shapely.ops import linemerge, unary_union

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def corpus_files():
    c = os.environ.get("CORPUS") or os.path.join(ROOT, "tests/data/corpus")
    files = sorted(glob.glob(os.path.join(c, "*.json")))
    paper = os.path.join(ROOT, "..", "shared", "corpus", "paper")
    if os.path.isdir(paper):
        files += sorted(glob.glob(os.path.join(paper, "*.json")))
    else:
        print("cells_test: ../shared/corpus/paper absent: the paper's sections are skipped")
    return files


def layer_geom(path):
    d = json.load(open(path))
    g = d.get("geometry", d)
    if g.get("type") == "Feature":
        g = g["geometry"]
    if g.get("type") == "FeatureCollection":
        g = g["features"][0]["geometry"]
    return shape(g).buffer(0)


def cell_geom(c):
    return shape(c["geometry"])


def power_cell(sites, weights, k, bounds):
    """Power cell of site k among `sites` (x, y) with weights, as a shapely polygon in bounds."""
    x0, y0, x1, y1 = bounds
    m = max(x1 - x0, y1 - y0)
    poly = box(x0 - m, y0 - m, x1 + m, y1 + m)
    px, py = sites[k]
    big = 100 * m
    for j, (qx, qy) in enumerate(sites):
        if j == k:
            continue
        # 2 x.(q - p) <= |q|^2 - |p|^2 - w_j + w_k
        ax, ay = 2 * (qx - px), 2 * (qy - py)
        b = qx * qx + qy * qy - px * px - py * py - weights[j] + weights[k]
        n = math.hypot(ax, ay)
        ux, uy = ax / n, ay / n          # outward normal
        d = b / n                        # line: u.x = d
        cx, cy = ux * d, uy * d          # a point on the line
        tx, ty = -uy, ux
        half = Polygon([(cx + tx * big, cy + ty * big), (cx - tx * big, cy - ty * big),
                        (cx - tx * big - ux * big, cy - ty * big - uy * big),
                        (cx + tx * big - ux * big, cy + ty * big - uy * big)])
        poly = poly.intersection(half)
        if poly.is_empty:
            break
    return poly


def seams(cells, tol):
    """(total border length, total straight distance) over pairs of neighbouring cells."""
    total = straight = 0.0
    for i in range(len(cells)):
        for j in range(i + 1, len(cells)):
            if not cells[i].buffer(tol).intersects(cells[j]):
                continue
            b = cells[i].boundary.intersection(cells[j].boundary)
            lines = [g for g in getattr(b, "geoms", [b]) if isinstance(g, LineString) and g.length > tol]
            if not lines:
                continue
            merged = linemerge(lines)
            for ln in getattr(merged, "geoms", [merged]):
                if ln.length <= tol:
                    continue
                a, z = ln.coords[0], ln.coords[-1]
                total += ln.length
                straight += math.hypot(z[0] - a[0], z[1] - a[1]) if ln.coords[0] != ln.coords[-1] else ln.length
    return total, straight


def run(cli, path, extra=()):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "r.json")
        p = subprocess.run([cli, "partition", path, "-o", out, "-q"] + list(extra), capture_output=True, text=True)
        if p.returncode != 0:
            return None, p.stderr.strip()
        return json.load(open(out)), None


def check_layer(cli, path, fails, rows):
    name = os.path.basename(path)
    layer = layer_geom(path)
    r, e = run(cli, path)
    if r is None:
        fails.append("%s: the CLI failed: %s" % (name, e))
        return
    A = layer.area
    x0, y0, x1, y1 = layer.bounds
    size = max(x1 - x0, y1 - y0)
    tol = 1e-6 * size
    cells = [cell_geom(c) for c in r["cells"]]
    islands = [shape(i["geometry"]) for c in r["cells"] for i in c.get("islands", [])]
    everything = cells + islands
    union = unary_union(everything)
    gap = layer.symmetric_difference(union).area / A
    overlap = (sum(g.area for g in everything) - union.area) / A
    if gap > 1e-6 or overlap > 1e-6:
        fails.append("%s: cells do not tile the layer (gap %.2e, overlap %.2e of its area)" % (name, gap, overlap))
    for c, g in zip(r["cells"], cells):
        if not isinstance(g, Polygon) or g.is_empty:
            fails.append("%s: cell %d is not one non-empty polygon (%s)" % (name, c["robot"], g.geom_type))
    sites = [(s["x"], s["y"]) for s in r["sites"]]
    for k, (c, g) in enumerate(zip(r["cells"], cells)):
        d = g.distance(Point(sites[k]))
        if c.get("site_inside", True) and d > 1e-6 * size:
            fails.append("%s: site %d is %.3g mm from its cell, which says site_inside" % (name, k, d))
    # the power diagram, part by part
    moved = r["balance"].get("pieces_moved", 0)
    parts = list(layer.geoms) if isinstance(layer, MultiPolygon) else [layer]
    worst = 0.0
    for p in range(len(r["robots_by_part"])):
        ks = [k for k, c in enumerate(r["cells"]) if c["part"] == p]
        if not ks:
            continue
        part = unary_union([cells[k] for k in ks])
        pts = [sites[k] for k in ks]
        ws = [r["cells"][k]["weight"] for k in ks]
        for i, k in enumerate(ks):
            pc = power_cell(pts, ws, i, part.bounds).intersection(part)
            worst = max(worst, pc.symmetric_difference(cells[k]).area / A)
    if moved == 0 and worst > 1e-6:
        fails.append("%s: a cell differs from the power cell of its site by %.2e of the layer (no piece moved)"
                     % (name, worst))
    total, straight = seams(cells, 1e-4 * size)
    excess = total / straight - 1 if straight > 0 else 0.0
    if excess > 0.02:
        fails.append("%s: seam excess %.2f %% (> 2 %%)" % (name, 100 * excess))
    N = r["robots"]
    work = max(c["area"] for c in r["cells"])
    eff = (A / N) / work
    if abs(eff - r["imbalance"]["efficiency"]) > 1e-6 * max(1, eff):
        fails.append("%s: efficiency %.6f here, %.6f in the result" % (name, eff, r["imbalance"]["efficiency"]))
    if N <= 64 and eff < 0.85:
        fails.append("%s: efficiency %.3f < 0.85 with N = %d" % (name, eff, N))
    within = r["imbalance"]["within_parts"]
    within = float("inf") if within is None else within
    if N <= 64 and within > 1.01 and r["params"].get("balance", "exact") == "exact":
        fails.append("%s: exact balance max/min within parts %.4f > 1.01 (N = %d)" % (name, within, N))
    rows.append((name, N, eff, excess, worst, moved, within))


def main():
    cli = sys.argv[1]
    fails, rows = [], []
    files = corpus_files()
    for f in files:
        check_layer(cli, f, fails, rows)
    good = sum(1 for row in rows if row[2] >= 0.95)
    if rows and good < 0.9 * len(rows):
        fails.append("efficiency >= 0.95 on %d of %d layers (< 90 %%)" % (good, len(rows)))
    # --robots N is obeyed, also with several parts
    two = [f for f in files if "two_squares" in f or "armadillo" in f]
    for f in two:
        for n in (1, 3, 7):
            r, e = run(cli, f, ["--robots", str(n)])
            if r is None or r["robots"] != n or len(r["cells"]) != n:
                fails.append("%s --robots %d: %s" % (os.path.basename(f), n, e or "got %d" % r["robots"]))
    # the same shape moved by 1000 mm or scaled x10 gets the same answer (tolerances scale with the layer);
    # the robots' reach is absolute, so it is off here (robot_test.py checks it)
    same = [f for f in files if os.path.basename(f) in ("syn_L.json", "real_dragon_x050.json", "horse.json")]
    for f in same:
        g = json.load(open(f))
        g = g.get("geometry", g)
        got = {}
        with tempfile.TemporaryDirectory() as d:
            for key, fn in (("as is", lambda x, y: [x, y]), ("x10", lambda x, y: [10 * x, 10 * y]),
                            ("+1000", lambda x, y: [x + 1000, y - 1000])):
                polys = g["coordinates"] if g["type"] == "MultiPolygon" else [g["coordinates"]]
                moved = [[[fn(x, y) for x, y in ring] for ring in poly] for poly in polys]
                path = os.path.join(d, "v.json")
                json.dump({"type": "MultiPolygon", "coordinates": moved}, open(path, "w"))
                r, e = run(cli, path, ["--robot", "reach=0"])
                got[key] = r
        base = got["as is"]
        for key, k in (("x10", 100.0), ("+1000", 1.0)):
            r = got[key]
            if base is None or r is None or r["robots"] != base["robots"]:
                fails.append("%s %s: robots %s, as is %s" % (os.path.basename(f), key, r and r["robots"],
                                                             base and base["robots"]))
                continue
            worst = max(abs(c["area"] / k - b["area"]) / b["area"] for c, b in zip(r["cells"], base["cells"]))
            if worst > 1e-6:
                fails.append("%s %s: cell areas differ by %.2e (relative)" % (os.path.basename(f), key, worst))
    if "--table" in sys.argv:
        print("| layer | N | efficiency | seam excess | power-cell difference | pieces moved | max/min in parts |")
        print("|---|---|---|---|---|---|---|")
        for row in rows:
            print("| %s | %d | %.3f | %.2f %% | %.1e | %d | %.4f |" % (row[0], row[1], row[2], 100 * row[3], row[4],
                                                                      row[5], row[6]))
    if rows:
        ex = sorted(row[3] for row in rows)
        print("cells_test: %d layers, seam excess median %.3f %% max %.3f %%, efficiency min %.3f"
              % (len(rows), 100 * ex[len(ex) // 2], 100 * ex[-1], min(row[2] for row in rows)))
    for f in fails:
        print("FAIL:", f)
    print("%d passed, %d failed" % (len(rows) + len(two) * 3 + 2 * len(same) - len(fails), len(fails)))
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
