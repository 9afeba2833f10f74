// main.js - the page's controls: read the inputs, run a layer or a part,
// show what arrives, offer the downloads.
import { ApiError, partitionLayer, partitionMesh, setToken, version } from "./api.js";
import { drawCurve, drawGantt, drawMakespan, drawPart, drawPartition, drawToolpaths, geojson, layerGeometry,
  partRobotTable, robotTable } from "./draw.js";

const $ = (id) => document.getElementById(id);
const state = { layer: null, layerName: "layer", mesh: null, result: null, rows: [], results: [],
  programs: {}, gcodeLayers: [] }; /* programs: robot id -> its whole file; gcodeLayers[k]: robot id -> layer k's */

function status(text, isError) {
  $("status").textContent = text;
  $("status").classList.toggle("error", !!isError);
}

function params() {
  const p = { alpha: Number($("alpha").value), samples: Number($("samples").value), balance: $("balance").value };
  if ($("max-robots").value) p.max_robots = Number($("max-robots").value);
  if ($("robots-given").value) p.robots = Number($("robots-given").value);
  return p;
}

function opts() {
  return { mat: $("show-mat").checked, disks: $("show-disks").checked, bases: state.summary ? state.summary.bases : null };
}

function showError(e) {
  if (e instanceof ApiError) {
    if (e.code === "unauthorized") $("auth").hidden = false;
    const retry = e.code === "busy" && e.retryAfter ? ` (retry after ${e.retryAfter} s)` : "";
    status(`${e.message}${retry}`, true); // "code: message", as the daemon said it
  } else {
    status(String(e.message || e), true);
  }
  document.body.dataset.state = "error";
}

function downloads(on) {
  for (const id of ["dl-json", "dl-svg", "dl-geojson"]) $(id).disabled = !on;
}

function show(result, geometry) {
  state.result = result;
  drawPartition($("view"), result, geometry, opts());
  drawCurve($("curve"), result.alpha_curve, result.params.alpha, (a) => {
    $("alpha").value = a.toFixed(4);
    run();
  });
  $("robots").textContent = String(result.robots);
  robotTable($("robot-table"), result.cells);
  drawGantt($("gantt"), result.schedule);
  downloads(true);
}

// The plan the daemon made (the planner every front end runs): its line,
// the makespan curve with the team, each robot's time, area and layers.
function showPart(summary) {
  const t = summary.team || {};
  $("team-line").textContent = t.line || "";
  drawMakespan($("makespan"), t.curve || [], t.size || t.recommended);
  partRobotTable($("part-robots"), summary.robots || []);
}

// An earlier part's plan, gone before the next request (so a failed one
// leaves nothing of it on the page).
function clearPart() {
  state.rows = [];
  state.results = [];
  state.summary = null;
  state.programs = {};
  state.gcodeLayers = [];
  $("dl-summary").disabled = true;
  $("dl-gcode").disabled = true;
  $("team-line").textContent = "";
  for (const id of ["makespan", "part-plot"]) $(id).replaceChildren();
  $("part-robots").replaceChildren();
  $("z-label").textContent = "";
}

async function runLayer() {
  const geometry = layerGeometry(state.layer);
  await partitionLayer(state.layer, params(), (e) => {
    if (e.event === "accepted") status(`queued (position ${e.queue_position})`);
    else if (e.event === "robots") {
      $("robots").textContent = String(e.robots);
      status(`${e.robots} robots; placing their sites…`);
    } else if (e.event === "progress") $("progress").value = e.generation / Math.max(e.generations, 1);
    else if (e.event === "result") {
      $("progress").value = 1;
      show(e.result, geometry);
      const r = e.result;
      status(`done: ${r.robots} robots, max/min area ${r.imbalance.max_over_min.toFixed(4)}` +
        (r.slender ? " (a slender layer: many robots are expected)" : ""));
    } else if (e.event === "error") throw new ApiError(e.code, e.message, 200, null);
  });
}

// The decimals every layer's z needs (the layer height's precision), as part.svg prints them.
function zPlaces(rows) {
  for (let d = 0; d < 6; d++)
    if (rows.every((r) => r.z === null || r.z === undefined || Math.abs(r.z * 10 ** d - Math.round(r.z * 10 ** d)) < 1e-6)) return d;
  return 6;
}

function showRow(k) {
  const row = state.rows[k], res = state.results[k];
  $("z-label").textContent = row ? `z = ${row.z.toFixed(zPlaces(state.rows))} mm: ${row.error ? row.error.code : (row.robots || 0) + " robots"}` : "";
  drawPart($("part-plot"), state.rows, k);
  if (res) show(res, null);
  if (res && $("show-paths").checked) drawToolpaths($("view"), state.gcodeLayers[k], res.params.robot.line);
}

// A piece of a robot's program: its head (no layer) or a layer's.
function keepProgram(e) {
  state.programs[e.robot] = (state.programs[e.robot] || "") + e.text;
  if (e.layer === undefined) return;
  (state.gcodeLayers[e.layer] = state.gcodeLayers[e.layer] || {})[e.robot] = e.text;
}

