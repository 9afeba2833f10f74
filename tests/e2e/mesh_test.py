#!/usr/bin/python3
"""End-to-end tests of whole parts from meshes: `medialpart part MODEL`
on meshes built here (a frame with a square through-hole beside a block:
two parts, one hole, known areas) written as binary and ASCII STL, OBJ and
OFF; layer areas against the exact ones, parts and holes, summary.json;
bad meshes each with its code; `partition` pointing a mesh to `part`.
Usage: mesh_test.py BIN_DIR.  Last line: "mesh: N passed, M failed"."""
import json, os, struct, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from harness import Daemon  # noqa: E402
from report import done, test  # noqa: E402

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
CLI = os.path.join(BIN, "medialpart")
T = tempfile.mkdtemp()


def prism(outer, inner, h):
    """Triangles of a prism of height h over the region between the square
    rings outer and inner (4 corners each, counter-clockwise), or a solid
    box when inner is None."""
    tris = []
    if inner is None:
        bot = [(x, y, 0) for x, y in outer]
        top = [(x, y, h) for x, y in outer]
        tris += [(bot[0], bot[2], bot[1]), (bot[0], bot[3], bot[2]), (top[0], top[1], top[2]), (top[0], top[2], top[3])]
    else:
        for k in range(4):
            o0, o1, i0, i1 = outer[k], outer[(k + 1) % 4], inner[k], inner[(k + 1) % 4]
            for z, up in ((0, False), (h, True)):
                a, b, c, d = (o0 + (z,)), (o1 + (z,)), (i1 + (z,)), (i0 + (z,))
                quad = [(a, b, c), (a, c, d)] if up else [(a, c, b), (a, d, c)]
                tris += quad
        for k in range(4):  # inner walls face inwards (towards the hole)
            p, q = inner[k], inner[(k + 1) % 4]
            tris += [(q + (0,), p + (0,), p + (h,)), (q + (0,), p + (h,), q + (h,))]
    for k in range(4):
        p, q = outer[k], outer[(k + 1) % 4]
        tris += [(p + (0,), q + (0,), q + (h,)), (p + (0,), q + (h,), p + (h,))]
    return tris


def box(x, y, z):
    return prism([(0, 0), (x, 0), (x, y), (0, y)], None, z)


FRAME = prism([(0, 0), (40, 0), (40, 30), (0, 30)], [(15, 10), (25, 10), (25, 20), (15, 20)], 10)
BLOCK = prism([(50, 0), (60, 0), (60, 10), (50, 10)], None, 10)
TRIS = FRAME + BLOCK
AREA = 40 * 30 - 10 * 10 + 10 * 10  # per layer, mm^2


def write_stl_binary(path, tris):
    with open(path, "wb") as f:
        f.write(b"medialpart test mesh".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0))
            for p in t:
                f.write(struct.pack("<3f", *p))
            f.write(b"\0\0")


def write_stl_ascii(path, tris):
    with open(path, "w") as f:
        f.write("solid test\n")
        for t in tris:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for p in t:
                f.write("   vertex %r %r %r\n" % p)
            f.write("  endloop\n endfacet\n")
        f.write("endsolid test\n")


def indexed(tris):
    pts, index, faces = [], {}, []
    for t in tris:
        face = []
        for p in t:
            if p not in index:
                index[p] = len(pts)
                pts.append(p)
            face.append(index[p])
        faces.append(face)
    return pts, faces


def write_obj(path, tris):
    pts, faces = indexed(tris)
    with open(path, "w") as f:
        f.write("# test\n")
        for p in pts:
            f.write("v %r %r %r\n" % p)
        for fc in faces:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in fc))


def write_off(path, tris):
    pts, faces = indexed(tris)
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(pts), len(faces)))
        for p in pts:
            f.write("%r %r %r\n" % p)
        for fc in faces:
            f.write("3 %d %d %d\n" % tuple(fc))


def part(*args):
    return subprocess.run([CLI, "part", "-q", *args], capture_output=True, text=True, timeout=300)


FAST = ["--samples", "300", "--population", "8", "--generations", "3", "--no-refine"]


@test
def every_format_gives_the_same_layers():
    counts = None
    for name, writer in (("b.stl", write_stl_binary), ("a.stl", write_stl_ascii), ("m.obj", write_obj),
                         ("m.off", write_off)):
        path = os.path.join(T, name)
        writer(path, TRIS)
        out = os.path.join(T, "out_" + name.replace(".", "_"))
        r = part(path, "-o", out, "--layer-height", "2.5", *FAST)
        assert r.returncode == 0, (name, r.stderr)
        s = json.load(open(os.path.join(out, "summary.json")))
        assert [round(l["z"], 9) for l in s["layers"]] == [1.25, 3.75, 6.25, 8.75], s["layers"]
        for l in s["layers"]:
            assert abs(l["area"] - AREA) <= 1e-3 * AREA and l["parts"] == 2 and l["robots_wanted"] >= 2, l
            assert 1 <= l["robots"] <= l["robots_wanted"], l  # (the bodies that fit around a 60 mm part: fewer)
            res = json.load(open(l["file"]))
            assert res["layer"]["parts"] == 2 and res["layer"]["rings"] == 3 and abs(res["layer"]["z"] - l["z"]) < 1e-12
        got = [l["robots"] for l in s["layers"]]
        assert s["robots_max"] == max(got)
        import xml.dom.minidom
        svg = xml.dom.minidom.parse(os.path.join(out, "part.svg"))  # the plot and the layers' pictures
        assert len(svg.getElementsByTagName("polyline")) == 3 and len(svg.getElementsByTagName("svg")) == 1 + 4
        texts = [t.firstChild.data for t in svg.getElementsByTagName("text") if t.firstChild and t.parentNode.tagName == "svg"
                 and t.parentNode.parentNode == svg]
        assert [t for t in texts if t.startswith("z = ")] == ["z = %.2f mm: %d robots" % (l["z"], l["robots"])
                                                              for l in s["layers"]], texts  # (2.5 mm layers from 1.25)
        assert any(t.endswith("mm (every layer above at this scale)") for t in texts), texts
        assert "planned (the plan line): %.0f s = %.2f h" % (s["makespan_s"], s["makespan_s"] / 3600) in texts, texts
        scales = {g.getAttribute("transform") for g in svg.getElementsByTagName("g") if g.parentNode.parentNode == svg}
        boxes = [v.getAttribute("viewBox").split() for v in svg.getElementsByTagName("svg")[1:]]
        px_per_mm = {round(float(t.split("scale(")[1].rstrip(")")) * 800 / float(b[2]), 3) for t, b in zip(sorted(
            scales, key=lambda t: float(t.split("(")[1].split()[0])), boxes)}
        assert len(px_per_mm) == 1, px_per_mm  # every layer's picture at one scale
        counts = counts or got
        assert got == counts, (name, got, counts)  # same geometry, same robots whatever the format


