#!/usr/bin/python3
"""make attack: every attack of issues 10 and 18 against the real daemon,
at full size, with figures (RSS peak, slots, log lines, the latency a real client
sees).  Bounded in time (about 3 minutes).  Prints a Markdown table (the
docs/daemon.md's "Attack suite" table is this output) and exits 1 when a defence
does not hold.  Usage: attack.py BIN_DIR"""
import json, os, socket, statistics, subprocess, sys, threading, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "integration"))
BIN = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin")
sys.argv = [sys.argv[0], os.path.join(BIN, "medialpartd")]
import harness as h  # noqa: E402

ROWS, FAILED = [], []
SQUARE = {"type": "Polygon", "coordinates": [[[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]]]}


def row(item, what, before, after, ok):
    ROWS.append((item, what, before, after, "held" if ok else "**NOT HELD**"))
    if not ok:
        FAILED.append(item)
    print("  %-4s %-58s %s" % ("ok" if ok else "FAIL", what, after), flush=True)


def rss(pid, field="VmHWM"):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) // 1024
    return -1


def is_open(s):
    """False once the peer has closed s (reads what is pending)."""
    s.setblocking(False)
    try:
        while True:
            if s.recv(65536) == b"":
                return False
    except BlockingIOError:
        return True
    except OSError:
        return False


def ping_ms(port, timeout=5):
    t0 = time.time()
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
        s.sendall(b'{"v":1,"id":1,"op":"ping"}\n')
        ok = b"pong" in s.recv(4096)
        s.close()
        return (time.time() - t0) * 1000 if ok else None
    except OSError:
        return None


def curl_ms(url):
    t0 = time.time()
    code, _ = h.curl("--max-time", "5", url)
    return (time.time() - t0) * 1000 if code == 200 else None


def watch(probe, seconds, every=0.5):
    """Runs probe() every `every` s for `seconds`; (median ms, max ms, failures)."""
    got, fails, t0 = [], 0, time.time()
    while time.time() - t0 < seconds:
        v = probe()
        if v is None:
            fails += 1
        else:
            got.append(v)
        time.sleep(every)
    return (statistics.median(got) if got else float("nan"), max(got) if got else float("nan"), fails)


def strip(r):
    r = dict(r)
    r.pop("timing_ms", None)
    return json.dumps(r, sort_keys=True)


def determinism():
    lay, other = h.layer("syn_L.json"), h.layer("syn_T.json")
    for workers in ("1", "2"):
        d = h.Daemon("--workers", workers)
        c = d.conn()
        for k in range(12):
            c.send({"v": 1, "id": "a%d" % k, "op": "partition", "layer": lay})
            c.send({"v": 1, "id": "b%d" % k, "op": "partition", "layer": other, "params": {"generations": 2 + k}})
        got = {}
        while len(got) < 24:
            e = c.recv()
            if h.terminal(e):
                got[e["id"]] = e
        n = len({strip(got["a%d" % k]["result"]) for k in range(12)})
        ev = sorted({got["a%d" % k]["result"]["search"]["evaluations"] for k in range(12)})
        row("1", "syn_L x12 on one connection, %s worker(s), interleaved" % workers, "2-3 distinct results",
            "%d distinct (evaluations %s)" % (n, ev), n == 1)
        c.close()
        d.stop()


def flood(port, line, conns, seconds):
    """conns connections that send line over and over and never read."""
    socks = [socket.create_connection(("127.0.0.1", port), timeout=5) for _ in range(conns)]
    for s in socks:
        s.setblocking(False)
    data, t0, closed = line * 2000, time.time(), 0
    while time.time() - t0 < seconds and closed < len(socks):
        for s in socks:
            if s.fileno() < 0:
                continue
            try:
                s.send(data)
            except BlockingIOError:
                pass
            except OSError:
                s.close()
                closed += 1
        time.sleep(0.005)
    for s in socks:
        s.close()
    return closed


def memory():
    d = h.Daemon()
    base = rss(d.p.pid, "VmRSS")
    closed = flood(d.tcp, b'{"op":"stats"}\n', 4, 10)
    peak = rss(d.p.pid)
    row("2", "4 connections pipelining stats, never reading, 10 s: RSS peak", "5 MB -> 1.06 GB",
        "%d MB -> %d MB, %d of 4 dropped" % (base, peak, closed), peak < 200)
    d.stop()
    d = h.Daemon("--auth-token", "s3cret")
    base = rss(d.p.pid, "VmRSS")
    closed = flood(d.tcp, b'{"op":"ping"}\n', 1, 5)
    peak = rss(d.p.pid)
    row("2", "1 unauthenticated connection sending pings, 5 s: RSS peak", "270 MB",
        "%d MB -> %d MB, dropped: %s" % (base, peak, "yes" if closed else "no"), peak < 64 and closed == 1)
    d.stop()


