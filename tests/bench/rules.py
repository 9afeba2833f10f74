#!/usr/bin/python3
"""rules.py - the robot count under two degree rules, and how stable each is (issue 19, item 5).

Rule "contact" is medialpart's (core/mat.h: a vertex's degree is the number of pieces of boundary
its disk touches); rule "graph" is the one of the paper authors' code and of the Python reference
(../shared/ref: the number of medial-axis edges at the Voronoi vertex).  For every layer of the
shared corpus (and paper/), N at alpha 0.2 is computed at 1000 samples and under the variants
800, 1200, 1600, 2000 samples, the ring reversed and the layer turned by 37 degrees; a layer is
stable when every variant gives the same N.  Prints one row per layer and the share of stable
layers per rule.  Needs the reference and scipy/shapely; about 5 minutes here.

Usage: rules.py CLI [REF]
"""
import glob, json, math, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.abspath(sys.argv[1])
REF = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "..", "shared", "ref", "medialpart_ref.py")
CORPUS = os.environ.get("CORPUS") or os.path.join(ROOT, "..", "shared", "corpus")


def geometry(path):
    d = json.load(open(path))
    return d.get("geometry", d)


def variant(g, how):
    """The layer's geometry reversed or turned."""
    c, s = math.cos(math.radians(37)), math.sin(math.radians(37))
    polys = g["coordinates"] if g["type"] == "MultiPolygon" else [g["coordinates"]]
    out = []
    for p in polys:
        rings = []
        for r in p:
            r = r[::-1] if how == "reversed" else [[c * x - s * y, s * x + c * y] for x, y in r]
            rings.append(r)
        out.append(rings)
    return {"type": "MultiPolygon", "coordinates": out} if len(out) > 1 else {"type": "Polygon", "coordinates": out[0]}


def count(rule, path, samples, d):
    out = os.path.join(d, "o.json")
    if rule == "contact":
        p = subprocess.run([CLI, "partition", path, "-q", "-o", out, "--samples", str(samples), "--generations", "0",
                            "--population", "2", "--no-refine"], capture_output=True, text=True)
        return json.load(open(out))["robots"] if p.returncode == 0 else None
    p = subprocess.run(["/usr/bin/python3", REF, path, "--alpha", "0.2", "--samples", str(samples), "--pop", "2",
                        "--gens", "0", "--seed", "1", "--out", out], capture_output=True, text=True, timeout=600)
    return json.load(open(out))["N"] if p.returncode == 0 else None


def main():
    if not os.path.exists(REF):
        print("rules: the Python reference is absent (%s): skipped" % REF)
        return 0
    files = sorted(glob.glob(os.path.join(CORPUS, "*.json"))) + sorted(glob.glob(os.path.join(CORPUS, "paper", "*.json")))
    stable = {"contact": 0, "graph": 0}
    print("| layer | contact: N (variants) | graph: N (variants) |\n|---|---|---|")
    with tempfile.TemporaryDirectory() as d:
        for f in files:
            row = []
            g = geometry(f)
            paths = {}
            for how in ("reversed", "turned"):
                paths[how] = os.path.join(d, how + ".json")
                json.dump(variant(g, how), open(paths[how], "w"))
            for rule in ("contact", "graph"):
                n = [count(rule, f, s, d) for s in (1000, 800, 1200, 1600, 2000)]
                n += [count(rule, paths[h], 1000, d) for h in ("reversed", "turned")]
                stable[rule] += len(set(n)) == 1
                row.append("%s (%s)" % (n[0], ", ".join(str(x) for x in n[1:])))
            print("| %s | %s | %s |" % (os.path.relpath(f, CORPUS), row[0], row[1]), flush=True)
    for rule in stable:
        print("rules: %s: stable on %d of %d layers (%.1f %%)" % (rule, stable[rule], len(files),
                                                                100.0 * stable[rule] / len(files)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
