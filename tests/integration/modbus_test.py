#!/usr/bin/python3
"""Integration tests of the Modbus bridge against real peers from Debian:
mbpoll as the PLC/HMI in server mode, a pymodbus server as the PLC in
client mode, and raw sockets for garbage.  Usage: modbus_test.py medialpartd
Last line: "modbus: N passed, M failed"."""
import os, re, shutil, socket, subprocess, sys, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness as dt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
if not shutil.which("mbpoll"):
    print("SKIP modbus tests: mbpoll is not installed (make deps installs it)")
    print("modbus: 0 passed, 0 failed, 1 skipped")
    sys.exit(0)


def mbpoll(port, ref, count=1, unit=1, write=None):
    """Reads count holding registers from ref (0-based) or writes values."""
    args = ["mbpoll", "-m", "tcp", "-a", str(unit), "-0", "-r", str(ref), "-t", "4", "-1", "-o", "1", "-p", str(port)]
    if write is None:
        args += ["-c", str(count), "127.0.0.1"]
    else:
        args += ["127.0.0.1", *map(str, write)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=20)
    regs = {int(a): int(b) for a, b in re.findall(r"^\[(\d+)\]:\s+(-?\d+)", r.stdout, re.M)}
    return r.returncode, regs, r.stdout + r.stderr


def i32(hi, lo):
    v = (hi << 16) | lo
    return v - (1 << 32) if v & 0x80000000 else v


def job(conn, id_, lay, publish=True, params=None):
    conn.send({"v": 1, "id": id_, "op": "partition", "layer": lay, "publish": publish,
               "params": params or {"generations": 10}})
    return conn.until(lambda e: e.get("id") == id_ and e["event"] in ("result", "error"))[-1]


def wait_for(pred, timeout):
    t0 = time.time()
    while time.time() - t0 < timeout:
        v = pred()
        if v:
            return v
        time.sleep(0.1)
    return pred()


class ModbusServerDaemon(dt.Daemon):
    def __init__(self, *extra):
        super().__init__("--modbus-mode", "server", "--modbus-listen", "127.0.0.1:0", *extra)
        self.modbus = self.ports["modbus"]


S = ModbusServerDaemon()
T_LAYER = {"z": 1.25, "geometry": dt.layer("syn_T.json")["geometry"]}


@dt.test
def server_block_after_a_published_job():
    rc, regs, out = mbpoll(S.modbus, 0, 9)
    assert rc == 0 and regs[1] == 0 and i32(regs[2], regs[3]) == 0, out
    c = S.conn()
    e = job(c, "pub1", T_LAYER)
    res = e["result"]
    rc, regs, out = mbpoll(S.modbus, 0, 9)
    assert regs[0] == res["robots"] and regs[1] == 2 and i32(regs[2], regs[3]) == 1, regs
    assert i32(regs[4], regs[5]) == 1250 and regs[7] == 0, regs
    n = min(res["robots"], 46)
    assert regs[8] == n, regs
    rc, sites, out = mbpoll(S.modbus, 16, 4 * n)
    for k in range(n):
        x, y = i32(sites[16 + 4 * k], sites[17 + 4 * k]), i32(sites[18 + 4 * k], sites[19 + 4 * k])
        assert (x, y) == (round(res["sites"][k]["x"] * 1000), round(res["sites"][k]["y"] * 1000)), (k, x, y)
    assert mbpoll(S.modbus, 10, 3)[1][12] == 0  # no bases: the robots stand on the boundary
    e = job(c, "pub_bases", T_LAYER, params={"generations": 10, "bases": [[-150, -150], [150, -150], [0, 250]],
                                            "robot": {"reach": 0}})
    assert e["event"] == "result", e
    rc, regs, out = mbpoll(S.modbus, 10, 3)
    ms = round(e["result"]["time_s"] * 1000)  # the schedule's makespan, and the bases the robots stand at
    assert (regs[10] << 16 | regs[11]) == ms and regs[12] == 3, (regs, ms)
    job(c, "quiet", T_LAYER, publish=False)  # not published: the block stays
    assert i32(*[mbpoll(S.modbus, 2, 2)[1][k] for k in (2, 3)]) == 2
    c.close()


@dt.test
def heartbeat_advances():
    a = mbpoll(S.modbus, 6)[1][6]
    time.sleep(2.2)
    b = mbpoll(S.modbus, 6)[1][6]
    assert 2 <= b - a <= 3, (a, b)