def trickle(port, n, head, seconds, probe):
    """n connections that send `head` one byte every 3 s; probe() meanwhile."""
    socks = h.connect_many(port, n)
    result, t0, pos = {}, time.time(), 0

    def drip():
        nonlocal pos
        while time.time() - t0 < seconds:
            for s in socks:
                try:
                    s.send(head[pos % len(head):pos % len(head) + 1])
                except OSError:
                    pass
            pos += 1
            time.sleep(3)

    th = threading.Thread(target=drip)
    th.start()
    result["probe"] = watch(probe, seconds)
    th.join()
    alive = sum(is_open(s) for s in socks)
    for s in socks:
        s.close()
    return len(socks), alive, result["probe"]


def slots():
    d = h.Daemon()
    n, alive, (med, worst, fails) = trickle(d.tcp, 1030, b'{"op":"ping"}', 15, lambda: ping_ms(d.tcp))
    row("3", "TCP: %d connections trickling a byte every 3 s, 15 s" % n, "all 1,024 slots held, clients refused",
        "real client ping median %.1f ms, max %.0f ms, %d refused; %d tricklers left" % (med, worst, fails, alive),
        fails == 0 and alive < 50)
    n, alive, (med, worst, fails) = trickle(d.http, 300, b"GET /healthz HTTP/1.1\r\nHost: x\r\n", 15,
                                            lambda: curl_ms("http://127.0.0.1:%d/healthz" % d.http))
    row("3", "HTTP: %d connections sending headers a byte every 3 s, 15 s" % n, "no cap, header lives past 28 s",
        "curl median %.1f ms, max %.0f ms, %d failed; %d slow ones left" % (med, worst, fails, alive),
        fails == 0 and alive < 50)
    d.stop()


def fds():
    d = h.Daemon(nofile=256)
    time.sleep(0.1)
    lines0 = len(d.logtext().splitlines())
    socks = h.connect_many(d.http, 400, timeout=2)
    time.sleep(6)
    lines = len(d.logtext().splitlines()) - lines0
    stat = open("/proc/%d/stat" % d.p.pid).read().split(")")[1].split()
    cpu = (float(stat[11]) + float(stat[12])) / os.sysconf("SC_CLK_TCK")
    for s in socks:
        s.close()
    time.sleep(0.3)
    ok = curl_ms("http://127.0.0.1:%d/healthz" % d.http)
    # The caps now fit the fd limit (issue 18): the flood is met by eviction, not EMFILE; every connection
    # is logged (connected, evicted, closed), so the bound is per connection, not per second.
    row("4", "RLIMIT_NOFILE 256, 400 HTTP connections, 6 s", "1.46 M log lines, busy loop",
        "%d log lines (%.1f per connection), %.2f s CPU, healthz after: %s" % (lines, lines / 400, cpu,
                                                                                "%.0f ms" % ok if ok else "failed"),
        lines <= 4 * 400 and ok is not None and cpu < 3)
    d.stop()


def mbpoll_ms(port):
    t0 = time.time()
    r = subprocess.run(["mbpoll", "-m", "tcp", "-a", "1", "-0", "-r", "0", "-t", "4", "-1", "-o", "2", "-p", str(port),
                        "-c", "1", "127.0.0.1"], capture_output=True, timeout=20)
    return (time.time() - t0) * 1000 if r.returncode == 0 else None


def modbus():
    d = h.Daemon("--modbus-mode", "server", "--modbus-listen", "127.0.0.1:0", "--modbus-idle-timeout-ms", "3000")
    mb = d.ports["modbus"]
    idle = [socket.create_connection(("127.0.0.1", mb), timeout=5) for _ in range(16)]
    time.sleep(0.3)
    t = mbpoll_ms(mb)
    time.sleep(4)
    left = sum(is_open(s) for s in idle)
    for s in idle:
        s.close()
    row("5", "Modbus: 16 idle connections, then a PLC (mbpoll)", "every PLC locked out",
        "mbpoll %s; idle ones left after 4 s (timeout 3 s): %d" % ("%.0f ms" % t if t else "failed", left),
        t is not None and left == 0)
    d.stop()


