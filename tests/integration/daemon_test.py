#!/usr/bin/python3
"""Integration tests of medialpartd: real daemon, real sockets, real curl.

Usage: daemon_test.py PATH/TO/medialpartd   (CORPUS defaults to ../shared/corpus, else tests/data/corpus)
Each test starts the daemon it needs on free ports (port 0 + --ports-file)
and prints one line; the last line is "daemon: N passed, M failed".
"""
import json, os, re, signal, socket, subprocess, tempfile, time

from harness import DAEMON, FAST, SLOW, UNBOUNDED, Daemon, curl, finish, layer, terminal, test

D = Daemon("--workers", "2", "--read-timeout-ms", "800", "--idle-timeout-ms", "3000", *UNBOUNDED)


@test
def ping_stats_version():
    c = D.conn()
    c.send({"v": 1, "id": "a", "op": "ping"})
    assert c.recv() == {"v": 1, "id": "a", "event": "pong"}
    c.send({"v": 1, "id": 5, "op": "stats"})
    e = c.recv()
    assert e["event"] == "stats" and e["id"] == 5 and e["stats"]["workers"] == 2
    c.close()


@test
def pipelined_200_jobs_each_answered_once():
    c = D.conn()
    lay = layer("syn_L.json")
    batch = "".join(json.dumps({"v": 1, "id": "j%d" % k, "op": "partition", "layer": lay, "params": FAST}) + "\n"
                    for k in range(200))
    c.s.sendall(batch.encode())
    seen, order = {}, {}
    while len(seen) < 200:
        e = c.recv()
        assert e is not None, "connection closed early"
        order.setdefault(e["id"], []).append(e["event"])
        if terminal(e):
            assert e["id"] not in seen, "two terminal events for " + e["id"]
            seen[e["id"]] = e
    assert all(e["event"] == "result" for e in seen.values()), [e for e in seen.values() if e["event"] != "result"][:1]
    for ev in order.values():
        assert ev[0] == "accepted" and ev[1] == "robots" and ev[-1] == "result", ev
    c.send({"v": 1, "id": "after", "op": "ping"})  # nothing extra is pending
    assert c.recv()["id"] == "after"
    c.close()


