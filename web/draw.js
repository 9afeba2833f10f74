// draw.js - pictures from results: the partition (cells, layer, medial
// axis, disks, sites), the robot count against alpha, N and area along z.

const NS = "http://www.w3.org/2000/svg";

function el(name, attrs, parent) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

export function clear(svg) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
}

// The robots' colours: evenly spaced hues, the same as k grows.
export function colour(k) {
  return `hsl(${(k * 137.508) % 360}, 62%, 62%)`;
}

function ringPath(ring) {
  return "M" + ring.map((p) => `${p[0]},${p[1]}`).join("L") + "Z";
}

function polygonPath(geometry) {
  const polys = geometry.type === "MultiPolygon" ? geometry.coordinates : [geometry.coordinates];
  return polys.map((rings) => rings.map(ringPath).join("")).join("");
}

// The layer's rings from a layer file (bare geometry, Feature, corpus form, one-Feature collection).
export function layerGeometry(doc) {
  if (!doc) return null;
  if (doc.type === "FeatureCollection" && doc.features && doc.features.length === 1) doc = doc.features[0];
  if (doc.type === "Polygon" || doc.type === "MultiPolygon") return doc;
  return doc.geometry || null;
}

function extent(result, geometry, bases) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  const add = (p) => { x0 = Math.min(x0, p[0]); y0 = Math.min(y0, p[1]); x1 = Math.max(x1, p[0]); y1 = Math.max(y1, p[1]); };
  for (const c of result.cells) polygonPathPoints(c.geometry).forEach(add);
  if (geometry) polygonPathPoints(geometry).forEach(add);
  if (bases) bases.forEach(add); /* (robots stand outside the part) */
  if (!(x1 > x0)) { x1 = x0 + 1; }
  if (!(y1 > y0)) { y1 = y0 + 1; }
  return { x0, y0, x1, y1 };
}

function polygonPathPoints(g) {
  const polys = g.type === "MultiPolygon" ? g.coordinates : [g.coordinates];
  return polys.flat(2);
}

// The partition of one layer in svg: one path of class "cell" per robot
// (its islands included), with its area and share as a tooltip.
export function drawPartition(svg, result, geometry, opts) {
  clear(svg);
  const b = extent(result, geometry, opts.bases);
  const pad = 0.03 * Math.max(b.x1 - b.x0, b.y1 - b.y0), keyh = 0.07 * Math.max(b.x1 - b.x0, b.y1 - b.y0);
  svg.setAttribute("viewBox", `${b.x0 - pad} ${-b.y1 - pad} ${b.x1 - b.x0 + 2 * pad} ${b.y1 - b.y0 + 2 * pad + keyh}`);
  const g = el("g", { transform: "scale(1,-1)" }, svg);
  const cells = el("g", { class: "cells" }, g);
  for (const c of result.cells) {
    let d = polygonPath(c.geometry);
    for (const is of c.islands || []) d += polygonPath(is.geometry);
    const p = el("path", { class: "cell", d, fill: colour(c.robot), "fill-rule": "evenodd", "data-robot": c.robot }, cells);
    el("title", {}, p).textContent =
      `robot ${c.robot}: ${c.area.toFixed(1)} mm² (${(100 * c.share).toFixed(2)} %)` +
      (c.time_s !== undefined ? `, ${c.time_s.toFixed(1)} s` : "") +
      ((c.islands || []).length ? `, ${c.islands.length} island(s)` : "");
  }
  if (geometry) el("path", { class: "outline", d: polygonPath(geometry), "fill-rule": "evenodd" }, g);
  const graph = result.mat && result.mat.graph;
  if (opts.mat && graph) {
    const rmax = Math.max(...graph.vertices.map((v) => v[2]), 1e-12);
    const mat = el("g", { class: "mat-graph" }, g);
    for (const [a, c] of graph.edges) {
      const u = graph.vertices[a], v = graph.vertices[c];
      const hue = 240 - 240 * ((u[2] + v[2]) / 2 / rmax);
      el("line", { class: "mat", x1: u[0], y1: u[1], x2: v[0], y2: v[1], stroke: `hsl(${hue}, 80%, 42%)` }, mat);
    }
  }
  if (opts.disks) {
    const disks = el("g", { class: "disks" }, g);
    for (const s of result.selection) el("circle", { class: "disk", cx: s.x, cy: s.y, r: s.r }, disks);
  }
  const r = 0.008 * Math.max(b.x1 - b.x0, b.y1 - b.y0);
  const sites = el("g", { class: "sites" }, g);
  result.sites.forEach((s, k) => {
    const c = el("circle", { class: "site", cx: s.x, cy: s.y, r }, sites);
    el("title", {}, c).textContent = `site of robot ${result.cells[k] ? result.cells[k].robot : k}`;
  });
  if (opts.bases) { /* the part's bases: robot k's, its reach dashed */
    const reach = result.params && result.params.robot ? result.params.robot.reach : 0, bases = el("g", { class: "bases" }, g);
    opts.bases.forEach(([x, y], k) => {
      el("rect", { class: "base", x: x - 2 * r, y: y - 2 * r, width: 4 * r, height: 4 * r, fill: colour(k), stroke: "#222" }, bases);
      if (reach > 0) el("circle", { class: "reach", cx: x, cy: y, r: reach, fill: "none", stroke: colour(k), "stroke-dasharray": `${2 * r} ${2 * r}` }, bases);
    });
  }
  keys(svg, b, pad + keyh / 2, opts.mat && graph ? Math.max(...graph.vertices.map((v) => v[2]), 1e-12) : 0);
}