def auth():
    d = h.Daemon("--auth-token", "s3cret")
    s = socket.create_connection(("127.0.0.1", d.tcp), timeout=10)
    lines = [json.dumps({"v": 1, "id": k, "op": "hello", "token": "g%d" % k}) for k in range(95)]
    s.sendall(("\n".join(lines + [json.dumps({"v": 1, "id": "r", "op": "hello", "token": "s3cret"}),
                                  json.dumps({"v": 1, "id": "p", "op": "ping"})]) + "\n").encode())
    answers = [json.loads(l) for l in s.makefile("rb")]
    s.close()
    pong = any(a.get("event") == "pong" for a in answers)
    row("6", "95 wrong hellos + the right one + ping, in one write", "all answered, then authenticated",
        "%d answers, then closed; authenticated: %s" % (len(answers), "yes" if pong else "no"),
        len(answers) == 3 and not pong)
    t0, guesses, blocked = time.time(), 0, 0
    while time.time() - t0 < 3:
        c = socket.create_connection(("127.0.0.1", d.tcp), timeout=5)
        c.sendall(b'{"v":1,"id":1,"op":"hello","token":"guess"}\n')
        msg = c.recv(4096)
        blocked += b"too many" in msg
        guesses += b"wrong token" in msg and b"too many" not in msg
        c.close()
    row("6", "reconnecting guesses from one address, 3 s", "~5,000 guesses/s",
        "%d guesses checked in 3 s, %d refused unchecked" % (guesses, blocked), guesses <= 12)
    d.stop()