@test
def explicit_heights_axis_and_empty_layers():
    path = os.path.join(T, "b.stl")
    out = os.path.join(T, "out_z")
    r = part(path, "-o", out, "--z", "5,20", *FAST)
    assert r.returncode == 0, r.stderr
    s = json.load(open(os.path.join(out, "summary.json")))
    assert s["layers"][0]["robots_wanted"] >= 2 and s["layers"][1].get("empty") and s["layers"][1]["robots"] == 0, s
    r = part(path, "-o", os.path.join(T, "out_x"), "--axis", "x", "--z", "20", *FAST)
    assert r.returncode == 0, r.stderr
    l = json.load(open(os.path.join(T, "out_x", "summary.json")))["layers"][0]
    assert abs(l["area"] - (30 * 10 - 10 * 10)) < 1e-3 and l["parts"] == 2, l  # the frame cut across: two bars


@test
def bad_meshes_have_their_own_codes():
    open_mesh = os.path.join(T, "open.stl")
    write_stl_binary(open_mesh, TRIS[:-1])
    trunc = os.path.join(T, "trunc.stl")
    data = open(os.path.join(T, "b.stl"), "rb").read()
    open(trunc, "wb").write(data[:84 + 50 * 10 + 7])
    empty = os.path.join(T, "empty.off")
    open(empty, "w").write("OFF\n0 0 0\n")
    text = os.path.join(T, "notes.obj")
    open(text, "w").write("v 1 2\nthis is not a mesh\n")
    for path, code in ((trunc, "invalid_mesh"), (empty, "invalid_mesh"), (text, "invalid_mesh")):
        r = part(path, "-o", os.path.join(T, "bad"))
        assert r.returncode == 2 and ("medialpart: %s:" % code) in r.stderr, (path, r.returncode, r.stderr)
    # a mesh with a hole (one triangle missing) is cut as slicers cut it: the gaps closed, a warning, exit 0
    r = part(open_mesh, "-o", os.path.join(T, "open_out"), "--layer-height", "2.5", *FAST)
    assert r.returncode == 0 and "layers repaired" in r.stderr, (r.returncode, r.stderr)
    s = json.load(open(os.path.join(T, "open_out", "summary.json")))
    fixed = [l for l in s["layers"] if l.get("repaired")]
    assert fixed and all(l["repaired"]["gaps_closed"] >= 1 and l.get("robots") for l in fixed), s["layers"]
    assert s["repaired_layers"] == len(fixed)
    assert all(l["area"] == 1200 for l in s["layers"]), [l["area"] for l in s["layers"]]  # nothing lost
    # a side missing altogether (a 40 mm gap, wider than 2 % of the section): each cut closes on its chord
    wall = [t for t in TRIS if not all(p[1] == 0 and p[0] <= 40 for p in t)]
    write_stl_binary(os.path.join(T, "no_side.stl"), wall)
    r = part(os.path.join(T, "no_side.stl"), "-o", os.path.join(T, "no_side"), "--layer-height", "2.5", *FAST)
    rows = json.load(open(os.path.join(T, "no_side", "summary.json")))["layers"]
    assert r.returncode == 0 and all(l["area"] == 1200 and l["repaired"]["gaps_closed"] == 1 for l in rows), rows
    # two boxes that overlap (the mesh crosses itself): each cut is the union of the two rings
    two = box(40, 20, 3) + [tuple((x + 20, y + 10, z) for x, y, z in t) for t in box(40, 20, 3)]
    write_stl_binary(os.path.join(T, "two.stl"), two)
    r = part(os.path.join(T, "two.stl"), "-o", os.path.join(T, "two"), "--layer-height", "1.5", *FAST)
    rows = json.load(open(os.path.join(T, "two", "summary.json")))["layers"]
    assert r.returncode == 0 and all(l["repaired"]["united"] and abs(l["area"] - 1400) < 0.01 for l in rows), rows
    assert all(abs(l["repaired"]["area_change"] + 0.125) < 1e-4 for l in rows), rows  # 1600 cut, 1400 kept
    # a surface with no inside (one wall alone): nothing to close, the layers are errors naming the gap
    write_stl_binary(os.path.join(T, "wall.stl"), [t for t in FRAME if all(p[1] == 0 for p in t)])
    r = part(os.path.join(T, "wall.stl"), "-o", os.path.join(T, "wall"), "--layer-height", "2.5", *FAST)
    rows = json.load(open(os.path.join(T, "wall", "summary.json")))["layers"]
    assert r.returncode == 1 and all(l["error"]["code"] == "mesh_not_closed" for l in rows), rows
    assert "does not close near" in rows[0]["error"]["message"], rows[0]


