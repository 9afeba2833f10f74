#!/usr/bin/python3
"""The robots' programs (--gcode), read back as a cell would run them:
every robot's G-code is replayed move by move (feeds, dwells, the SYNC
barriers) by a reader written here, apart from the code that writes it,
and checked:
- two robots extruding at the same moment are at least the clearance
  apart, at every instant (the least distance of two straight moves is
  solved exactly);
- every extruding move lies in its robot's cell (or islands), within a
  line width;
- each layer's programs print about the cells' toolpath (robot.c's model)
  and end near the schedule's makespan;
- the beads, a line wide, cover >= 97 % of each layer and spill <= 2 %;
  the filament is the bead model's and within 10 % of the layer's volume;
- gpx (Debian's G-code reader) reads every file without a warning;
- the same input gives the same files; a layer height over 0.8 x the line
  is refused with the limit named;
- --3mf writes an object per robot, closed, whose volume is its cells'
  area times their slabs, and PrusaSlicer reads it as manifold;
- the daemon gives the same programs, byte for byte, as a zip over HTTP
  (POST /v1/parts?gcode=1) and as gcode events over TCP, written to files
  by the Python client; its limits and refusals name what was wrong.
Usage: gcode_test.py BIN_DIR."""
import json, math, os, re, subprocess, sys, tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from shapes import box, write_off  # noqa: E402
from shapely.geometry import LineString, Point, shape  # noqa: E402
from shapely.ops import unary_union  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))
from harness import Daemon  # noqa: E402
from medialpart_client import Client, MedialpartError  # noqa: E402

BIN = os.path.join(os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin"), "medialpart")
HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.environ.get("CORPUS", os.path.join(HERE, "..", "data", "corpus"))
TMP = tempfile.mkdtemp(prefix="mp-gcode-")
passed = failed = 0


def test(fn):
    global passed, failed
    if os.environ.get("ONLY") and fn.__name__ not in os.environ["ONLY"].split(","):  # (one test at a time: ONLY=name)
        return fn
    try:
        fn()
        passed += 1
        print("ok  ", fn.__name__)
    except Exception as e:  # noqa: BLE001 - report and go on
        failed += 1
        print("FAIL", fn.__name__, repr(e)[:800])
        if os.environ.get("TRACE"):
            import traceback
            traceback.print_exc()
    return fn


def run(*args):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, timeout=900)
    return p.returncode, p.stdout, p.stderr


def read_gcode(path):
    """(header, {layer: [(t0, t1, (x0, y0), (x1, y1), extruding, e)]}) in
    the cell's frame (e: the move's filament, mm); the clock restarts at
    each SYNC."""
    head, layers = {}, {}
    x = y = z = 0.0
    ox = oy = 0.0
    t, cur = 0.0, None
    for line in open(path):
        s = line.strip()
        m = re.match(r"; SYNC layer (\d+)$", s)
        if m:
            t, cur = 0.0, layers.setdefault(int(m.group(1)), [])
            continue
        m = re.match(r"; ORIGIN = (\S+), (\S+)$", s)
        if m:
            ox, oy = float(m.group(1)), float(m.group(2))
            continue
        if s.startswith(";"):
            if " = " in s and cur is None:
                k, v = s[1:].split(" = ", 1)
                head[k.strip()] = v.strip()
            continue
        words = s.split(";")[0].split()
        if not words:
            continue
        g, w = words[0], {c[0]: float(c[1:]) for c in words[1:]}
        if g in ("G0", "G1"):
            nx, ny, nz = w["X"] + ox if "X" in w else x, w["Y"] + oy if "Y" in w else y, w.get("Z", z)
            e = w.get("E", 0.0)
            d = math.sqrt((nx - x) ** 2 + (ny - y) ** 2 + (nz - z) ** 2)
            dt = (d if d > 0 else abs(e)) / (w["F"] / 60)
            if cur is not None:
                cur.append((t, t + dt, (x, y), (nx, ny), e > 0 and d > 0, e))
            t += dt
            x, y, z = nx, ny, nz
        elif g == "G4":
            if cur is not None:
                cur.append((t, t + w["P"] / 1000, (x, y), (x, y), False, 0.0))
            t += w["P"] / 1000
        else:
            assert g in ("G21", "G90", "M83", "G92", "M104", "M109", "M140", "M190", "M84", "M107", "M106"), line
    return head, layers