@test
def multi_layer_request():
    c = D.conn()
    c.send({"v": 1, "id": "part", "op": "partition", "params": FAST,
            "layers": [layer("syn_T.json"), layer("syn_H.json"), {"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [1, 0], [0, 1]]]}]})
    got = {}
    while len(got) < 3:
        e = c.recv()
        if terminal(e):
            got[e["layer"]] = e
    assert got[0]["event"] == "result" and got[1]["event"] == "result"
    assert got[2]["event"] == "error" and got[2]["code"] == "self_intersection"
    c.close()


@test
def bad_lines_get_errors_and_the_connection_carries_on():
    c = D.conn()
    cases = [
        (b"this is not json\n", "invalid_json", None),
        (b"\x00\x01\x02\xff\xfe binary\n", "invalid_json", None),
        (b"[1,2,3]\n", "invalid_request", None),
        (json.dumps({"v": 1, "id": "u", "op": "frobnicate"}).encode() + b"\n", "unknown_op", "u"),
        (json.dumps({"v": 9, "id": "v", "op": "ping"}).encode() + b"\n", "unsupported_version", "v"),
        (json.dumps({"v": 1, "id": "m", "op": "partition"}).encode() + b"\n", "invalid_request", "m"),
        (json.dumps({"v": 1, "id": "t", "op": "partition", "layer": layer("syn_L.json"), "params": {"alpha": "x"}}).encode() + b"\n", "invalid_parameter", "t"),
        (json.dumps({"v": 1, "id": "k", "op": "partition", "layer": layer("syn_L.json"), "params": {"bogus": 1}}).encode() + b"\n", "invalid_parameter", "k"),
        (b'{"v":1,"id":"n","op":"partition","layer":{"type":"Polygon","coordinates":[[[0,0],[NaN,0],[1,1]]]}}\n', "invalid_json", None),
        (json.dumps({"v": 1, "id": "s", "op": "partition", "layer": {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10]]]}}).encode() + b"\n", "self_intersection", "s"),
        (json.dumps({"v": 1, "id": 3, "op": "cancel", "target": "nothing"}).encode() + b"\n", "not_found", 3),
    ]
    for raw, code, id_ in cases:
        c.send(raw)
        e = c.until(terminal)[-1]
        assert e["event"] == "error" and e["code"] == code, (raw[:40], e)
        assert e["id"] == id_, (raw[:40], e)
        assert e["message"], e
    c.send({"v": 1, "id": "still", "op": "ping"})
    assert c.recv()["event"] == "pong"
    c.close()


@test
def a_100MB_line_is_refused_and_the_connection_survives():
    c = D.conn()
    chunk = b"x" * (1 << 20)
    for _ in range(100):
        c.s.sendall(chunk)
    c.s.sendall(b"\n")
    e = c.recv()
    assert e["event"] == "error" and e["code"] == "too_large", e
    c.send({"v": 1, "id": "alive", "op": "ping"})
    assert c.recv()["id"] == "alive"
    c.close()


@test
def a_stalled_half_line_is_dropped():
    c = D.conn()
    c.s.sendall(b'{"v":1,"id":"half","op":')
    t0 = time.time()
    e = c.recv()
    assert e["event"] == "error" and e["code"] == "timeout", e
    assert c.recv() is None  # closed
    assert time.time() - t0 < 5
    other = D.conn()  # others unaffected
    other.send({"v": 1, "id": "x", "op": "ping"})
    assert other.recv()["event"] == "pong"
    other.close()


@test
def idle_connection_is_closed():
    c = D.conn()
    t0 = time.time()
    assert c.recv() is None
    assert 2.5 < time.time() - t0 < 8, time.time() - t0


@test
def cancel_and_deadline():
    c = D.conn()
    c.send({"v": 1, "id": "long", "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
    c.until(lambda e: e["event"] == "progress")
    c.send({"v": 1, "id": "c1", "op": "cancel", "target": "long"})
    evs = c.until(lambda e: terminal(e) and e["id"] == "long")
    assert any(e["event"] == "canceled" and e["id"] == "c1" for e in evs), evs
    assert evs[-1]["code"] == "canceled", evs[-1]
    t0 = time.time()
    c.send({"v": 1, "id": "dl", "op": "partition", "layer": layer("syn_H.json"), "params": dict(SLOW, deadline_ms=300)})
    e = c.until(lambda e: terminal(e))[-1]
    assert e["code"] == "deadline_exceeded" and time.time() - t0 < 5, e
    c.close()


@test
def http_api_with_curl():
    base = "http://127.0.0.1:%d" % D.http
    assert curl(base + "/healthz") == (200, "ok")
    assert curl(base + "/readyz") == (200, "ready")
    code, body = curl(base + "/v1/version")
    assert code == 200 and json.loads(body)["protocol"] == 1
    req = json.dumps({"v": 1, "id": "h1", "layer": layer("syn_T.json"), "params": FAST})
    code, body = curl("-H", "Content-Type: application/json", "--data-binary", req, base + "/v1/partition")
    assert code == 200 and json.loads(body)["robots"] > 0, (code, body[:200])
    code, body = curl("-N", "-H", "Accept: application/x-ndjson", "--data-binary", req, base + "/v1/partition")
    evs = [json.loads(l) for l in body.splitlines()]
    assert code == 200 and [e["event"] for e in evs][:2] == ["accepted", "robots"] and evs[-1]["event"] == "result", evs[:2]
    multi = json.dumps({"v": 1, "id": "hm", "layers": [layer("syn_T.json"), layer("syn_L.json")], "params": FAST})
    code, body = curl("--data-binary", multi, base + "/v1/partition")
    assert code == 200 and len(json.loads(body)["results"]) == 2
    bad = json.dumps({"layer": {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10]]]}})
    code, body = curl("--data-binary", bad, base + "/v1/partition")
    assert code == 400 and json.loads(body)["error"]["code"] == "self_intersection", (code, body)
    code, body = curl("--data-binary", "{not json", base + "/v1/partition")
    assert code == 400 and json.loads(body)["error"]["code"] == "invalid_json"
    code, body = curl("--data-binary", json.dumps({"layer": layer("syn_H.json"), "params": dict(SLOW, deadline_ms=200)}),
                      base + "/v1/partition")
    assert code == 504 and json.loads(body)["error"]["code"] == "deadline_exceeded", (code, body)
    assert curl(base + "/nope")[0] == 404
    assert curl("-X", "DELETE", base + "/healthz")[0] == 405
    code, body = curl(base + "/metrics")
    assert code == 200 and "medialpart_jobs_total{outcome=\"ok\"}" in body and "medialpart_job_latency_seconds_bucket" in body