@test
def partition_points_a_mesh_to_part():
    r = subprocess.run([CLI, "partition", os.path.join(T, "b.stl")], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "is a mesh" in r.stderr and "medialpart part" in r.stderr, r.stderr
    svg = os.path.join(T, "x.svg")
    open(svg, "w").write("<svg xmlns='http://www.w3.org/2000/svg'></svg>")
    r = subprocess.run([CLI, "partition", svg], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "SVG" in r.stderr, r.stderr


@test
def same_part_same_output_whatever_the_jobs():
    path = os.path.join(T, "b.stl")
    outs = []
    for jobs in ("1", "2"):
        out = os.path.join(T, "out_j" + jobs)
        r = part(path, "-o", out, "--layer-height", "2.5", "--jobs", jobs, *FAST)
        assert r.returncode == 0, r.stderr
        outs.append([open(os.path.join(out, f)).read() for f in sorted(os.listdir(out)) if f.endswith(".result.json")])
    assert outs[0] == outs[1] and len(outs[0]) == 4


CGAL_DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"  # from libcgal-dev (make deps)


def off_mesh(name):
    """A mesh of CGAL's data (OFF): vertices and triangles (fans for larger faces)."""
    import tarfile
    with tarfile.open(CGAL_DATA) as t:
        f = t.extractfile("data/meshes/%s.off" % name).read().decode().split()
    nv, nf = int(f[1]), int(f[2])
    v = [tuple(map(float, f[4 + 3 * k:7 + 3 * k])) for k in range(nv)]
    o, tris = 4 + 3 * nv, []
    for _ in range(nf):
        n = int(f[o])
        ids = [int(x) for x in f[o + 1:o + 1 + n]]
        tris += [(v[ids[0]], v[ids[j - 1]], v[ids[j]]) for j in range(2, n)]
        o += 1 + n
    return tris


def section_area(tris, z):
    """The area of the cut at z, independently of CGAL: each triangle's
    segment oriented by its normal, summed with the shoelace formula
    (Green's theorem needs no loops)."""
    a = 0.0
    for t in tris:
        side = [p[2] - z for p in t]
        pts = []
        for i in range(3):
            p, q, dp, dq = t[i], t[(i + 1) % 3], side[i], side[(i + 1) % 3]
            if (dp < 0) != (dq < 0):
                s = dp / (dp - dq)
                pts.append((p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])))
        if len(pts) != 2:
            continue
        ux, uy, uz = (t[1][k] - t[0][k] for k in range(3))
        vx, vy, vz = (t[2][k] - t[0][k] for k in range(3))
        nx, ny = uy * vz - uz * vy, uz * vx - ux * vz
        (x1, y1), (x2, y2) = pts
        if (x2 - x1) * -ny + (y2 - y1) * nx < 0:
            (x1, y1), (x2, y2) = (x2, y2), (x1, y1)
        a += (x1 * y2 - x2 * y1) / 2
    return abs(a)


@test
def a_real_mesh_from_cgal_data():
    if not os.path.exists(CGAL_DATA):
        raise AssertionError("%s is missing (make deps installs libcgal-dev)" % CGAL_DATA)
    tris = off_mesh("bull")
    path = os.path.join(T, "bull.stl")
    write_stl_binary(path, tris)
    out = os.path.join(T, "out_bull")
    r = part(path, "-o", out, "--layer-height", "0.02", *FAST)
    s = json.load(open(os.path.join(out, "summary.json")))
    layers = s["layers"]
    assert len(layers) == 40, len(layers)
    done = [l for l in layers if "robots" in l and not l.get("empty")]
    failed = [l for l in layers if "error" in l]
    assert len(done) >= 38 and all(l["error"]["code"] == "self_intersection" for l in failed), failed
    for l in layers[::7]:  # float32 coordinates in the STL: 0.1 %
        want = section_area([tuple(tuple(struct.unpack("<3f", struct.pack("<3f", *p))) for p in t) for t in tris],
                            l["z"])
        assert abs(l["area"] - want) <= 1e-3 * want, (l["z"], l["area"], want)
    assert r.returncode in (0, 1)  # 1 when some layer failed, as the table says


@test
def geojson_layers_in_process():
    src = os.path.join(T, "layers")
    os.mkdir(src)
    for k in range(2):
        json.dump({"z": 0.5 * (k + 1), "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [60, 0], [60, 20],
                                                                                          [0, 20], [0, 0]]]}},
                  open(os.path.join(src, "l%d.json" % k), "w"))
    out = os.path.join(T, "out_layers")
    r = part(src, "-o", out, *FAST)
    assert r.returncode == 0, r.stderr
    s = json.load(open(os.path.join(out, "summary.json")))
    assert [l["z"] for l in s["layers"]] == [0.5, 1.0] and all(l["robots"] >= 1 for l in s["layers"]), s
    assert os.path.exists(os.path.join(out, "l0.result.json"))