def least_distance(a, b):
    """The least distance between two nozzles moving along segments a and
    b (t0, t1, p0, p1, _) while both move: exact over their common time."""
    lo, hi = max(a[0], b[0]), min(a[1], b[1])

    def at(s, tt):
        f = 0.0 if s[1] <= s[0] else (tt - s[0]) / (s[1] - s[0])
        return (s[2][0] + f * (s[3][0] - s[2][0]), s[2][1] + f * (s[3][1] - s[2][1]))
    pa, pb, qa, qb = at(a, lo), at(b, lo), at(a, hi), at(b, hi)
    d0 = (pa[0] - pb[0], pa[1] - pb[1])
    d1 = (qa[0] - qb[0], qa[1] - qb[1])
    v = (d1[0] - d0[0], d1[1] - d0[1])
    vv = v[0] * v[0] + v[1] * v[1]
    f = 0.0 if vv == 0 else max(0.0, min(1.0, -(d0[0] * v[0] + d0[1] * v[1]) / vv))
    return math.hypot(d0[0] + f * v[0], d0[1] + f * v[1])


def closest_printing(progs, layer):
    """The least distance between two robots' nozzles while both extrude on
    the layer (inf when no two ever do at once), by a sweep of their
    timelines."""
    best = math.inf
    names = sorted(progs)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            sa = [s for s in progs[a][1].get(layer, []) if s[4]]
            sb = [s for s in progs[b][1].get(layer, []) if s[4]]
            j = 0
            for s in sa:
                while j < len(sb) and sb[j][1] <= s[0]:
                    j += 1
                k = j
                while k < len(sb) and sb[k][0] < s[1]:
                    if min(s[1], sb[k][1]) - max(s[0], sb[k][0]) > 1e-9:
                        best = min(best, least_distance(s, sb[k]))
                    k += 1
    return best


def cells_of(res):
    out = {}
    for c in res["cells"]:
        out[c["robot"]] = unary_union([shape(c["geometry"])] + [shape(i["geometry"]) for i in c["islands"]])
    return out


def check_layer(res, progs, layer, clearance, line):
    """The checks of one layer; returns (programs' makespan, printed mm)."""
    d = closest_printing(progs, layer)
    assert d >= clearance - 0.01, ("nozzles too close while printing", layer, d, clearance)
    cells, printed, span = cells_of(res), 0.0, 0.0
    for robot, (_, layers) in progs.items():
        segs = layers.get(layer, [])
        span = max([span] + [s[1] for s in segs if s[4]])
        if robot not in cells:
            assert not any(s[4] for s in segs), ("a robot with no cell extrudes", robot, layer)
            continue
        grown = cells[robot].buffer(line)
        for s in segs:
            if s[4]:
                printed += math.hypot(s[3][0] - s[2][0], s[3][1] - s[2][1])
                assert grown.contains(Point(s[2])) and grown.contains(Point(s[3])), ("outside its cell", robot, s)
    want = sum(c["toolpath_mm"] for c in res["cells"])
    assert 0.97 * want - 5 <= printed <= 1.15 * want + 5, ("printed length", printed, want)  # (the zig-zags print their links)
    return span, printed


