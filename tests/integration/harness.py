"""Shared helpers of the integration tests: start medialpartd on free
ports, talk JSON lines to it, run curl, count results."""
import json, os, signal, socket, subprocess, sys, tempfile, time

DAEMON = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "bin/medialpartd")
CORPUS = os.environ.get("CORPUS") or ("../shared/corpus" if os.path.exists("../shared/corpus/syn_L.json") else "tests/data/corpus")
FAST = {"samples": 200, "population": 8, "generations": 2, "refine": False}
SLOW = {"generations": 100000, "stall": 100000}  # runs until canceled / deadline ...
UNBOUNDED = ("--max-work", "1000000000000000")  # ... on a daemon started with these (else too_large)
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from report import done, failed, results, test  # noqa: E402,F401 - the suites import them from here


def layer(name):
    with open(os.path.join(CORPUS, name)) as f:
        return json.load(f)


class Daemon:
    """medialpartd (path, default the suite's) on free ports; nofile: its
    RLIMIT_NOFILE; env: variables added.  self.ports has every bound port
    by name (tcp, http, modbus)."""

    def __init__(self, *args, nofile=None, env=None, path=None):
        import resource
        self.dir = tempfile.mkdtemp()
        ports = os.path.join(self.dir, "ports")
        self.log = open(os.path.join(self.dir, "log"), "w+")
        limit = (lambda: resource.setrlimit(resource.RLIMIT_NOFILE, (nofile, nofile))) if nofile else None
        self.p = subprocess.Popen([path or DAEMON, "--tcp", "127.0.0.1:0", "--http", "127.0.0.1:0", "--ports-file", ports,
                                   *args], stderr=self.log, stdout=self.log, preexec_fn=limit,
                                  env=dict(os.environ, **env) if env else None)
        for _ in range(200):
            if os.path.exists(ports):
                break
            time.sleep(0.02)
        self.ports = {k: int(v) for k, v in (l.strip().split("=") for l in open(ports))}
        self.tcp, self.http = self.ports["tcp"], self.ports["http"]

    def conn(self):
        return Conn(self.tcp)

    def stop(self, sig=signal.SIGTERM, timeout=30):
        if self.p.poll() is None:
            self.p.send_signal(sig)
        try:
            return self.p.wait(timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            return -999

    def logtext(self):
        self.log.flush()
        return open(self.log.name).read()


class Conn:
    def __init__(self, port, timeout=60):
        self.s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
        self.f = self.s.makefile("rb")

    def send(self, obj):
        self.s.sendall((obj if isinstance(obj, (bytes, str)) and not isinstance(obj, dict) else json.dumps(obj)).encode()
                       if not isinstance(obj, bytes) else obj)
        if not isinstance(obj, bytes) and not (isinstance(obj, str) and obj.endswith("\n")):
            self.s.sendall(b"\n")

    def recv(self):
        line = self.f.readline()
        return json.loads(line) if line else None

    def until(self, pred, limit=100000):
        got = []
        for _ in range(limit):
            e = self.recv()
            if e is None:
                break
            got.append(e)
            if pred(e):
                break
        return got

    def close(self):
        self.f.close()
        self.s.close()


def connect_many(port, n, timeout=5):
    """Up to n TCP connections to port (those the daemon or the kernel refuse are left out)."""
    socks = []
    for _ in range(n):
        try:
            socks.append(socket.create_connection(("127.0.0.1", port), timeout=timeout))
        except OSError:
            pass
    return socks


def haproxy(daemons):
    """deploy/haproxy.cfg (PROXY v2 to its servers: start the daemons with
    --proxy-from 127.0.0.1) in front of daemons, its three servers cycling
    through them: (process, TCP port, HTTP port), once its checks passed."""
    ports = []
    for _ in range(2):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        ports.append(s.getsockname()[1])
        s.close()
    env = dict(os.environ, MP_TCP_BIND="127.0.0.1:%d" % ports[0], MP_HTTP_BIND="127.0.0.1:%d" % ports[1])
    for k in range(3):
        d = daemons[k % len(daemons)]
        env["MP%d_TCP" % (k + 1)], env["MP%d_HTTP" % (k + 1)] = "127.0.0.1:%d" % d.tcp, "127.0.0.1:%d" % d.http
    cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "deploy", "haproxy.cfg")
    hp = subprocess.Popen(["haproxy", "-db", "-f", cfg], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(2.5)  # health checks: rise 2 at 1 s
    return hp, ports[0], ports[1]


def raw_http(port, data, timeout=10, src=None):
    """Sends data on a fresh connection (from address src, if given); every
    byte the daemon answers until it closes."""
    s = socket.socket()
    s.settimeout(timeout)
    if src:
        s.bind((src, 0))
    s.connect(("127.0.0.1", port))
    s.sendall(data)
    got = b""
    try:
        while True:
            b = s.recv(65536)
            if not b:
                break
            got += b
    except (ConnectionResetError, socket.timeout):
        pass
    s.close()
    return got


def http_statuses(raw):
    """The status codes of the responses in a raw HTTP byte stream."""
    import re
    return [int(m) for m in re.findall(rb"(?:^|\n)HTTP/1\.[01] (\d{3}) ", raw)]


def metric(port, name):
    """One sample of GET /metrics (name with its labels), or None."""
    code, body = curl("http://127.0.0.1:%d/metrics" % port)
    for line in body.splitlines():
        if line.startswith(name + " "):
            return float(line.split()[1])
    return None


def curl(*args):
    r = subprocess.run(["curl", "-s", "-S", "-o", "-", "-w", "\n%{http_code}", *args], capture_output=True, text=True,
                       timeout=60)
    body, _, code = r.stdout.rpartition("\n")
    return int(code or 0), body.strip()




def terminal(e):
    return e.get("event") in ("result", "error")




def free_port():
    """A TCP port that was free a moment ago (for daemons restarted on the same port)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def finish(name, daemon):
    """Stops the suite's daemon, prints "NAME: N passed, M failed", exits."""
    rc = daemon.stop()
    if rc != 0:
        failed("daemon exit status %d" % rc)
    done(name)
