#!/usr/bin/python3
"""vs_ref.py - medialpart against the Python reference (../shared/ref), side by side, in `make bench`.

For every layer of the shared corpus (and its paper/ sections), at the reference's settings (2000
samples, population 60, 50 generations, seed 1), runs `medialpart partition` and the reference
(`/usr/bin/python3 ../shared/ref/medialpart_ref.py`) one after the other, RUNS times each,
interleaved, and prints the median wall-clock times of both (end to end: process start, reading,
all stages, writing the result), their ratio, both robot counts and both max/min; then the geometric
mean of the ratios.  A reference run over REF_TIMEOUT seconds is stopped and counted at that time
(the ratio is then a lower bound, marked >=).  Skips with a message when the reference or its
Python modules (scipy, shapely) are absent.

Usage: vs_ref.py CLI [REF]   (RUNS, default 1 reference and 3 medialpart runs; REF_TIMEOUT 120 s)
"""
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.path.abspath(sys.argv[1])
REF = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "..", "shared", "ref", "medialpart_ref.py")
RUNS = int(os.environ.get("RUNS", "1"))
OURS = 3 * RUNS
TIMEOUT = float(os.environ.get("REF_TIMEOUT", "120"))
ARGS = dict(samples=2000, pop=60, gens=50, seed=1)


def wall(cmd, timeout=None):
    t = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return time.perf_counter() - t, p.returncode, p.stderr
    except subprocess.TimeoutExpired:
        return None, -1, "timeout"


def main():
    if not os.path.exists(REF):
        print("vs_ref: the Python reference is absent (%s): skipped" % REF)
        return 0
    if subprocess.run(["/usr/bin/python3", "-c", "import scipy, shapely, numpy"], capture_output=True).returncode:
        print("vs_ref: scipy, shapely or numpy missing for /usr/bin/python3: skipped (make deps installs them)")
        return 0
    corpus = os.environ.get("CORPUS") or os.path.join(ROOT, "..", "shared", "corpus")
    files = sorted(glob.glob(os.path.join(corpus, "*.json"))) + sorted(glob.glob(os.path.join(corpus, "paper", "*.json")))
    if not files:
        print("vs_ref: no corpus at %s: skipped" % corpus)
        return 0
    print("\nmedialpart vs the Python reference, 2000 samples, population 60, 50 generations, seed 1 "
          "(wall clock, end to end; medialpart median of %d, reference median of %d):\n" % (OURS, RUNS))
    print("| layer | N (ours / ref) | medialpart s | reference s | ratio | max/min (ours / ref) |")
    print("|---|---|---|---|---|---|")
    logs, n_ok = [], 0
    with tempfile.TemporaryDirectory() as d:
        for f in files:
            name = os.path.relpath(f, corpus)
            ours, refs, bound = [], [], False
            for _ in range(RUNS):
                for _ in range(OURS // RUNS):
                    t, rc, err = wall([CLI, "partition", f, "-q", "-o", os.path.join(d, "m.json"), "--samples", "2000",
                                       "--population", "60", "--generations", "50", "--seed", "1",
                                       "--robot", "min_cell=0"])  # (the reference's N: no cell-size cap)
                    if rc == 0:
                        ours.append(t)
                t, rc, err = wall(["/usr/bin/python3", REF, f, "--alpha", "0.2", "--samples", "2000", "--pop", "60",
                                   "--gens", "50", "--seed", "1", "--out", os.path.join(d, "r.json")], TIMEOUT)
                if t is None:
                    refs.append(TIMEOUT)
                    bound = True
                elif rc == 0:
                    refs.append(t)
            if not ours or not refs:
                print("| %s | | | | failed | |" % name)
                continue
            m = json.load(open(os.path.join(d, "m.json")))
            r = json.load(open(os.path.join(d, "r.json"))) if not bound else None
            a, b = statistics.median(ours), statistics.median(refs)
            logs.append(math.log(b / a))
            n_ok += 1
            print("| %s | %d / %s | %.3f | %s%.2f | %s%.0f | %.4f / %s |" % (
                name, m["robots"], r["N"] if r else "?", a, ">=" if bound else "", b, ">=" if bound else "", b / a,
                m["imbalance"]["max_over_min"], "%.4f" % r["imbalance"]["max_over_min"] if r else "?"), flush=True)
    if logs:
        print("\nvs_ref: geometric mean of the ratios over %d layers: %.0f x (median %.0f x, min %.0f x)"
              % (n_ok, math.exp(sum(logs) / len(logs)), math.exp(statistics.median(logs)), math.exp(min(logs))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
