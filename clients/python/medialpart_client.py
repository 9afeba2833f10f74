"""Python client for medialpartd (standard library only, Python >= 3.9).

Two transports with one API:

    from medialpart_client import Client
    with Client.tcp("127.0.0.1", 7878) as c:          # JSON lines, events as they happen
        result = c.partition(layer, alpha=0.2)        # blocking: returns the result dict
        for event in c.events(c.submit(layer)):       # or iterate over the events
            print(event["event"])
    c = Client.http("http://127.0.0.1:7879")          # HTTP, same calls
    results = c.partition_part([load_layer("a.json"), load_layer("b.json")])  # one result (or error) per layer

A layer is what the daemon accepts: a GeoJSON Polygon/MultiPolygon dict, a
Feature, or {"geometry": ..., "z": ...} (the corpus file format); use
load_layer(path) for a file.  Errors from the daemon raise MedialpartError
with .code (the protocol's error code) and .message.  See proto/PROTOCOL.md.
"""
import base64
import itertools
import json
import os
import socket
import urllib.error
import urllib.parse
import urllib.request

__all__ = ["Client", "MedialpartError", "load_layer"]
__version__ = "0.1.0"


class MedialpartError(Exception):
    """An error event from the daemon (code as in proto/PROTOCOL.md)."""

    def __init__(self, code, message, layer=None):
        super().__init__("%s: %s" % (code, message))
        self.code, self.message, self.layer = code, message, layer


def write_programs(folder, pieces, status):
    """Writes robot_K.gcode in folder from each robot's gcode event texts
    (pieces: robot -> texts in event order); status is the summary's
    "gcode" member: its "code" means there are none (MedialpartError)."""
    if "code" in status or not pieces:
        raise MedialpartError(status.get("code", "internal"), status.get("message", "no programs came"))
    os.makedirs(folder, exist_ok=True)
    for k, texts in sorted(pieces.items()):
        path = os.path.join(folder, "robot_%d.gcode" % k)
        with open(path + ".tmp", "w") as f:
            f.write("".join(texts))
    for k in pieces:
        path = os.path.join(folder, "robot_%d.gcode" % k)
        os.replace(path + ".tmp", path)


def load_layer(path):
    """Reads a layer file (GeoJSON geometry or {"geometry", "z"} object)."""
    with open(path) as f:
        return json.load(f)