async function runMesh() {
  clearPart();
  $("part").hidden = false;
  const q = { layer_height: $("layer-height").value, svg: true, ...params() }; /* (svg: each layer's picture.svg) */
  if ($("team").value) q.team = Number($("team").value);
  if ($("units").value) q.units = $("units").value;
  if (Number($("scale").value) !== 1) q.scale = Number($("scale").value);
  if (Number($("rotate").value)) q.rotate = Number($("rotate").value);
  if ($("center").checked) q.center = true;
  if ($("with-gcode").checked) q.gcode = 1;
  let total = 0, done = 0;
  await partitionMesh(state.mesh, q, (e) => {
    if (e.event === "accepted") {
      total = e.layers;
      status(`${e.layers} layers (${e.triangles} triangles): planning`);
    } else if (e.event === "planning") {
      $("progress").value = e.done / Math.max(e.total, 1);
      status(e.pass ? `planning, pass ${e.pass}/${e.passes}: layer ${e.done}/${e.total}` : `counting robots: layer ${e.done}/${e.total}`);
    } else if (e.event === "layer") {
      state.rows[e.layer] = { z: e.z, area: e.area, robots: e.robots || 0, error: e.error };
      if (e.result) state.results[e.layer] = e.result;
      done++;
      $("progress").value = done / Math.max(total, 1);
      status(`layer ${done} / ${total}`);
    } else if (e.event === "gcode") {
      keepProgram(e);
    } else if (e.event === "summary") {
      state.rows = e.summary.layers;
      state.summary = e.summary;
      $("dl-summary").disabled = false;
      $("dl-gcode").disabled = !Object.keys(state.programs).length;
      showPart(e.summary);
      const s = $("z-slider");
      s.max = String(state.rows.length - 1);
      const first = state.results.findIndex((r) => r);
      s.value = String(Math.max(first, 0));
      showRow(Number(s.value));
      const f = e.summary.failed_layers;
      const g = e.summary.gcode, none = g && g.code ? `; no programs: ${g.code}: ${g.message}` : "";
      status((e.summary.plan === "none" ? e.summary.team.line : `done: ${state.rows.length} layers, robots up to ` +
        `${e.summary.robots_max} (median ${e.summary.robots_median})` + (f ? `; ${f} failed` : "")) + none, f > 0 || !!none);
    }
  });
}

async function run() {
  document.body.dataset.runs = String(Number(document.body.dataset.runs || 0) + 1); // (the browser test waits on it)
  $("progress").value = 0;
  $("robots").textContent = "–";
  downloads(false);
  document.body.dataset.state = "running";
  if (!state.layer && !state.mesh) return status("Choose a layer or a part first.", true);
  $("run").disabled = true;
  try {
    if (state.mesh) await runMesh();
    else await runLayer();
    document.body.dataset.state = "done";
  } catch (e) {
    showError(e);
  } finally {
    $("run").disabled = false;
  }
}

async function readLayer(file) {
  state.mesh = null;
  $("part").hidden = true;
  state.layerName = file.name.replace(/\.(geo)?json$/i, "");
  try {
    state.layer = JSON.parse(await file.text());
    status(`${file.name}: ready`);
  } catch (e) {
    state.layer = null;
    status(`invalid_json: ${file.name}: ${e.message}`, true);
  }
}

function readMesh(file) {
  state.layer = null;
  state.mesh = file;
  state.layerName = file.name.replace(/\.[a-z]+$/i, "");
  status(`${file.name}: ready (${(file.size / 1024).toFixed(0)} KiB)`);
}

function save(name, type, text) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

$("layer-file").addEventListener("change", (e) => e.target.files[0] && readLayer(e.target.files[0]));
$("mesh-file").addEventListener("change", (e) => e.target.files[0] && readMesh(e.target.files[0]));
$("run").addEventListener("click", run);
for (const id of ["show-mat", "show-disks", "show-paths"])
  $(id).addEventListener("change", () => {
    if (state.mesh && state.rows.length) showRow(Number($("z-slider").value));
    else if (state.result) drawPartition($("view"), state.result, layerGeometry(state.layer), opts());
  });
$("z-slider").addEventListener("input", (e) => showRow(Number(e.target.value)));
$("with-gcode").addEventListener("change", (e) => { /* (a program's layer is a bead: at most 0.8 x the 0.4 mm line) */
  if (e.target.checked && Number($("layer-height").value) > 0.32) $("layer-height").value = "0.2";
});
$("save-token").addEventListener("click", () => {
  setToken($("token").value);
  $("auth").hidden = true;
  status("token set; Run again.");
});
$("dl-json").addEventListener("click", () => {
  const { svg, ...plain } = state.result;
  save(state.layerName + ".result.json", "application/json", JSON.stringify(plain, null, 1));
});
$("dl-summary").addEventListener("click", () =>
  save(state.layerName + ".summary.json", "application/json", JSON.stringify(state.summary, null, 1)));
$("dl-gcode").addEventListener("click", () => {
  for (const [id, text] of Object.entries(state.programs)) save(`robot_${id}.gcode`, "text/x-gcode", text);
});
$("dl-svg").addEventListener("click", () => save(state.layerName + ".svg", "image/svg+xml", state.result.svg || ""));
$("dl-geojson").addEventListener("click", () =>
  save(state.layerName + ".geojson", "application/geo+json", JSON.stringify(geojson(state.result))));
const drop = $("drop");
drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault();
  drop.classList.remove("over");
  const f = e.dataTransfer.files[0];
  if (f) (/\.(stl|obj|off)$/i.test(f.name) ? readMesh(f) : readLayer(f));
});
version().then((v) => { $("version").textContent = v ? "v" + v : ""; });
document.body.dataset.state = "idle";
window.medialpartState = state; // for the browser test and the curious