@dt.test
def plc_register_200_caps_published_jobs():
    rc, _, out = mbpoll(S.modbus, 200, write=[3])
    assert rc == 0, out
    assert mbpoll(S.modbus, 200)[1][200] == 3
    c = S.conn()
    e = job(c, "capped", dt.layer("real_dragon_x050.json"))
    assert e["result"]["robots"] <= 3 and e["result"]["params"]["max_robots"] == 3, e["result"]["robots"]
    e = job(c, "free", dt.layer("real_dragon_x050.json"), publish=False)
    assert e["result"]["params"]["max_robots"] is None  # only published jobs are capped
    assert mbpoll(S.modbus, 200, write=[0])[0] == 0
    c.close()


@dt.test
def failed_job_sets_status_and_code():
    c = S.conn()
    e = job(c, "bad", {"type": "Polygon", "coordinates": [[[0, 0], [10, 10], [10, 0], [0, 10]]]})
    assert e["code"] == "self_intersection"
    regs = mbpoll(S.modbus, 0, 9)[1]
    assert regs[1] == 3 and regs[7] == 8, regs  # 8 = self_intersection (README table)
    c.close()


@dt.test
def one_block_read_of_registers_0_to_19():
    """Registers 13-15 are reserved and read as zeros, so a PLC reads the
    header and the first site in one request; and docs/modbus.md's mbpoll
    line (1-based -r) reads the same registers."""
    rc, regs, out = mbpoll(S.modbus, 0, 20)
    assert rc == 0 and sorted(regs) == list(range(20)) and all(regs[k] == 0 for k in (13, 14, 15)), out[-300:]
    doc = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "modbus.md")).read()
    line = re.search(r"^\$ (mbpoll .*)$", doc, re.M).group(1).replace("1502", str(S.modbus))
    r = subprocess.run(line.split(), capture_output=True, text=True, timeout=20)
    got = {int(a) - 1: int(b) for a, b in re.findall(r"^\[(\d+)\]:\s+(-?\d+)", r.stdout, re.M)}
    assert r.returncode == 0 and sorted(got) == list(range(20)), r.stdout[-300:] + r.stderr[-300:]
    assert all(got[k] == regs[k] for k in range(20) if k != 6), (got, regs)  # (6: the heartbeat moves)


@dt.test
def illegal_addresses_and_writes():
    for ref, count in ((201, 1), (199, 3), (250, 1), (190, 12)):
        rc, _, out = mbpoll(S.modbus, ref, count)
        assert rc != 0 and "Illegal data address" in out, (ref, count, out[-200:])
    for ref in (0, 6, 16, 201):
        rc, _, out = mbpoll(S.modbus, ref, write=[5])
        assert rc != 0 and "Illegal data address" in out, (ref, out[-200:])
    rc, _, out = mbpoll(S.modbus, 0, 1, unit=9)  # another unit: no answer
    assert rc != 0, out


@dt.test
def garbage_and_truncated_frames():
    g = socket.create_connection(("127.0.0.1", S.modbus), timeout=5)
    g.sendall(b"\xff" * 300)  # unit 255, function 255, over and over
    try:
        reply = g.recv(100)
        assert reply == b"" or (len(reply) >= 9 and reply[7] == 0x7f and reply[8] == 1), reply  # dropped, or exceptions 1 (illegal function)
    except ConnectionResetError:
        pass
    g.close()
    import random
    rnd = random.Random(7)
    for _ in range(20):  # random junk: answered (exception) or dropped, never fatal
        j = socket.create_connection(("127.0.0.1", S.modbus), timeout=5)
        j.sendall(bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 300))))
        j.close()
    assert mbpoll(S.modbus, 0, 1)[0] == 0
    half = socket.create_connection(("127.0.0.1", S.modbus), timeout=5)
    half.sendall(bytes([0, 1, 0, 0, 0, 6, 1, 3]))  # MBAP says 6 more bytes; 1 sent, then silence
    t0 = time.time()
    rc, regs, out = mbpoll(S.modbus, 0, 1)  # another PLC is not held up
    assert rc == 0 and time.time() - t0 < 1.5, (rc, time.time() - t0, out)
    fc99 = socket.create_connection(("127.0.0.1", S.modbus), timeout=5)
    fc99.sendall(bytes([0, 7, 0, 0, 0, 2, 1, 99]))  # unknown function
    reply = fc99.recv(100)
    assert reply[7] == 99 | 0x80 and reply[8] == 1, reply  # exception: illegal function
    half.close(), fc99.close()
    c = S.conn()
    c.send({"v": 1, "id": "alive", "op": "ping"})
    assert c.recv()["event"] == "pong"
    c.close()


