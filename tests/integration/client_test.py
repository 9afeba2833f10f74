#!/usr/bin/python3
"""Tests of the clients against the real daemon: the CLI's --server mode and
`part` (the C client library underneath, including reconnect-and-resubmit),
and the Python client over TCP and HTTP with its example script.
Usage: client_test.py BIN_DIR   Last line: "clients: N passed, M failed"."""
import json, os, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
sys.argv[1:] = [os.path.join(BIN, "medialpartd")]  # the harness reads the daemon path from argv
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "clients", "python"))
import harness as h  # noqa: E402
from medialpart_client import Client, MedialpartError, load_layer  # noqa: E402

CLI = os.path.join(BIN, "medialpart")
FASTARGS = ["--samples", "200", "--population", "8", "--generations", "2", "--no-refine"]
D = h.Daemon("--workers", "2", *h.UNBOUNDED)  # long jobs to cancel
SERVER = "127.0.0.1:%d" % D.tcp


def cli(*args, **kw):
    return subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120, **kw)


def strip(path):
    d = json.load(open(path))
    d.pop("timing_ms")
    return d


@h.test
def cli_server_gives_the_same_result_as_in_process():
    t = tempfile.mkdtemp()
    f = os.path.join(h.CORPUS, "real_bunny_z045.json")
    a = cli("partition", f, "-q", "-o", t + "/local.json", "--generations", "30")
    b = cli("partition", f, "-q", "-o", t + "/remote.json", "--generations", "30", "--server", SERVER)
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    assert strip(t + "/local.json") == strip(t + "/remote.json")
    a = cli("partition", f, "-q", "-o", t + "/l2.json", "--svg", t + "/local.svg", "--generations", "10")
    b = cli("partition", f, "-q", "-o", t + "/r2.json", "--svg", t + "/remote.svg", "--generations", "10", "--server", SERVER)
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    assert open(t + "/local.svg").read() == open(t + "/remote.svg").read()  # the same picture
    assert strip(t + "/l2.json") == strip(t + "/r2.json")


@h.test
def cli_server_errors_keep_their_codes():
    t = tempfile.mkdtemp()
    with open(t + "/bad.json", "w") as f:
        f.write('{"type":"Polygon","coordinates":[[[0,0],[10,10],[10,0],[0,10]]]}')
    r = cli("partition", t + "/bad.json", "-q", "-o", t + "/out.json", "--server", SERVER)
    assert r.returncode == 2 and r.stderr.startswith("medialpart: self_intersection: ring 0"), r.stderr
    assert not os.path.exists(t + "/out.json")
    r = cli("partition", t + "/bad.json", "-q", "--server", "127.0.0.1:1")
    assert r.returncode == 1 and "connect_failed" in r.stderr, r.stderr


def balancer(close_first):
    """A TCP 'load balancer' on a free port: it closes its first close_first
    connections without a byte (as HAProxy does while a killed daemon is
    still in its pool), and joins the later ones to the daemon."""
    import socket, threading
    lis = socket.socket()
    lis.bind(("127.0.0.1", 0))
    lis.listen(16)
    seen = [0]

    def pipe(a, b):
        try:
            while True:
                data = a.recv(65536)
                if not data:
                    break
                b.sendall(data)
        except OSError:
            pass
        for s in (a, b):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def serve():
        while True:
            try:
                c, _ = lis.accept()
            except OSError:
                return
            seen[0] += 1
            if seen[0] <= close_first:
                c.close()
                continue
            d = socket.create_connection(("127.0.0.1", D.tcp))
            threading.Thread(target=pipe, args=(c, d), daemon=True).start()
            threading.Thread(target=pipe, args=(d, c), daemon=True).start()

    threading.Thread(target=serve, daemon=True).start()
    return lis, seen


