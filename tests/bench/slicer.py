#!/usr/bin/python3
"""make bench's "slicer" table: one robot's toolpath and time against
PrusaSlicer 2.5 (Debian's prusa-slicer) at matched settings - 0.4 mm
lines, 0.2 mm layers, 2 perimeters, solid rectilinear infill, no top or
bottom layers, skirt or brim, 40 mm/s printing, 150 mm/s travel - on the
same meshes: its G-code's printed and travel lengths (E > 0 moves and the
others, summed here) and its own time estimate, beside medialpart's
(`part --team 1 --robot clearance=0`: the cells' toolpath_mm, travel_mm and
time_s, and the --gcode programs' lengths read back the same way).
A second table times the whole plan of a team (bases, schedules and,
with --gcode, every robot's program) beside PrusaSlicer slicing the same
part for one printer, medians of three runs each, all in this run.
Usage: slicer.py BIN_DIR.  Skips with a message without prusa-slicer."""
import json, math, os, re, shutil, statistics, subprocess, sys, tarfile, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from shapes import box, tube, write_off  # noqa: E402

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
CLI = os.path.join(BIN, "medialpart")
ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
T = tempfile.mkdtemp()
SETTINGS = ["--layer-height", "0.2", "--first-layer-height", "0.2", "--perimeters", "2", "--fill-density", "100%",
            "--fill-pattern", "rectilinear", "--solid-infill-below-area", "0", "--top-solid-layers", "0",
            "--bottom-solid-layers", "0", "--skirts", "0", "--brim-width", "0", "--nozzle-diameter", "0.4",
            "--extrusion-width", "0.4", "--first-layer-extrusion-width", "0.4", "--perimeter-speed", "40",
            "--external-perimeter-speed", "40", "--infill-speed", "40", "--solid-infill-speed", "40",
            "--top-solid-infill-speed", "40", "--first-layer-speed", "40", "--travel-speed", "150",
            "--gap-fill-speed", "40", "--infill-overlap", "0", "--perimeter-extrusion-width", "0.4",
            "--external-perimeter-extrusion-width", "0.4", "--infill-extrusion-width", "0.4",
            "--solid-infill-extrusion-width", "0.4", "--top-infill-extrusion-width", "0.4", "--gcode-comments"]


def gcode_lengths(path):
    """(printed mm, travel mm, the file's time estimate s or None) of a
    Marlin file (G90, relative or absolute E: only its sign is read)."""
    x = y = 0.0
    pr = tr = 0.0
    est = None
    rel = False
    e_last = 0.0
    for line in open(path, errors="replace"):
        s = line.strip()
        m = re.match(r"; estimated printing time \(normal mode\) = (.*)$", s)
        if m:
            est = sum(int(v) * {"d": 86400, "h": 3600, "m": 60, "s": 1}[u] for v, u in re.findall(r"(\d+)([dhms])", m.group(1)))
        w = s.split(";")[0].split()
        if not w:
            continue
        if w[0] == "M83":
            rel = True
        if w[0] == "M82":
            rel = False
        if w[0] not in ("G0", "G1"):
            continue
        a = {c[0]: float(c[1:]) for c in w[1:] if len(c) > 1 and c[0] in "XYZEF"}
        nx, ny = a.get("X", x), a.get("Y", y)
        d = math.hypot(nx - x, ny - y)
        de = a.get("E", 0.0) if rel else a.get("E", e_last) - e_last
        if "E" in a and not rel:
            e_last = a["E"]
        if d > 0:
            if de > 0:
                pr += d
            else:
                tr += d
        x, y = nx, ny
    return pr, tr, est


def ours(mesh):
    out, gc = os.path.join(T, "out"), os.path.join(T, "gcode")
    shutil.rmtree(gc, ignore_errors=True)
    r = subprocess.run([CLI, "part", mesh, "-q", "-o", out, "--layer-height", "0.2", "--team", "1", "--robot",
                        "clearance=0", "--gcode", gc], capture_output=True, text=True, timeout=3600)
    if r.returncode:
        return None
    s = json.load(open(os.path.join(out, "summary.json")))
    tp = tv = t = 0.0
    for row in s["layers"]:
        if row.get("file"):
            res = json.load(open(row["file"]))
            tp += sum(c["toolpath_mm"] for c in res["cells"])
            tv += sum(c["travel_mm"] for c in res["cells"])
            t += res["time_s"]
    g = gcode_lengths(os.path.join(gc, "robot_0.gcode"))
    return tp, tv, t, g


def prusa(mesh_off):
    stl = mesh_off[:-4] + ".stl"
    write_stl(mesh_off, stl)
    out = os.path.join(T, "prusa.gcode")
    r = subprocess.run(["prusa-slicer", "--export-gcode", *SETTINGS, "-o", out, stl], capture_output=True, text=True,
                       timeout=3600)
    if r.returncode:
        sys.stderr.write(r.stderr[-500:])
        return None
    return gcode_lengths(out)


