#!/usr/bin/python3
"""make bench's "seams" table: how much of each layer's seams (the borders
between two robots' cells) lies within 1 mm of the layer below's, with the
seams staggered (the default seam_stagger: odd layers' sites slide along
the boundary) and stacked (seam_stagger=0); the median over the layers,
the part's seam area (summary.seams: seam length x layer height), carried
(the share printed by the same robot as the layer below) and the makespan.  Usage:
seams.py BIN_DIR."""
import json, os, statistics, subprocess, sys, tarfile, tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from shapes import box, write_off  # noqa: E402
from shapely.geometry import shape  # noqa: E402
from shapely.ops import unary_union  # noqa: E402

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
CLI = os.path.join(BIN, "medialpart")
T = tempfile.mkdtemp()


def seams(res):
    cells = [shape(c["geometry"]) for c in res["cells"] if c["geometry"]]
    if len(cells) < 2:
        return None
    outline = unary_union(cells).boundary.buffer(0.05)
    return unary_union([c.boundary for c in cells]).difference(outline)


def part(mesh, *args):
    out = os.path.join(T, "out")
    r = subprocess.run([CLI, "part", mesh, "-q", "-o", out, *args], capture_output=True, text=True, timeout=3600)
    if r.returncode:
        return None
    s = json.load(open(os.path.join(out, "summary.json")))
    rows = [x for x in s["layers"] if x.get("file")]
    prev, shares, area = None, [], s["seams"]["area_mm2"]
    for row in rows:
        sm = seams(json.load(open(row["file"])))
        if sm is not None and prev is not None and sm.length > 0:
            shares.append(sm.intersection(prev.buffer(1.0)).length / sm.length)
        prev = sm
    return (statistics.median(shares) if shares else None, area, s.get("carried_median"), s["team"]["size"], len(rows),
            s["makespan_s"])


def main():
    parts = [("plate 300 x 150 mm, 3 robots", write_off(os.path.join(T, "plate.off"), box(300, 150, 6)),
              ["--layer-height", "0.3", "--team", "3"])]
    with tarfile.open("/usr/share/doc/libcgal-dev/data.tar.gz") as tar:
        for name, scale, h in (("anchor", 150, "2"), ("couplingdown", 200, "4")):
            path = os.path.join(T, name + ".off")
            open(path, "wb").write(tar.extractfile("data/meshes/%s.off" % name).read())
            parts.append(("%s (%d mm), %s mm layers" % (name, scale, h), path, ["--layer-height", h, "--scale", str(scale)]))
    print("| part | team | layers | seams within 1 mm of the layer below's, median: stacked / staggered | seam area mm², stacked / staggered | carried median, stacked / staggered | makespan s, stacked / staggered |")  # noqa: E501
    print("|---|---|---|---|---|---|---|")
    for name, mesh, args in parts:
        a = part(mesh, *args, "--seam-stagger", "0")
        b = part(mesh, *args)
        if not a or not b:
            print("| %s | failed | | | | | |" % name)
            continue
        f = lambda v: "%.3f" % v if v is not None else "-"  # noqa: E731
        print("| %s | %d | %d | %s / %s | %.0f / %.0f | %s / %s | %.0f / %.0f (%+.1f %%) |" % (
            name, b[3], b[4], f(a[0]), f(b[0]), a[1], b[1], f(a[2]), f(b[2]), a[5], b[5], 100 * (b[5] / a[5] - 1)))
        sys.stdout.flush()


main()
