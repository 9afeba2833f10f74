#!/usr/bin/python3
"""Scale-out test (make scaletest): medialpartd instances behind HAProxy
(deploy/haproxy.cfg) on loopback.  Runs the same job set through 1 and
through 3 instances; in the 3-instance run one instance is killed (SIGKILL)
mid-run and restarted.  Clients reconnect through HAProxy and resubmit the
jobs a dead instance dropped; every job must end with exactly one result.
Prints a table; exits 1 if a job is lost or duplicated.
Usage: scaletest.py BIN_DIR   (CORPUS defaults to ../shared/corpus, else tests/data/corpus)"""
import asyncio, json, os, re, socket, subprocess, sys, time

BIN = sys.argv[1] if len(sys.argv) > 1 else "bin"
CORPUS = os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus")
JOBS = int(os.environ.get("JOBS", 1500))
CONNS = 16
WINDOW = 4
PARAMS = {"samples": 400, "population": 16, "generations": 20}
SMALL = ["syn_L.json", "syn_T.json", "syn_triangle.json", "syn_star5.json", "syn_two_squares.json",
         "syn_dogbone.json", "real_elephant_x050.json", "real_bunny_y020.json"]
LAYERS = [json.load(open(os.path.join(CORPUS, f))) for f in SMALL]
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
from harness import free_port  # noqa: E402

EV = re.compile(rb'"id":"([^"]*)","event":"(\w+)"')
CODE = re.compile(rb'"code":"(\w+)"')


class Instance:
    def __init__(self):
        self.tcp, self.http = free_port(), free_port()
        self.p = None

    def start(self):
        self.p = subprocess.Popen([os.path.join(BIN, "medialpartd"), "--tcp", "127.0.0.1:%d" % self.tcp, "--http",
                                   "127.0.0.1:%d" % self.http, "--workers", "1", "--log-level", "warn",
                                   "--proxy-from", "127.0.0.1"])  # (deploy/haproxy.cfg sends PROXY v2)
        for _ in range(100):
            try:
                socket.create_connection(("127.0.0.1", self.tcp), timeout=1).close()
                return
            except OSError:
                time.sleep(0.05)

    def kill(self):
        self.p.kill()
        self.p.wait()

    def stop(self):
        self.p.terminate()
        return self.p.wait(60)


def haproxy(instances):
    tcp, http = free_port(), free_port()
    env = dict(os.environ, MP_TCP_BIND="127.0.0.1:%d" % tcp, MP_HTTP_BIND="127.0.0.1:%d" % http)
    for k in range(3):
        i = instances[k % len(instances)]
        env["MP%d_TCP" % (k + 1)] = "127.0.0.1:%d" % i.tcp
        env["MP%d_HTTP" % (k + 1)] = "127.0.0.1:%d" % i.http
    p = subprocess.Popen(["haproxy", "-db", "-f", "deploy/haproxy.cfg"], env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    time.sleep(2.5)  # health checks: rise 2 at 1 s
    return p, tcp


async def client(port, jobs, st):
    """Runs its jobs to completion through HAProxy, reconnecting and
    resubmitting after a dropped connection and retrying 'busy'."""
    todo = list(jobs)  # (id, line) not yet sent
    open_ = {}         # id -> line, sent and not finished
    while todo or open_:
        try:
            r, w = await asyncio.open_connection("127.0.0.1", port, limit=1 << 26)
        except OSError:
            await asyncio.sleep(0.2)
            continue
        if open_:
            st["resubmitted"] += len(open_)
            for line in open_.values():
                w.write(line)
        try:
            while todo or open_:
                while todo and len(open_) < WINDOW:
                    jid, line = todo.pop(0)
                    open_[jid] = line
                    w.write(line)
                await w.drain()
                line = await asyncio.wait_for(r.readline(), 30)
                if not line:
                    raise ConnectionError("dropped")
                m = EV.search(line, 0, 300)
                if not m or m.group(2) not in (b"result", b"error"):
                    continue
                jid = m.group(1).decode()
                if jid not in open_:
                    st["duplicates"] += 1
                    continue
                if m.group(2) == b"result":
                    st["done"][jid] = st["done"].get(jid, 0) + 1
                    del open_[jid]
                else:
                    code = CODE.search(line).group(1).decode()
                    if code in ("busy", "shutting_down", "canceled"):
                        st["retried"] += 1
                        todo.append((jid, open_.pop(jid)))
                        await asyncio.sleep(0.05)
                    else:
                        st["errors"][code] = st["errors"].get(code, 0) + 1
                        del open_[jid]
        except (ConnectionError, OSError, asyncio.TimeoutError):
            st["reconnects"] += 1
            await asyncio.sleep(0.2)
        finally:
            w.close()


def run(port, label, chaos=None):
    jobs = []
    for k in range(JOBS):
        jid = "%s-%d" % (label, k)
        req = {"v": 1, "id": jid, "op": "partition", "layer": LAYERS[k % len(LAYERS)], "params": PARAMS}
        jobs.append((jid, (json.dumps(req) + "\n").encode()))
    st = {"done": {}, "errors": {}, "resubmitted": 0, "retried": 0, "reconnects": 0, "duplicates": 0}

    async def main():
        tasks = [asyncio.ensure_future(client(port, jobs[c::CONNS], st)) for c in range(CONNS)]
        if chaos:
            asyncio.ensure_future(chaos(st))
        await asyncio.gather(*tasks)

    t0 = time.time()
    asyncio.run(main())
    st["wall"] = time.time() - t0
    st["lost"] = JOBS - len(st["done"]) - sum(st["errors"].values())
    st["twice"] = sum(1 for v in st["done"].values() if v > 1)
    return st


def main():
    print("scale test: %d jobs, %d client connections (window %d), params %s, 1 worker per instance, %d cores"
          % (JOBS, CONNS, WINDOW, PARAMS, os.cpu_count()))
    one = Instance()
    one.start()
    hp, port = haproxy([one])
    s1 = run(port, "one")
    hp.terminate(), hp.wait()
    one.stop()
    three = [Instance() for _ in range(3)]
    for i in three:
        i.start()
    hp, port = haproxy(three)

    async def chaos(st):
        while len(st["done"]) < JOBS // 3:
            await asyncio.sleep(0.05)
        three[1].kill()
        st["killed_at"] = len(st["done"])
        await asyncio.sleep(1.0)
        three[1].start()

    s3 = run(port, "three", chaos)
    hp.terminate(), hp.wait()
    for i in three:
        i.stop()
    print()
    print("| instances | jobs | results | other errors | jobs/s | resubmitted after a drop | busy retries | reconnects | lost | twice |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, s in ((1, s1), (3, s3)):
        print("| %d%s | %d | %d | %s | %.1f | %d | %d | %d | %d | %d |" % (
            n, " (one killed after %d results, restarted 1 s later)" % s.get("killed_at", 0) if n == 3 else "",
            JOBS, len(s["done"]), s["errors"] or 0, len(s["done"]) / s["wall"], s["resubmitted"], s["retried"],
            s["reconnects"], s["lost"], s["twice"] + s["duplicates"]))
    print()
    print("speed-up 3 vs 1 instance: %.2fx (this machine has %d cores)" % (
        (len(s3["done"]) / s3["wall"]) / (len(s1["done"]) / s1["wall"]), os.cpu_count()))
    bad = [s for s in (s1, s3) if s["lost"] or s["twice"] or s["duplicates"] or s["errors"]]
    part_ok = part_over_a_farm()
    print("scaletest: %d passed, %d failed" % (3 - len(bad) - (not part_ok), len(bad) + (not part_ok)))
    sys.exit(1 if bad or not part_ok else 0)


def tube_off(path, ro=33.5, ri=30.0, n=24, h=120.0):
    """A closed n-gon tube, 120 mm tall: 120 layers at 1 mm."""
    import math
    ring = lambda r, z: [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), z) for k in range(n)]
    v = ring(ro, 0) + ring(ro, h) + ring(ri, 0) + ring(ri, h)
    ob, ot, ib, it = 0, n, 2 * n, 3 * n
    f = []
    for k in range(n):
        j = (k + 1) % n
        f += [(ob + k, ob + j, ot + j), (ob + k, ot + j, ot + k), (ib + j, ib + k, it + k), (ib + j, it + k, it + j)]
        f += [(ot + k, ot + j, it + j), (ot + k, it + j, it + k), (ob + k, ib + j, ob + j), (ob + k, ib + k, ib + j)]
    with open(path, "w") as o:
        o.write("OFF\n%d %d 0\n" % (len(v), len(f)))
        o.writelines("%r %r %r\n" % p for p in v)
        o.writelines("3 %d %d %d\n" % t for t in f)


