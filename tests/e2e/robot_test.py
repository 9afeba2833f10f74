#!/usr/bin/python3
"""Robots as machines (issue 20), end to end through the CLI, checked with
this script's own geometry (shapely):

- the toolpath of a 100 x 20 mm rectangle at line 0.4 mm, 2 walls, solid
  infill, against a hand computation;
- reach: no cell's farthest vertex (recomputed here) is beyond the robots'
  reach, and robots are added where the geometry's N cannot meet it; with
  the count fixed, the layer is `unreachable` (exit 2) naming the point;
- bases: each robot stands at its base, its id is the base's index, it
  prints within reach of it, and a base out of reach idles;
- the team: on a synthetic part whose makespan curve has an obvious knee
  (every layer wants 5 robots) the recommendation is 5; --team 3 caps
  every layer at 3 robots with ids 0..2; the summary is the same with
  --jobs 1 and --jobs 2; a real mesh (libcgal-demo's bull) has no
  one-layer blip in its active count;
- layers too small for their robots (min_cell) get fewer;
- a thin-walled part (an octagonal pocket's wall) gets a team of tens at
  most, robots that stay put (carried >= 0.9) and no blip; so does
  libcgal-demo's part.off (a machined part) at 1 mm layers.

Usage: robot_test.py BIN_DIR
"""
import json
import math
import os
import subprocess
import sys
import tarfile
import tempfile

from shapely.geometry import shape

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from shapes import box, tube, write_off  # noqa: E402

BIN = os.path.join(sys.argv[1], "medialpart")
HERE = os.path.dirname(os.path.abspath(__file__))
LAYERS = os.path.join(HERE, "..", "data", "layers")
CORPUS = os.environ.get("CORPUS", os.path.join(HERE, "..", "data", "corpus"))
DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"  # (from libcgal-demo)
TMP = tempfile.mkdtemp(prefix="mp-robot-")
passed = failed = 0


def test(fn):
    global passed, failed
    try:
        fn()
        passed += 1
        print("ok  ", fn.__name__)
    except Exception as e:  # noqa: BLE001 - report and go on
        failed += 1
        print("FAIL", fn.__name__, repr(e)[:800])
        if os.environ.get("TRACE"): import traceback; traceback.print_exc()
    return fn


def run(*args):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def partition(layer, *args):
    rc, out, err = run("partition", layer, "-q", *args)
    assert rc == 0, (rc, err[-400:])
    return json.loads(out)


def write(name, obj):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        json.dump(obj, f)
    return path


