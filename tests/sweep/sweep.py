#!/usr/bin/python3
"""make sweep: every closed mesh of Debian's libcgal-demo (data/meshes/*.off),
scaled so that its longest side is 150 mm, cut along x, y and z at 15
heights each (spread over the inner 90 % of its extent), every layer
partitioned in-process by `medialpart part --no-coherent`.  Prints the
outcomes by code and the failing layers (mesh, axis, height, code,
message), then a closing line; exits 1 when a layer failed with an exit-1
code (an internal error: the caller's input was valid), as issue 19 asks.
Meshes that are refused as a whole (open, not a mesh) are counted apart.
A measurement, not part of make test: about 8 minutes here.

--fixtures FILE: only the sections listed there (tests/sweep/fixtures.txt:
every section that once failed with exit 1, and the issue's public cases),
and --fast: a few meshes at 5 heights per axis; both run in make test.

Usage: sweep.py BIN_DIR [MAX_MESHES] | sweep.py --fixtures FILE BIN_DIR | sweep.py --fast BIN_DIR
(SWEEP_JOBS: --jobs, default 2)"""
import collections, json, os, subprocess, sys, tarfile, tempfile, time

DATA = "/usr/share/doc/libcgal-dev/data.tar.gz"
HEIGHTS, SIDE = 15, 150.0
FAST = ["anchor.off", "cactus.off", "elephant.off", "pyramid.off", "rotor.off", "tetrahedron.off", "hole.off"]
# exit-1 codes (mp_code_name): the input was valid, the tool failed
INTERNAL = {"out_of_memory", "internal", "geometry_failed"}


def scaled_off(text, side=None):
    """The OFF text with its vertices scaled and moved so that the longest
    side of the box is side (default SIDE) mm, from the origin, and the
    box's sides; None if not a plain OFF."""
    side = SIDE if side is None else side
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
    s = side / max(h - l for h, l in zip(hi, lo))
    out = ["OFF", "%d %d 0" % (nv, nf)]
    out += ["%.9g %.9g %.9g" % tuple((p[a] - lo[a]) * s for a in range(3)) for p in pts]
    out += lines[at + nv:at + nv + nf]
    return "\n".join(out) + "\n", [(h - l) * s for h, l in zip(hi, lo)]


def height(size, axis, k, n=HEIGHTS):
    return size["xyz".index(axis)] * (0.05 + 0.9 * (k + 0.5) / n)


class Sweep:
    def __init__(self, bin_dir):
        self.bin = os.path.abspath(bin_dir)
        self.work = tempfile.mkdtemp(prefix="medialpart-sweep-")
        self.outcomes, self.failed, self.refused = collections.Counter(), [], []
        self.meshes = self.layers = 0

    def run(self, label, path, axis, zs):
        """Cuts the mesh at path along axis at zs and tallies the layers."""
        out = os.path.join(self.work, "%s_%s" % (label, axis))
        r = subprocess.run([os.path.join(self.bin, "medialpart"), "part", path, "--axis", axis, "--z",
                            ",".join("%.9g" % z for z in zs), "-q", "--no-coherent", "--jobs",
                            os.environ.get("SWEEP_JOBS", "2"), "-o", out], capture_output=True, text=True, timeout=1800)
        summary = os.path.join(out, "summary.json")
        if not os.path.exists(summary):
            self.refused.append((label + " " + axis, r.stderr.strip().splitlines()[-1][:120]
                                 if r.stderr.strip() else "exit %d" % r.returncode))
            return
        for row in json.load(open(summary))["layers"]:
            self.layers += 1
            if "error" in row:
                code = row["error"]["code"]
                self.outcomes[code] += 1
                self.failed.append((label, axis, row["z"], code, row["error"]["message"][:110]))
            else:
                self.outcomes["empty" if row.get("empty") else "ok"] += 1

    def mesh(self, tar, name, scaled):
        """(path, size) of a mesh of the archive written here, scaled or as it is; None if not plain OFF."""
        try:
            text = tar.extractfile("data/meshes/" + name).read().decode("latin-1")
            got = scaled_off(text) if scaled else (text, None)
        except (KeyError, ValueError, IndexError):
            got = None
        if not got:
            self.refused.append((name, "not a plain OFF"))
            return None
        path = os.path.join(self.work, ("s_" if scaled else "") + name)
        open(path, "w").write(got[0] if scaled else text)
        self.meshes += 1
        return path, got[1]

    def report(self, t0):
        print("\n| outcome | layers | exit |\n|---|---|---|")
        for code, n in self.outcomes.most_common():
            print("| %s | %d | %s |" % (code, n, "0" if code in ("ok", "empty") else "1" if code in INTERNAL else "2"))
        print("\n%d meshes, %d layers; %d meshes or axes refused as a whole" % (self.meshes, self.layers,
                                                                               len(self.refused)))
        for what, why in self.refused:
            print("  refused: %s: %s" % (what, why))
        if self.failed:
            print("\n| mesh | axis | height (mm) | code | message |\n|---|---|---|---|---|")
            for f in self.failed:
                print("| %s | %s | %.4g | %s | %s |" % f)
        internal = sum(n for c, n in self.outcomes.items() if c in INTERNAL)
        print("\nsweep: %d layers, %d internal errors (exit 1), %d refused by their geometry (exit 2), %.0f s"
              % (self.layers, internal, sum(n for c, n in self.outcomes.items() if c not in INTERNAL | {"ok", "empty"}),
                 time.time() - t0))
        return internal


def main():
    t0 = time.time()
    args = sys.argv[1:]
    mode = args.pop(0) if args and args[0] in ("--fixtures", "--fast") else None
    fixtures = args.pop(0) if mode == "--fixtures" else None
    sw = Sweep(args[0] if args else "bin")
    limit = int(args[1]) if len(args) > 1 else 10 ** 9
    if not os.path.exists(DATA):
        print("sweep: %s is missing (Debian's libcgal-demo; make deps installs it)" % DATA)
        sys.exit(1)
    with tarfile.open(DATA) as tar:
        if fixtures:
            for line in open(fixtures):
                line = line.split("#")[0].split()
                if not line:
                    continue
                name, axis, at = line
                key, value = at.split("=")
                got = sw.mesh(tar, name, key == "k")
                if got:
                    z = height(got[1], axis, int(value)) if key == "k" else float(value)
                    sw.run(name, got[0], axis, [z])
        else:
            names = sorted(os.path.basename(m) for m in tar.getnames()
                           if m.startswith("data/meshes/") and m.endswith(".off"))
            names = [n for n in names if n in FAST] if mode == "--fast" else names[:limit]
            n = 5 if mode == "--fast" else HEIGHTS
            for name in names:
                got = sw.mesh(tar, name, True)
                if not got:
                    continue
                for axis in "xyz":
                    sw.run(name, got[0], axis, [height(got[1], axis, k, n) for k in range(n)])
                if not mode:
                    print("  %-36s %d layers so far, %d failed" % (name, sw.layers, len(sw.failed)), flush=True)
    internal = sum(n for c, n in sw.outcomes.items() if c in INTERNAL)
    if not mode or internal or sw.layers == 0:  # (make test's tiers: the tally alone when all went well)
        sw.report(t0)
    if mode:  # the make test tiers: their last line for the suite's tally
        print("sweep%s: %d passed, %d failed" % (" fixtures" if fixtures else " fast", sw.layers - internal, internal))
    sys.exit(1 if internal or (mode and sw.layers == 0) else 0)


if __name__ == "__main__":
    main()
