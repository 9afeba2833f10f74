// api.js - the daemon's HTTP API as the page uses it: streamed jobs (NDJSON
// over fetch), errors with their code, the token.  See proto/PROTOCOL.md.

export class ApiError extends Error {
  constructor(code, message, status, retryAfter) {
    super(`${code}: ${message}`);
    this.code = code;
    this.status = status;
    this.retryAfter = retryAfter;
  }
}

let token = sessionStorage.getItem("medialpart-token") || "";

export function setToken(t) {
  token = t;
  sessionStorage.setItem("medialpart-token", t);
}

function headers(extra) {
  const h = { Accept: "application/x-ndjson", ...extra };
  if (token) h.Authorization = "Bearer " + token;
  return h;
}

// An error answer (any status) as an ApiError.
async function failure(res) {
  let e = { code: "http_" + res.status, message: res.statusText };
  try { // {"error": {...}}, or (a streamed request refused outright) the error event
    const body = JSON.parse((await res.text()).split("\n")[0]);
    if (body && body.error) e = body.error;
    else if (body && body.event === "error") e = body;
  } catch (_) { /* not JSON: keep the status */ }
  return new ApiError(e.code, e.message, res.status, res.headers.get("Retry-After"));
}

// POSTs body to path and calls onEvent(event) for every line of the
// stream; an "error" event without a layer ends it with an ApiError.
export async function stream(path, body, contentType, onEvent) {
  const res = await fetch(path, { method: "POST", headers: headers({ "Content-Type": contentType }), body });
  if (!res.ok) throw await failure(res);
  const reader = res.body.getReader();
  const text = new TextDecoder();
  let buf = "";
  const line = (l) => {
    if (!l.trim()) return;
    const e = JSON.parse(l);
    if (e.event === "error" && e.layer === undefined) throw new ApiError(e.code, e.message, res.status, null);
    onEvent(e);
  };
  for (;;) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += text.decode(value, { stream: true });
    let i;
    while ((i = buf.indexOf("\n")) >= 0) {
      line(buf.slice(0, i));
      buf = buf.slice(i + 1);
    }
  }
  line(buf);
}

// One layer: the result object carries the MAT graph and the CLI's SVG.
export function partitionLayer(layer, params, onEvent) {
  return stream("/v1/partition", JSON.stringify({ v: 1, layer, params: { ...params, mat: true }, svg: true }),
    "application/json", onEvent);
}

// A whole part: the mesh as the body, the parameters in the query.
export function partitionMesh(file, query, onEvent) {
  const q = new URLSearchParams(query);
  return stream("/v1/parts?" + q, file, "application/octet-stream", onEvent);
}

export async function version() {
  const res = await fetch("/v1/version");
  return res.ok ? (await res.json()).version : "";
}