RECT = write("rect.json", {"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 20], [0, 20], [0, 0]]]})


def cell_points(c):
    g = c["geometry"]
    polys = g["coordinates"] if g["type"] == "MultiPolygon" else [g["coordinates"]]
    polys += [i["geometry"]["coordinates"] for i in c["islands"]]
    return [p for poly in polys for ring in poly for p in ring]


@test
def toolpath_of_a_rectangle_by_hand():
    # beads 0.4 mm wide and 0.2 mm high lie s = 0.4 - 0.2 (1 - pi/4) = 0.357080 mm apart;
    # walls at 0.2 and 0.2 + s inside: 2 (99.6 + 19.6) + 2 (98.88584 + 18.88584) = 473.94336 mm;
    # infill inside 0.2 + 1.5 s = 0.73562 mm: 98.52876 x 18.52876, rows on the layer's grid (y = (j + 1/2) s)
    # printed as one zig-zag: the rows, and a link of s between each two
    s = 0.4 - 0.2 * (1 - math.pi / 4)
    inset = 0.2 + 1.5 * s
    rows = [j for j in range(-2, 80) if inset < (j + 0.5) * s < 20 - inset]
    want = 2 * (99.6 + 19.6) + 2 * (100 - 2 * (0.2 + s) + 20 - 2 * (0.2 + s)) + len(rows) * (100 - 2 * inset) + (len(rows) - 1) * s
    d = partition(RECT, "--robots", "1", "--robot", "line=0.4,height=0.2,walls=2,infill=1,speed=40,travel=150,accel=0")
    c = d["cells"][0]
    assert len(rows) == 52 and abs(c["toolpath_mm"] - want) < 0.01, (c["toolpath_mm"], want)
    assert abs(c["time_s"] - (c["toolpath_mm"] / 40 + c["travel_mm"] / 150)) < 1e-6, c
    assert c["travel_mm"] < 240, c["travel_mm"]  # (from wall to wall to the rows: less than a lap)
    assert d["time_s"] == c["time_s"]
    # with acceleration (1500 mm/s^2 from and to 10 mm/s) each row takes 2 (40 - 10) / 1500 - 2 d / 40 longer,
    # d = (40^2 - 10^2) / 3000 = 0.5 mm: 0.015 s; the links are too short to reach 40 mm/s
    a = partition(RECT, "--robots", "1", "--robot", "line=0.4,height=0.2,walls=2,infill=1,speed=40,travel=150")["cells"][0]
    assert 52 * 0.015 < a["time_s"] - c["time_s"] < 52 * 0.015 + 51 * 0.05 + 2, (a["time_s"], c["time_s"])
    d = partition(RECT, "--robots", "1", "--robot", "line=0.4,walls=0,infill=0.5")
    # no walls, half density: rows 2 s = 0.714 mm apart on the grid over the whole 20 mm: 28 rows of 100 mm
    # and 27 links
    assert abs(d["cells"][0]["toolpath_mm"] - (2800.0 + 27 * 2 * s)) < 0.01, d["cells"][0]["toolpath_mm"]


@test
def toolpath_around_a_hole_by_hand():
    # 100 mm square, 50 mm square hole in the middle; line 1 mm, 0.2 mm beads (s = 1 - 0.2 (1 - pi/4)), 1 wall,
    # solid: walls 4 x 99 (outer, 0.5 in) + 4 x 51 (hole, 0.5 out) = 600 mm; infill inside 0.5 + s/2 mm of
    # both: rows s apart from half a spacing above its bottom, cut by the grown hole
    sq = write("frame.json", {"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]],
                                                                  [[25, 25], [25, 75], [75, 75], [75, 25], [25, 25]]]})
    c = partition(sq, "--robots", "1", "--robot", "line=1,height=0.2,walls=1,infill=1,reach=0")["cells"][0]
    s = 1 - 0.2 * (1 - math.pi / 4)
    i = 0.5 + s / 2
    side, hole = 100 - 2 * i, 50 + 2 * i
    ys = [(j + 0.5) * s for j in range(-2, 120) if i < (j + 0.5) * s < 100 - i]
    cut = [y for y in ys if 25 - i < y < 75 + i]
    spans = 600 + sum(side - (hole if y in cut else 0) for y in ys)
    # the zig-zags add a link of about s per row, at most one per span
    assert spans < c["toolpath_mm"] <= spans + (len(ys) + len(cut)) * s * 1.01, (c["toolpath_mm"], spans)


@test
def reach_is_never_exceeded():
    names = ["syn_L.json", "syn_star5.json", "syn_two_squares.json", "syn_H.json", "syn_dogbone.json"]
    for name in names:
        layer = os.path.join(CORPUS, name)
        free = partition(layer)
        d = partition(layer, "--robot", "reach=45")
        for c in d["cells"]:
            far = max(math.dist(p, c["from"]) for p in cell_points(c))
            assert far <= 45 + 1e-6, (name, c["robot"], far)
            assert abs(far - c["reach_mm"]) < 1e-6, (name, far, c["reach_mm"])
        assert d["robots"] >= free["robots"], (name, d["robots"], free["robots"])
        assert d["robots"] == d["robots_from_selection"] + d["robots_for_reach"], name
        got = sum(c["area"] for c in d["cells"])
        assert abs(got - d["layer"]["area"]) < 1e-6 * d["layer"]["area"], (name, got)
    dog = partition(os.path.join(CORPUS, "syn_dogbone.json"), "--robot", "reach=45")
    assert dog["robots_for_reach"] > 0, dog["robots"]


@test
def unreachable_names_the_point():
    rc, out, err = run("partition", RECT, "-q", "--robots", "1", "--robot", "reach=30")
    assert rc == 2 and "unreachable" in err and "reaches (" in err and "30 mm" in err, (rc, err)
    # a point farther from the boundary than the reach: no robot on the boundary gets there
    rc, out, err = run("partition", os.path.join(CORPUS, "real_bunny_z045.json"), "-q", "--robot", "reach=20")
    assert rc == 2 and "unreachable" in err and "from the layer's boundary" in err, (rc, err)


@test
def bases_pin_the_robots():
    bases = write("bases.json", [[0, -10], [100, -10], [50, 30], [500, 500]])
    d = partition(RECT, "--bases", bases, "--robot", "reach=80,base_spacing=40")
    assert d["robots"] == 3 and d["search"]["placement"] == "bases", d["robots"]
    want = {0: [0, -10], 1: [100, -10], 2: [50, 30]}
    for c, s in zip(d["cells"], d["sites"]):
        assert c["from"] == want[c["robot"]], c["from"]
        assert max(math.dist(p, c["from"]) for p in cell_points(c)) <= 80 + 1e-6
        # the site is on the boundary, near its base's nearest boundary point
        bx, by = want[c["robot"]]
        near = (min(max(bx, 0), 100), 0 if by < 10 else 20)
        assert math.dist((s["x"], s["y"]), near) < 2.5, (s, near)
    assert sorted(c["robot"] for c in d["cells"]) == [0, 1, 2]  # base 3 is out of reach: it idles
    rc, _, err = run("partition", RECT, "-q", "--bases", bases, "--robot", "reach=40,base_spacing=40")
    assert rc == 2 and "unreachable" in err and "one per base" in err, err
    rc, _, err = run("partition", RECT, "-q", "--bases", bases, "--robot", "reach=80")  # the arm's 200 mm: bodies collide
    assert rc == 2 and "bases[0] and bases[1] are 100 mm apart; robot.base_spacing is 200 mm" in err, err


def layers(folder, shapes):
    os.makedirs(folder, exist_ok=True)
    for k, src in enumerate(shapes):
        with open(src) as f:
            doc = json.load(f)
        doc["z"] = float(k)
        with open(os.path.join(folder, "l%02d.json" % k), "w") as f:
            json.dump(doc, f)
    return folder


@test
def the_team_is_the_knee_of_the_curve():
    star, tri = os.path.join(CORPUS, "syn_star5.json"), os.path.join(CORPUS, "syn_triangle.json")
    assert partition(star)["robots"] == 5 and partition(tri)["robots"] == 3
    part = layers(os.path.join(TMP, "stars"), [tri] * 3 + [star] * 6)
    out = os.path.join(TMP, "stars_out")
    rc, _, err = run("part", part, "-o", out, "-q", "--robot", "mobile=1,clearance=0")  # (points: the team's arithmetic alone)
    assert rc == 0, err
    s = json.load(open(os.path.join(out, "summary.json")))
    t = s["team"]
    curve = [p["makespan_s"] for p in t["curve"]]
    assert t["recommended"] == 5 and t["size"] == 5 and t["source"] == "recommended", t
    # the candidates: up to the largest team any layer could use, min(largest N, 2 x median N) = 5
    assert len(curve) == 5 and all(curve[m] < curve[m - 1] for m in range(1, 5)), curve
    rows = [r for r in s["layers"] if r.get("robots")]
    assert [r["robots_wanted"] for r in rows] == [3] * 3 + [5] * 6, rows  # the geometry's N stays in every row
    # the triangles take the team's idle robots: 5 where 3 were wanted, sooner than with 3 (pass 1's answer)
    assert [r["robots"] for r in rows] == [5] * 9, rows
    assert s["utilisation"] >= 0.9 and s["team"]["utilisation"] == s["utilisation"], s["utilisation"]
    work = sum(r["time_s"] for r in s["robots"])
    printing = sum(r["time_s"] for r in rows)
    assert abs(s["utilisation"] - work / (5 * printing)) < 1e-9, (s["utilisation"], work, printing)
    assert abs(s["makespan_s"] - sum(r["time_s"] + s["wait_s"] for r in rows)) < 1e-6
    ids = {r["id"] for r in s["robots"]}
    assert ids == set(range(5)), ids
    assert sum(r["layers"] for r in s["robots"]) == sum(r["robots"] for r in rows)
    # --team 3: every layer at most 3 robots, ids 0..2
    out3 = os.path.join(TMP, "stars_out3")
    rc, _, err = run("part", part, "-o", out3, "-q", "--team", "3", "--robot", "mobile=1,clearance=0")
    assert rc == 0, err
    s3 = json.load(open(os.path.join(out3, "summary.json")))
    assert s3["team"]["size"] == 3 and s3["team"]["source"] == "asked", s3["team"]
    for r in s3["layers"]:
        res = json.load(open(r["file"]))
        assert res["robots"] <= 3 and {c["robot"] for c in res["cells"]} <= {0, 1, 2}, r
    assert s3["makespan_s"] > s["makespan_s"], (s3["makespan_s"], s["makespan_s"])


@test
def layers_too_small_for_their_robots():
    with open(os.path.join(CORPUS, "syn_star5.json")) as f:
        doc = json.load(f)
    g = doc.get("geometry", doc)
    g["coordinates"] = [[[0.1 * x, 0.1 * y] for x, y in ring] for ring in g["coordinates"]]
    small = write("star_small.json", g)
    d = partition(small)
    area = d["layer"]["area"]
    assert d["robots"] == max(1, int(area // 25)) < 5 and d["selection_stop"]["reason"] == "min_cell", (d["robots"], area)
    assert d["capped"] is True
    assert partition(small, "--robot", "min_cell=0")["robots"] == 5  # the geometry's N, uncapped
    assert partition(small, "--robots", "5")["robots"] == 5  # a count given is kept


def off_of(tris, path):
    return write_off(path, tris)


def summary_of(mesh, *args):
    out = os.path.join(TMP, os.path.basename(mesh) + "_out")
    rc, _, err = run("part", mesh, "-o", out, "-q", *args)
    assert rc == 0, err
    return json.load(open(os.path.join(out, "summary.json")))


@test
def a_thin_walled_part_gets_a_team_of_tens():
    # an octagonal pocket's wall: 67 mm across, 1.5 mm thick, 67 mm tall, at 4 mm layers
    s = summary_of(off_of(tube(33.5, 32.0, 8, 67.0), os.path.join(TMP, "octagon.off")), "--layer-height", "4", "--robot",
                   "mobile=1,clearance=0")  # (points: no bases to fit, no heads to keep apart)
    rows = [r for r in s["layers"] if r.get("robots")]
    t = s["team"]
    assert 2 <= t["size"] <= 40 and t["source"] == "recommended", t["size"]
    assert t["curve"][-1]["robots"] > t["size"], "the layers want more robots than the team"  # the knee, not the top
    assert max(r["robots"] for r in rows) <= t["size"] and s["blips"] == 0
    assert s["carried_median"] >= 0.9, s["carried_median"]


def cgal_mesh(name, side):
    """A mesh of libcgal-demo's data scaled so its longest side is side mm
    (sweep.py's scaling), as an OFF file here."""
    sys.path.insert(0, os.path.join(HERE, "..", "sweep"))
    import sweep  # noqa: E402
    with tarfile.open(DATA) as t:
        text = t.extractfile(next(x for x in t.getmembers() if x.name.endswith("meshes/" + name))).read().decode()
    path = os.path.join(TMP, "%s_%g.off" % (name, side))
    with open(path, "w") as f:
        f.write(sweep.scaled_off(text, side)[0])
    return path


@test
def a_cad_part_keeps_its_robots():
    # libcgal-demo's part.off (a machined part, thin walls) at 120 mm, 1 mm layers
    s = summary_of(cgal_mesh("part.off", 120.0), "--layer-height", "1")
    rows = [r for r in s["layers"] if r.get("robots")]
    assert s["blips"] == 0 and max(r["robots"] for r in rows) <= s["team"]["size"]
    assert s["carried_median"] >= 0.9, s["carried_median"]
    assert all(r["carried"] <= r["carried_max"] + 1e-9 for r in rows if r.get("carried") is not None)
    print("     part.off (120 mm, 1 mm layers): team %d, carried median %.3f (%.3f of what the layers' overlap allows)"
          % (s["team"]["size"], s["carried_median"], s["carried_of_possible_median"]))


def strip(s):
    s.pop("timing_ms", None)
    for r in s["layers"]:
        r.pop("file", None)
    return s


def plan_with_one_and_two_jobs(mesh, name, *args):
    """The part's summary at 2 mm layers (timings stripped), the same with
    --jobs 1 and 2."""
    sums = []
    for jobs in ("1", "2"):
        out = os.path.join(TMP, "%s_j%s" % (name, jobs))
        rc, _, err = run("part", mesh, "--layer-height", "2", "-o", out, "-q", "--jobs", jobs, *args)
        assert rc == 0, err
        sums.append(strip(json.load(open(os.path.join(out, "summary.json")))))
    assert sums[0] == sums[1], "the plan differs with --jobs 1 and 2"
    return sums[0]


@test
def the_same_plan_with_one_or_two_jobs():
    s = plan_with_one_and_two_jobs(cgal_mesh("bull.off", 60.0), "bull")
    rows = [r for r in s["layers"] if r.get("robots")]
    assert s["blips"] == 0, s["blips"]
    assert max(r["robots"] for r in rows) <= s["team"]["size"], s["team"]
    print("     bull (60 mm, 2 mm layers): team %d, makespan %.0f s, carried median %.3f, %d layers"
          % (s["team"]["size"], s["makespan_s"], s["carried_median"], len(rows)))


@test
def robots_keep_their_cells_across_run_boundaries():
    """Issue 29, 2: layers are planned in runs of 16 that go in parallel; a
    run whose first layer is the section below (examples/bracket.off's
    layer 16, z = 33, the 20 x 40 mm block again) was planned afresh:
    carried 0.570, all 8 robots moved.  Now every layer whose section and
    robot count are the layer below's keeps its cells (carried >= 0.99),
    with --jobs 1 and 2 alike."""
    rows = plan_with_one_and_two_jobs(os.path.join(HERE, "..", "..", "examples", "bracket.off"), "bracket", "--robot",
                                      "mobile=1,clearance=0", "--seam-stagger", "0")["layers"]
    # (robots that stand on each layer's sites; seams stacked: staggered ones move every other layer by design)
    same = [k for k in range(1, len(rows)) if rows[k]["area"] == rows[k - 1]["area"] and rows[k]["robots"] == rows[k - 1]["robots"]]
    low = [(k, rows[k]["carried"]) for k in same if rows[k]["carried"] < 0.99]
    assert 16 in same and not low, low


BRACKET = os.path.join(HERE, "..", "..", "examples", "bracket.off")


def summary_in(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


@test
def failed_layers_come_first():
    """Issue 29, 4: a run that mostly fails claims no plan; one that partly
    fails says so first and covers the planned layers only; no layer at
    all exits 2 with the part's height and the layer height."""
    out = os.path.join(TMP, "far")  # x 40: the plate and the blocks are deeper than the 300 mm reach
    rc, stdout, err = run("part", BRACKET, "-q", "-o", out, "--layer-height", "4", "--scale", "40", "--robot", "mobile=1")
    s = summary_in(out)
    assert rc == 1 and s["plan"] == "none" and s["failed_layers"] > s["planned_layers"], (rc, s["plan"], err[-500:])
    line = [l for l in err.splitlines() if l.startswith("no plan: ")]
    assert line and "of %d layers failed" % len(s["layers"]) in line[0] and "units" in line[0], err[-800:]
    assert s["team"]["size"] is None and s["makespan_s"] is None and line[0] in stdout.splitlines(), s["team"]
    out = os.path.join(TMP, "part_far")  # x 20: only the 1.6 m plate is out of reach
    rc, stdout, err = run("part", BRACKET, "-q", "-o", out, "--layer-height", "4", "--scale", "20", "--robot", "mobile=1")
    s = summary_in(out)
    n, bad = len(s["layers"]), s["failed_layers"]
    assert rc == 1 and s["plan"] == "partial" and 0 < bad < n / 2, (rc, s["plan"], bad, n)
    assert ("%d of %d layers failed; team: " % (bad, n)) in err and "(the planned layers only)" in err, err[-600:]
    rc, _, err = run("part", BRACKET, "-q", "-o", os.path.join(TMP, "none"), "--layer-height", "100")
    assert rc == 2 and "no layer: the part is 40 mm tall" in err and "layer_height 100" in err, err


@test
def the_output_holds_this_runs_files():
    """Issue 29, 4: -o's folder keeps no result of the same source from an
    earlier run; without -o the results go to NAME.parts/; -q hides only
    the progress, which names its pass."""
    out = os.path.join(TMP, "again")
    assert run("part", BRACKET, "-q", "-o", out, "--layer-height", "2")[0] == 0
    assert os.path.exists(os.path.join(out, "bracket.off_0019.result.json"))
    rc, stdout, err = run("part", BRACKET, "-o", out, "--layer-height", "4")  # 10 layers now; stderr is a pipe
    assert rc == 0, err
    left = sorted(f for f in os.listdir(out) if f.endswith(".result.json"))
    assert left == ["bracket.off_%04d.result.json" % k for k in range(10)], left
    import re
    assert any(re.match(r"pass 1/[23]: layer ", l) for l in err.splitlines()), err  # one line per 10 s, and the last
    assert any(re.match(r"pass 1/[23]: layer 10/10", l) for l in err.splitlines()), err
    rc, _, quiet = run("part", BRACKET, "-q", "-o", out, "--layer-height", "4")
    assert "pass 1/" not in quiet and [l for l in quiet.splitlines() if l.startswith("team: ")], quiet
    cwd = os.path.join(TMP, "cwd")
    os.makedirs(cwd, exist_ok=True)
    p = subprocess.run([os.path.abspath(BIN), "part", os.path.abspath(BRACKET), "-q", "--layer-height", "4"], capture_output=True, text=True,
                       timeout=600, cwd=cwd)
    assert p.returncode == 0 and sorted(os.listdir(cwd)) == ["bracket.parts"], (p.stderr, os.listdir(cwd))
    assert os.path.exists(os.path.join(cwd, "bracket.parts", "summary.json"))


def check_bases(s, spacing, standoff, reach):
    """Recomputed from the summary and the results, apart from the code
    that placed them: bases pairwise >= spacing, each >= standoff from the
    footprint (every layer's cells), robot k standing at base k on every
    layer, every cell point within reach of its base."""
    from shapely.ops import unary_union
    bases = s["bases"]
    assert len(bases) == s["team"]["size"] <= s["team"]["fits"], (len(bases), s["team"])
    for i in range(len(bases)):
        for j in range(i + 1, len(bases)):
            assert math.dist(bases[i], bases[j]) >= spacing - 1e-6, (i, j, math.dist(bases[i], bases[j]))
    cells = []
    for r in s["layers"]:
        if not r.get("robots"):
            continue
        res = json.load(open(r["file"]))
        for c in res["cells"]:
            assert c["from"] == bases[c["robot"]], (r["index"], c["robot"], c["from"])
            assert max(math.dist(p, c["from"]) for p in cell_points(c)) <= reach + 1e-6, (r["index"], c["robot"])
            cells.append(shape(c["geometry"]))
    foot = unary_union(cells)
    from shapely.geometry import Point
    assert all(foot.distance(Point(b)) >= standoff - 1e-6 for b in bases), [foot.distance(Point(b)) for b in bases]


@test
def robots_stand_on_bases_that_fit():
    """Issue 30, 2: a part's team stands on bases planned once, outside the
    footprint by robot.standoff and robot.base_spacing apart; the team is
    capped by the bases that fit (the default arm: 200 mm apart, 100 mm
    out); a team that does not fit is refused; the bases are a --bases
    file."""
    s = summary_of(BRACKET, "--layer-height", "4")  # 80 x 50 mm
    assert s["team"]["fits"] == 3 and s["team"]["size"] <= 3 and len(s["team"]["curve"]) <= 3, s["team"]
    check_bases(s, 200, 100, 300)
    strip = summary_of(off_of(box(100, 20, 4), os.path.join(TMP, "strip.off")), "--layer-height", "2")
    wall = summary_of(off_of(tube(35, 33.5, 8, 8), os.path.join(TMP, "wall70.off")), "--layer-height", "2")
    for t in (strip, wall):
        assert 1 <= t["team"]["size"] <= t["team"]["fits"] <= 4, t["team"]
        check_bases(t, 200, 100, 300)
    rc, _, err = run("part", BRACKET, "-q", "-o", os.path.join(TMP, "big_team"), "--layer-height", "4", "--team", "8")
    assert rc == 2 and "team 8: only 3 bases fit around the part" in err, err
    close = summary_of(BRACKET, "--layer-height", "4", "--robot", "base_spacing=60,standoff=20")
    assert close["team"]["fits"] > 3, close["team"]
    check_bases(close, 60, 20, 300)
    path = write("planned_bases.json", s["bases"])  # the summary's bases as --bases: the same cells
    again = summary_of(BRACKET, "--layer-height", "4", "--bases", path)
    assert [r.get("robots") for r in again["layers"]] == [r.get("robots") for r in s["layers"]]
    assert again["makespan_s"] == s["makespan_s"], (again["makespan_s"], s["makespan_s"])
    mobile = summary_of(BRACKET, "--layer-height", "4", "--robot", "mobile=1")
    assert mobile["bases"] is None and mobile["team"]["fits"] is None, mobile["team"]


def valid(g):
    """g, or (when Clipper's rounding to its integer grid left a ring
    crossing itself, by a grid unit: 1/1024 mm) g repaired, which must
    change its area by no more than that."""
    if g.is_valid:
        return g
    h = g.buffer(0)
    assert abs(h.area - g.area) <= 1e-3 * max(1.0, g.length / 100), (g.area, h.area)
    return h


def check_schedule(res, clearance):
    """A result's schedule recomputed with shapely, apart from the code that
    built it: tasks of different robots running at once are >= clearance
    apart; a robot's tasks cover its cell (islands included) and never
    overlap in time; time_s is the makespan; the bound is the busiest
    robot's work.  Returns (makespan, lower bound)."""
    from shapely.ops import unary_union
    from shapely.geometry import LineString
    s = res["schedule"]
    tasks = s["tasks"]
    frm = {c["robot"]: c["from"] for c in res["cells"]}
    geo = [valid(shape(t["geometry"])) if t["geometry"] else None for t in tasks]
    eps = 1e-6
    for a in range(len(tasks)):
        for b in range(a + 1, len(tasks)):
            ta, tb = tasks[a], tasks[b]
            if ta["robot"] == tb["robot"]:
                continue
            if ta["start_s"] < tb["end_s"] - eps and tb["start_s"] < ta["end_s"] - eps:
                d = geo[a].distance(geo[b]) if geo[a] is not None else 0
                assert d >= clearance - 0.01, (a, b, d, ta["start_s"], tb["start_s"])
                if clearance > 0:  # the straight arms (where each stands -> its zone's centre) do not cross
                    arm = [LineString([frm[t["robot"]], (g.centroid.x, g.centroid.y)]) for t, g in ((ta, geo[a]), (tb, geo[b]))]
                    assert not arm[0].crosses(arm[1]), (a, b, ta["robot"], tb["robot"])
    by = {}
    for t, g in zip(tasks, geo):
        by.setdefault(t["robot"], []).append((t, g))
    for c in res["cells"]:
        mine = sorted(by[c["robot"]], key=lambda x: x[0]["start_s"])
        for (t0, _), (t1, _) in zip(mine, mine[1:]):
            assert t0["end_s"] <= t1["start_s"] + eps, (c["robot"], t0, t1)
        if mine[0][1] is not None:
            cell = unary_union([shape(c["geometry"])] + [shape(i["geometry"]) for i in c["islands"]])
            got = unary_union([g for _, g in mine])
            assert abs(got.area - cell.area) <= 1e-3 * cell.area + 1e-3, (c["robot"], got.area, cell.area)
            assert got.symmetric_difference(cell).area <= 1e-3 * cell.area + 1e-3, c["robot"]
    work = {r: sum(t["end_s"] - t["start_s"] for t, _ in v) for r, v in by.items()}
    assert abs(s["makespan_s"] - max(t["end_s"] for t in tasks)) < 1e-6 and abs(res["time_s"] - s["makespan_s"]) < 1e-6
    assert s["lower_bound_s"] >= max(work.values()) - 1e-6 * max(1, s["lower_bound_s"]), (s["lower_bound_s"], work)
    assert s["makespan_s"] >= s["lower_bound_s"] - 1e-6 and s["optimal"] == (s["makespan_s"] <= s["lower_bound_s"] * (1 + 1e-9))
    return s["makespan_s"], s["lower_bound_s"]


@test
def the_schedule_keeps_the_clearance():
    """Issue 30, 3: every layer's schedule, checked with shapely: tasks of
    different robots at the same moment are >= robot.clearance apart, each
    robot's tasks tile its cell one at a time; with clearance 0, every cell
    at once (today's times)."""
    seen = []
    for name in ("syn_H.json", "real_bunny_z045.json", "syn_plus.json", "syn_annulus.json"):
        layer = os.path.join(HERE, "..", "..", "examples", name)
        res = partition(layer)
        assert res["schedule"]["method"] == "list" and res["params"]["robot"]["clearance"] == 50, res["schedule"]["method"]
        seen.append((name,) + check_schedule(res, 50))
        free = partition(layer, "--robot", "clearance=0")
        assert free["schedule"]["method"] == "none" and free["schedule"]["optimal"]
        assert abs(free["time_s"] - max(c["time_s"] for c in free["cells"])) < 1e-9
        check_schedule(free, 0)
        wide = partition(layer, "--robot", "clearance=5")
        check_schedule(wide, 5)
    s = summary_of(BRACKET, "--layer-height", "8")
    for r in s["layers"]:
        if r.get("robots"):
            check_schedule(json.load(open(r["file"])), 50)
    print("     schedules (makespan / bound, s): " + ", ".join("%s %.0f/%.0f" % x for x in seen))


@test
def no_clearance_violation_on_the_corpus_or_a_real_part():
    """Issue 30's target, checked as the_schedule_keeps_the_clearance does:
    every corpus layer (the method's N, robots on the boundary) and every
    layer of libcgal-demo's bull planned at 100 mm (bases, the team's
    schedule), at the default 50 mm and at 20 mm."""
    layers = sorted(f for f in os.listdir(CORPUS) if f.endswith(".json"))
    for name in layers:
        for c in (50, 20):
            check_schedule(partition(os.path.join(CORPUS, name), "--robot", "clearance=%d" % c, "--generations", "20"), c)
    for c in (50, 20):
        s = summary_of(cgal_mesh("bull.off", 100.0), "--layer-height", "4", "--robot", "clearance=%d" % c)
        for r in s["layers"]:
            if r.get("robots"):
                check_schedule(json.load(open(r["file"])), c)
    print("     %d corpus layers and the bull's %d layers at 50 and 20 mm: no violation" % (len(layers), len(s["layers"])))


def seam_lines(res):
    from shapely.ops import unary_union
    cells = [shape(c["geometry"]) for c in res["cells"] if c["geometry"]]
    return unary_union([c.boundary for c in cells]).difference(unary_union(cells).boundary.buffer(0.05))


@test
def seams_do_not_stack():
    """Issue 31: a part's odd layers are partitioned with their seams moved
    (seam_stagger, 3 mm): on a 300 x 150 mm plate by 3 robots, little of
    layer 1's seams lies within 1 mm of layer 0's (all of it with
    --seam-stagger 0), the robots keep their cells (carried >= 0.9), and
    summary.seams reports the seams' length and area, as shapely finds them."""
    mesh = off_of(box(300, 150, 0.9), os.path.join(TMP, "seam_plate.off"))
    got = {}
    for stagger in ("3", "0"):
        s = summary_of(mesh, "--layer-height", "0.3", "--team", "3", "--seam-stagger", stagger)
        rows = [json.load(open(r["file"])) for r in s["layers"] if r.get("file")]
        lines = [seam_lines(r) for r in rows]
        got[stagger] = lines[1].intersection(lines[0].buffer(1.0)).length / lines[1].length
        length = sum(x.length for x in lines)
        assert abs(s["seams"]["length_mm"] - length) < 0.01 * length + 1, (s["seams"], length)
        assert abs(s["seams"]["area_mm2"] - 0.3 * length) < 0.01 * 0.3 * length + 1, (s["seams"], length)
        assert s["carried_median"] >= 0.9, s["carried_median"]
    assert got["3"] <= 0.3 and got["0"] >= 0.9, got
    print("     seams within 1 mm of the layer below's: %.3f staggered, %.3f stacked" % (got["3"], got["0"]))


print("robot: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