class Client:
    """A connection to medialpartd. Build with Client.tcp() or Client.http()."""

    _ids = itertools.count(1)

    def __init__(self, transport):
        self._t = transport

    @classmethod
    def tcp(cls, host="127.0.0.1", port=7878, timeout=60.0, token=None):
        """Connects to the JSON-lines protocol (raises OSError when unreachable)."""
        return cls(_Tcp(host, port, timeout, token))

    @classmethod
    def http(cls, base="http://127.0.0.1:7879", timeout=60.0, token=None):
        """Uses the HTTP API (POST /v1/partition, streaming ndjson)."""
        return cls(_Http(base.rstrip("/"), timeout, token))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        """Closes the connection (TCP); jobs still running are canceled by the daemon."""
        self._t.close()

    def submit(self, layer=None, layers=None, id=None, publish=False, **params):
        """Sends a partition request without waiting; returns its id.
        Give layer (one) or layers (a whole part); params are the protocol's
        (alpha, max_robots, robots, samples, population, generations, seed,
        deadline_ms, mat, ...; robot={"reach": 300, "line": 0.4, ...}, the
        robot model; team=N, the cell's robots; bases=[[x, y], ...], the
        robots' bases)."""
        if (layer is None) == (layers is None):
            raise ValueError("give exactly one of layer and layers")
        id = id if id is not None else "py-%d-%d" % (os.getpid(), next(self._ids))
        req = {"v": 1, "id": id, "op": "partition", "params": params, "publish": publish}
        if layer is not None:
            req["layer"] = layer
        else:
            req["layers"] = list(layers)
        self._t.send(req, id)
        return id

    def events(self, id):
        """Iterates over the events of request id (dicts) until every layer
        has its terminal event ("result" or "error")."""
        return self._t.events(id)

    def partition(self, layer, **params):
        """Partitions one layer and returns the result dict (docs/reference.md, "Result JSON");
        raises MedialpartError on an error event."""
        result = None
        for e in self.events(self.submit(layer=layer, **params)):
            if e["event"] == "error":
                raise MedialpartError(e["code"], e["message"])
            if e["event"] == "result":
                result = e["result"]
        return result

    def partition_part(self, layers, **params):
        """Partitions every layer of a part (spread over the daemon's workers);
        returns a list with, per layer, the result dict or a MedialpartError."""
        layers = list(layers)
        out = [None] * len(layers)
        for e in self.events(self.submit(layers=layers, **params)):
            if e["event"] == "result":
                out[e["layer"]] = e["result"]
            elif e["event"] == "error":
                out[e.get("layer") or 0] = MedialpartError(e["code"], e["message"], e.get("layer"))
        return out

    def mesh_events(self, mesh, id=None, params=None, **members):
        """Sends a whole part, a mesh file (its bytes, or a path), to be cut
        and partitioned by the daemon; iterates over its events (dicts):
        "accepted" (with "layers"), one "layer" per layer as it is decided
        (with "result", or "error", or "empty"), then "summary" (team,
        makespan, placement).  members are partition_mesh's: layer_height,
        first_z, z, axis, units, scale, rotate, center, team, robot, bases,
        gcode, gcode_frame ("gcode" events: each robot's program in pieces);
        params the protocol's params (alpha, samples, ...).  A mesh refused
        as a whole ends with an "error" event without "layer"."""
        if isinstance(mesh, (str, os.PathLike)):
            with open(mesh, "rb") as f:
                mesh = f.read()
        id = id if id is not None else "py-%d-%d" % (os.getpid(), next(self._ids))
        return self._t.mesh_events(bytes(mesh), id, dict(params or {}), members)

    def partition_mesh(self, mesh, on_layer=None, gcode_dir=None, **kw):
        """mesh_events gathered: returns (layers, summary), layers[k] the
        result dict of layer k, a MedialpartError, or None (empty); calls
        on_layer(event) for each layer event as it comes.  Raises
        MedialpartError when the mesh is refused as a whole.  gcode_dir:
        the robots' programs too ("gcode": true), written there as
        robot_K.gcode once all have come (each as .tmp, then renamed; none
        when the daemon says there are none: MedialpartError)."""
        layers, summary, progs = {}, None, {}
        if gcode_dir is not None:
            kw["gcode"] = True
        for e in self.mesh_events(mesh, **kw):
            if e["event"] == "error" and "layer" not in e:
                raise MedialpartError(e["code"], e["message"])
            if e["event"] == "layer":
                er = e.get("error")
                layers[e["layer"]] = e.get("result") if not er else MedialpartError(er["code"], er["message"], e["layer"])
                if on_layer:
                    on_layer(e)
            elif e["event"] == "gcode":
                progs.setdefault(e["robot"], []).append(e["text"])
            elif e["event"] == "summary":
                summary = e["summary"]
        if gcode_dir is not None:
            write_programs(gcode_dir, progs, (summary or {}).get("gcode", {}))
        n = len(summary["layers"]) if summary else 0
        return [layers.get(k) for k in range(n)], summary

    def cancel(self, id):
        """Asks the daemon to cancel request id (TCP only)."""
        self._t.cancel(id)

    def ping(self):
        """True when the daemon answers."""
        return self._t.ping()