def expensive():
    d = h.Daemon()
    holes = [[[10 * (k % 100) + 4, 10 * (k // 100) + 4], [10 * (k % 100) + 4, 10 * (k // 100) + 6],
              [10 * (k % 100) + 6, 10 * (k // 100) + 6], [10 * (k % 100) + 6, 10 * (k // 100) + 4],
              [10 * (k % 100) + 4, 10 * (k // 100) + 4]] for k in range(9999)]
    layers = {"9,999 holes": {"type": "Polygon", "coordinates": [[[0, 0], [1000, 0], [1000, 1000], [0, 1000], [0, 0]], *holes]},
              "1,000 parts": {"type": "MultiPolygon", "coordinates": [
                  [[[20 * (k % 40), 20 * (k // 40)], [20 * (k % 40) + 10, 20 * (k // 40)],
                    [20 * (k % 40) + 10, 20 * (k // 40) + 10], [20 * (k % 40), 20 * (k // 40) + 10],
                    [20 * (k % 40), 20 * (k // 40)]]] for k in range(1000)]}}
    c = d.conn()
    for name, lay in layers.items():
        t0 = time.time()
        c.send({"v": 1, "id": name, "op": "partition", "layer": lay})
        e = c.until(h.terminal)[-1]
        dt = time.time() - t0
        what = e.get("code") or "result, %d robots" % e["result"]["robots"]
        row("7", "a layer with %s (inside the limits)" % name, "> 300 s, a worker held",
            "%s in %.1f s" % (what, dt), dt < 10 and e["event"] in ("result", "error") and what != "deadline_exceeded")
    c.close()
    d.stop()


def small_ones():
    d = h.Daemon()
    body = json.dumps({"layer": SQUARE, "params": h.FAST}).encode()
    s = socket.create_connection(("127.0.0.1", d.http), timeout=30)
    s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nContent-Length: %d\r\n\r\n" % len(body) + body)
    s.shutdown(socket.SHUT_WR)
    reply = b"".join(iter(lambda: s.recv(65536), b""))
    s.close()
    while reply.startswith(b"HTTP/1.1 1"):  # interim responses (102 Processing)
        reply = reply.split(b"\r\n\r\n", 1)[1]
    status = reply.split(b"\r\n", 1)[0].decode()
    row("8", "HTTP POST then shutdown(SHUT_WR)", "503 canceled", status, " 200 " in status + " ")
    s = socket.create_connection(("127.0.0.1", d.http), timeout=10)
    s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nTransfer-Encoding : chunked\r\n\r\n0\r\n\r\n")
    status = s.recv(4096).split(b"\r\n", 1)[0].decode()
    s.close()
    row("9", "'Transfer-Encoding : chunked' (space before the colon)", "treated as absent", status, " 400 " in status)
    big = b'{"op":"ping","pad":"' + b"x" * (15 << 20) + b'"}\n'
    lat = []
    done = threading.Event()

    def send_big():
        b = socket.create_connection(("127.0.0.1", d.tcp), timeout=30)
        b.sendall(big)
        b.recv(100)
        b.close()
        done.set()

    p = d.conn()
    p.s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def one_ping():
        t0 = time.time()
        p.s.sendall(b'{"v":1,"id":1,"op":"ping"}\n')  # one write: no Nagle wait
        p.recv()
        return (time.time() - t0) * 1000
    base = [one_ping() for _ in range(20)]
    th = threading.Thread(target=send_big)
    th.start()
    while not done.is_set():
        lat.append(one_ping())
        time.sleep(0.005)
    th.join()
    p.close()
    row("9", "a 15 MiB line on one connection: another's ping latency", "I/O thread stalls ~0.3 s",
        "max %.0f ms, median %.2f ms over %d pings (%.2f ms before)" % (max(lat), statistics.median(lat), len(lat),
                                                                       statistics.median(base)), max(lat) < 200)
    r = subprocess.run([h.DAEMON, "--http", "127.0.0.1:78x9"], capture_output=True, text=True, timeout=10)
    row("9", "--http 127.0.0.1:78x9", "listens on port 78", "exit %d: %s" % (r.returncode, r.stderr.strip()[:70]),
        r.returncode == 2)
    d.stop()
    d = h.Daemon("--max-request-bytes", "4096")
    t0 = time.time()
    r = subprocess.run([os.path.join(BIN, "medialpart"), "partition", "-q", "--server", "127.0.0.1:%d" % d.tcp,
                        os.path.join(h.CORPUS, "real_dragon_x050.json")], capture_output=True, text=True, timeout=60)
    row("9", "medialpart partition --server, line over the daemon's limit", "hangs forever",
        "exit %d in %.1f s (%s)" % (r.returncode, time.time() - t0, r.stderr.split(":")[1].strip() if ":" in r.stderr else ""),
        r.returncode == 2)
    d.stop()
    d = h.Daemon("--modbus-mode", "server", "--modbus-listen", "127.0.0.1:0")
    mb = d.ports["modbus"]
    g = socket.create_connection(("127.0.0.1", mb), timeout=5)
    g.sendall(bytes([0, 1, 0, 7, 0, 2, 1, 0xFF]))
    try:
        got = g.recv(100)
    except ConnectionResetError:
        got = b""
    g.close()
    row("9", "Modbus frame with protocol id 7 and function 0xFF", "malformed exception reply",
        "closed" if got == b"" else "answered %r" % got, got == b"")
    d.stop()


def keep_sending(s, seconds, chunk=b"x" * 65536):
    """Sends chunk until the peer closes or time is up; bytes sent."""
    s.setblocking(False)
    sent, t0 = 0, time.time()
    while time.time() - t0 < seconds:
        try:
            sent += s.send(chunk)
        except BlockingIOError:
            time.sleep(0.002)
        except OSError:
            break
    return sent


def chunk_wrap():
    d = h.Daemon("--max-request-bytes", str(1 << 20))
    s = socket.create_connection(("127.0.0.1", d.http), timeout=5)
    s.sendall(b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n1\r\na\r\n-1\r\n")
    answer = s.recv(4096)
    sent = keep_sending(s, 4)  # read and dropped while the connection lingers, then closed
    s.close()
    peak = rss(d.p.pid)
    row("18.1", "chunk size -1 after a chunk, then 4 s of bytes (limit 1 MiB)", "806 MB RSS after 400 MiB",
        "%s; %d MB RSS peak (%d MiB sent, discarded)" % (h.http_statuses(answer), peak, sent >> 20),
        h.http_statuses(answer) == [400] and peak < 40)
    d.stop()


def flood_bodies(port, n, head, seconds):
    socks = []
    for _ in range(n):
        c = socket.create_connection(("127.0.0.1", port), timeout=5)
        c.sendall(head)
        c.setblocking(False)
        socks.append(c)
    t0, closed, chunk = time.time(), set(), b"x" * 65536
    while time.time() - t0 < seconds and len(closed) < n:
        for i, c in enumerate(socks):
            if i in closed:
                continue
            try:
                c.send(chunk)
            except BlockingIOError:
                pass
            except OSError:
                closed.add(i)
        time.sleep(0.001)
    for c in socks:
        c.close()
    return len(closed)


def unauthenticated_bodies():
    budget = 64
    d = h.Daemon("--auth-token", "s3cret", "--max-buffered-bytes", str(budget << 20))
    head = b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nContent-Length: %d\r\n\r\n" % (15 << 20)
    closed = flood_bodies(d.http, 40, head, 6)
    peak = rss(d.p.pid)
    row("18.2", "40 connections, 15 MiB bodies each, no token (budget %d MiB)" % budget, "1.2 GB RSS, uncounted",
        "%d MB RSS peak; %d of 40 answered 401 at the head and closed" % (peak, closed), peak < 20 and closed == 40)
    d.stop()
    d = h.Daemon("--auth-token", "s3cret", "--max-buffered-bytes", str(budget << 20)) # (40 wrong tokens block the address)
    head = head.replace(b"Host: x\r\n", b"Host: x\r\nAuthorization: Bearer s3cret\r\n")
    closed = flood_bodies(d.http, 40, head, 8)
    peak = rss(d.p.pid)
    row("18.2", "the same with the token: bodies counted in the budget", "uncounted",
        "%d MB RSS peak (budget %d MiB), %d of 40 shed" % (peak, budget, closed), peak < budget + 24 and closed > 0)
    d.stop()


def smuggling():
    d = h.Daemon("--proxy-from", "127.0.0.1")  # (deploy/haproxy.cfg sends PROXY v2)
    hp, _, http_port = h.haproxy([d])
    inner = json.dumps({"layer": SQUARE, "params": h.FAST}).encode()
    hidden = b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nContent-Length: %d\r\n\r\n" % len(inner) + inner
    before = h.metric(d.http, 'medialpart_requests_total{proto="http"}')
    got = h.raw_http(http_port, b"POST /v1/partition HTTP/1.1\r\nHost: x\r\nX-A: a\0b\r\nContent-Length: %d\r\n\r\n"
              % len(hidden) + hidden)
    time.sleep(0.5)
    after = h.metric(d.http, 'medialpart_requests_total{proto="http"}')
    hp.terminate()
    hp.wait()
    row("18.3", "a NUL in a header through deploy/haproxy.cfg (hidden second POST)", "1 answer, 2 requests run",
        "answers %s, requests run %d" % (h.http_statuses(got) or "none", after - before), len(h.http_statuses(got)) <= 1 and after == before)
    d.stop()


def framing():
    d = h.Daemon()
    H = b"Host: x\r\n"
    cases = [
        ("no Host on HTTP/1.1", b"GET /healthz HTTP/1.1\r\n\r\n", 400, "200"),
        ("two Host", b"GET /healthz HTTP/1.1\r\n" + H + H + b"\r\n", 400, "200"),
        ("a tab in the request line", b"GET\t/healthz HTTP/1.1\r\n" + H + b"\r\n", 400, "200"),
        ("a bare CR in a value", b"GET /healthz HTTP/1.1\r\n" + H + b"X: a\rb\r\n\r\n", 400, "200"),
        ("a NUL in a value (Content-Length after it)",
         b"POST /v1/partition HTTP/1.1\r\n" + H + b"X: \0\r\nContent-Length: 2\r\n\r\n{}", 400, "headers dropped"),
        ("chunk size 0x2", b"POST /v1/partition HTTP/1.1\r\n" + H + b"Transfer-Encoding: chunked\r\n\r\n0x2\r\n{}\r\n0\r\n\r\n",
         400, "read as 2"),
        ("Transfer-Encoding on HTTP/1.0", b"POST /v1/partition HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n", 400,
         "chunked"),
        ("a 1,100-byte target", b"GET /" + b"a" * 1100 + b" HTTP/1.1\r\n" + H + b"\r\n", 414, "505"),
        ("an 8-letter method", b"PROPFINDX / HTTP/1.1\r\n" + H + b"\r\n", 501, "505"),
        ("Expect: foo", b"POST /v1/partition HTTP/1.1\r\n" + H + b"Expect: foo\r\nContent-Length: 2\r\n\r\n{}", 417,
         "417 Error"),
        ("an absolute-URI target", b"GET http://x/healthz HTTP/1.1\r\n" + H + b"\r\n", 200, "404"),
    ]
    for what, data, want, before in cases:
        st = h.http_statuses(h.raw_http(d.http, data))
        row("18.4", what, before, "%s" % (st or "no answer"), st == [want])
    code, body = h.curl("--data-binary", "solid x\nendsolid x\n", "-H", "Content-Type: model/stl",
                        "http://127.0.0.1:%d/v1/parts?layer_height=nan" % d.http)
    row("18.6", "?layer_height=nan on /v1/parts", "dropped, 1 mm used", "%d: %s" % (code, body[-70:]),
        code == 400 and "layer_height" in body)
    import http.client
    c = http.client.HTTPConnection("127.0.0.1", d.http, timeout=30)
    c.connect()
    body = json.dumps({"layer": SQUARE, "params": h.FAST})
    c.putrequest("POST", "/v1/partition")
    c.putheader("Content-Length", str(len(body)))
    c.endheaders(body.encode())
    c.sock.shutdown(socket.SHUT_WR)
    r = c.getresponse()
    text = r.read()
    row("18.6", "CPython http.client, request then shutdown(SHUT_WR)", "102 taken as final, empty body",
        "%d, %d bytes" % (r.status, len(text)), r.status == 200 and b"robots" in text)
    d.stop()


def big_layer(points):
    import math
    ring = [[round(50 * math.cos(2 * math.pi * k / points), 6), round(50 * math.sin(2 * math.pi * k / points), 6)]
            for k in range(points)]
    return json.dumps({"layer": {"type": "Polygon", "coordinates": [ring + [ring[0]]]},
                       "params": {"samples": 300, "population": 8, "generations": 5}})


def post_ms(port, body):
    t0 = time.time()
    r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code}", "--data-binary", "@-",
                        "http://127.0.0.1:%d/v1/partition" % port], input=body, capture_output=True, text=True, timeout=120)
    return (time.time() - t0) * 1000 if r.stdout == "200" else None


def mesh_jobs():
    sys.path.insert(0, HERE)
    import meshgen
    stl = meshgen.torus_stl(300, 300)  # 180,000 triangles, 9 MB
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "medialpart-attack-%d.stl" % os.getpid())
    with open(path, "wb") as f:
        f.write(stl)
    d = h.Daemon("--workers", "2")
    body = big_layer(9000)
    alone = statistics.median([post_ms(d.http, body) for _ in range(3)])
    up = subprocess.Popen(["curl", "-s", "-o", "/dev/null", "--data-binary", "@" + path, "-H", "Content-Type: model/stl",
                           "http://127.0.0.1:%d/v1/parts?layer_height=2&samples=200&generations=2" % d.http])
    time.sleep(0.3)
    during = post_ms(d.http, body)
    up.wait(120)
    row("18.5", "a %d KiB layer request during a 9 MB STL upload (2 workers)" % (len(body) >> 10), "6.1 s vs 0.12 s",
        "%.0f ms vs %.0f ms alone (%.2fx)" % (during or -1, alone, (during or 1e9) / alone),
        during is not None and during < 2 * alone)
    d.stop()
    big = meshgen.torus_stl(1000, 1000)  # 2,000,000 triangles, 100 MB
    with open(path, "wb") as f:
        f.write(big)
    del big
    d = h.Daemon("--max-request-bytes", str(128 << 20), "--max-buffered-bytes", str(512 << 20))
    code, _ = h.curl("--data-binary", "@" + path, "-H", "Content-Type: model/stl",
                     "http://127.0.0.1:%d/v1/parts?z=0.5&samples=200&generations=2" % d.http)
    peak = rss(d.p.pid)
    mb = os.path.getsize(path) / 1e6
    row("18.6", "a valid 100 MB STL (2 M triangles), one layer: RSS peak", "1 GB, 10x the body",
        "%d: %d MB, %.1fx the body" % (code, peak, peak * 1.048576 / mb), code == 200 and peak * 1.048576 / mb < 5)
    d.stop()
    os.unlink(path)


def fd_flood_probes():
    d = h.Daemon(nofile=256)
    socks = h.connect_many(d.http, 400, timeout=2)
    time.sleep(0.5)
    p, c = ping_ms(d.tcp), curl_ms("http://127.0.0.1:%d/healthz" % d.http)
    for s in socks:
        s.close()
    row("18.6", "RLIMIT_NOFILE 256, 400 idle HTTP connections: ping and /healthz during", "both fail",
        "ping %s, healthz %s" % ("%.1f ms" % p if p else "failed", "%.1f ms" % c if c else "failed"), p is not None and c is not None)
    d.stop()


def zip_3mf(path, parts):
    """A 3MF whose model is the text pieces of parts (an iterable), streamed."""
    import zipfile
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("_rels/.rels", '<?xml version="1.0"?><Relationships xmlns="http://schemas.openxmlformats.org/package/'
                   '2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="r0" Type="http://schemas.microsoft.'
                   'com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
        with z.open("3D/3dmodel.model", "w", force_zip64=True) as f:
            for piece in parts:
                f.write(piece.encode())


CUBE = ('<object id="1" type="model"><mesh><vertices>%s</vertices><triangles>%s</triangles></mesh></object>' % (
    "".join('<vertex x="%d" y="%d" z="%d"/>' % (x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)),
    "".join('<triangle v1="%d" v2="%d" v3="%d"/>' % t for t in [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5),
            (0, 5, 4), (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)])))
HEAD = ('<?xml version="1.0" encoding="UTF-8"?><model unit="millimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/'
        'core/2015/02"><resources>')


def post_mesh(d, path, query="layer_height=0.5"):
    t0 = time.time()
    code, body = h.curl("--data-binary", "@" + path, "-H", "Content-Type: model/3mf",
                        "http://127.0.0.1:%d/v1/parts?%s" % (d.http, query))
    return code, body, (time.time() - t0) * 1000


def three_mf():
    tmp = os.environ.get("TMPDIR", "/tmp")
    bomb = os.path.join(tmp, "medialpart-bomb-%d.3mf" % os.getpid())
    levels = "".join('<object id="%d" type="model"><components>%s</components></object>' % (
        k + 2, '<component objectid="%d"/>' % (k + 1) * 10) for k in range(6))
    zip_3mf(bomb, [HEAD, CUBE, levels, '</resources><build><item objectid="7"/></build></model>'])
    d = h.Daemon("--max-buffered-bytes", str(64 << 20))
    code, body, ms = post_mesh(d, bomb)
    row("28.1", "a %d-byte 3MF of nested components (10^6 cubes)" % os.path.getsize(bomb), "917 MB, 5.6 s, then 413",
        "%d in %.0f ms, RSS peak %d MB" % (code, ms, rss(d.p.pid)), code == 413 and ms < 100 + 1000 and rss(d.p.pid) < 64 + 64)
    d.stop()
    unused = os.path.join(tmp, "medialpart-unused-%d.3mf" % os.getpid())
    line = '<vertex x="0" y="0" z="0"/>' * 1000
    head, tail = CUBE.split("</vertices>")  # the unused vertices inside the object, after its own
    zip_3mf(unused, [HEAD, head, *(line for _ in range(10000)), "</vertices>", tail,
                     "</resources><build><item objectid='1'/></build></model>"])
    d = h.Daemon("--max-buffered-bytes", str(64 << 20))
    code, body, ms = post_mesh(d, unused)
    row("28.1", "a %d KB 3MF with 10^7 unused vertices" % (os.path.getsize(unused) >> 10), "612 MB, answered 200",
        "%d in %.0f ms, RSS peak %d MB: %s" % (code, ms, rss(d.p.pid), body.split('"message":"')[-1][:40]),
        code == 413 and rss(d.p.pid) < 64 + 64)
    d.stop()
    os.unlink(bomb), os.unlink(unused)


def repair_and_deadline():
    import struct
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "medialpart-dup-%d.stl" % os.getpid())
    with open(path, "wb") as f:
        f.write(b"\0" * 80 + struct.pack("<I", 100000))
        tri = struct.pack("<3f", 0, 0, 0) + b"".join(struct.pack("<3f", *p) for p in [(0, 0, 0), (10, 0, 10), (0, 10, 5)]) + b"\0\0"
        f.write(tri * 100000)
    d = h.Daemon()
    probes = []
    th = threading.Thread(target=lambda: probes.append(watch(lambda: curl_ms("http://127.0.0.1:%d/healthz" % d.http), 3, 0.2)))
    th.start()
    t0 = time.time()
    code, body = h.curl("--data-binary", "@" + path, "-H", "Content-Type: model/stl",
                        "http://127.0.0.1:%d/v1/parts?layer_height=0.5&deadline_ms=3000" % d.http)
    took = time.time() - t0
    th.join()
    med, worst, fails = probes[0]
    row("28.2", "100,000 copies of one triangle, 20 layers, deadline_ms=3000; /healthz during", "answered after 73.6 s",
        "%d in %.1f s; healthz median %.1f ms, max %.1f ms" % (code, took, med, worst), took < 3 + 1 and worst < 100 and not fails)
    import base64
    c = d.conn()  # the same mesh at 0.05 mm (200 layers), canceled after 1 s
    c.send({"v": 1, "id": "m", "op": "partition_mesh", "mesh_base64": base64.b64encode(open(path, "rb").read()).decode(),
            "layer_height": 0.05, "params": h.FAST})
    time.sleep(1)
    t0 = time.time()
    c.send({"v": 1, "id": "c", "op": "cancel", "target": "m"})
    evs = c.until(lambda e: e.get("id") == "m" and e["event"] in ("error", "summary"))
    took = time.time() - t0
    c.close()
    row("28.2", "the same mesh at 0.05 mm (200 layers) over TCP, canceled after 1 s", "9 s to act",
        "%s %.2f s after the cancel" % (evs[-1].get("code", evs[-1]["event"]), took), took < 1)
    d.stop()
    os.unlink(path)


def queued_budget():
    d = h.Daemon("--workers", "1", "--max-buffered-bytes", str(64 << 20), *h.UNBOUNDED)
    c = d.conn()
    c.send({"v": 1, "id": "run", "op": "partition", "layer": SQUARE, "params": {"generations": 100000, "stall": 100000}})
    c.until(lambda e: e["event"] == "progress")
    layer = json.dumps(json.loads(big_layer(99000))["layer"])
    accepted = busy = 0
    for k in range(245):
        c.send('{"v":1,"id":"q%d","op":"partition","layer":%s}' % (k, layer))
        e = c.until(lambda e: e["event"] in ("accepted", "error"))[-1]
        accepted += e["event"] == "accepted"
        busy += e.get("code") == "busy"
    peak = rss(d.p.pid)
    c.close()
    row("28.3", "245 queued 99k-vertex layers on a 64 MiB budget", "RSS 457 MB, all queued",
        "%d queued, %d busy; RSS peak %d MB" % (accepted, busy, peak), busy > 0 and peak < 64 + 64)
    d.stop()


def one_client_share():
    d = h.Daemon("--workers", "1", "--queue", "1024", *h.UNBOUNDED)
    c = d.conn()
    for k in range(1100):  # (each about 0.1 s: the fair queue serves the other client next)
        c.send({"v": 1, "id": "hog%d" % k, "op": "partition", "layer": SQUARE, "params": {"generations": 300, "stall": 300}})
    c.until(lambda e: e.get("id") == "hog1099" and e["event"] in ("accepted", "error"))
    codes = [h.curl("-o", "/dev/null", "--data-binary", json.dumps({"layer": SQUARE, "params": h.FAST}),
                    "http://127.0.0.1:%d/v1/partition" % d.http)[0] for _ in range(6)]
    ready = h.curl("http://127.0.0.1:%d/readyz" % d.http)[0]
    c.close()
    row("28.8", "one TCP client keeping its queue full: another's 6 POSTs, /readyz", "429 on 4 of 6, readyz 503",
        "POSTs %s, readyz %d" % (",".join(map(str, codes)), ready), codes == [200] * 6 and ready == 200)
    d.stop()


def sync_answer():
    d = h.Daemon("--max-buffered-bytes", str(64 << 20))
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "medialpart-3000-%d.json" % os.getpid())
    with open(path, "w") as f:
        json.dump({"layers": [SQUARE] * 3000, "params": h.FAST}, f)
    t0 = time.time()
    code, text = h.curl("-D", "-", "--data-binary", "@" + path, "http://127.0.0.1:%d/v1/partition" % d.http)
    os.unlink(path)
    row("28.9", "POST /v1/partition with 3,000 layers, 64 MiB budget", "515 MB RSS, no status after 29 s",
        "%d after %.1f s (%s), RSS peak %d MB" % (code, time.time() - t0, "shed" if "shed:" in text else "answered",
                                                  rss(d.p.pid)), code in (200, 429) and rss(d.p.pid) < 64 + 64)
    d.stop()


def main():
    t0 = time.time()
    for part in (determinism, memory, slots, fds, modbus, auth, expensive, small_ones, chunk_wrap, unauthenticated_bodies,
                 smuggling, framing, mesh_jobs, fd_flood_probes, three_mf, repair_and_deadline, queued_budget,
                 one_client_share, sync_answer):
        if os.environ.get("ATTACK_ONLY") and part.__name__ not in os.environ["ATTACK_ONLY"].split(","):
            continue  # ATTACK_ONLY=name,name runs only those
        print(part.__name__, flush=True)
        try:
            part()
        except Exception as e:  # noqa: BLE001 - a report
            row("-", part.__name__, "", "crashed: %r" % e, False)
    print("\n| # | attack | before (issue 10; 18.x: issue 18) | now | |\n|---|---|---|---|---|")
    for r in ROWS:
        print("| %s | %s | %s | %s | %s |" % r)
    print("\nattack: %d checks, %d not held, %.0f s" % (len(ROWS), len(FAILED), time.time() - t0))
    sys.exit(1 if FAILED else 0)


main()
