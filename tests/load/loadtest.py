#!/usr/bin/python3
"""Load test of medialpartd (make loadtest): prints a table of figures.

1. baseline: the job set through W independent `medialpart` CLI processes in
   parallel (W = the daemon's workers) - the machine's real parallel capacity;
2. TCP: 64 connections, 5000 jobs, each connection keeping a few in flight;
3. overload: 64 connections offering 4x the measured capacity for a while;
4. HTTP: wrk with a Lua body script against POST /v1/partition.
Every accepted job must get exactly one terminal event; the script exits 1
if one does not, or if throughput is under 90 % of the baseline.
Usage: loadtest.py BIN_DIR   (CORPUS defaults to ../shared/corpus, else tests/data/corpus)
"""
import asyncio, json, os, re, shutil, subprocess, sys, tempfile, time

BIN = sys.argv[1] if len(sys.argv) > 1 else "bin"
CORPUS = os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus")
WORKERS = int(os.environ.get("WORKERS", os.cpu_count() or 1))
JOBS = int(os.environ.get("JOBS", 5000))
CONNS = 64
PARAMS = {"samples": 400, "population": 16, "generations": 20}
SMALL = ["syn_L.json", "syn_T.json", "syn_triangle.json", "syn_star5.json", "syn_two_squares.json",
         "syn_dogbone.json", "real_elephant_x050.json", "real_bunny_y020.json"]
WRK_LAYER = "real_elephant_x050.json"  # one mid-size layer for every HTTP request
EV = re.compile(rb'"id":"([^"]*)","event":"(\w+)"')
CODE = re.compile(rb'"code":"(\w+)"')
LAYERS = [json.load(open(os.path.join(CORPUS, f))) for f in SMALL]
failures = []


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(p / 100 * len(xs)))] if xs else float("nan")


def baseline(n):
    """n jobs through WORKERS parallel CLI processes; jobs/s."""
    args = sum((["--" + k, str(v)] for k, v in PARAMS.items()), [])
    files = [os.path.join(CORPUS, SMALL[k % len(SMALL)]) for k in range(n)]
    t0, running, k = time.time(), [], 0
    while k < n or running:
        while k < n and len(running) < WORKERS:
            running.append(subprocess.Popen([os.path.join(BIN, "medialpart"), "partition", files[k], "-q", *args],
                                            stdout=subprocess.DEVNULL))
            k += 1
        running[0].wait()
        running = [p for p in running if p.poll() is None]
    return n / (time.time() - t0)


class Daemon:
    def __init__(self, *extra):
        self.dir = tempfile.mkdtemp()
        ports = os.path.join(self.dir, "ports")
        self.p = subprocess.Popen([os.path.join(BIN, "medialpartd"), "--tcp", "127.0.0.1:0", "--http", "127.0.0.1:0",
                                   "--ports-file", ports, "--workers", str(WORKERS), "--log-level", "warn", *extra])
        while not os.path.exists(ports):
            time.sleep(0.02)
        kv = dict(l.strip().split("=") for l in open(ports))
        self.tcp, self.http = int(kv["tcp"]), int(kv["http"])
        self.peak = 0

    def rss_mib(self):
        for line in open("/proc/%d/status" % self.p.pid):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
        return float("nan")

    def stop(self):
        self.p.terminate()
        return self.p.wait(60)


async def client(port, jobs, window, stats, pace=None):
    """Sends its jobs (keeping at most `window` in flight; pace = seconds
    between sends, None = as fast as the window allows) and reads events."""
    r, w = await asyncio.open_connection("127.0.0.1", port, limit=1 << 26)
    sent, pending, accepted = {}, set(), set()
    can_send = asyncio.Semaphore(window)

    async def reader():
        while len(sent) < len(jobs) or pending:
            line = await r.readline()
            if not line:
                raise RuntimeError("connection closed")
            m = EV.search(line, 0, 300)
            if not m:
                continue
            jid, ev = m.group(1).decode(), m.group(2)
            if ev == b"accepted":
                accepted.add(jid)
            elif ev in (b"result", b"error"):
                if jid not in pending:
                    stats["duplicates"] += 1
                    continue
                pending.discard(jid)
                can_send.release()
                if ev == b"result":
                    stats["ok"] += 1
                    stats["lat"].append(time.time() - sent[jid])
                else:
                    code = CODE.search(line).group(1).decode()
                    stats["errors"][code] = stats["errors"].get(code, 0) + 1
                    if code == "busy":
                        stats["busy_lat"].append(time.time() - sent[jid])
                        if jid in accepted:
                            stats["busy_after_accept"] += 1
                    elif jid in accepted:
                        stats["lat"].append(time.time() - sent[jid])
                if jid in accepted:
                    stats["terminal_for_accepted"] += 1

    task = asyncio.ensure_future(reader())
    for jid, text in jobs:
        await can_send.acquire()
        if task.done():
            break
        sent[jid] = time.time()
        pending.add(jid)
        w.write(text)
        await w.drain()
        if pace:
            await asyncio.sleep(pace)
    await task
    stats["accepted"] += len(accepted)
    w.close()