@test
def http_client_leaving_cancels_its_job():
    d = Daemon("--workers", "1", *UNBOUNDED)
    try:
        body = json.dumps({"layer": layer("syn_H.json"), "params": SLOW})
        url = "http://127.0.0.1:%d/v1/partition" % d.http
        for extra in ([], ["-N", "-H", "Accept: application/x-ndjson"]):
            subprocess.run(["curl", "-s", "--max-time", "1", *extra, "--data-binary", body, url], capture_output=True)
            t0 = time.time()
            while time.time() - t0 < 5:
                s = d.conn()
                s.send({"op": "stats"})
                st = s.recv()["stats"]
                s.close()
                if st["running"] == 0:
                    break
                time.sleep(0.1)
            assert st["running"] == 0, ("job still running after the client left", extra, st)
    finally:
        d.stop()


@test
def log_has_one_line_per_job():
    """Each job the daemon ran is one line of its log: h1 (sent twice by
    http_api_with_curl, from two connections) twice, status, code and robots
    on each line; and as many job lines as jobs it counted."""
    text = D.logtext()
    h1 = [l for l in text.splitlines() if " job job=\"h1\" " in l]
    assert len(h1) == 2 and len({re.search(r"peer=(\S+)", l).group(1) for l in h1}) == 2, h1 or text[-500:]
    assert all("status=ok code=ok robots=" in l for l in h1), h1
    jobs = [l for l in text.splitlines() if re.search(r" job job=\S+( \([^)]*\))?( layer=\d+)? peer=", l)]
    c = D.conn()
    c.send({"op": "stats"})
    st = c.recv()["stats"]
    c.close()
    assert len(jobs) == st["jobs_ok"] + st["jobs_failed"], (len(jobs), st)