// The layer's schedule: a row per robot, time across, a bar per task in
// its robot's colour (border zones outlined in red), the waits the gaps.
export function drawGantt(svg, schedule) {
  clear(svg);
  if (!schedule || !schedule.tasks || !schedule.tasks.length) return;
  const ids = [...new Set(schedule.tasks.map((t) => t.robot))].sort((a, b) => a - b);
  const W = 400, L = 48, row = 12, T = 16, H = T + row * ids.length + 4, span = Math.max(schedule.makespan_s, 1e-9);
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  el("text", { class: "axis", x: 2, y: 11 }, svg).textContent = `schedule (${schedule.method}): ${schedule.makespan_s.toFixed(1)} s, ` +
    `bound ${schedule.lower_bound_s.toFixed(1)} s${schedule.optimal ? ", optimal" : ""}`;
  ids.forEach((id, k) => {
    el("text", { class: "axis", x: 2, y: T + row * k + 9 }, svg).textContent = `robot ${id}`;
    for (const t of schedule.tasks.filter((u) => u.robot === id))
      el("rect", { class: `task ${t.kind}`, x: L + ((W - L - 4) * t.start_s) / span, y: T + row * k,
        width: Math.max(((W - L - 4) * (t.end_s - t.start_s)) / span, 0.5), height: row - 3, fill: colour(id),
        stroke: t.kind === "border" ? "#c0392b" : "#333" }, svg);
  });
}

// A round length near a fifth of w: 1, 2 or 5 times a power of ten.
function roundLength(w) {
  const t = w / 5, p = Math.pow(10, Math.floor(Math.log10(t)));
  return [1, 2, 5, 10].map((k) => k * p).reduce((a, c) => (Math.abs(c - t) < Math.abs(a - t) ? c : a));
}

// The picture's keys, in its bottom margin (below, at depth `below`): a
// scale bar in mm and, with the medial axis shown, its colours' radius
// scale (blue at radius 0 to red at the widest disk, as the axis is drawn).
function keys(svg, b, below, rmax) {
  const w = b.x1 - b.x0, len = roundLength(w), y = -b.y0 + below, fs = 0.022 * Math.max(w, b.y1 - b.y0);
  const k = el("g", { class: "keys", "font-size": fs }, svg);
  el("line", { class: "scale-bar", x1: b.x0, y1: y, x2: b.x0 + len, y2: y, stroke: "#222", "stroke-width": fs / 4 }, k);
  el("text", { x: b.x0 + len + fs / 2, y: y + fs / 3 }, k).textContent = `${len} mm`;
  if (!(rmax > 0)) return;
  const x0 = b.x0 + 0.5 * w, n = 12, step = 0.3 * w / n;
  for (let i = 0; i < n; i++)
    el("rect", { class: "radius-key", x: x0 + i * step, y: y - fs / 3, width: step, height: fs / 1.5,
      fill: `hsl(${240 - 240 * (i + 0.5) / n}, 80%, 42%)` }, k);
  el("text", { x: x0, y: y - fs / 1.8 }, k).textContent = `medial axis radius 0 … ${rmax.toPrecision(3)} mm`;
}