@test
def geojson_output_opens_in_shapely():
    from shapely.geometry import shape
    from shapely.ops import unary_union
    lay = os.path.join(T, "frame_layer.json")
    json.dump({"z": 1, "geometry": {"type": "Polygon", "coordinates": [
        [[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]], [[15, 10], [15, 20], [25, 20], [25, 10], [15, 10]]]}},
        open(lay, "w"))
    g = os.path.join(T, "frame.geojson")
    r = subprocess.run([CLI, "partition", lay, "-q", "-o", os.path.join(T, "frame.result.json"), "--geojson", g, *FAST],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    doc = json.load(open(g))
    cells = [f for f in doc["features"] if f["properties"]["kind"] == "cell"]
    sites = [f for f in doc["features"] if f["properties"]["kind"] == "site"]
    assert doc["type"] == "FeatureCollection" and len(cells) == len(sites) == doc["properties"]["robots"] >= 2
    shapes = [shape(f["geometry"]) for f in cells]
    assert all(s.is_valid and s.geom_type == "Polygon" for s in shapes), [s.geom_type for s in shapes]
    assert abs(unary_union(shapes).area - 1100) < 1e-6 and abs(sum(s.area for s in shapes) - 1100) < 1e-6
    for f, s in zip(cells, shapes):
        assert abs(f["properties"]["area"] - s.area) < 1e-6 * 1100, (f["properties"]["area"], s.area)


@test
def coherent_robots_keep_their_place():
    """A prism: every layer is the same, so with --coherent (the default)
    each robot prints what it printed below (carried 1 but for the
    overlay's discretisation); --no-coherent reports no carried."""
    path = os.path.join(T, "frame_only.stl")
    write_stl_binary(path, FRAME)
    for flag, want in (("--coherent", True), ("--no-coherent", False)):
        out = os.path.join(T, "out_coh" + flag)
        r = part(path, "-o", out, "--layer-height", "1", flag, *FAST)
        assert r.returncode == 0, r.stderr
        layers = json.load(open(os.path.join(out, "summary.json")))["layers"]
        assert len(layers) == 10 and layers[0]["carried"] is None, layers[0]
        for l in layers[1:]:
            res = json.load(open(l["file"]))
            assert [c["robot"] for c in res["cells"]] == list(range(res["robots"]))
            if want:
                assert l["carried"] >= 0.99 and abs(res["carried"] - l["carried"]) < 1e-12, l
            else:
                assert l["carried"] is None and "carried" not in res, l


def curl(url, *args):
    r = subprocess.run(["curl", "-s", "-w", "\n%{http_code}", *args, url], capture_output=True, timeout=120)
    body, _, code = r.stdout.rpartition(b"\n")
    return int(code), body


QUERY = "samples=300&population=8&generations=3&refine=false"


@test
def the_daemon_takes_meshes():
    d = Daemon(path=os.path.join(BIN, "medialpartd"))
    ports = d.ports
    try:
        url = "http://127.0.0.1:%d/v1/parts?layer_height=2.5&%s" % (ports["http"], QUERY)
        path = os.path.join(T, "b.stl")
        code, body = curl(url, "--data-binary", "@" + path, "-H", "Content-Type: model/stl")
        assert code == 200, (code, body[:300])
        doc = json.loads(body)
        rows = doc["summary"]["layers"]
        assert [round(l["z"], 9) for l in rows] == [1.25, 3.75, 6.25, 8.75] and doc["summary"]["triangles"] == len(TRIS)
        assert all(abs(l["area"] - AREA) <= 1e-3 * AREA and l["parts"] == 2 and l["robots"] >= 1 for l in rows), rows
        assert [l["layer"] for l in doc["layers"]] == [0, 1, 2, 3] and all(l["result"]["robots"] == l["robots"]
                                                                         for l in doc["layers"])
        # the same plan in-process (the one planner): the same rows, team and makespan
        out = os.path.join(T, "out_srv_local")
        r = part(path, "-o", out, "--layer-height", "2.5", *FAST)
        local = json.load(open(os.path.join(out, "summary.json")))
        assert [{k: v for k, v in l.items() if k != "file"} for l in local["layers"]] == rows, (local["layers"], rows)
        assert local["team"] == doc["summary"]["team"] and local["makespan_s"] == doc["summary"]["makespan_s"]
        # streamed: accepted, a layer event per layer, then the summary; the OBJ by ?format=
        obj = os.path.join(T, "m.obj")
        code, body = curl(url + "&format=obj&output=geojson", "--data-binary", "@" + obj, "-H",
                          "Content-Type: application/octet-stream", "-H", "Accept: application/x-ndjson")
        ev = [json.loads(l) for l in body.decode().splitlines()]
        planning = [e for e in ev if e["event"] == "planning"]  # after each batch of the plan: where it is
        assert planning and all(0 < e["done"] <= e["total"] for e in planning) and planning[-1]["pass"] == planning[-1]["passes"], planning
        ev = [e for e in ev if e["event"] != "planning"]
        assert code == 200 and ev[0]["event"] == "accepted" and ev[0]["layers"] == 4 and ev[-1]["event"] == "summary"
        assert sorted(e["layer"] for e in ev[1:-1]) == [0, 1, 2, 3] and all(e["event"] == "layer" for e in ev[1:-1]), [(e["event"], e.get("layer")) for e in ev]
        assert all(e["result"]["type"] == "FeatureCollection" for e in ev[1:-1])
        code, body = curl(url + "&svg=true", "--data-binary", "@" + path)  # every partition_mesh member works as a query
        assert code == 200 and all(l["result"]["svg"].startswith("<?xml") for l in json.loads(body)["layers"]), code
        # over TCP, base64; then part --server gives the in-process table
        import base64, socket
        s = socket.create_connection(("127.0.0.1", ports["tcp"]), timeout=60)
        f = s.makefile("rb")
        s.sendall((json.dumps({"id": "m", "op": "partition_mesh", "layer_height": 2.5, "params": dict(
            samples=300, population=8, generations=3, refine=False),
            "mesh_base64": base64.b64encode(open(path, "rb").read()).decode()}) + "\n").encode())
        got = []
        while not got or got[-1]["event"] not in ("summary", "error"):
            got.append(json.loads(f.readline()))
        assert got[-1]["event"] == "summary" and got[-1]["summary"]["layers"] == rows, got[-1]
        s.close()
        out = os.path.join(T, "out_srv")
        r = part(path, "-o", out, "--layer-height", "2.5", "--server", "127.0.0.1:%d" % ports["tcp"], *FAST)
        assert r.returncode == 0, r.stderr
        remote = json.load(open(os.path.join(out, "summary.json")))["layers"]
        assert [l["robots"] for l in remote] == [l["robots"] for l in rows] and remote[1]["carried"] >= 0.99, remote
        assert r.stdout.splitlines()[0] == "| layer | z | regions | robots | max/min | efficiency | time s | carried | result |"
        # bad meshes: each its code and status
        text = os.path.join(T, "notes.txt")
        open(text, "w").write("just some notes\n")
        code, body = curl(url, "--data-binary", "@" + os.path.join(T, "open.stl"), "-H", "Content-Type: model/stl")
        rows = json.loads(body)["summary"]["layers"]
        assert code == 200 and any(l.get("repaired", {}).get("gaps_closed") for l in rows), (code, rows)  # gaps closed
        for body_file, ctype, status, wire in ((os.path.join(T, "trunc.stl"), "model/stl", 400, "invalid_mesh"),
                                               (text, "text/plain", 400, "invalid_mesh")):
            code, body = curl(url, "--data-binary", "@" + body_file, "-H", "Content-Type: " + ctype)
            assert code == status and json.loads(body)["error"]["code"] == wire, (body_file, code, body)
        code, body = curl(url.replace("layer_height=2.5", "layer_height=0.001&first_z=-10"), "--data-binary", "@" + path)
        assert code == 413 and "limit" in json.loads(body)["error"]["message"], (code, body)
        code, body = curl(url + "&alfa=2", "--data-binary", "@" + path)
        assert code == 400 and json.loads(body)["error"]["code"] == "invalid_parameter", (code, body)
        code, body = curl("http://127.0.0.1:%d/metrics" % ports["http"])
        assert b'medialpart_limit_count{name="max_mesh_triangles"} 2000000' in body, body[-600:]
    finally:
        assert d.stop() == 0


@test
def a_mesh_is_a_job_of_its_own():
    """A mesh is read and cut by a worker: its layer count is checked
    against the queue before any cut (busy/too_large), it can be canceled
    and has a deadline while it is cut, and another client is answered
    meanwhile (figures, not timing assertions)."""
    import base64, socket, time
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "attack"))
    import meshgen
    path = os.path.join(T, "torus.stl")
    open(path, "wb").write(meshgen.torus_stl(300, 300))  # 180,000 triangles, 9 MB
    d = Daemon("--workers", "2", "--queue", "40", "--max-request-bytes", str(32 << 20), path=os.path.join(BIN, "medialpartd"))
    try:
        base = "http://127.0.0.1:%d/v1/parts?" % d.ports["http"]
        code, body = curl(base + "layer_height=0.4&" + QUERY, "--data-binary", "@" + path, "-H", "Content-Type: model/stl")
        err = json.loads(body)["error"]
        assert code == 413 and "the queue holds 40 jobs" in err["message"], (code, err)  # 50 layers: checked before cutting
        s = socket.create_connection(("127.0.0.1", d.ports["tcp"]), timeout=60)
        f = s.makefile("rb")
        b64 = base64.b64encode(open(path, "rb").read()).decode()
        s.sendall((json.dumps({"id": "slow", "op": "partition_mesh", "layer_height": 0.6, "mesh_base64": b64,
                               "params": {"deadline_ms": 1}}) + "\n").encode())
        e = json.loads(f.readline())
        assert e["event"] == "error" and e["code"] == "deadline_exceeded" and "layer" not in e, e
        s.sendall((json.dumps({"id": "c", "op": "partition_mesh", "layer_height": 0.6, "mesh_base64": b64,
                               "params": {"samples": 300, "population": 8, "generations": 3}}) + "\n").encode())
        time.sleep(0.2)
        t0 = time.time()
        r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code}", "--data-binary",
                            json.dumps({"layer": {"type": "Polygon", "coordinates": [[[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]]]},
                                        "params": {"samples": 300, "population": 8, "generations": 3}}),
                            "http://127.0.0.1:%d/v1/partition" % d.ports["http"]], capture_output=True, text=True, timeout=60)
        other = time.time() - t0
        s.sendall(b'{"op":"cancel","target":"c"}\n')
        got = []
        while not got or got[-1]["event"] not in ("summary", "error"):
            got.append(json.loads(f.readline()))
        s.close()
        assert r.stdout == "200", r.stdout
        end = got[-1]
        canceled = end["event"] == "error" and end["code"] == "canceled" or \
            any(e.get("error", {}).get("code") == "canceled" for e in got if e["event"] == "layer")
        print("  another client's layer during a mesh's slicing: %.0f ms; the mesh: %s" % (other * 1000, end["event"]))
        assert canceled, got[-3:]
    finally:
        assert d.stop() == 0