@h.test
def a_connection_closed_unanswered_is_tried_again():
    """The C library (the CLI's --server) and the Python client meet a
    balancer that closes a new connection before the daemon answers: they
    try again; one that always does so is named, not waited on for ever."""
    f = os.path.join(h.CORPUS, "syn_plus.json")
    lis, seen = balancer(2)
    r = cli("partition", f, "-q", *FASTARGS, "--server", "127.0.0.1:%d" % lis.getsockname()[1])
    assert r.returncode == 0 and json.loads(r.stdout)["robots"] >= 1 and seen[0] == 3, (r.returncode, r.stderr, seen)
    lis.close()
    lis, seen = balancer(10 ** 6)
    r = cli("partition", f, "-q", *FASTARGS, "--server", "127.0.0.1:%d" % lis.getsockname()[1])
    want = "closed the connection before answering a ping (9 tries)"
    assert r.returncode == 1 and "connect_failed" in r.stderr and want in r.stderr and seen[0] == 9, (r.stderr, seen)
    lis.close()
    lis, seen = balancer(1)
    try:
        Client.tcp("127.0.0.1", lis.getsockname()[1])
        raise AssertionError("the Python client took a closed connection for a daemon")
    except ConnectionError as e:  # transient: the caller's retry (the farm's) gets the next one
        assert "closed the connection before answering a ping" in str(e), e
    with Client.tcp("127.0.0.1", lis.getsockname()[1]) as c:
        assert c.partition(load_layer(f), samples=200, population=8, generations=2, refine=False)["robots"] >= 1
    lis.close()


def summary(path):
    d = json.load(open(path))
    for k in ("timing_ms", "source"):
        d.pop(k, None)
    for l in d.get("layers", []):
        l.pop("file", None)
    return d