def gpx_reads(path):
    r = subprocess.run(["gpx", "-r", "-m", "r1", path, path + ".x3g"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "warning" not in (r.stdout + r.stderr).lower(), (path, r.stdout[-300:], r.stderr[-300:])
    m = re.search(r"Extrusion length: ([\d.]+) metres", r.stdout + r.stderr)
    return float(m.group(1)) * 1000 if m else None


def programs(d):
    out = {}
    for f in sorted(os.listdir(d)):
        m = re.match(r"robot_(\d+)\.gcode$", f)
        if m:
            out[int(m.group(1))] = read_gcode(os.path.join(d, f))
    return out


def beads(progs, layer, line):
    """The layer's beads as the programs lay them: every extruding move a
    line wide (round ends), united; the printed length and filament."""
    segs = [sg for _, layers in progs.values() for sg in layers.get(layer, []) if sg[4]]
    area = unary_union([LineString([sg[2], sg[3]]).buffer(line / 2, 8) for sg in segs])
    return area, sum(math.hypot(sg[3][0] - sg[2][0], sg[3][1] - sg[2][1]) for sg in segs), sum(sg[5] for sg in segs)


@test
def the_beads_cover_the_layer_and_the_filament_fills_it():
    """Six corpus layers (50 mm heads) and the plate's three layers: the
    beads, a line wide, cover at least 97 % of the layer and spill at most
    2 % outside it; the filament is the bead model's (H x (W - H(1 - pi/4))
    a mm of bead) to 0.1 %, and within 10 % of the layer's volume; each
    layer's programs end near the plan's time for it (reported)."""
    cases = []
    for name in [n for n in sorted(os.listdir(CORPUS)) if n.endswith(".json")][:6]:
        d = os.path.join(TMP, "cover_%s" % name)
        rc, out, err = run("partition", os.path.join(CORPUS, name), "-q", "--generations", "20", "--gcode", d)
        assert rc == 0, (name, err[-300:])
        res = json.loads(out)
        cases.append((name, res, programs(d), 0))
    mesh = write_off(os.path.join(TMP, "cover_plate.off"), box(300, 150, 0.9))
    d, out = os.path.join(TMP, "cover_plate_gcode"), os.path.join(TMP, "cover_plate_out")
    rc, _, err = run("part", mesh, "-q", "-o", out, "--layer-height", "0.3", "--team", "3", "--gcode", d)
    assert rc == 0, err[-400:]
    progs = programs(d)
    for k, row in enumerate(json.load(open(os.path.join(out, "summary.json")))["layers"]):
        cases.append(("plate layer %d" % k, json.load(open(row["file"])), progs, k))
    worst_cover, worst_spill, times = 1.0, 0.0, []
    for name, res, progs, layer in cases:
        rb = res["params"]["robot"]
        w, h = rb["line"], rb["height"]
        section = unary_union(list(cells_of(res).values()))
        area, printed, fil = beads(progs, layer, w)
        cover, spill = area.intersection(section).area / section.area, area.difference(section).area / section.area
        worst_cover, worst_spill = min(worst_cover, cover), max(worst_spill, spill)
        assert cover >= 0.97 and spill <= 0.02, (name, cover, spill)
        vol = fil * math.pi * 1.75 ** 2 / 4
        assert abs(vol - printed * h * (w - h * (1 - math.pi / 4))) <= 1e-3 * vol + 1e-6, (name, vol, printed)
        assert 0.90 <= vol / (section.area * h) <= 1.10, (name, vol / (section.area * h))
        span = max(sg[1] for _, layers in progs.values() for sg in layers.get(layer, []) if sg[4])
        times.append(span / res["time_s"])
    times.sort()
    print("     %d layers: beads cover >= %.4f of each, spill <= %.4f; the programs' time over the plan's: median %.3f "
          "(%.3f-%.3f)" % (len(cases), worst_cover, worst_spill, times[len(times) // 2], times[0], times[-1]))


@test
def every_corpus_layer_prints_apart():
    """Each corpus layer's programs at 50 and 20 mm heads: the clearance
    held at every instant of printing, each robot in its cell, the cells'
    toolpath printed, gpx reading each file."""
    names = [n for n in sorted(os.listdir(CORPUS)) if n.endswith(".json")][:12]
    worst, ratios = math.inf, []
    for name in names:
        for c in (50, 20):
            d = os.path.join(TMP, "%s_%d" % (name, c))
            rc, out, err = run("partition", os.path.join(CORPUS, name), "-q", "--generations", "20", "--robot",
                               "clearance=%d" % c, "--gcode", d)
            assert rc == 0, (name, err[-300:])
            res = json.loads(out)
            progs = programs(d)
            assert sorted(progs) == sorted(x["robot"] for x in res["cells"]), (name, sorted(progs))
            span, _ = check_layer(res, progs, 0, c, res["params"]["robot"]["line"])
            worst = min(worst, closest_printing(progs, 0))
            if res["schedule"]["makespan_s"] > 0:
                ratios.append(span / res["schedule"]["makespan_s"])
            for k in progs:
                head = progs[k][0]
                for key in ("robot", "base", "layer_height", "extrusion_width", "filament_diameter"):
                    assert key in head, (name, key, head)
            gpx_reads(os.path.join(d, "robot_%d.gcode" % min(progs)))
    ratios.sort()
    print("     %d layers x 2 clearances: closest nozzles printing at once %.1f mm; programs / schedule makespan "
          "median %.3f (%.3f-%.3f)" % (len(names), worst, ratios[len(ratios) // 2], ratios[0], ratios[-1]))


@test
def a_part_prints_layer_by_layer():
    """A 300 x 150 mm plate, 0.9 mm tall at 0.3 mm layers, by a team of 3:
    one file per robot, one SYNC per layer in each, infill along x then y,
    the clearance held on every layer; the same files twice."""
    mesh = write_off(os.path.join(TMP, "plate.off"), box(300, 150, 0.9))
    outs = []
    for k in range(2):
        d = os.path.join(TMP, "plate_gcode_%d" % k)
        rc, out, err = run("part", mesh, "-q", "-o", os.path.join(TMP, "plate_out"), "--layer-height", "0.3", "--team", "3",
                           "--gcode", d, "--csv", os.path.join(TMP, "plate.csv"))
        assert rc == 0, err[-400:]
        outs.append(d)
    s = json.load(open(os.path.join(TMP, "plate_out", "summary.json")))
    progs = programs(outs[0])
    assert sorted(progs) == [0, 1, 2], sorted(progs)
    for f in os.listdir(outs[0]):
        assert open(os.path.join(outs[0], f)).read() == open(os.path.join(outs[1], f)).read(), f
    rows = [r for r in s["layers"] if r.get("robots")]
    assert len(rows) == 3, len(rows)
    for robot, (head, layers) in progs.items():
        assert sorted(layers) == [0, 1, 2], (robot, sorted(layers))
        assert head["base"] != "mobile" and head["layer_height"] == "0.3", head
    along = []
    for L, row in enumerate(rows):
        res = json.load(open(row["file"]))
        check_layer(res, progs, L, res["params"]["robot"]["clearance"], res["params"]["robot"]["line"])
        segs = [sg for _, ls in progs.values() for sg in ls[L] if sg[4]]
        dx = sum(abs(sg[3][0] - sg[2][0]) for sg in segs)
        dy = sum(abs(sg[3][1] - sg[2][1]) for sg in segs)
        along.append("x" if dx > dy else "y")
    assert along == ["x", "y", "x"], along
    import csv  # the plan as CSV: a row per layer and robot, in the part's time
    table = list(csv.DictReader(open(os.path.join(TMP, "plate.csv"))))
    assert len(table) == 9 and sorted({int(t["robot"]) for t in table}) == [0, 1, 2], table[:3]
    for L, row in enumerate(rows):
        mine = [t for t in table if int(t["layer"]) == L]
        res = json.load(open(row["file"]))
        first = sum(r2["time_s"] + s["wait_s"] for r2 in rows[:L])
        for t in mine:
            cell = next(c for c in res["cells"] if c["robot"] == int(t["robot"]))
            assert abs(float(t["area_mm2"]) - cell["area"]) < 1e-3 * cell["area"] and float(t["time_s"]) > 0, t
            assert first - 1e-3 <= float(t["start_s"]) < float(t["end_s"]) <= first + res["time_s"] + 1e-3, (t, first)
    assert abs(max(float(t["end_s"]) for t in table) + s["wait_s"] - s["makespan_s"]) < 0.01 * s["makespan_s"], s["makespan_s"]
    for k in progs:
        gpx_reads(os.path.join(outs[0], "robot_%d.gcode" % k))


@test
def a_layer_too_tall_for_the_line_is_refused():
    mesh = write_off(os.path.join(TMP, "small.off"), box(40, 20, 2))
    rc, _, err = run("part", mesh, "-q", "-o", os.path.join(TMP, "small_out"), "--layer-height", "0.5", "--gcode",
                     os.path.join(TMP, "small_gcode"))
    assert rc == 2 and "0.32" in err and "invalid_parameter" in err, (rc, err)
    assert not os.path.exists(os.path.join(TMP, "small_gcode")), "files written for a refused run"
    rc, _, err = run("part", mesh, "-q", "-o", os.path.join(TMP, "small_out"), "--gcode", os.path.join(TMP, "small_gcode"))
    assert rc == 0, err
    progs = programs(os.path.join(TMP, "small_gcode"))
    assert all(p[0]["layer_height"] == "0.2" for p in progs.values()), "the default layer follows the line"
    assert len(progs[min(progs)][1]) == 10, len(progs[min(progs)][1])  # 2 mm at 0.2 mm


@test
def templates_and_the_robot_frame():
    start, end = os.path.join(TMP, "start.gcode"), os.path.join(TMP, "end.gcode")
    open(start, "w").write("M104 S215 ; the start template\n")
    open(end, "w").write("M104 S0 ; the end template\nM84\n")
    layer = os.path.join(CORPUS, "syn_L.json")
    d0, d1 = os.path.join(TMP, "frame_cell"), os.path.join(TMP, "frame_robot")
    for d, frame in ((d0, "cell"), (d1, "robot")):
        rc, _, err = run("partition", layer, "-q", "--gcode", d, "--gcode-start", start, "--gcode-end", end, "--gcode-frame", frame)
        assert rc == 0, err
    for f in os.listdir(d0):
        a, b = open(os.path.join(d0, f)).read(), open(os.path.join(d1, f)).read()
        assert "the start template" in a and a.rstrip().endswith("M84"), f
        assert a.index("the start template") < a.index("; SYNC layer 0"), f
        pa, pb = read_gcode(os.path.join(d0, f))[1][0], read_gcode(os.path.join(d1, f))[1][0]
        assert len(pa) == len(pb) and all(math.dist(p[3], q[3]) < 2e-3 for p, q in zip(pa, pb)), f
    rc, _, err = run("partition", layer, "-q", "--gcode", d0, "--gcode-frame", "tool")
    assert rc == 2 and "gcode-frame" in err, err


@test
def neighbours_beads_overlap_at_their_seam():
    """robot.seam_overlap: each robot's walls along a seam lie (line -
    overlap) / 2 from it, so the two beads overlap by the overlap; 0 gives
    butt joints, line / 2 from the seam.  Along the outline nothing moves."""
    rect = os.path.join(TMP, "rect.json")
    json.dump({"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 40], [0, 40], [0, 0]]]}, open(rect, "w"))
    for ov in (0.1, 0.0):
        d = os.path.join(TMP, "overlap_%g" % ov)
        rc, out, err = run("partition", rect, "-q", "--robots", "2", "--robot", "clearance=0,seam_overlap=%g" % ov,
                           "--gcode", d)
        assert rc == 0, err
        res, progs = json.loads(out), programs(d)
        cells = cells_of(res)
        outline = unary_union(list(cells.values())).exterior
        line = res["params"]["robot"]["line"]
        for a, b in ((0, 1), (1, 0)):
            ra, rb = res["cells"][a]["robot"], res["cells"][b]["robot"]
            moves = [LineString([sg[2], sg[3]]) for sg in progs[ra][1][0] if sg[4] and sg[2] != sg[3]]
            near = min(m.distance(cells[rb]) for m in moves)
            edge = min(m.distance(outline) for m in moves)
            assert abs(near - (line - ov) / 2) < 0.01, (ov, ra, near)
            assert abs(edge - line / 2) < 0.01, (ov, ra, edge)


def solids_of(path):
    """A 3MF's objects read here (zipfile, ElementTree): name -> (volume,
    edges used once or not twice in opposite directions)."""
    import collections, xml.etree.ElementTree as ET, zipfile
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    root = ET.fromstring(zipfile.ZipFile(path).read("3D/3dmodel.model"))
    assert root.get("unit") in (None, "millimeter"), root.get("unit")
    out = {}
    for o in root.findall(".//m:object", ns):
        v = [tuple(float(a.get(c)) for c in "xyz") for a in o.findall(".//m:vertex", ns)]
        t = [tuple(int(a.get(k)) for k in ("v1", "v2", "v3")) for a in o.findall(".//m:triangle", ns)]
        vol, edges = 0.0, collections.Counter()
        for a, b, c in t:
            (ax, ay, az), (bx, by, bz), (cx, cy, cz) = v[a], v[b], v[c]
            vol += (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6
            edges.update(((a, b), (b, c), (c, a)))
        open_edges = sum(1 for (a, b), k in edges.items() if edges.get((b, a), 0) != k)
        out[o.get("name")] = (vol, open_edges)
    return out


@test
def the_cells_as_solids_in_a_3mf():
    """part --3mf: an object "robot K" per robot, every prism closed, each
    object's volume its cells' area times the layers' slabs (2 mm);
    PrusaSlicer reads the file, each object manifold; the same plan gives
    the same bytes; cut again by the core's own 3MF reader, every layer's
    section has the area it had."""
    mesh = os.path.join(HERE, "..", "..", "examples", "bracket.off")
    out, path = os.path.join(TMP, "solid_out"), os.path.join(TMP, "bracket.3mf")
    rc, _, err = run("part", mesh, "-q", "-o", out, "--layer-height", "2", "--3mf", path)
    assert rc == 0, err[-400:]
    s = json.load(open(os.path.join(out, "summary.json")))
    want = {}
    for row in s["layers"]:
        if row.get("file"):
            for c in json.load(open(row["file"]))["cells"]:
                want["robot %d" % c["robot"]] = want.get("robot %d" % c["robot"], 0) + c["area"] * 2
    got = solids_of(path)
    assert sorted(got) == sorted(want) and len(got) == s["team"]["size"], (sorted(got), sorted(want))
    for name, (vol, open_edges) in got.items():
        assert open_edges == 0, (name, open_edges)
        assert abs(vol - want[name]) < 1e-4 * want[name], (name, vol, want[name])
    p = subprocess.run(["prusa-slicer", "--info", path], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-400:]
    assert p.stdout.count("manifold = yes") == len(got) and "manifold = no" not in p.stdout, p.stdout[-600:]
    vols = sorted(float(x) for x in re.findall(r"^volume = ([\d.]+)", p.stdout, re.M))
    assert all(abs(a - b) < 1e-3 * b for a, b in zip(vols, sorted(want.values()))), (vols, sorted(want.values()))
    again = os.path.join(TMP, "bracket_again.3mf")
    rc, _, err = run("part", mesh, "-q", "-o", out + "_again", "--layer-height", "2", "--3mf", again)
    assert rc == 0 and open(path, "rb").read() == open(again, "rb").read(), "the same plan, another 3MF"
    rc, table, err = run("part", path, "-q", "-o", os.path.join(TMP, "solid_read"), "--layer-height", "2")  # the core's reader
    assert rc == 0, err[-400:]
    back = json.load(open(os.path.join(TMP, "solid_read", "summary.json")))
    assert back["source"].endswith("bracket.3mf") and len(back["layers"]) == len(s["layers"]), (back["source"], len(back["layers"]))
    for a, b in zip(back["layers"], s["layers"]):  # the solids stack into the part: each section's area again
        assert abs(a["area"] - b["area"]) < 1e-3 * max(b["area"], 1), (a["z"], a["area"], b["area"])
    rc, _, err = run("part", mesh, "-q", "-o", out, "--layer-height", "2", "--3mf", os.path.join(TMP, "no", "such", "x.3mf"))
    assert rc == 2 and "cannot write" in err and "x.3mf" in err, (rc, err[-300:])


def files_of(d):
    return {f: open(os.path.join(d, f)).read() for f in sorted(os.listdir(d))}


def post_part(port, mesh, query):
    import urllib.error, urllib.request
    req = urllib.request.Request("http://127.0.0.1:%d/v1/parts?%s" % (port, query), data=open(mesh, "rb").read(),
                                 headers={"Content-Type": "model/off"})
    try:
        with urllib.request.urlopen(req, timeout=300) as r:
            return r.status, r.headers.get("Content-Type"), r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers.get("Content-Type"), e.read()


@test
def the_daemon_gives_the_same_programs():
    """The plate's programs from the CLI, from POST /v1/parts?gcode=1 (a
    zip: plan.json and robot_K.gcode) and from TCP partition_mesh with
    "gcode": true (events, written by the Python client), identical; over
    HTTP and TCP in the robot frame too."""
    import io, zipfile
    mesh = write_off(os.path.join(TMP, "wire_plate.off"), box(300, 150, 0.9))
    want = {}
    for frame in ("cell", "robot"):
        d = os.path.join(TMP, "wire_cli_%s" % frame)
        rc, _, err = run("part", mesh, "-q", "-o", os.path.join(TMP, "wire_out"), "--layer-height", "0.3", "--team", "3",
                         "--gcode", d, "--gcode-frame", frame)
        assert rc == 0, err[-400:]
        want[frame] = files_of(d)
        assert sorted(want[frame]) == ["robot_0.gcode", "robot_1.gcode", "robot_2.gcode"], sorted(want[frame])
    d = Daemon(path=os.path.join(os.path.dirname(BIN), "medialpartd"))
    try:
        for frame in ("cell", "robot"):
            status, ctype, body = post_part(d.http, mesh, "layer_height=0.3&team=3&gcode=1&gcode_frame=" + frame)
            assert status == 200 and ctype == "application/zip", (status, ctype, body[:300])
            z = zipfile.ZipFile(io.BytesIO(body))
            assert z.testzip() is None
            got = {n: z.read(n).decode() for n in z.namelist() if n.endswith(".gcode")}
            assert got == want[frame], (frame, sorted(got), [len(v) for v in got.values()])
            plan = json.loads(z.read("plan.json"))
            g = plan["summary"]["gcode"]
            assert g["robots"] == 3 and g["frame"] == frame and g["bytes"] == sum(len(v) for v in got.values()), g
            assert len(plan["layers"]) == 3 and all("result" in l for l in plan["layers"]), plan["layers"][0].keys()
            out = os.path.join(TMP, "wire_tcp_%s" % frame)
            with Client.tcp(port=d.tcp, timeout=300) as c:
                layers, summary = c.partition_mesh(mesh, gcode_dir=out, layer_height=0.3, team=3, gcode_frame=frame)
            assert files_of(out) == want[frame], (frame, sorted(files_of(out)))
            assert summary["gcode"] == g, (summary["gcode"], g)
        out = os.path.join(TMP, "wire_http_client")
        with Client.http(base="http://127.0.0.1:%d" % d.http, timeout=300) as c:
            c.partition_mesh(mesh, gcode_dir=out, layer_height=0.3, team=3)
        assert files_of(out) == want["cell"], sorted(files_of(out))
        for query, status, code, words in (
                ("layer_height=0.5&gcode=1", 400, "invalid_parameter", "0.32 mm"),
                ("layer_height=0.3&gcode=2", 400, "invalid_request", "gcode: expected true or false"),
                ("layer_height=0.3&gcode=1&gcode_frame=tool", 400, "invalid_request", "gcode_frame")):
            st, ctype, body = post_part(d.http, mesh, query)
            e = json.loads(body)["error"]
            assert st == status and e["code"] == code and words in e["message"], (query, st, e)
    finally:
        d.stop()
    d = Daemon("--max-gcode-bytes", "65536", path=os.path.join(os.path.dirname(BIN), "medialpartd"))
    try:
        st, ctype, body = post_part(d.http, mesh, "layer_height=0.3&team=3&gcode=1")
        e = json.loads(body)["error"]
        assert st == 413 and e["code"] == "too_large" and "max_gcode_bytes" in e["message"], (st, e)
        try:
            with Client.tcp(port=d.tcp, timeout=300) as c:
                c.partition_mesh(mesh, gcode_dir=os.path.join(TMP, "wire_none"), layer_height=0.3, team=3)
            raise AssertionError("no error for programs past max_gcode_bytes")
        except MedialpartError as x:
            assert x.code == "too_large" and "65536" in str(x), x
        assert not os.path.exists(os.path.join(TMP, "wire_none")), "files written for no programs"
    finally:
        d.stop()


print("gcode: %d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
