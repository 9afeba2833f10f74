#!/usr/bin/python3
"""Integration tests of the daemon's defences (issue 10): the same answer
for the same request whatever ran before, the cost model, the request
deadline and the connection reserve, the write timeout and the global
output budget, connection caps under the fd limit, the auth limits (the
token before any body byte), HTTP half-close, strict framing and the
smuggling it stops, one HOST:PORT parser, and the CLI facing an oversized-line
refusal.  Each check is quick; `make attack` runs the same attacks at full
size with figures.  Usage: hardening_test.py medialpartd (bin/ beside it).
Last line: "hardening: N passed, M failed"."""
import json, os, socket, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import (DAEMON, FAST, Conn, Daemon, connect_many, curl, finish, haproxy, http_statuses, layer, metric,  # noqa: E402
                     raw_http, terminal, test)

BIN = os.path.dirname(DAEMON)
CLI = os.path.join(BIN, "medialpart")
D = Daemon("--workers", "2")
SQUARE = {"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]]]}


def strip_timing(r):
    r = dict(r)
    r.pop("timing_ms", None)
    return json.dumps(r, sort_keys=True)


def cli_result(path, params):
    out = tempfile.mktemp(suffix=".json")
    args = [CLI, "partition", path, "-q", "-o", out]
    for k, v in params.items():
        args += ["--" + k, str(v)]
    subprocess.run(args, check=True, capture_output=True, timeout=120)
    with open(out) as f:
        r = json.load(f)
    os.unlink(out)
    return r


def rss_kb(pid, field="VmHWM"):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return -1


def asan(pid):
    """1 for a daemon built with ASan: its quarantine holds freed memory, so RSS says nothing there."""
    with open("/proc/%d/maps" % pid) as f:
        return "libasan" in f.read()


def closed(sock, timeout=10):
    """Reads until EOF or reset; returns (bytes read, True) or (n, False) on timeout."""
    sock.settimeout(timeout)
    n = 0
    try:
        while True:
            b = sock.recv(1 << 16)
            if not b:
                return n, True
            n += len(b)
    except ConnectionResetError:
        return n, True
    except socket.timeout:
        return n, False


def stats(d):
    c = d.conn()
    c.send({"v": 1, "id": "st", "op": "stats"})
    st = c.recv()["stats"]
    c.close()
    return st


@test
def same_request_same_answer_on_one_and_two_workers():
    params = {"generations": 20, "seed": 3}
    want = strip_timing(cli_result(os.path.join(os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus"), "syn_L.json"), params))
    lay, other = layer("syn_L.json"), layer("syn_T.json")
    for workers in ("1", "2"):
        d = Daemon("--workers", workers)
        try:
            c = d.conn()
            for k in range(6):  # interleaved with another layer and other parameters
                c.send({"v": 1, "id": "a%d" % k, "op": "partition", "layer": lay, "params": params})
                c.send({"v": 1, "id": "b%d" % k, "op": "partition", "layer": other,
                        "params": {"generations": 3 + k, "population": 10 + k}})
            got = {}
            while len(got) < 12:
                e = c.recv()
                if terminal(e):
                    got[e["id"]] = e
            outs = {strip_timing(got["a%d" % k]["result"]) for k in range(6)}
            assert outs == {want}, ("workers", workers, len(outs), [o[:120] for o in outs])
            c.close()
        finally:
            d.stop()


def grid_of_holes(n):
    """A 1000 mm square with n tiny square holes on a grid (n < 10 000)."""
    side = 100
    holes = []
    for k in range(n):
        x, y = 10 * (k % side) + 4, 10 * (k // side) + 4
        holes.append([[x, y], [x, y + 2], [x + 2, y + 2], [x + 2, y], [x, y]])
    return {"type": "Polygon", "coordinates": [[[0, 0], [1000, 0], [1000, 1000], [0, 1000], [0, 0]], *holes]}


def many_parts(n):
    polys = []
    for k in range(n):
        x, y = 20 * (k % 40), 20 * (k // 40)
        polys.append([[[x, y], [x + 10, y], [x + 10, y + 10], [x, y + 10], [x, y]]])
    return {"type": "MultiPolygon", "coordinates": polys}


@test
def expensive_layers_are_refused_or_bounded():
    c = D.conn()
    t0 = time.time()
    c.send({"v": 1, "id": "holes", "op": "partition", "layer": grid_of_holes(9999)})
    e = c.until(terminal)[-1]
    assert e["event"] == "error" and e["code"] == "too_large" and "face evaluations" in e["message"], e
    assert time.time() - t0 < 120, "9,999 holes: %.1f s" % (time.time() - t0)  # a hang guard, not a speed claim
    # (the robots' reach off: 744 islands over 800 x 500 mm ride with robots up to 700 mm away; with the
    # default 300 mm reach the same layer is refused as unreachable, naming the point)
    c.send({"v": 1, "id": "parts", "op": "partition", "layer": many_parts(1000), "params": {"robot": {"reach": None}}})
    e = c.until(terminal)[-1]
    assert e["event"] == "result", e
    r = e["result"]
    assert r["robots"] == 256 and sum(r["robots_by_part"]) == 256, (r["robots"], sum(r["robots_by_part"]))
    assert sum(len(cell.get("islands", [])) for cell in r["cells"]) == 744
    c.close()


@test
def cost_limit_is_a_documented_option():
    c = D.conn()
    c.send({"v": 1, "id": "big", "op": "partition", "layer": layer("syn_H.json"),
            "params": {"generations": 5000, "stall": 5000}})
    e = c.until(terminal)[-1]
    assert e["code"] == "too_large" and "limit is 6e+07" in e["message"], e
    c.close()
    r = subprocess.run([CLI, "partition", "-q", "--generations", "5000", "--stall", "5000", "--max-work", "1e5",
                        os.path.join(os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus"), "syn_T.json")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "too_large" in r.stderr and "max_work" in r.stderr, r.stderr


@test
def http_half_close_still_gets_its_result():
    body = json.dumps({"layer": layer("syn_T.json"), "params": FAST}).encode()
    s = socket.create_connection(("127.0.0.1", D.http), timeout=60)
    s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n"
              % len(body) + body)
    s.shutdown(socket.SHUT_WR)
    data = b""
    while True:
        b = s.recv(65536)
        if not b:
            break
        data += b
    s.close()
    head, _, rest = data.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 200"), data[:300]  # the answer itself, no interim 102 (CPython takes it as final)
    assert json.loads(rest)["robots"] > 0


@test
def strict_http_headers():
    r = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nTransfer-Encoding : chunked\r\n\r\n0\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 400"), r[:200]
    r = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 501"), r[:200]
    r = raw_http(D.http, b"GET /healthz HTTP/1.1\r\nHost: x\r\nX: " + b"a" * 70000 + b"\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 431"), r[:200]
    r = raw_http(D.http, b"GET /healthz HTTP/2.0\r\nHost: x\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 505"), r[:200]
    chunked = json.dumps({"layer": SQUARE, "params": FAST}).encode()
    r = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
                 + b"%x\r\n" % 10 + chunked[:10] + b"\r\n" + b"%x\r\n" % (len(chunked) - 10) + chunked[10:]
                 + b"\r\n0\r\n\r\n")
    assert r.startswith(b"HTTP/1.1 200") and b'"robots"' in r, r[:300]


@test
def pipelined_wrong_tokens_close_at_the_third():
    d = Daemon("--auth-token", "s3cret")
    try:
        s = socket.create_connection(("127.0.0.1", d.tcp), timeout=10)
        lines = [json.dumps({"v": 1, "id": k, "op": "hello", "token": "guess%d" % k}) for k in range(95)]
        lines += [json.dumps({"v": 1, "id": "right", "op": "hello", "token": "s3cret"}),
                  json.dumps({"v": 1, "id": "p", "op": "ping"})]
        s.sendall(("\n".join(lines) + "\n").encode())
        f = s.makefile("rb")
        evs = [json.loads(l) for l in f]
        assert len(evs) == 3 and all(e["code"] == "unauthorized" for e in evs), evs
        s.close()
        for _ in range(3):  # 3 x 3 wrong = 9 (+3 above): this address is blocked now
            c = d.conn()
            for k in range(3):
                c.send({"v": 1, "id": k, "op": "hello", "token": "nope"})
            c.until(lambda e: False)
            c.close()
        c = d.conn()  # blocked: a wrong token closes at the first ...
        c.send({"v": 1, "id": "late", "op": "hello", "token": "nope"})
        e = c.recv()
        assert e["code"] == "unauthorized" and "too many from this address: closing" in e["message"], e
        assert c.recv() is None
        c.close()
        c = d.conn()  # ... and the right one is still taken (issue 28, 5: the lockout never refuses it)
        c.send({"v": 1, "id": "right", "op": "hello", "token": "s3cret"})
        assert c.recv()["event"] == "hello"
        c.close()
        code, body = curl("-D", "-", "-H", "Authorization: Bearer nope", "--data-binary", json.dumps({"layer": SQUARE}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 401 and "too many from this address" in body and "Connection: close" in body, (code, body)
        code, body = curl("-H", "Authorization: Bearer s3cret", "--data-binary", json.dumps({"layer": SQUARE, "params": FAST}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 200, (code, body[:300])
    finally:
        d.stop()


@test
def preauth_connections_get_almost_nothing():
    d = Daemon("--auth-token", "s3cret")
    try:
        s = socket.create_connection(("127.0.0.1", d.tcp), timeout=10)
        try:
            s.sendall(b'{"op":"ping"}\n' * 20000)  # 280 KB of pings, never reading
        except (BrokenPipeError, ConnectionResetError):
            pass
        n, gone = closed(s)
        assert gone and n <= 16384, (n, gone)
        assert asan(d.p.pid) or rss_kb(d.p.pid) < 100000, rss_kb(d.p.pid)
        s.close()
    finally:
        d.stop()


@test
def request_deadline_and_reserve_against_slow_clients():
    d = Daemon("--max-connections", "8", "--read-timeout-ms", "1000")
    try:
        slow = []
        for _ in range(12):  # more than the slots, each trickling a request
            try:
                s = socket.create_connection(("127.0.0.1", d.tcp), timeout=5)
                s.sendall(b"{")
                slow.append(s)
            except OSError:
                pass
        c = d.conn()  # a real client still gets in: the stalest trickler makes room
        c.send({"v": 1, "id": "real", "op": "ping"})
        assert c.recv()["event"] == "pong"
        c.close()
        t0, alive = time.time(), slow[-1]
        try:
            while time.time() - t0 < 5:  # one byte every 0.2 s does not keep it alive
                alive.sendall(b" ")
                time.sleep(0.2)
        except (BrokenPipeError, ConnectionResetError):
            pass
        n, gone = closed(alive, 5)
        assert gone and time.time() - t0 < 5, time.time() - t0
        for s in slow:
            s.close()
        assert stats(d)  # still serving
    finally:
        d.stop()


@test
def clients_that_never_read_are_dropped_and_memory_stays_bounded():
    import re
    d = Daemon("--write-timeout-ms", "500", "--max-buffered-bytes", str(3 << 20))
    try:
        base = rss_kb(d.p.pid, "VmRSS")
        socks = []
        for _ in range(4):
            s = socket.create_connection(("127.0.0.1", d.tcp), timeout=5)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            s.setblocking(False)
            socks.append(s)
        line = b'{"op":"stats"}\n' * 4000
        t0 = time.time()
        while time.time() - t0 < 2:  # as much as they take, never reading
            for s in socks:
                try:
                    s.send(line)
                except OSError:  # full (EAGAIN), or already dropped
                    pass
            time.sleep(0.01)

        def dropped():
            body = curl("http://127.0.0.1:%d/metrics" % d.http)[1]
            return sum(int(n) for n in re.findall(r'connections_closed_total\{why="(?:shed|timeout)"\} (\d+)', body))
        while dropped() < 4 and time.time() - t0 < 120:  # not read from meanwhile: reading would let them go on
            time.sleep(0.2)
        assert dropped() >= 4, "%d of 4 clients that never read dropped after %.1f s" % (dropped(), time.time() - t0)
        for s in socks:
            n, gone = closed(s, 5)
            assert gone
            s.close()
        peak = rss_kb(d.p.pid)
        assert asan(d.p.pid) or peak - base < 64000, (base, peak)
        c = d.conn()
        c.send({"v": 1, "id": "fresh", "op": "ping"})
        assert c.recv()["event"] == "pong"
        c.close()
    finally:
        d.stop()


@test
def connection_caps_fit_the_fd_limit():
    """At 256 descriptors the caps shrink to fit with a reserve (logged), so
    a flood of 400 idle HTTP connections leaves a ping and /healthz their
    descriptors: both answer during the flood."""
    d = Daemon(nofile=256)
    try:
        text = d.logtext()
        assert "RLIMIT_NOFILE is 256" in text and "max_http_connections 256 ->" in text, text[-600:]
        socks = connect_many(d.http, 400)
        time.sleep(0.5)
        t0 = time.time()
        c = d.conn()
        c.send({"op": "ping"})
        assert c.recv()["event"] == "pong"
        c.close()
        assert curl("--max-time", "5", "http://127.0.0.1:%d/healthz" % d.http) == (200, "ok")
        took = time.time() - t0
        assert "out of file descriptors" not in d.logtext(), d.logtext()[-500:]
        for s in socks:
            s.close()
        assert took < 5, took
    finally:
        d.stop()


@test
def http_framing_is_strict_on_a_real_daemon():
    """The parser's table (tests/unit/test_httpparse.c) holds on the wire:
    a few of its cases, each one request and one answer, then closed."""
    base = b"Host: x\r\n"
    cases = [
        (b"GET /healthz HTTP/1.1\r\n\r\n", 400),                                  # no Host
        (b"GET /healthz HTTP/1.1\r\n" + base + base + b"\r\n", 400),                 # two
        (b"GET\t/healthz HTTP/1.1\r\n" + base + b"\r\n", 400),
        (b"GET /healthz HTTP/1.1\r\n" + base + b"X: a\rb\r\n\r\n", 400),            # bare CR
        (b"GET /" + b"a" * 1100 + b" HTTP/1.1\r\n" + base + b"\r\n", 414),
        (b"PROPFIND /healthz HTTP/1.1\r\n" + base + b"\r\n", 501),
        (b"POST /v1/partition HTTP/1.1\r\n" + base + b"Expect: foo\r\nContent-Length: 2\r\n\r\n{}", 417),
        (b"POST /v1/partition HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n", 400),
        (b"POST /v1/partition HTTP/1.1\r\n" + base + b"Transfer-Encoding: chunked\r\n\r\n0x2\r\n{}\r\n0\r\n\r\n", 400),
        (b"POST /v1/partition HTTP/1.1\r\n" + base + b"Transfer-Encoding: chunked\r\n\r\n1\r\n{\r\n-1\r\n", 400),
        (b"GET http://x/healthz HTTP/1.1\r\n" + base + b"\r\n", 200),                 # absolute-form
    ]
    for raw, want in cases:
        r = raw_http(D.http, raw)
        assert r.startswith(b"HTTP/1.1 %d " % want), (raw[:60], r[:200])
        assert len(http_statuses(r)) == 1, r[:400]
    r = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\n" + base + b"Expect: foo\r\nContent-Length: 2\r\n\r\n{}")
    assert b"417 Expectation Failed" in r, r[:100]


@test
def a_nul_cannot_smuggle_a_second_request():
    """A NUL inside a header used to hide Content-Length: the body then ran
    as a second request the proxy never saw.  Now: one 400, the body is
    never read as a request, and the request counter does not move."""
    inner = json.dumps({"layer": SQUARE, "params": FAST}).encode()
    hidden = b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nContent-Length: %d\r\n\r\n" % len(inner) + inner
    before = metric(D.http, 'medialpart_requests_total{proto="http"}')
    r = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nX-A: a\0b\r\nContent-Length: %d\r\n\r\n"
                 % len(hidden) + hidden)
    assert r.startswith(b"HTTP/1.1 400") and len(http_statuses(r)) == 1, r[:300]
    assert b"NUL" in r, r[:300]
    time.sleep(0.3)
    assert metric(D.http, 'medialpart_requests_total{proto="http"}') == before


@test
def the_token_is_checked_before_any_body_byte():
    """With a token, a POST's head alone is answered 401 (no 100 Continue):
    the 15 MiB it announces are never read nor buffered."""
    d = Daemon("--auth-token", "s3cret")
    try:
        s = socket.create_connection(("127.0.0.1", d.http), timeout=5)
        s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\n"
                  b"Content-Length: 15728640\r\n\r\n")
        data = s.recv(65536)
        assert data.startswith(b"HTTP/1.1 401"), data[:200]
        assert b"100 Continue" not in data, data[:200]
        s.close()
        s = socket.create_connection(("127.0.0.1", d.http), timeout=5)
        s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer s3cret\r\n"
                  b"Expect: 100-continue\r\nContent-Length: 2\r\n\r\n")
        assert s.recv(65536).startswith(b"HTTP/1.1 100 Continue"), "no 100 Continue with the right token"
        s.sendall(b"{}")
        data = s.recv(65536)
        assert data.startswith(b"HTTP/1.1 400"), data[:200]  # authorized, then the body is read: not a request
        s.close()
    finally:
        d.stop()


@test
def non_finite_query_values_are_refused_by_name():
    mesh = b"solid t\nendsolid t\n"
    for q in ("layer_height=nan", "layer_height=inf", "z=1,nan"):
        code, body = curl("--data-binary", mesh.decode(), "-H", "Content-Type: model/stl",
                          "http://127.0.0.1:%d/v1/parts?%s" % (D.http, q))
        assert code == 400 and q.split("=")[0] in body and "finite" in body, (q, code, body)


@test
def large_requests_are_parsed_off_the_io_thread_in_order():
    import math
    ring = [[round(50 * math.cos(2 * math.pi * k / 30000), 9), round(50 * math.sin(2 * math.pi * k / 30000), 9)]
            for k in range(30000)]
    big = {"type": "Polygon", "coordinates": [ring + [ring[0]]]}
    line = json.dumps({"v": 1, "id": "big", "op": "partition", "layer": big, "params": FAST})
    assert len(line) > 600000
    c = D.conn()
    c.send(line + "\n" + json.dumps({"v": 1, "id": "after", "op": "ping"}) + "\n")
    evs = c.until(lambda e: e.get("id") == "big" and terminal(e))
    order = [(e["id"], e["event"]) for e in evs]
    assert order[0] == ("big", "accepted") and ("after", "pong") in order, order[:4]
    assert evs[-1]["event"] == "result", evs[-1]
    c.close()
    path = tempfile.mktemp(suffix=".json")
    with open(path, "w") as f:
        json.dump({"layer": big, "params": FAST}, f)
    code, body = curl("--data-binary", "@" + path, "http://127.0.0.1:%d/v1/partition" % D.http)
    os.unlink(path)
    assert code == 200 and json.loads(body)["robots"] >= 1, (code, body[:200])


@test
def one_strict_hostport_parser():
    for opt, bad in (("--http", "127.0.0.1:78x9"), ("--tcp", "127.0.0.1:"), ("--tcp", "127.0.0.1:99999"),
                     ("--modbus-listen", "localhost:1502x")):
        r = subprocess.run([DAEMON, opt, bad], capture_output=True, text=True, timeout=10)
        assert r.returncode == 2 and bad.split(":")[-1] in r.stderr, (opt, bad, r.returncode, r.stderr)


@test
def cli_server_reports_an_oversized_line_instead_of_hanging():
    d = Daemon("--max-request-bytes", "4096")
    try:
        path = os.path.join(os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus"), "real_dragon_x050.json")
        r = subprocess.run([CLI, "partition", path, "-q", "--server", "127.0.0.1:%d" % d.tcp],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "too_large" in r.stderr, (r.returncode, r.stderr)
    finally:
        d.stop()


def circle(n, r=50.0):
    import math
    pts = [[r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n)] for k in range(n)]
    return {"type": "Polygon", "coordinates": [pts + [pts[0]]]}


SLOW_JOB = {"generations": 100000, "stall": 100000}


@test
def queued_layers_are_in_the_budget():
    """A queued layer holds its parsed points: they count against
    max_buffered_bytes, so past it a new request is busy (with the figures),
    never queued to grow the daemon (issue 28, 3)."""
    d = Daemon("--workers", "1", "--max-buffered-bytes", str(4 << 20), "--max-work", "1000000000000000")
    try:
        c = d.conn()
        c.send({"v": 1, "id": "run", "op": "partition", "layer": SQUARE, "params": SLOW_JOB})
        c.until(lambda e: e["event"] == "progress")
        big = circle(20000)  # 20,000 points: 320 kB parsed
        codes = []
        for k in range(30):
            c.send({"v": 1, "id": "q%d" % k, "op": "partition", "layer": big, "params": FAST})
            e = c.until(lambda e: e["event"] in ("accepted", "error"))[-1]
            codes.append(e.get("code", "accepted"))
            if e["event"] == "error":
                break
        assert codes[-1] == "busy" and 3 < len(codes) < 30, codes
        assert "of its 4194304-byte budget (max_buffered_bytes; jobs may hold three quarters)" in e["message"], e
        c2 = d.conn()  # another client's small job still fits
        c2.send({"v": 1, "id": "small", "op": "partition", "layer": SQUARE, "params": FAST})
        assert c2.until(lambda e: e["event"] in ("accepted", "error"))[-1]["event"] == "accepted"
        c2.close()
        c.close()
    finally:
        assert d.stop() == 0


@test
def a_sync_answer_over_the_budget_is_shed_with_a_status():
    """POST /v1/partition keeps every layer's result until it answers: the
    results count against the budget, and past it the request is answered
    busy (429, Retry-After) and its jobs dropped, never cut without a word
    (issue 28, 9)."""
    d = Daemon("--workers", "2", "--max-buffered-bytes", str(1 << 20))
    try:
        layers = [SQUARE] * 400
        t0 = time.time()
        code, body = curl("-D", "-", "--data-binary", json.dumps({"layers": layers, "params": FAST}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        took = time.time() - t0
        assert code == 429 and "Retry-After: 1" in body and "shed: this connection held" in body, (code, body[:400])
        print("  400 layers' results on a 1 MiB budget: 429 after %.1f s" % took)
        code, body = curl("--data-binary", json.dumps({"layer": SQUARE, "params": FAST}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 200, (code, body[:300])  # the daemon goes on
    finally:
        assert d.stop() == 0


@test
def a_mesh_that_cannot_fit_is_refused_by_its_cost():
    """A mesh's slicer costs about 256 bytes a triangle: charged before it is
    built, so a mesh over the budget is too_large naming the figures."""
    import struct
    tris = []
    for i in range(60):  # 60 x 60 cubes: 43,200 triangles, ~10 MB charged
        for j in range(60):
            v = [(2 * i + x, 2 * j + y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
            for t in [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4), (2, 6, 7), (2, 7, 3), (0, 4, 6),
                      (0, 6, 2), (1, 3, 7), (1, 7, 5)]:
                tris.append([v[k] for k in t])
    path = tempfile.mktemp(suffix=".stl")
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0")
    d = Daemon("--max-buffered-bytes", str(8 << 20))
    try:
        code, body = curl("--data-binary", "@" + path, "-H", "Content-Type: model/stl",
                          "http://127.0.0.1:%d/v1/parts?layer_height=0.5" % d.http)
        assert code == 413 and "slicing 43200 triangles (10 MB, beyond the file's 2) needs about 8 MB; the daemon's budget is 8 MB" \
            in body, (code, body[:300])
    finally:
        assert d.stop() == 0
        os.unlink(path)


def post_from(src, port, token, body):
    """A POST /v1/partition from source address src: (status, body)."""
    head = "POST /v1/partition HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer %s\r\nContent-Length: %d\r\n" \
           "Connection: close\r\n\r\n" % (token, len(body))
    got = raw_http(port, head.encode() + body, timeout=30, src=src)
    codes = http_statuses(got)
    return (codes[0] if codes else 0), got.decode(errors="replace")


@test
def behind_haproxy_the_right_token_is_never_locked_out():
    """deploy/haproxy.cfg with a token: its TCP check (an unauthenticated
    ping) keeps the servers up, PROXY v2 tells the daemon each client's
    address, and one client's 24 wrong tokens lock out neither another
    client nor its own right token (issue 28, 5 and 6)."""
    d = Daemon("--auth-token", "s3cret-token", "--proxy-from", "127.0.0.1")
    hp, tcp, http = haproxy([d])
    try:
        c = Conn(tcp)  # through HAProxy's TCP pool: up only if its check passed
        c.send({"v": 1, "id": "h", "op": "hello", "token": "s3cret-token"})
        assert c.recv()["event"] == "hello"
        c.send({"v": 1, "id": "p", "op": "partition", "layer": SQUARE, "params": FAST})
        assert c.until(terminal)[-1]["event"] == "result"
        c.close()
        body = json.dumps({"layer": SQUARE, "params": FAST}).encode()
        wrong = [post_from("127.0.0.2", http, "guess%d" % k, body) for k in range(24)]
        assert all(code == 401 for code, _ in wrong), [code for code, _ in wrong]
        assert "too many from this address" in wrong[-1][1] and "too many" not in wrong[0][1], wrong[-1][1][-200:]
        assert post_from("127.0.0.3", http, "s3cret-token", body)[0] == 200  # another client
        assert post_from("127.0.0.2", http, "s3cret-token", body)[0] == 200  # the guesser's own right token
        log = d.logtext()
        assert "127.0.0.2:" in log and "127.0.0.3:" in log, log[-800:]  # the clients, not HAProxy
        raw = socket.create_connection(("127.0.0.1", d.http), timeout=10)  # a malformed header from a trusted address
        raw.sendall(b"\r\n\r\n\0\r\nQUIT\n\x99\x11\x00\x0c" + b"\0" * 12)
        assert closed(raw)[1]
    finally:
        hp.terminate()
        hp.wait()
        assert d.stop() == 0


@test
def http_keep_alive_and_continue_as_the_rfc_says():
    """A second Connection: keep-alive does not undo close; an HTTP/1.0
    client's Expect: 100-continue is ignored (RFC 9110 10.1.1) (issue 28, 11)."""
    body = json.dumps({"layer": SQUARE, "params": FAST}).encode()
    got = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nConnection: close\r\nConnection: keep-alive\r\n"
                   b"Content-Length: %d\r\n\r\n" % len(body) + body + b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
    assert http_statuses(got) == [200] and b"Connection: close" in got, got[:300]
    got = raw_http(D.http, b"POST /v1/partition HTTP/1.0\r\nExpect: 100-continue\r\nContent-Length: %d\r\n\r\n"
                   % len(body) + body)
    assert http_statuses(got) == [200] and b"100 Continue" not in got, got[:300]
    got = raw_http(D.http, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nExpect: 100-continue\r\nConnection: close\r\n"
                   b"Content-Length: %d\r\n\r\n" % len(body) + body)
    assert http_statuses(got) == [100, 200], got[:300]


finish("hardening", D)