@test
def queue_full_gives_busy_and_429():
    """A client past its share (three quarters of the queue plus the
    workers: 4 jobs, one running, three queued) gets busy while the queue
    still has room and /readyz stays 200; a second client filling the
    queue makes a third's POST 429."""
    d = Daemon("--workers", "1", "--queue", "4", *UNBOUNDED)
    try:
        c = d.conn()
        c.send({"v": 1, "id": "b0", "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
        c.until(lambda e: e["event"] == "progress")  # the only worker is busy with b0 now
        for k in range(1, 6):
            c.send({"v": 1, "id": "b%d" % k, "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
        busy = [e for e in c.until(lambda e: e["event"] == "error" and e["id"] == "b5") if e["event"] == "error"]
        assert [e["id"] for e in busy] == ["b4", "b5"] and all(e["code"] == "busy" for e in busy), busy
        assert "its share is 4 (option max_inflight)" in busy[0]["message"], busy[0]
        assert curl("http://127.0.0.1:%d/readyz" % d.http)[0] == 200  # one client over its share: still ready
        c2 = d.conn()
        for k in (1,):  # another client is served: the queue (b1, b2, b3 waiting) has room for one
            c2.send({"v": 1, "id": "o%d" % k, "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
            assert c2.until(lambda e: e["event"] in ("accepted", "error"))[-1]["event"] == "accepted"
        c2.send({"v": 1, "id": "o2", "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
        e = c2.until(lambda e: e["event"] in ("accepted", "error"))[-1]
        assert e["event"] == "error" and e["code"] == "busy" and "queue is full" in e["message"], e
        code, body = curl("-D", "-", "--data-binary", json.dumps({"layer": layer("syn_T.json")}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 429 and "Retry-After: 1" in body, (code, body[:300])
        assert curl("http://127.0.0.1:%d/readyz" % d.http)[0] == 503
        c2.close()
        c.close()  # disconnect: queued dropped, running canceled
        t0 = time.time()
        while time.time() - t0 < 5:
            s = d.conn()
            s.send({"v": 1, "id": "s", "op": "stats"})
            st = s.recv()["stats"]
            s.close()
            if st["running"] == 0 and st["queue_depth"] == 0:
                break
            time.sleep(0.1)
        assert st["running"] == 0 and st["queue_depth"] == 0, st
        q = d.conn()
        q.send({"v": 1, "id": "fresh", "op": "partition", "layer": layer("syn_T.json"), "params": FAST})
        assert q.until(terminal)[-1]["event"] == "result"
        q.close()
    finally:
        d.stop()


@test
def limits_body_and_connections():
    d = Daemon("--max-request-bytes", "4096", "--max-connections", "2", *UNBOUNDED)
    try:
        code, body = curl("--data-binary", json.dumps({"layer": layer("real_dragon_x050.json")}),
                          "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 413, (code, body[:200])
        a, b = d.conn(), d.conn()
        a.send({"v": 1, "id": 1, "op": "ping"}), b.send({"v": 1, "id": 2, "op": "ping"})
        assert a.recv()["event"] == "pong" and b.recv()["event"] == "pong"
        third = d.conn()  # full of idle connections: the stalest (a) makes room
        third.send({"v": 1, "id": 3, "op": "ping"})
        assert third.recv()["event"] == "pong"
        assert a.recv() is None  # closed for the newcomer
        slow = {"v": 1, "op": "partition", "layer": layer("syn_H.json"), "params": SLOW}
        b.send(dict(slow, id="b")), third.send(dict(slow, id="t"))  # both busy now
        assert b.recv()["event"] == "accepted" and third.recv()["event"] == "accepted"
        fourth = d.conn()
        e = fourth.recv()
        assert e["event"] == "error" and e["code"] == "too_large" and fourth.recv() is None, e
        b.close(), third.close()
    finally:
        d.stop()


@test
def config_file_flags_and_layer_limit():
    cfg = os.path.join(tempfile.mkdtemp(), "medialpartd.conf")
    with open(cfg, "w") as f:
        f.write("# test config\nqueue = 3\nmax_layers = 2   # at most two\nlog_level = \"warn\"\n")
    d = Daemon("--config", cfg, "--workers", "1")
    try:
        c = d.conn()
        c.send({"v": 1, "id": 1, "op": "stats"})
        assert c.recv()["stats"]["queue_capacity"] == 3
        c.send({"v": 1, "id": 2, "op": "partition", "layers": [layer("syn_T.json")] * 3})
        e = c.recv()
        assert e["event"] == "error" and e["code"] == "too_large" and "layers" in e["message"], e
        c.close()
    finally:
        d.stop()
    with open(cfg, "w") as f:
        f.write("queue = lots\n")
    r = subprocess.run([DAEMON, "--config", cfg], capture_output=True, text=True, timeout=10)
    assert r.returncode == 2 and "queue" in r.stderr and ":1:" in r.stderr, (r.returncode, r.stderr)
    r = subprocess.run([DAEMON, "--no-such-flag", "1"], capture_output=True, text=True, timeout=10)
    assert r.returncode == 2 and "unknown option" in r.stderr
    r = subprocess.run([DAEMON, "--help"], capture_output=True, text=True, timeout=10)
    assert r.returncode == 0 and "--max-request-bytes" in r.stdout


@test
def auth_token():
    d = Daemon("--auth-token", "s3cret")
    try:
        c = d.conn()
        c.send({"v": 1, "id": 1, "op": "ping"})  # a balancer's health check needs no token (it learns nothing)
        assert c.recv()["event"] == "pong"
        c.send({"v": 1, "id": 1, "op": "stats"})
        assert c.recv()["code"] == "unauthorized"
        c.send({"v": 1, "id": 2, "op": "hello", "token": "wrong"})
        assert c.recv()["code"] == "unauthorized"
        c.send({"v": 1, "id": 3, "op": "hello", "token": "s3cret"})
        assert c.recv()["event"] == "hello"
        c.send({"v": 1, "id": 4, "op": "ping"})
        assert c.recv()["event"] == "pong"
        c.close()
        url = "http://127.0.0.1:%d/v1/partition" % d.http
        req = json.dumps({"layer": layer("syn_T.json"), "params": FAST})
        assert curl("--data-binary", req, url)[0] == 401
        assert curl("-H", "Authorization: Bearer nope", "--data-binary", req, url)[0] == 401
        assert curl("-H", "Authorization: Bearer s3cret", "--data-binary", req, url)[0] == 200
    finally:
        d.stop()


@test
def sigterm_drains_every_accepted_job():
    d = Daemon("--workers", "2")
    try:
        c = d.conn()
        for k in range(8):
            c.send({"v": 1, "id": "d%d" % k, "op": "partition", "layer": layer("syn_L.json"),
                    "params": {"generations": 200, "population": 32}})
        c.until(lambda e: e["event"] == "accepted" and e["id"] == "d7")
        d.p.send_signal(signal.SIGTERM)
        t0 = time.time()  # wait until the daemon has seen the signal
        while curl("http://127.0.0.1:%d/readyz" % d.http)[0] != 503 and time.time() - t0 < 10:
            time.sleep(0.02)
        c.send({"v": 1, "id": "late", "op": "partition", "layer": layer("syn_T.json"), "params": FAST})
        code, body = curl("--data-binary", json.dumps({"layer": layer("syn_T.json")}), "http://127.0.0.1:%d/v1/partition" % d.http)
        assert code == 503 and json.loads(body)["error"]["code"] == "shutting_down", (code, body)
        assert curl("http://127.0.0.1:%d/readyz" % d.http)[0] == 503
        done = {}
        while True:
            e = c.recv()
            if e is None:
                break
            if terminal(e):
                done[e["id"]] = e
        assert all(done["d%d" % k]["event"] == "result" for k in range(8)), done
        assert done["late"]["code"] == "shutting_down", done.get("late")
        assert d.p.wait(30) == 0
        try:
            socket.create_connection(("127.0.0.1", d.tcp), timeout=2).close()
            raise AssertionError("still accepting after exit")
        except OSError:
            pass
    finally:
        d.stop()


@test
def drain_timeout_cancels_with_a_terminal_event():
    d = Daemon("--workers", "1", "--drain-timeout-ms", "300", *UNBOUNDED)
    try:
        c = d.conn()
        c.send({"v": 1, "id": "run", "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
        c.send({"v": 1, "id": "wait", "op": "partition", "layer": layer("syn_H.json"), "params": SLOW})
        c.until(lambda e: e["event"] == "progress")
        d.p.send_signal(signal.SIGTERM)
        codes = {e["id"]: e["code"] for e in c.until(lambda e: False) if terminal(e)}
        assert codes == {"run": "canceled", "wait": "shutting_down"}, codes
        assert d.p.wait(30) == 0
    finally:
        d.stop()


@test
def operations_request_ids_logs_metrics_environment():
    """X-Request-Id (generated, or the client's) answered and used as the
    job id; JSON log lines with connections (peer address) and rejected
    requests; process_* metrics, build_info, robots per job; the token from
    MEDIALPARTD_AUTH_TOKEN."""
    d = Daemon("--log-format", "json", env={"MEDIALPARTD_AUTH_TOKEN": "s3cret", "MEDIALPARTD_MAX_LAYERS": "7"})
    try:
        url = "http://127.0.0.1:%d" % d.http
        req = json.dumps({"layer": layer("syn_T.json"), "params": FAST})
        r = subprocess.run(["curl", "-s", "-i", url + "/v1/partition", "-d", req], capture_output=True, text=True)
        assert r.stdout.startswith("HTTP/1.1 401"), r.stdout[:200]  # the environment's token is required
        auth = ["-H", "Authorization: Bearer s3cret"]
        r = subprocess.run(["curl", "-s", "-i", *auth, url + "/v1/partition", "-d", req], capture_output=True, text=True)
        head = r.stdout.split("\n\n")[0]  # (text mode: CRLF read as LF)
        gen = [l.split(": ")[1] for l in head.split("\n") if l.lower().startswith("x-request-id:")]
        assert r.stdout.startswith("HTTP/1.1 200") and len(gen) == 1 and gen[0].startswith("mp-"), head
        r = subprocess.run(["curl", "-s", "-i", *auth, "-H", "X-Request-Id: slicer-7.layer-3", url + "/v1/partition",
                            "-d", req], capture_output=True, text=True)
        assert "X-Request-Id: slicer-7.layer-3" in r.stdout.split("\n\n")[0].split("\n"), r.stdout[:300]
        many = json.dumps({"layers": [layer("syn_T.json")] * 8, "params": FAST})
        code, body = curl(*auth, url + "/v1/partition", "-d", many)
        assert code == 413 and "limit is 7" in body, (code, body)  # MEDIALPARTD_MAX_LAYERS
        code, metrics = curl(url + "/metrics")
        for name in ("process_cpu_seconds_total", "process_resident_memory_bytes", "process_open_fds",
                     "process_start_time_seconds", 'medialpart_build_info{version="0.1.0"} 1',
                     "medialpart_job_robots_count 2", 'medialpart_limit_count{name="max_layers"} 7',
                     'medialpart_limit_bytes{name="max_request_bytes"} ', 'medialpart_limit_seconds{name="max_deadline"} '):
            assert name in metrics, name
        rss = int(re.search(r"^process_resident_memory_bytes (\d+)$", metrics, re.M).group(1))
        assert 1 << 20 < rss < 1 << 32, rss
        time.sleep(0.2)
        lines = [json.loads(l) for l in d.logtext().splitlines() if l.strip()]
        assert all(set(l) >= {"ts", "level", "msg"} for l in lines)
        msgs = [l["msg"] for l in lines]
        jobs = [l for l in lines if l["msg"].startswith("job ")]
        assert any(l.get("job") == gen[0] for l in jobs), jobs  # the generated id is the job's (a field of its own)
        assert any(l.get("job") == "slicer-7.layer-3" for l in jobs), jobs
        ok = [l for l in jobs if l.get("status") == "ok"]
        assert ok and all(l["code"] == "ok" and isinstance(l["ms"], (int, float)) and l["peer"].startswith("127.0.0.1:")
                          and isinstance(l["robots"], int) for l in ok), ok[:2]
        rej = [l for l in lines if l.get("status") == 401]
        assert rej and all(isinstance(l["request_id"], str) for l in rej), rej  # an HTTP refusal's fields
        assert any(re.match(r"http 127\.0\.0\.1:\d+ connected$", m) for m in msgs), msgs
        assert any(re.match(r"http 127\.0\.0\.1:\d+ POST /v1/partition rejected request_id=mp-\S+ status=401 unauthorized", m)
                   for m in msgs), msgs
        assert any(re.match(r"http 127\.0\.0\.1:\d+ closed after [0-9.]+ s: \d+ bytes in, \d+ out$", m) for m in msgs)
    finally:
        d.stop()


finish("daemon", D)