// N(alpha) as steps; onPick(alpha) when one is clicked.
export function drawCurve(svg, curve, alpha, onPick) {
  clear(svg);
  if (!curve || !curve.length) return;
  const W = 400, H = 140, L = 34, B = 20, T = 8;
  const nmax = Math.max(...curve.map((s) => s.robots), 1);
  const x = (a) => L + (W - L - 8) * a, y = (n) => H - B - (H - B - T) * (n / nmax);
  el("line", { x1: L, y1: H - B, x2: W - 8, y2: H - B, stroke: "#999" }, svg);
  el("line", { x1: L, y1: T, x2: L, y2: H - B, stroke: "#999" }, svg);
  el("text", { class: "axis", x: L, y: H - 6 }, svg).textContent = "0";
  el("text", { class: "axis", x: W - 16, y: H - 6 }, svg).textContent = "1";
  el("text", { class: "axis", x: 2, y: T + 8 }, svg).textContent = String(nmax);
  el("text", { class: "axis", x: W / 2 - 12, y: H - 6 }, svg).textContent = "alpha";
  for (const s of curve) {
    const w = Math.max(x(s.to) - x(s.from), 1.5);
    const rect = el("rect", { class: "step" + (s.from < alpha && alpha <= s.to ? " current" : ""), x: x(s.from),
      y: y(s.robots), width: w, height: H - B - y(s.robots) }, svg);
    el("title", {}, rect).textContent = `${s.robots} robots for alpha in (${s.from.toFixed(4)}, ${s.to.toFixed(4)}]`;
    rect.addEventListener("click", () => onPick((s.from + s.to) / 2));
  }
}

// A table of robots: a colour swatch, then one cell per column of each row
// (row.id gives the colour); rows get class rowClass.
function robotRows(table, heads, rows, rowClass) {
  table.replaceChildren();
  const head = table.insertRow();
  for (const h of ["", ...heads]) head.appendChild(document.createElement("th")).textContent = h;
  for (const r of rows) {
    const row = table.insertRow();
    row.className = rowClass;
    const sw = row.insertCell().appendChild(document.createElement("span"));
    sw.className = "swatch";
    sw.style.background = colour(r.id);
    for (const v of r.values) row.insertCell().textContent = v;
  }
}

// The robots of one layer: colour, id, area, print time.
export function robotTable(table, cells) {
  robotRows(table, ["robot", "area mm²", "time s"], cells.map((c) => ({ id: c.robot,
    values: [String(c.robot), c.area.toFixed(1), c.time_s !== undefined ? c.time_s.toFixed(1) : "–"] })), "robot-row");
}

// The part's robots: colour, id, print time, area, layers.
export function partRobotTable(table, robots) {
  robotRows(table, ["robot", "time s", "area mm²", "layers"], robots.map((r) => ({ id: r.id,
    values: [String(r.id), r.time_s.toFixed(0), r.area_mm2.toFixed(0), String(r.layers)] })), "part-robot-row");
}

function inRing(ring, x, y) {
  let inside = false;
  for (let i = 0, j = ring.length - 1; i < ring.length; j = i++) {
    const [xi, yi] = ring[i], [xj, yj] = ring[j];
    if ((yi > y) !== (yj > y) && x < xi + ((y - yi) * (xj - xi)) / (yj - yi)) inside = !inside;
  }
  return inside;
}

function cellAt(cells, x, y) {
  for (let k = 0; k < cells.length; k++) {
    const c = cells[k], polys = [];
    const g = c.geometry;
    (g.type === "MultiPolygon" ? g.coordinates : [g.coordinates]).forEach((p) => polys.push(p));
    for (const is of c.islands || []) polys.push(is.geometry.coordinates);
    for (const rings of polys) if (rings.reduce((a, r) => a !== inRing(r, x, y), false)) return k;
  }
  return -1;
}

// The makespan curve: team size across, hours up, the team marked.
export function drawMakespan(svg, curve, team) {
  clear(svg);
  if (!curve || !curve.length) return;
  curve = curve.filter((p) => p.makespan_s !== null); /* (team sizes that cannot plan the part: none) */
  if (!curve.length) return;
  const W = 400, H = 120, L = 40, B = 16, T = 8, top = Math.max(...curve.map((p) => p.makespan_s), 1e-9);
  const n = curve.length, x = (m) => L + ((W - L - 8) * (m - 1)) / Math.max(n - 1, 1), y = (t) => H - B - ((H - B - T) * t) / top;
  el("polyline", { class: "makespan", fill: "none", stroke: "#1f5fbf", "stroke-width": 2,
    points: curve.map((p) => `${x(p.robots)},${y(p.makespan_s)}`).join(" ") }, svg);
  el("text", { class: "axis", x: 2, y: T + 8 }, svg).textContent = `${(top / 3600).toFixed(2)} h`;
  el("text", { class: "axis", x: L, y: H - 3 }, svg).textContent = "1 robot";
  el("text", { class: "axis", x: W - 70, y: H - 3 }, svg).textContent = `${n} robots`;
  if (team >= 1 && team <= n) {
    el("line", { class: "team", x1: x(team), y1: T, x2: x(team), y2: H - B, stroke: "#b00020" }, svg);
    el("text", { class: "axis", x: x(team) + 3, y: T + 18 }, svg).textContent =
      `team ${team}: ${(curve[team - 1].makespan_s / 3600).toFixed(2)} h`;
  }
}

