#!/usr/bin/python3
"""make sweep: every closed mesh of Debian's libcgal-demo (data/meshes/*.off),
scaled so that its longest side is 150 mm, cut along x, y and z at 15
heights each (spread over the inner 90 % of its extent), every layer
partitioned in-process by `medialpart part --no-coherent`.  Prints the
outcomes by code and the failing layers (mesh, axis, height, code,
message), then a closing line; exits 1 when a layer failed with an exit-1
code (an internal error: the caller's input was valid), as issue 19 asks.
Meshes that are refused as a whole (open, not a mesh) are counted apart.
A measurement, not part of make test: about 10 minutes here.

Usage: sweep.py BIN_DIR [MAX_MESHES]  (SWEEP_JOBS: --jobs, default 2)"""
import collections, json, os, subprocess, sys, tarfile, tempfile, time

BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
LIMIT = int(sys.argv[2]) if len(sys.argv) > 2 else 10**9
DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
HEIGHTS, SIDE = 15, 150.0
# exit-1 codes (mp_code_name): the input was valid, the tool failed
INTERNAL = {"out_of_memory", "internal", "geometry_failed"}


def scaled_off(text):
    """The OFF text with its vertices scaled and moved so that the longest
    side of the box is SIDE mm, from the origin; None if not a plain OFF."""
    words = text.split("\n")
    lines = [l.split("#")[0].strip() for l in words]
    lines = [l for l in lines if l]
    if not lines or not lines[0].startswith("OFF"):
        return None
    head = lines[0][3:].split() or lines[1].split()
    at = 1 if lines[0][3:].split() else 2
    nv, nf = int(head[0]), int(head[1])
    pts = [list(map(float, lines[at + k].split()[:3])) for k in range(nv)]
    lo = [min(p[a] for p in pts) for a in range(3)]
    hi = [max(p[a] for p in pts) for a in range(3)]
    s = SIDE / max(h - l for h, l in zip(hi, lo))
    out = ["OFF", "%d %d 0" % (nv, nf)]
    out += ["%.9g %.9g %.9g" % tuple((p[a] - lo[a]) * s for a in range(3)) for p in pts]
    out += lines[at + nv:at + nv + nf]
    return "\n".join(out) + "\n", [(h - l) * s for h, l in zip(hi, lo)]


def main():
    t0 = time.time()
    work = tempfile.mkdtemp(prefix="medialpart-sweep-")
    outcomes, failed, refused, meshes, layers = collections.Counter(), [], [], 0, 0
    with tarfile.open(DATA) as tar:
        names = sorted(m for m in tar.getnames() if m.startswith("data/meshes/") and m.endswith(".off"))
        for name in names[:LIMIT]:
            try:
                got = scaled_off(tar.extractfile(name).read().decode("latin-1"))
            except (ValueError, IndexError):
                got = None
            if not got:
                refused.append((os.path.basename(name), "not a plain OFF"))
                continue
            text, size = got
            path = os.path.join(work, os.path.basename(name))
            open(path, "w").write(text)
            meshes += 1
            for axis in "xyz":
                a = "xyz".index(axis)
                zs = ",".join("%.6g" % (size[a] * (0.05 + 0.9 * (k + 0.5) / HEIGHTS)) for k in range(HEIGHTS))
                out = os.path.join(work, "%s_%s" % (os.path.basename(name), axis))
                r = subprocess.run([os.path.join(BIN, "medialpart"), "part", path, "--axis", axis, "--z", zs, "-q",
                                    "--no-coherent", "--jobs", os.environ.get("SWEEP_JOBS", "2"), "-o", out],
                                   capture_output=True, text=True, timeout=1800)
                summary = os.path.join(out, "summary.json")
                if not os.path.exists(summary):
                    refused.append((os.path.basename(name) + " " + axis, r.stderr.strip().splitlines()[-1][:120]
                                    if r.stderr.strip() else "exit %d" % r.returncode))
                    continue
                for row in json.load(open(summary))["layers"]:
                    layers += 1
                    if "error" in row:
                        code = row["error"]["code"]
                        outcomes[code] += 1
                        failed.append((os.path.basename(name), axis, row["z"], code, row["error"]["message"][:110]))
                    else:
                        outcomes["empty" if row.get("empty") else "ok"] += 1
            print("  %-36s %d layers so far, %d failed" % (os.path.basename(name), layers, len(failed)), flush=True)
    print("\n| outcome | layers | exit |\n|---|---|---|")
    for code, n in outcomes.most_common():
        print("| %s | %d | %s |" % (code, n, "0" if code in ("ok", "empty") else "1" if code in INTERNAL else "2"))
    print("\n%d meshes, %d layers; %d meshes or axes refused as a whole" % (meshes, layers, len(refused)))
    for what, why in refused:
        print("  refused: %s: %s" % (what, why))
    if failed:
        print("\n| mesh | axis | height (mm) | code | message |\n|---|---|---|---|---|")
        for f in failed:
            print("| %s | %s | %.4g | %s | %s |" % f)
    internal = sum(n for c, n in outcomes.items() if c in INTERNAL)
    print("\nsweep: %d layers, %d internal errors (exit 1), %d refused by their geometry (exit 2), %.0f s"
          % (layers, internal, sum(n for c, n in outcomes.items() if c not in INTERNAL | {"ok", "empty"}),
             time.time() - t0))
    sys.exit(1 if internal else 0)


main()