def write_stl(off, stl):
    """An ASCII STL of an OFF mesh (PrusaSlicer reads STL, OBJ, 3MF)."""
    words = [w for line in open(off) for w in line.split("#")[0].split()]
    nv, nf = int(words[1]), int(words[2])
    v = [tuple(float(c) for c in words[4 + 3 * i:7 + 3 * i]) for i in range(nv)]
    k = 4 + 3 * nv
    with open(stl, "w") as f:
        f.write("solid m\n")
        for _ in range(nf):
            n = int(words[k])
            idx = [int(i) for i in words[k + 1:k + 1 + n]]
            k += 1 + n
            for j in range(1, n - 1):
                f.write("facet normal 0 0 0\nouter loop\n")
                for i in (idx[0], idx[j], idx[j + 1]):
                    f.write("vertex %r %r %r\n" % v[i])
                f.write("endloop\nendfacet\n")
        f.write("endsolid m\n")


def timed(args, runs=3):
    """The median wall time of args over runs (each must succeed)."""
    t = []
    for _ in range(runs):
        t0 = time.monotonic()
        subprocess.run(args, check=True, capture_output=True, timeout=3600)
        t.append(time.monotonic() - t0)
    return statistics.median(t)


def whole_plan(name, mesh, layer, team, robot):
    """A row of the second table: PrusaSlicer's slicing time and G-code
    size, medialpart's plan without and with the programs."""
    stl = mesh[:-4] + ".stl"
    write_stl(mesh, stl)
    pg = os.path.join(T, "whole.gcode")
    tp = timed(["prusa-slicer", "--export-gcode", "--layer-height", str(layer), "--first-layer-height", str(layer), "-o", pg, stl])
    out, gc = os.path.join(T, "whole_out"), os.path.join(T, "whole_gcode")
    args = [CLI, "part", mesh, "-q", "-o", out, "--layer-height", str(layer), "--team", str(team), "--robot", robot]
    t0, t1 = timed(args), timed(args + ["--gcode", gc])
    s = json.load(open(os.path.join(out, "summary.json")))
    mb = sum(os.path.getsize(os.path.join(gc, f)) for f in os.listdir(gc)) / 1e6
    print("| %s | %d, %d robots (%s) | %.2f s, %.1f MB | %.2f s | %.2f s | %+.0f %% | %.1f MB | %.2f |" % (
        name, len(s["layers"]), s["team"]["size"], robot, tp, os.path.getsize(pg) / 1e6, t0, t1, 100 * (t1 / t0 - 1), mb,
        t1 / tp))
    sys.stdout.flush()


def main():
    if not shutil.which("prusa-slicer"):
        print("slicer: skipped: prusa-slicer is not installed (make deps installs it)")
        return
    sys.path.insert(0, os.path.join(ROOT, "tests", "sweep"))
    import sweep  # noqa: E402
    parts = [("box 40 x 20 x 2 mm", write_off(os.path.join(T, "box.off"), box(40, 20, 2))),
             ("octagonal tube 60 mm, 5 mm wall, 2 mm", write_off(os.path.join(T, "tube.off"), tube(30, 25, 8, 2)))]
    with tarfile.open("/usr/share/doc/libcgal-dev/data.tar.gz") as tar:
        for name in ("bull", "elephant"):
            text = tar.extractfile("data/meshes/%s.off" % name).read().decode()
            path = os.path.join(T, name + ".off")
            open(path, "w").write(sweep.scaled_off(text, 40.0)[0])
            parts.append(("%s (40 mm)" % name, path))
    print("| part | PrusaSlicer print / travel mm, time s | medialpart's model: print / travel mm, time s | its programs: print / travel mm | print: model / programs over PrusaSlicer | travel over PrusaSlicer's | time over PrusaSlicer's |")  # noqa: E501
    print("|---|---|---|---|---|---|---|")
    for name, mesh in parts:
        p, m = prusa(mesh), ours(mesh)
        if not p or not m:
            print("| %s | failed | | | | | |" % name)
            continue
        print("| %s | %.0f / %.0f, %s | %.0f / %.0f, %.0f | %.0f / %.0f | %.3f / %.3f | %.2f | %s |" % (
            name, p[0], p[1], p[2], m[0], m[1], m[2], m[3][0], m[3][1], m[0] / p[0], m[3][0] / p[0], m[1] / max(p[1], 1e-9),
            "%.3f" % (m[2] / p[2]) if p[2] else "-"))
        sys.stdout.flush()
    print()
    print("| part | layers, team | PrusaSlicer (one printer): slicing, G-code | medialpart: the plan | with every robot's program | the programs add | their G-code | plan with programs over PrusaSlicer |")  # noqa: E501
    print("|---|---|---|---|---|---|---|---|")
    with tarfile.open("/usr/share/doc/libcgal-dev/data.tar.gz") as tar:
        text = tar.extractfile("data/meshes/couplingdown.off").read().decode()
    path = os.path.join(T, "coupling100.off")
    open(path, "w").write(sweep.scaled_off(text, 100.0)[0])
    whole_plan("couplingdown (100 mm)", path, 0.3, 10, "base_spacing=90,clearance=20")


main()