def part_over_a_farm():
    """A 120-layer part (medialpart part --server LB --jobs 3) through
    HAProxy to 3 daemons, one killed (SIGKILL) while it runs: the summary
    equals the in-process one (each layer on its own, --no-coherent), no
    layer lost or counted twice."""
    import tempfile, threading
    d = tempfile.mkdtemp(prefix="mp-farm-")
    mesh = os.path.join(d, "tube.off")
    tube_off(mesh)
    cli = os.path.join(BIN, "medialpart")
    common = ["--layer-height", "1", "--no-coherent", "--team", "0", "-q", "--samples", "400", "--population", "16",
              "--generations", "20"]
    t0 = time.time()
    local = subprocess.run([cli, "part", mesh, "-o", os.path.join(d, "local"), *common], capture_output=True, text=True)
    t_local = time.time() - t0
    three = [Instance() for _ in range(3)]
    for i in three:
        i.start()
    hp, port = haproxy(three)
    killed = {}

    def chaos():
        time.sleep(1.0)
        three[1].kill()
        killed["at"] = time.time() - t0

    t0 = time.time()
    threading.Thread(target=chaos, daemon=True).start()
    farm = subprocess.run([cli, "part", mesh, "-o", os.path.join(d, "farm"), "--server", "127.0.0.1:%d" % port,
                           "--jobs", "3", *common], capture_output=True, text=True)
    t_farm = time.time() - t0
    hp.terminate(), hp.wait()
    for i in (three[0], three[2]):
        i.stop()
    ok = local.returncode == 0 and farm.returncode == 0
    key = lambda s: [(l["index"], l["z"], l.get("robots"), l.get("max_over_min"), l.get("error")) for l in s["layers"]]
    if ok:
        a = json.load(open(os.path.join(d, "local", "summary.json")))
        b = json.load(open(os.path.join(d, "farm", "summary.json")))
        ok = key(a) == key(b) and len(b["layers"]) == 120 and a["team"]["recommended"] == b["team"]["recommended"]
    print("\npart over a farm: 120 layers, 3 daemons behind HAProxy, --jobs 3, one daemon killed after %.1f s: "
          "%s in %.1f s (in-process, 2 threads: %.1f s); resubmitted: %s; summary equal to the in-process one: %s"
          % (killed.get("at", -1), "exit %d" % farm.returncode, t_farm, t_local,
             "yes" if "resubmitted" in farm.stderr else "no", "yes" if ok else "NO"))
    if not ok:
        print(local.stderr[-500:], farm.stderr[-1500:])
    return ok


main()