// Robots (blue), area (grey) and print time (orange) along z for a whole part.
export function drawPart(svg, rows, current) {
  clear(svg);
  const W = 400, H = 120, L = 30, B = 16, T = 6;
  const zs = rows.map((r) => r.z), z0 = Math.min(...zs), z1 = Math.max(...zs, z0 + 1e-9);
  const nmax = Math.max(...rows.map((r) => r.robots || 0), 1), amax = Math.max(...rows.map((r) => r.area || 0), 1e-12);
  const x = (z) => L + (W - L - 8) * (z1 > z0 ? (z - z0) / (z1 - z0) : 0.5);
  const line = (f, colourName) => el("polyline", { fill: "none", stroke: colourName, "stroke-width": 2,
    points: rows.map((r) => `${x(r.z)},${H - B - (H - B - T) * f(r)}`).join(" ") }, svg);
  const tmax = Math.max(...rows.map((r) => r.time_s || 0), 1e-12);
  line((r) => (r.area || 0) / amax, "#aaa");
  line((r) => (r.time_s || 0) / tmax, "#e67e22");
  line((r) => (r.robots || 0) / nmax, "#1f5fbf");
  el("text", { class: "axis", x: 2, y: T + 8 }, svg).textContent = String(nmax);
  el("text", { class: "axis", x: L, y: H - 3 }, svg).textContent = `z ${z0.toFixed(2)}`;
  el("text", { class: "axis", x: W - 60, y: H - 3 }, svg).textContent = `${z1.toFixed(2)} mm`;
  if (current !== undefined && rows[current]) {
    el("line", { x1: x(rows[current].z), y1: T, x2: x(rows[current].z), y2: H - B, stroke: "#b00020" }, svg);
  }
}

// The result as GeoJSON, as medialpart partition --geojson writes it.
export function geojson(result) {
  const features = result.cells.map((c) => ({ type: "Feature", geometry: c.geometry, properties: {
    kind: "cell", robot: c.robot, area: c.area, share: c.share, part: c.part, connected: c.connected,
    islands: (c.islands || []).length } }));
  result.sites.forEach((s, k) => features.push({ type: "Feature", geometry: { type: "Point", coordinates: [s.x, s.y] },
    properties: { kind: "site", robot: k } }));
  result.selection.forEach((s, k) => features.push({ type: "Feature", geometry: { type: "Point", coordinates: [s.x, s.y] },
    properties: { kind: "selected_vertex", order: k, radius: s.r, degree: s.degree } }));
  return { type: "FeatureCollection", properties: { robots: result.robots }, features };
}

// A layer program's extruding moves (Marlin: G90 absolute XY, M83 relative
// E; "; ORIGIN = x, y" puts a robot-frame program back in the cell's frame)
// as polylines, one per run of extrusion.
export function toolpathRuns(text) {
  const runs = [];
  let x = 0, y = 0, ox = 0, oy = 0, cur = null;
  for (const line of text.split("\n")) {
    const o = /^; ORIGIN = (-?[\d.]+), (-?[\d.]+)/.exec(line);
    if (o) { ox = Number(o[1]); oy = Number(o[2]); continue; }
    if (!/^G[01] /.test(line)) continue;
    const word = (c) => { const m = new RegExp(" " + c + "(-?[\\d.]+)").exec(line); return m ? Number(m[1]) : null; };
    const nx = word("X"), ny = word("Y"), e = word("E");
    const to = [nx === null ? x : nx + ox, ny === null ? y : ny + oy];
    if (e !== null && e > 0 && (to[0] !== x || to[1] !== y)) {
      if (!cur) { cur = [[x, y]]; runs.push(cur); }
      cur.push(to);
    } else if (to[0] !== x || to[1] !== y) cur = null;
    [x, y] = to;
  }
  return runs;
}

// Each robot's toolpaths (programs: robot id -> its layer's G-code) over the
// partition drawn in svg, a thin line in the robot's colour, darker.
export function drawToolpaths(svg, programs, line) {
  const g = svg.querySelector("g");
  if (!g || !programs) return;
  const paths = el("g", { class: "toolpaths" }, g);
  for (const [id, text] of Object.entries(programs)) {
    const d = toolpathRuns(text).map((r) => "M" + r.map((p) => `${p[0]},${p[1]}`).join("L")).join("");
    if (!d) continue;
    const p = el("path", { class: "toolpath", d, fill: "none", stroke: `hsl(${(id * 137.508) % 360}, 62%, 32%)`,
      "stroke-width": line || 0.4, "data-robot": id }, paths);
    el("title", {}, p).textContent = `robot ${id}'s toolpath`;
  }
}