@h.test
def a_hung_daemon_does_not_hang_the_farm():
    """part --server through HAProxy with one of two daemons SIGSTOPped (for
    good, and for a while): its silent connections are given up after
    --server-timeout and their runs go to the other daemon; every layer
    counted once, the summary the same as on a healthy daemon.  A lone
    daemon stopped for good: exit 1 with a message, not a hang (issue 28, 7)."""
    import signal
    t = tempfile.mkdtemp()
    mesh = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "bracket.off")
    gens = "300" if "/san/" in CLI else "2000"  # (about 0.4 s a layer, ASan's build about 7 times slower: the runs are
    args = ["part", mesh, "-q", "--layer-height", "2", "--no-coherent", "--team", "0", "--jobs", "4", "--generations",
            gens, "--stall", gens]  # under way when the daemon stops)
    ref = cli(*args, "-o", t + "/ref", "--server", SERVER)
    assert ref.returncode == 0, ref.stderr
    a, b = (h.Daemon("--workers", "1", "--proxy-from", "127.0.0.1", *h.UNBOUNDED) for _ in range(2))
    hp, port, _ = h.haproxy([a, b])
    try:
        for pause in (None, 6):
            t0 = time.time()
            p = subprocess.Popen([CLI, *args, "-o", t + "/farm%s" % pause, "--server", "127.0.0.1:%d" % port,
                                  "--server-timeout", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            time.sleep(1)
            os.kill(a.p.pid, signal.SIGSTOP)
            if pause:
                subprocess.Popen(["sh", "-c", "sleep %d; kill -CONT %d" % (pause, a.p.pid)])
            out, err = p.communicate(timeout=300)
            r = subprocess.CompletedProcess(p.args, p.returncode, out, err)
            took = time.time() - t0
            print("  one of two daemons stopped %s: exit %d in %.1f s" % ("for %d s" % pause if pause else "for good",
                                                                       r.returncode, took))
            assert r.returncode == 0 and summary(t + "/farm%s/summary.json" % pause) == summary(t + "/ref/summary.json"), \
                r.stderr[-600:]
            assert "taken for hung" in r.stderr, r.stderr[-400:]
            if not pause:
                os.kill(a.p.pid, signal.SIGCONT)
            time.sleep(6)  # (HAProxy sees it up again: rise 2 at 1 s, after its checks time out)
        t0 = time.time()  # a lone daemon, direct, stopped for good in the middle of the part
        p = subprocess.Popen([CLI, *args, "-o", t + "/alone", "--server", "127.0.0.1:%d" % a.tcp, "--server-timeout", "2"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1)
        os.kill(a.p.pid, signal.SIGSTOP)
        out, err = p.communicate(timeout=300)
        print("  a lone daemon stopped for good: exit %d in %.1f s" % (p.returncode, time.time() - t0))
        assert p.returncode == 1 and "taken for hung" in err and "connect_failed" in err, err[-400:]
        os.kill(a.p.pid, signal.SIGCONT)
    finally:
        hp.terminate()
        hp.wait()
        a.stop(), b.stop()


@h.test
def part_server_names_the_protocol_codes():
    """A layer the daemon refuses with one of the protocol's own codes (busy:
    its queue is full) is printed by that name, not 'unknown' (issue 28, 11)."""
    d = h.Daemon("--workers", "1", "--queue", "2", "--max-inflight", "8", *h.UNBOUNDED)
    try:
        c = d.conn()
        slow = {"generations": 100000, "stall": 100000}
        for k in range(3):  # one running, two queued: the queue is full
            c.send({"v": 1, "id": "s%d" % k, "op": "partition", "layer": load_layer(os.path.join(h.CORPUS, "syn_L.json")),
                    "params": slow})
            c.until(lambda e: e["event"] in ("accepted", "error"))
        f = os.path.join(h.CORPUS, "syn_T.json")
        r = cli("part", f, "-q", "-o", tempfile.mkdtemp(), "--server", "127.0.0.1:%d" % d.tcp)
        assert r.returncode == 1 and "| busy: the queue is full" in r.stdout and "unknown" not in r.stdout, (r.stdout, r.stderr)
        c.close()
    finally:
        d.stop()


@h.test
def cli_part_writes_one_result_per_layer_and_a_summary():
    t = tempfile.mkdtemp()
    src = os.path.join(t, "layers")
    os.mkdir(src)
    for k, name in enumerate(["syn_T.json", "syn_L.json", "syn_triangle.json"]):
        d = load_layer(os.path.join(h.CORPUS, name))
        d["z"] = 0.2 * (k + 1)
        json.dump(d, open(os.path.join(src, "layer%02d.json" % k), "w"))
    r = cli("part", src, "--server", SERVER, "-o", t, *FASTARGS)
    assert r.returncode == 0, r.stderr
    rows = [l for l in r.stdout.splitlines() if l.startswith("| layer0")]
    assert len(rows) == 3 and "| 0.2 |" in rows[0] and "| 0.6 |" in rows[2], r.stdout
    for k in range(3):
        res = json.load(open(os.path.join(t, "layer%02d.result.json" % k)))
        assert abs(res["layer"]["z"] - 0.2 * (k + 1)) < 1e-12 and res["robots"] > 0


@h.test
def c_client_reconnects_and_resubmits():
    port = h.free_port()
    a = subprocess.Popen([h.DAEMON, "--tcp", "127.0.0.1:%d" % port, "--http", "", *h.UNBOUNDED], stderr=subprocess.DEVNULL)
    time.sleep(0.4)
    t = tempfile.mkdtemp()
    run = subprocess.Popen([CLI, "partition", os.path.join(h.CORPUS, "syn_H.json"), "-q", "-o", t + "/r.json",
                            "--generations", "1500", "--stall", "1500", "--server", "127.0.0.1:%d" % port],
                           stderr=subprocess.PIPE, text=True)
    time.sleep(0.8)
    a.kill(), a.wait()  # the daemon dies mid-job
    b = subprocess.Popen([h.DAEMON, "--tcp", "127.0.0.1:%d" % port, "--http", "", *h.UNBOUNDED], stderr=subprocess.DEVNULL)
    try:
        rc = run.wait(120)
        err = run.stderr.read()
        assert rc == 0 and "resubmitted 1 request" in err, (rc, err)
        assert json.load(open(t + "/r.json"))["robots"] > 0
    finally:
        b.terminate(), b.wait()


@h.test
def python_client_tcp():
    try:  # the HTTP port by mistake: said at once
        Client.tcp("127.0.0.1", D.http)
        raise AssertionError("no error")
    except MedialpartError as e:
        assert e.code == "connect_failed" and "answered HTTP" in e.message, e
    with Client.tcp("127.0.0.1", D.tcp) as c:
        assert c.ping()
        r = c.partition(load_layer(os.path.join(h.CORPUS, "syn_T.json")), generations=5)
        assert r["robots"] > 0 and len(r["cells"]) == r["robots"]
        kinds = [e["event"] for e in c.events(c.submit(load_layer(os.path.join(h.CORPUS, "syn_L.json")), generations=3))]
        assert kinds[0] == "accepted" and kinds[1] == "robots" and kinds[-1] == "result", kinds
        try:
            c.partition({"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10]]]})
            raise AssertionError("no error")
        except MedialpartError as e:
            assert e.code == "self_intersection"
        part = c.partition_part([load_layer(os.path.join(h.CORPUS, n)) for n in ("syn_T.json", "syn_star5.json")],
                                generations=3)
        assert len(part) == 2 and all(isinstance(x, dict) and x["robots"] >= 1 for x in part), part
        long = c.submit(load_layer(os.path.join(h.CORPUS, "syn_H.json")), generations=100000, stall=100000)
        c.cancel(long)
        assert [e for e in c.events(long)][-1]["code"] == "canceled"


@h.test
def python_client_http():
    c = Client.http("http://127.0.0.1:%d" % D.http)
    assert c.ping()
    r = c.partition(load_layer(os.path.join(h.CORPUS, "syn_T.json")), generations=5)
    assert r["robots"] > 0
    try:
        c.partition({"type": "Point", "coordinates": [0, 0]})
        raise AssertionError("no error")
    except MedialpartError as e:
        assert e.code == "invalid_geojson", e
    part = c.partition_part([load_layer(os.path.join(h.CORPUS, "syn_T.json")),
                             {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10]]]}], generations=3)
    assert isinstance(part[0], dict) and isinstance(part[1], MedialpartError) and part[1].code == "self_intersection"
    # the robot model, the team and bases over the wire (TCP does the same)
    rect = {"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 20], [0, 20], [0, 0]]]}
    r = c.partition(rect, robots=1, robot={"line": 0.4, "height": 0.2, "walls": 2, "infill": 1, "speed": 40})
    # (robot_test's rectangle by hand: 473.94 mm of walls, 52 rows of 98.53 mm and 51 links of 0.357 mm)
    assert abs(r["cells"][0]["toolpath_mm"] - 5615.648) < 0.01 and r["params"]["robot"]["walls"] == 2, r["cells"][0]
    r = c.partition(load_layer(os.path.join(h.CORPUS, "syn_H.json")), team=3, generations=3)
    assert r["robots"] <= 3 and r["params"]["max_robots"] == 3, r["robots"]
    r = c.partition(rect, bases=[[0, -10], [100, -10]], robot={"reach": 80, "base_spacing": 100})
    assert [x["from"] for x in r["cells"]] == [[0, -10], [100, -10]] and r["search"]["placement"] == "bases", r["cells"]
    try:
        c.partition(rect, robots=1, robot={"reach": 30})
        raise AssertionError("no error")
    except MedialpartError as e:
        assert e.code == "unreachable" and "30 mm" in e.message, e
    try:
        c.partition(rect, robot={"speed": -1})
        raise AssertionError("no error")
    except MedialpartError as e:
        assert e.code == "invalid_parameter" and "robot.speed" in e.message, e


BOX_OFF = ("OFF\n8 12 0\n0 0 0\n40 0 0\n40 20 0\n0 20 0\n0 0 3\n40 0 3\n40 20 3\n0 20 3\n"
           "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n"
           "3 3 0 4\n3 3 4 7\n")


@h.test
def python_client_meshes():
    """Whole parts: layer events as they come, then the summary, over TCP
    and HTTP; a refused mesh raises."""
    seen = []
    with Client.tcp("127.0.0.1", D.tcp) as c:
        kinds = [e["event"] for e in c.mesh_events(BOX_OFF.encode(), layer_height=1, params={"generations": 3})]
        assert kinds[0] == "accepted" and kinds.count("layer") == 3 and kinds[-1] == "summary", kinds
        layers, summary = c.partition_mesh(BOX_OFF.encode(), on_layer=seen.append, layer_height=1, units="cm",
                                           team=3, params={"generations": 3})
        assert len(layers) == 30 and all(isinstance(r, dict) and r["robots"] <= 3 for r in layers), len(layers)
        assert summary["placement"]["units"] == "cm" and summary["team"]["size"] == 3 and len(seen) == 30
        try:
            c.partition_mesh(b"solid nothing\nendsolid\n")
            raise AssertionError("no error")
        except MedialpartError as e:
            assert e.code == "invalid_mesh", e
    path = os.path.join(tempfile.mkdtemp(prefix="mp-py-"), "box.off")
    with open(path, "w") as f:
        f.write(BOX_OFF)
    layers, summary = Client.http("http://127.0.0.1:%d" % D.http).partition_mesh(path, layer_height=1, generations=3)
    assert len(layers) == 3 and all(isinstance(r, dict) for r in layers) and summary["makespan_s"] > 0, summary


@h.test
def python_example_script():
    r = subprocess.run(["/usr/bin/python3", os.path.join(HERE, "..", "..", "clients", "python", "partition_folder.py"),
                        os.path.join(HERE, "..", "..", "examples"), "--port", str(D.tcp), "--generations", "10"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "syn_plus.json" in r.stdout and "robots" in r.stdout, (r.stdout, r.stderr)


h.finish("clients", D)