@test
def units_scale_rotate_center():
    """A part drawn in inches: warned about as it is, right with --units in
    (the same layers as the part drawn in mm); --rotate, --center and
    --scale as slicers have them; the daemon the same (query members)."""
    inch = os.path.join(T, "box_in.stl")
    write_stl_binary(inch, box(2, 1, 0.5))
    mm = os.path.join(T, "box_mm.stl")
    write_stl_binary(mm, box(50.8, 25.4, 12.7))
    r = part(inch, "-o", os.path.join(T, "in_raw"), "--layer-height", "0.25", *FAST)
    assert r.returncode == 0 and "is it in inches? try --units in" in r.stderr, r.stderr[-300:]
    raw = json.load(open(os.path.join(T, "in_raw", "summary.json")))
    assert raw["placement"]["units"] == "mm" and "inches" in raw["placement"]["warning"], raw["placement"]
    out = {}
    for name, path, extra in (("in", inch, ["--units", "in"]), ("mm", mm, [])):
        r = part(path, "-o", os.path.join(T, "u_" + name), "--layer-height", "1", *extra, *FAST)
        assert r.returncode == 0 and "warning" not in r.stderr, r.stderr[-300:]
        out[name] = json.load(open(os.path.join(T, "u_" + name, "summary.json")))
    a, b = out["in"], out["mm"]
    assert a["placement"]["units"] == "in" and a["placement"]["mm_per_unit"] == 25.4
    assert all(abs(p - q) < 1e-4 for p, q in zip(a["placement"]["bbox"], [0, 0, 0, 50.8, 25.4, 12.7])), a["placement"]
    assert len(a["layers"]) == len(b["layers"]) == 13, (len(a["layers"]), len(b["layers"]))  # z = 0.5 .. 12.5
    assert all(abs(p["area"] - q["area"]) < 1e-3 and p["robots"] == q["robots"] for p, q in zip(a["layers"], b["layers"]))
    r = part(mm, "-o", os.path.join(T, "u_rot"), "--layer-height", "1", "--rotate", "90", "--center", "--scale", "2", *FAST)
    pl = json.load(open(os.path.join(T, "u_rot", "summary.json")))["placement"]
    want = [-25.4, -50.8, 0, 25.4, 50.8, 25.4]
    assert r.returncode == 0 and all(abs(p - q) < 1e-4 for p, q in zip(pl["bbox"], want)), pl
    assert pl["rotate"] == [0, 0, 90] and pl["center"] is True and pl["scale"] == 2
    r = part(mm, "-o", os.path.join(T, "u_bad"), "--units", "furlong")
    assert r.returncode == 2 and "--units expects 'mm', 'cm', 'm', 'in'" in r.stderr, r.stderr
    d = Daemon(path=os.path.join(BIN, "medialpartd"))
    try:
        base = "http://127.0.0.1:%d/v1/parts?" % d.ports["http"]
        code, body = curl(base + "layer_height=1&units=in&" + QUERY, "--data-binary", "@" + inch, "-H", "Content-Type: model/stl")
        s = json.loads(body)["summary"]
        assert code == 200 and s["placement"]["units"] == "in" and len(s["layers"]) == 13, (code, s.get("placement"))
        assert "warning" not in s["placement"]
        code, body = curl(base + "units=furlong", "--data-binary", "@" + inch, "-H", "Content-Type: model/stl")
        assert code == 400 and json.loads(body)["error"]["message"].startswith("units: expected"), (code, body)
        # the parameter table's dotted names are the query's too, and a typo gets the nearest name
        code, body = curl(base + "layer_height=1&units=in&robot.reach=1234&" + QUERY, "--data-binary", "@" + inch, "-H",
                          "Content-Type: model/stl")
        assert code == 200, (code, body[:300])
        res = [l["result"] for l in json.loads(body)["layers"] if "result" in l]
        assert res and all(r["params"]["robot"]["reach"] == 1234 for r in res), [r["params"]["robot"] for r in res][:1]
        for typo, near in (("alph=0.3", "alpha"), ("robot.reech=100", "robot.reach"), ("deadline_mss=5", "deadline_ms")):
            code, body = curl(base + typo, "--data-binary", "@" + inch, "-H", "Content-Type: model/stl")
            e = json.loads(body)["error"]
            assert code == 400 and e["code"] == "invalid_parameter" and "(did you mean %s?)" % near in e["message"], (typo, e)
    finally:
        assert d.stop() == 0