class _Tcp:
    def __init__(self, host, port, timeout, token):
        self.s = socket.create_connection((host, port), timeout=timeout)
        self.timeout = timeout
        self.f = self.s.makefile("rb")
        self.pending = {}  # id -> events received for it, not yet consumed
        self.layers = {}   # id -> terminal events expected
        if token:
            self._raw({"v": 1, "id": "hello", "op": "hello", "token": token})
            e = self._handshake(host, port)
            if e.get("event") != "hello":
                raise MedialpartError(e.get("code", "unauthorized"), e.get("message", ""))
        else:  # a ping, answered within a second, or the peer is not a medialpart daemon (its HTTP port, say)
            try:
                self._raw({"v": 1, "id": "handshake", "op": "ping"})
                self._handshake(host, port)
            except (ConnectionResetError, BrokenPipeError):
                raise ConnectionError("%s:%s closed the connection before answering a ping" % (host, port)) from None

    def _handshake(self, host, port):
        self.s.settimeout(1.0)
        timed_out = False
        try:
            line = self.f.readline()
        except socket.timeout:
            line, timed_out = b"", True
        finally:
            self.s.settimeout(self.timeout)
        where = "%s:%s" % (host, port)
        if not line and not timed_out:  # closed unanswered (a balancer whose daemon just died): a try to repeat
            raise ConnectionError("%s closed the connection before answering a ping" % where)
        if line.startswith(b"HTTP/"):
            raise MedialpartError("connect_failed", "%s answered HTTP (the TCP protocol is on the daemon's --tcp port, "
                                  "7878 by default)" % where)
        try:
            e = json.loads(line)
        except ValueError:
            e = None
        if not isinstance(e, dict) or "event" not in e:
            raise MedialpartError("connect_failed", "%s does not speak the medialpart protocol (%s within 1 s)"
                                  % (where, "no JSON event in its answer to a ping" if line else "no answer to a ping"))
        return e

    def _raw(self, obj):
        self.s.sendall((json.dumps(obj) + "\n").encode())

    def _read(self):
        line = self.f.readline()
        if not line:
            raise ConnectionError("medialpartd closed the connection")
        return json.loads(line)

    def send(self, req, id):
        self.layers[id] = len(req.get("layers", [None]))
        self.pending[id] = []
        self._raw(req)

    def events(self, id):
        left = self.layers[id]
        while left:
            if self.pending[id]:
                e = self.pending[id].pop(0)
            else:
                e = self._read()
                if e.get("id") != id:  # another request's event: keep it
                    self.pending.setdefault(e.get("id"), []).append(e)
                    continue
            if e["event"] in ("result", "error"):
                left -= 1
            yield e
        del self.pending[id], self.layers[id]

    def mesh_events(self, mesh, id, params, members):
        req = {"v": 1, "id": id, "op": "partition_mesh", "mesh_base64": base64.b64encode(mesh).decode(), "params": params}
        req.update(members)
        self.pending[id] = []
        self._raw(req)
        while True:
            if self.pending[id]:
                e = self.pending[id].pop(0)
            else:
                e = self._read()
                if e.get("id") != id:
                    self.pending.setdefault(e.get("id"), []).append(e)
                    continue
            yield e
            if e["event"] == "summary" or (e["event"] == "error" and "layer" not in e):
                break
        del self.pending[id]

    def cancel(self, id):
        self._raw({"v": 1, "id": "cancel-%s" % id, "op": "cancel", "target": id})

    def ping(self):
        self._raw({"v": 1, "id": "ping", "op": "ping"})
        while True:
            e = self._read()
            if e.get("id") == "ping":
                return e.get("event") == "pong"
            self.pending.setdefault(e.get("id"), []).append(e)

    def close(self):
        self.f.close()
        self.s.close()


class _Http:
    def __init__(self, base, timeout, token):
        self.base, self.timeout, self.token = base, timeout, token
        self.reqs = {}

    def send(self, req, id):
        self.reqs[id] = req

    def _open(self, path, body=None, accept="application/json"):
        headers = {"Content-Type": "application/json", "Accept": accept}
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        data = json.dumps(body).encode() if body is not None else None
        return urllib.request.urlopen(urllib.request.Request(self.base + path, data=data, headers=headers),
                                      timeout=self.timeout)

    def events(self, id):
        try:
            with self._open("/v1/partition", self.reqs.pop(id), accept="application/x-ndjson") as r:
                for line in r:
                    if line.strip():
                        yield json.loads(line)
        except urllib.error.HTTPError as e:  # refused outright: the body is an error event
            body = e.read().decode()
            try:
                ev = json.loads(body.splitlines()[0])
            except (ValueError, IndexError):
                ev = {}
            err = ev.get("error", ev)
            yield {"v": 1, "id": id, "event": "error", "code": err.get("code", "http_%d" % e.code),
                   "message": err.get("message", body)}

    def mesh_events(self, mesh, id, params, members):
        query = dict(params)
        for k, v in members.items():
            if isinstance(v, (dict, list)):
                raise ValueError("%s: over HTTP the members go in the query; use the TCP client for objects" % k)
            query[k] = ("true" if v else "false") if isinstance(v, bool) else v
        query["id"] = id
        headers = {"Content-Type": "application/octet-stream", "Accept": "application/x-ndjson"}
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        url = self.base + "/v1/parts?" + urllib.parse.urlencode(query)
        try:
            with urllib.request.urlopen(urllib.request.Request(url, data=mesh, headers=headers), timeout=self.timeout) as r:
                for line in r:
                    if line.strip():
                        yield json.loads(line)
        except urllib.error.HTTPError as e:  # refused as a whole: the body is an error
            body = e.read().decode()
            try:
                err = json.loads(body).get("error", {})
            except ValueError:
                err = {}
            yield {"v": 1, "id": id, "event": "error", "code": err.get("code", "http_%d" % e.code),
                   "message": err.get("message", body)}

    def cancel(self, id):
        raise NotImplementedError("cancel is a TCP operation; close the HTTP request instead")

    def ping(self):
        try:
            with self._open("/healthz") as r:
                return r.status == 200
        except OSError:
            return False

    def close(self):
        pass