def closes(sock, timeout=5):
    """True when the peer closes sock (EOF or reset) within timeout, with no reply."""
    sock.settimeout(timeout)
    try:
        return sock.recv(100) == b""
    except ConnectionResetError:
        return True
    except socket.timeout:
        return False


@dt.test
def malformed_mbap_closes_the_connection():
    frames = {
        "protocol id 1": bytes([0, 1, 0, 1, 0, 6, 1, 3, 0, 0, 0, 1]),
        "length 2 for a 6-byte request": bytes([0, 1, 0, 0, 0, 2, 1, 3, 0, 0, 0, 1]),
        "length 9, 6 bytes then silence": bytes([0, 1, 0, 0, 0, 9, 1, 3, 0, 0, 0, 1]),
        "function 0xff (an exception code)": bytes([0, 1, 0, 0, 0, 2, 1, 0xFF]),
        "function 0x83": bytes([0, 1, 0, 0, 0, 6, 1, 0x83, 0, 0, 0, 1]),
    }
    for what, frame in frames.items():
        g = socket.create_connection(("127.0.0.1", S.modbus), timeout=5)
        g.sendall(frame)
        assert closes(g), what
        g.close()
    rc, regs, out = mbpoll(S.modbus, 0, 1)
    assert rc == 0, out


@dt.test
def idle_plcs_cannot_lock_the_others_out():
    held = [socket.create_connection(("127.0.0.1", S.modbus), timeout=5) for _ in range(16)]
    time.sleep(0.3)
    rc, regs, out = mbpoll(S.modbus, 0, 1)  # every slot taken by idle peers: the oldest makes room
    assert rc == 0, out
    assert closes(held[0], 3), "the longest idle connection is still open"
    for h in held:
        h.close()
    d = ModbusServerDaemon("--modbus-idle-timeout-ms", "400")
    try:
        idle = socket.create_connection(("127.0.0.1", d.modbus), timeout=5)
        t0 = time.time()
        assert closes(idle, 5) and time.time() - t0 < 4.5, time.time() - t0
        idle.close()
        assert mbpoll(d.modbus, 0, 1)[0] == 0
    finally:
        d.stop()


@dt.test
def error_register_numbers_are_fixed_by_name():
    c = S.conn()
    e = job(c, "big", dt.layer("syn_H.json"), params={"generations": 5000, "stall": 5000})
    assert e["code"] == "too_large", e
    assert mbpoll(S.modbus, 0, 9)[1][7] == 13  # too_large (README table)
    e = job(c, "thin", {"type": "Polygon", "coordinates": [[[0, 0], [1e7, 0], [1e7, 1e-3], [0, 1e-3], [0, 0]]]})
    assert e["code"] == "too_thin", e
    assert mbpoll(S.modbus, 0, 9)[1][7] == 19
    c.close()


@dt.test
def client_mode_writes_and_reconnects():
    port = dt.free_port()
    plc = subprocess.Popen(["/usr/bin/python3", os.path.join(HERE, "plc_sim.py"), str(port)], stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    d = dt.Daemon("--modbus-mode", "client", "--modbus-target", "127.0.0.1:%d" % port)
    try:
        c = d.conn()
        e = job(c, "c1", T_LAYER)
        seq = lambda: (lambda r: i32(r.get(2, 0), r.get(3, 0)))(mbpoll(port, 0, 9)[1])
        assert wait_for(lambda: seq() == 1, 5), mbpoll(port, 0, 9)
        regs = mbpoll(port, 0, 9)[1]
        assert regs[0] == e["result"]["robots"] and regs[1] == 2 and i32(regs[4], regs[5]) == 1250, regs
        plc.kill(), plc.wait()
        last = None
        for k in range(3):  # the PLC is away: partitioning goes on at full speed
            last = job(c, "away%d" % k, dt.layer("syn_L.json"))
            assert last["event"] == "result", last
        plc = subprocess.Popen(["/usr/bin/python3", os.path.join(HERE, "plc_sim.py"), str(port)], stderr=subprocess.DEVNULL)
        assert wait_for(lambda: seq() == 4, 12), mbpoll(port, 0, 9)
        assert mbpoll(port, 0, 1)[1][0] == last["result"]["robots"]
        code, body = dt.curl("http://127.0.0.1:%d/metrics" % d.http)
        m = re.search(r'medialpart_modbus_total\{op="reconnect"\} (\d+)', body)
        assert m and int(m.group(1)) >= 1, body[-600:]
        c.close()
    finally:
        d.stop()
        plc.kill()


dt.finish("modbus", S)