def make_jobs(prefix, n):
    out = []
    for k in range(n):
        jid = "%s-%d" % (prefix, k)
        req = {"v": 1, "id": jid, "op": "partition", "layer": LAYERS[k % len(LAYERS)], "params": PARAMS}
        out.append((jid, (json.dumps(req) + "\n").encode()))
    return out


def run_clients(port, total, window, pace=None):
    stats = {"ok": 0, "errors": {}, "lat": [], "busy_lat": [], "accepted": 0, "terminal_for_accepted": 0,
             "duplicates": 0, "busy_after_accept": 0}
    per = [make_jobs("c%d" % c, total // CONNS + (1 if c < total % CONNS else 0)) for c in range(CONNS)]

    async def main():
        await asyncio.gather(*(client(port, jobs, window, stats, pace) for jobs in per))

    t0 = time.time()
    asyncio.run(main())
    stats["wall"] = time.time() - t0
    return stats


def check(stats, label):
    if stats["duplicates"] or stats["terminal_for_accepted"] != stats["accepted"] or stats["busy_after_accept"]:
        failures.append("%s: %d accepted, %d terminal, %d duplicates" % (label, stats["accepted"],
                        stats["terminal_for_accepted"], stats["duplicates"]))


def wrk(port, seconds=10):
    if not shutil.which("wrk"):
        return None
    body = json.dumps({"v": 1, "id": "w", "layer": LAYERS[SMALL.index(WRK_LAYER)], "params": PARAMS})
    lua = os.path.join(tempfile.mkdtemp(), "post.lua")
    with open(lua, "w") as f:
        f.write('wrk.method = "POST"\nwrk.body = %s\nwrk.headers["Content-Type"] = "application/json"\n' % json.dumps(body))
        f.write('done = function(summary, latency, requests)\n'
                '  io.write(string.format("WRK %d %.1f %.1f %.1f %d %d\\n", summary.requests, '
                'summary.requests / (summary.duration / 1e6), latency:percentile(50) / 1000, '
                'latency:percentile(99) / 1000, summary.errors.status, summary.errors.timeout))\nend\n')
    out = subprocess.run(["wrk", "-t2", "-c32", "-d%ds" % seconds, "--timeout", "30s", "-s", lua,
                          "http://127.0.0.1:%d/v1/partition" % port], capture_output=True, text=True).stdout
    m = re.search(r"WRK (\d+) ([\d.]+) ([\d.]+) ([\d.]+) (\d+) (\d+)", out)
    return m.groups() if m else None


def main():
    print("load test: %d workers, %d connections, %d jobs, params %s, layers %s" % (WORKERS, CONNS, JOBS, PARAMS, SMALL))
    base = baseline(max(200, JOBS // 10))
    d = Daemon("--queue", "256")
    s = run_clients(d.tcp, JOBS, window=4)
    check(s, "tcp")
    thr = s["ok"] / s["wall"]
    rss_normal = d.rss_mib()
    # overload: offer 4x the measured throughput for ~10 s
    n_over = int(4 * thr * 10)
    pace = CONNS / (4 * thr)
    o = run_clients(d.tcp, n_over, window=10**6, pace=pace)
    check(o, "overload")
    rss_over = d.rss_mib()
    w = wrk(d.http)
    rc = d.stop()
    if rc != 0:
        failures.append("daemon exit status %d" % rc)
    ratio = thr / base
    print()
    print("| run | jobs | ok | errors | jobs/s | p50 ms | p99 ms | peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|")
    print("| %d CLI processes in parallel (baseline) | %d | | | %.1f | | | |" % (WORKERS, max(200, JOBS // 10), base))
    print("| TCP, %d connections, window 4 | %d | %d | %s | %.1f (%.0f %% of baseline) | %.1f | %.1f | %.1f |" % (
        CONNS, JOBS, s["ok"], s["errors"] or 0, thr, 100 * ratio, 1000 * pct(s["lat"], 50), 1000 * pct(s["lat"], 99), rss_normal))
    print("| TCP, 4x overload for 10 s | %d | %d | %s | %.1f | %.1f | %.1f | %.1f |" % (
        n_over, o["ok"], o["errors"], o["ok"] / o["wall"], 1000 * pct(o["lat"], 50), 1000 * pct(o["lat"], 99), rss_over))
    if w:
        print("| HTTP, wrk -t2 -c32 10 s, %s | %s | | %s non-2xx, %s timeouts | %s | %s | %s | |" % (
            WRK_LAYER, w[0], w[4], w[5], w[1], w[2], w[3]))
    print()
    print("overload: 'busy' answered in p50 %.2f ms / p99 %.2f ms; accepted jobs' p99 latency %.0f ms with a queue of 256"
          % (1000 * pct(o["busy_lat"], 50), 1000 * pct(o["busy_lat"], 99), 1000 * pct(o["lat"], 99)))
    print("every accepted job got exactly one terminal event: %s" % ("yes" if not failures else "NO"))
    if ratio < 0.9:
        failures.append("throughput %.1f jobs/s is %.0f %% of the CLI baseline (target 90 %%)" % (thr, 100 * ratio))
    for f in failures:
        print("FAIL:", f)
    print("loadtest: %d passed, %d failed" % (1 if not failures else 0, len(failures)))
    sys.exit(1 if failures else 0)


main()