@test
def no_silent_failures():
    """A client pointed at the HTTP port, or at a server that says nothing,
    is told so at once (no reconnecting for ever); part --svg and
    --geojson write what they say."""
    import socket, threading, time
    d = Daemon(path=os.path.join(BIN, "medialpartd"))
    try:
        layer = os.path.join(T, "sq.json")
        json.dump({"type": "Polygon", "coordinates": [[[0, 0], [40, 0], [40, 30], [0, 30], [0, 0]]]}, open(layer, "w"))
        for cmd in (["partition", layer], ["part", layer, "-o", os.path.join(T, "sq_out")]):
            t0 = time.time()
            r = subprocess.run([CLI, *cmd, "-q", "--server", "127.0.0.1:%d" % d.ports["http"]], capture_output=True,
                               text=True, timeout=60)
            took = time.time() - t0
            want = "answered HTTP (this is medialpartd's HTTP port: its JSON-lines TCP protocol is on port %d)" % d.ports["tcp"]
            assert r.returncode == 1 and "connect_failed: 127.0.0.1:%d" % d.ports["http"] in r.stderr and want in r.stderr, r.stderr
            assert took < 20, took  # a hang guard, not a speed claim: it answers at once
    finally:
        assert d.stop() == 0
    quiet = socket.socket()
    quiet.bind(("127.0.0.1", 0))
    quiet.listen(4)
    held = []
    threading.Thread(target=lambda: held.append(quiet.accept()), daemon=True).start()
    r = subprocess.run([CLI, "partition", layer, "-q", "--server", "127.0.0.1:%d" % quiet.getsockname()[1]],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "does not speak the medialpart protocol (no answer to a ping within 1000 ms)" in r.stderr, r.stderr
    quiet.close()
    stl = os.path.join(T, "frame_sg.stl")
    write_stl_binary(stl, FRAME)
    svg, gj = os.path.join(T, "where.svg"), os.path.join(T, "where.geojson")
    r = part(stl, "-o", os.path.join(T, "sg"), "--layer-height", "2.5", "--svg", svg, "--geojson", gj, *FAST)
    assert r.returncode == 0, r.stderr
    assert open(svg).read().startswith("<?xml") and "team:" in open(svg).read()
    doc = json.load(open(gj))
    zs = sorted({f["properties"]["z"] for f in doc["features"]})
    assert doc["type"] == "FeatureCollection" and zs == [1.25, 3.75, 6.25, 8.75], zs
    assert {f["properties"]["kind"] for f in doc["features"]} >= {"cell", "site"}
    r = part(stl, "-o", os.path.join(T, "sg2"), "--svg", os.path.join(T, "no", "such", "dir.svg"), *FAST)
    assert r.returncode == 2 and "cannot write" in r.stderr, r.stderr


def write_3mf(path, objects, items, unit="millimeter"):
    """A 3MF package (zip) written here: objects (lists of triangles), build
    items (object index, 3MF transform or None), the unit."""
    import zipfile
    xml = ['<?xml version="1.0" encoding="UTF-8"?>', '<model unit="%s" xml:lang="en-US" '
           'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources>' % unit]
    for i, tris in enumerate(objects):
        pts, faces = indexed(tris)
        xml.append('<object id="%d" type="model"><mesh><vertices>' % (i + 1))
        xml += ['<vertex x="%r" y="%r" z="%r"/>' % p for p in pts]
        xml.append("</vertices><triangles>")
        xml += ['<triangle v1="%d" v2="%d" v3="%d"/>' % tuple(f) for f in faces]
        xml.append("</triangles></mesh></object>")
    xml.append("</resources><build>")
    xml += ['<item objectid="%d"%s/>' % (k + 1, ' transform="%s"' % t if t else "") for k, t in items]
    xml.append("</build></model>")
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("[Content_Types].xml", '<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.'
                   'openxmlformats.org/package/2006/content-types"><Default Extension="rels" ContentType="application/'
                   'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType="application/'
                   'vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
        z.writestr("_rels/.rels", '<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.'
                   'openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" '
                   'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
        z.writestr("3D/3dmodel.model", "\n".join(xml))


@test
def a_3mf_file_like_the_same_part_as_stl():
    """3MF (lib3mf): two objects as parts, a build item's transform, the
    file's unit; the layers are those of the same part as STL."""
    frame, block = FRAME, prism([(0, 0), (10, 0), (10, 10), (0, 10)], None, 10)
    path = os.path.join(T, "two.3mf")
    write_3mf(path, [frame, block], [(0, None), (1, "1 0 0 0 1 0 0 0 1 50 0 0")])  # the block moved 50 mm along x
    r3 = part(path, "-o", os.path.join(T, "m3"), "--layer-height", "2.5", *FAST)
    rs = part(os.path.join(T, "b.stl"), "-o", os.path.join(T, "ms"), "--layer-height", "2.5", *FAST)
    assert r3.returncode == 0 and rs.returncode == 0, (r3.stderr, rs.stderr)
    a = json.load(open(os.path.join(T, "m3", "summary.json")))
    b = json.load(open(os.path.join(T, "ms", "summary.json")))
    assert a["source"].endswith("two.3mf") and a["placement"]["bbox"] == b["placement"]["bbox"], (a["placement"], b["placement"])
    assert [(l["area"], l["parts"], l["robots"]) for l in a["layers"]] == [(l["area"], l["parts"], l["robots"]) for l in b["layers"]]
    # the unit it declares, and a rotation: +90 degrees about z (3MF row vectors: p' = p M)
    write_3mf(os.path.join(T, "inch.3mf"), [prism([(0, 0), (2, 0), (2, 1), (0, 1)], None, 0.5)], [(0, "0 1 0 -1 0 0 0 0 1 0 0 0")],
              unit="inch")
    r = part(os.path.join(T, "inch.3mf"), "-o", os.path.join(T, "mi"), "--layer-height", "1", *FAST)
    pl = json.load(open(os.path.join(T, "mi", "summary.json")))["placement"]
    want = [-25.4, 0, 0, 0, 50.8, 12.7]
    assert r.returncode == 0 and pl["units"] == "in" and all(abs(p - q) < 1e-4 for p, q in zip(pl["bbox"], want)), pl
    r = part(os.path.join(T, "inch.3mf"), "-o", os.path.join(T, "mi2"), "--units", "mm", "--layer-height", "0.1", *FAST)
    assert r.returncode == 0 and "is it in inches" in r.stderr, r.stderr  # --units overrides the file's
    import zipfile
    bad = os.path.join(T, "bad.3mf")
    with zipfile.ZipFile(bad, "w") as z:  # a package whose model is not a 3MF model
        z.writestr("3D/3dmodel.model", "this is not a model")
    r = part(bad, "-o", os.path.join(T, "mb"))
    assert r.returncode == 2 and "invalid_mesh: 3mf: " in r.stderr, r.stderr
    d = Daemon(path=os.path.join(BIN, "medialpartd"))
    try:
        url = "http://127.0.0.1:%d/v1/parts?layer_height=2.5&%s" % (d.ports["http"], QUERY)
        code, body = curl(url, "--data-binary", "@" + path, "-H", "Content-Type: model/3mf")
        s = json.loads(body)["summary"]
        assert code == 200 and s["source"] == "3mf" and [l["area"] for l in s["layers"]] == [l["area"] for l in b["layers"]]
    finally:
        assert d.stop() == 0


def write_zip_3mf(path, model):
    """A 3MF package holding the model text as its root part."""
    import zipfile
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("_rels/.rels", '<?xml version="1.0"?><Relationships xmlns="http://schemas.openxmlformats.org/package/'
                   '2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="r0" Type="http://schemas.microsoft.com/'
                   '3dmanufacturing/2013/01/3dmodel"/></Relationships>')
        z.writestr("3D/3dmodel.model", model)


CUBE_3MF = ('<object id="1" type="model"><mesh><vertices>' +
            "".join('<vertex x="%d" y="%d" z="%d"/>' % (x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)) +
            '</vertices><triangles>' +
            "".join('<triangle v1="%d" v2="%d" v3="%d"/>' % t for t in
                    [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4), (2, 6, 7), (2, 7, 3), (0, 4, 6),
                     (0, 6, 2), (1, 3, 7), (1, 7, 5)]) + '</triangles></mesh></object>')


def model(body, build='<item objectid="1"/>'):
    return ('<?xml version="1.0" encoding="UTF-8"?><model unit="millimeter" xmlns="http://schemas.microsoft.com/'
            '3dmanufacturing/core/2015/02"><resources>%s</resources><build>%s</build></model>' % (body, build))


@test
def hostile_3mf_is_refused_as_it_grows():
    """The 3MF reader's budgets (core/mesh_3mf.h): a component bomb of 10^6
    cubes in about a kilobyte is refused before anything is expanded;
    vertices past the limit are refused while they are read; cycles, deep
    nesting, a DOCTYPE and dangling ids are named."""
    levels = "".join('<object id="%d" type="model"><components>%s</components></object>' %
                     (k + 2, '<component objectid="%d" transform="1 0 0 0 1 0 0 0 1 %d 0 0"/>' % (k + 1, 0) * 10)
                     for k in range(6))
    bomb = os.path.join(T, "bomb.3mf")
    write_zip_3mf(bomb, model(CUBE_3MF + levels, '<item objectid="7"/>'))
    size = os.path.getsize(bomb)
    t0 = time.time()
    r = part(bomb, "-o", os.path.join(T, "bomb"))
    took = time.time() - t0
    print("  a %d-byte component bomb (10^6 cubes, 1.2e7 triangles): exit %d in %.0f ms" % (size, r.returncode, 1000 * took))
    assert size < 2000 and r.returncode == 2 and "too_large: 3mf: the build places 12000000 triangles; the limit is" \
        in r.stderr, r.stderr
    cases = [
        (CUBE_3MF + '<object id="2"><components><component objectid="3"/></components></object>'
         '<object id="3"><components><component objectid="2"/></components></object>', '<item objectid="2"/>',
         "contains itself"),
        ("".join('<object id="%d"><components><component objectid="%d"/></components></object>' % (k + 2, k + 1)
                 for k in range(20)) + CUBE_3MF, '<item objectid="21"/>', "nest deeper than 16 levels"),
        (CUBE_3MF, '<item objectid="9"/>', "build item 1 names object 9"),
        (CUBE_3MF.replace('v3="3"', 'v3="8"', 1), '<item objectid="1"/>', "triangle 0: v3 names no vertex of its 8"),
        (CUBE_3MF + CUBE_3MF, '<item objectid="1"/>', "two objects have id 1"),
    ]
    for k, (body, build, want) in enumerate(cases):
        path = os.path.join(T, "bad%d.3mf" % k)
        write_zip_3mf(path, model(body, build))
        r = part(path, "-o", os.path.join(T, "bad%d" % k))
        assert r.returncode == 2 and "invalid_mesh: 3mf: " in r.stderr and want in r.stderr, (want, r.stderr)
    doc = os.path.join(T, "doctype.3mf")
    write_zip_3mf(doc, '<?xml version="1.0"?><!DOCTYPE lol [<!ENTITY a "aaaa">]>' + model(CUBE_3MF)[21:])
    r = part(doc, "-o", os.path.join(T, "doc"))
    assert r.returncode == 2 and "DOCTYPE" in r.stderr, r.stderr
    # vertices never used, past the daemon's limit: refused while read (the limit is max_mesh_triangles)
    unused = os.path.join(T, "unused.3mf")
    write_zip_3mf(unused, model(CUBE_3MF.replace("</vertices>", '<vertex x="0" y="0" z="0"/>' * 200000 + "</vertices>")))
    d = Daemon("--max-mesh-triangles", "1000", path=os.path.join(BIN, "medialpartd"))
    try:
        code, body = curl("http://127.0.0.1:%d/v1/parts?layer_height=0.5" % d.ports["http"], "--data-binary", "@" + unused,
                          "-H", "Content-Type: model/3mf")
        assert code == 413 and "more than 1000 vertices" in body.decode(), (code, body[:300])
        code, body = curl("http://127.0.0.1:%d/v1/parts?layer_height=0.5" % d.ports["http"], "--data-binary", "@" + bomb,
                          "-H", "Content-Type: model/3mf")
        assert code == 413 and "the build places 12000000 triangles" in body.decode(), (code, body[:300])
    finally:
        assert d.stop() == 0


@test
def a_real_3mf_reads_as_its_own_xml_says():
    """lib3mf's own example (Debian's lib3mf-doc: Helix.3mf) against the
    same mesh read from its XML by Python and written as OFF: the same
    layers."""
    import xml.etree.ElementTree as ET
    import zipfile
    src = "/usr/share/doc/lib3mf-dev/examples/Files/Helix.3mf"
    root = ET.fromstring(zipfile.ZipFile(src).read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    vs = [tuple(float(v.get(k)) for k in "xyz") for v in root.iterfind(".//m:vertex", ns)]
    ts = [tuple(int(t.get(k)) for k in ("v1", "v2", "v3")) for t in root.iterfind(".//m:triangle", ns)]
    off = os.path.join(T, "helix.off")
    with open(off, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(vs), len(ts)))
        f.writelines("%r %r %r\n" % tuple(float(struct.unpack("f", struct.pack("f", c))[0]) for c in v) for v in vs)
        f.writelines("3 %d %d %d\n" % t for t in ts)
    a = part(src, "-o", os.path.join(T, "helix3"), "--layer-height", "4", *FAST)
    b = part(off, "-o", os.path.join(T, "helixo"), "--layer-height", "4", *FAST)
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    la = json.load(open(os.path.join(T, "helix3", "summary.json")))["layers"]
    lb = json.load(open(os.path.join(T, "helixo", "summary.json")))["layers"]
    assert len(vs) == 252 and len(ts) == 500 and len(la) == len(lb) > 5
    assert [(l["area"], l["parts"], l["robots"]) for l in la] == [(l["area"], l["parts"], l["robots"]) for l in lb]


@test
def small_faults_have_their_codes():
    """Issue 28, 11: a bad .stl is invalid_mesh (was invalid_json); a 1 nm
    cube has no layer: exit 2 as the daemon says (was exit 0); a line width
    of 1e-15 mm is refused by the table (was geometry_failed, exit 1); the
    layer count has the daemon's cap (10^5 layers ran past 120 s);
    unreachable is HTTP 422."""
    bad = os.path.join(T, "bad84.stl")
    open(bad, "w").write("x" * 84)
    r = part(bad, "-o", os.path.join(T, "b84"))
    assert r.returncode == 2 and "invalid_mesh: " in r.stderr and "whatever its name says" in r.stderr, r.stderr
    nm = os.path.join(T, "nm.off")
    write_off(nm, prism([(0, 0), (1e-6, 0), (1e-6, 1e-6), (0, 1e-6)], None, 1e-6))
    r = part(nm, "-o", os.path.join(T, "nm"))
    assert r.returncode == 2 and "invalid_mesh: no layer: the part is 1e-06 mm tall along z (0 to 1e-06 mm) and the " \
        "first layer is at z = 0.5 (layer_height 1" in r.stderr, r.stderr
    sq = os.path.join(T, "sq.json")
    open(sq, "w").write(json.dumps({"type": "Polygon", "coordinates": [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]}))
    r = subprocess.run([CLI, "partition", sq, "-q", "--robot", "line=1e-15"], capture_output=True,
                       text=True, timeout=30)
    assert r.returncode == 2 and "--robot line expects a number in [0.01, 100] mm" in r.stderr, r.stderr
    t0 = time.time()
    r = part(os.path.join(T, "b.stl"), "-o", os.path.join(T, "many"), "--layer-height", "0.001", "--scale", "3")
    assert r.returncode == 2 and "too_large" in r.stderr and time.time() - t0 < 60, r.stderr
    d = Daemon(path=os.path.join(BIN, "medialpartd"))
    try:
        big = {"type": "Polygon", "coordinates": [[[0, 0], [1000, 0], [1000, 1000], [0, 1000], [0, 0]]]}
        code, body = curl("http://127.0.0.1:%d/v1/partition" % d.ports["http"], "--data-binary",
                          json.dumps({"layer": big, "params": {"robot": {"reach": 50}, "robots": 1}}))
        assert code == 422 and b"unreachable" in body, (code, body[:300])
    finally:
        assert d.stop() == 0


@test
def cgal_dirty_meshes_are_repaired():
    """CGAL's pig.stl (open: 1,296 edges with one triangle) is cut with its
    gaps closed; the bull scaled to 150 mm crosses itself at z = 29.75 and
    30.25 (an independent slicer agrees), where the section is united."""
    import tarfile
    pig = os.path.join(T, "pig.stl")
    with tarfile.open(CGAL_DATA) as t:
        open(pig, "wb").write(t.extractfile("data/meshes/pig.stl").read())
    r = part(pig, "-o", os.path.join(T, "pig"), "--layer-height", "2", *FAST)
    s = json.load(open(os.path.join(T, "pig", "summary.json")))
    rows = s["layers"]
    assert r.returncode == 0 and "layers repaired" in r.stderr, (r.returncode, r.stderr[-400:])
    assert all(l.get("robots") for l in rows) and s["repaired_layers"] > 0, [l.get("error") for l in rows if "error" in l]
    assert any(l.get("repaired", {}).get("gaps_closed") for l in rows)
    bull = os.path.join(T, "bull150.off")
    tris = off_mesh("bull")
    lo = [min(p[a] for t in tris for p in t) for a in range(3)]
    hi = [max(p[a] for t in tris for p in t) for a in range(3)]
    k = 150.0 / max(h - l for h, l in zip(hi, lo))
    write_off(bull, [tuple(tuple((p[a] - lo[a]) * k for a in range(3)) for p in t) for t in tris])
    r = part(bull, "-o", os.path.join(T, "bull"), "--z", "29.75,30.25", *FAST)
    rows = json.load(open(os.path.join(T, "bull", "summary.json")))["layers"]
    assert r.returncode == 0 and all(l["repaired"]["united"] and l.get("robots") for l in rows), rows
    assert all(abs(l["repaired"]["area_change"]) < 1e-3 for l in rows), rows  # a sliver, not a loss


done("mesh")
