// homog tira-teima page. No numerics here: every number shown comes from the server
// (`homog serve`, the same code as `homog offside`). The page keeps the clicks, converts
// screen positions to frame pixels (origin at the centre of the top-left pixel) and asks.
"use strict";

const $ = (id) => document.getElementById(id);
const SVGNS = "http://www.w3.org/2000/svg";

const state = {
  frame: null,          // {id, name, width, height}
  mode: "landmark",
  pending: null,        // a frame click waiting for its landmark, [u, v]
  distFrom: null,       // the first end of a distance, [u, v]
  scene: emptyScene(),
};
let undoStack = [], redoStack = [];
let view = { zoom: 1, x: 0, y: 0 };
let pitchInfo = null;
let requestSeq = 0;

function emptyScene() {
  return { clicks: [], attacking: "right", attackers: [], defenders: [], ball: null, distances: [], circle: false };
}

// ---------- scene ----------
function sceneJson() {
  const s = state.scene, out = { clicks: s.clicks, attacking: s.attacking };
  if (state.frame) out.frame = state.frame.name;
  if (s.attackers.length) out.attacker = s.attackers[0];
  if (s.attackers.length > 1) out.attackers = s.attackers.slice(1);
  if (s.defenders.length) out.defenders = s.defenders;
  if (s.ball) out.ball = s.ball;
  if (s.distances.length) out.distances = s.distances;
  return out;
}

function change(fn) {
  undoStack.push(JSON.stringify(state.scene));
  redoStack = [];
  fn(state.scene);
  refresh();
}
function undo() {
  if (state.pending || state.distFrom) { state.pending = state.distFrom = null; drawMarks(); return; }
  if (!undoStack.length) return;
  redoStack.push(JSON.stringify(state.scene));
  state.scene = JSON.parse(undoStack.pop());
  refresh();
}
function redo() {
  if (!redoStack.length) return;
  undoStack.push(JSON.stringify(state.scene));
  state.scene = JSON.parse(redoStack.pop());
  refresh();
}

// ---------- errors ----------
function showError(msg) { const e = $("error"); e.textContent = msg; e.hidden = false; }
function clearError() { $("error").hidden = true; $("error").textContent = ""; }
async function apiError(resp) {
  try { const j = await resp.json(); return j.error || resp.statusText; } catch (_) { return `HTTP ${resp.status}`; }
}
async function postScene(url) {
  const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(sceneJson()) });
  if (!r.ok) throw new Error(await apiError(r));
  return r;
}

// ---------- frame ----------
async function openFile(file) {
  if (!file) return;
  try {
    const r = await fetch("/api/frame?name=" + encodeURIComponent(file.name), { method: "POST", body: file });
    if (!r.ok) throw new Error(await apiError(r));
    const f = await r.json();
    state.frame = f;
    state.scene = emptyScene();
    state.scene.attacking = $("dir").value;
    state.scene.circle = $("circle").checked;
    state.pending = state.distFrom = null;
    undoStack = []; redoStack = [];
    clearError();
    const img = $("frame-img");
    await new Promise((ok, fail) => { img.onload = ok; img.onerror = () => fail(new Error("the frame cannot be shown")); img.src = "/api/frame/" + f.id; });
    $("placeholder").hidden = true;
    const m = $("marks");
    m.setAttribute("width", f.width); m.setAttribute("height", f.height);
    m.setAttribute("viewBox", `0 0 ${f.width} ${f.height}`);
    fit();
    refresh();
  } catch (e) {
    showError(e.message);
  }
}
async function openDemo() {
  try {
    const r = await fetch("/api/demo/frame.png");
    if (!r.ok) throw new Error(await apiError(r));
    await openFile(new File([await r.blob()], "demo_frame.png", { type: "image/png" }));
  } catch (e) { showError(e.message); }
}

// ---------- view: pan and zoom ----------
function applyView() {
  $("stage").style.transform = `translate(${view.x}px, ${view.y}px) scale(${view.zoom})`;
  drawMarks();
}
function fit() {
  if (!state.frame) return;
  const v = $("frame-view").getBoundingClientRect();
  view.zoom = Math.min(v.width / state.frame.width, v.height / state.frame.height);
  view.x = (v.width - state.frame.width * view.zoom) / 2;
  view.y = (v.height - state.frame.height * view.zoom) / 2;
  applyView();
}
function zoomAt(factor, cx, cy) {
  const v = $("frame-view").getBoundingClientRect();
  const px = cx - v.left, py = cy - v.top;
  view.x = px - (px - view.x) * factor;
  view.y = py - (py - view.y) * factor;
  view.zoom *= factor;
  applyView();
}
// Screen → frame pixel (pixel centres at integers).
function toFrame(clientX, clientY) {
  const r = $("frame-img").getBoundingClientRect();
  return [
    Math.round(((clientX - r.left) * state.frame.width / r.width - 0.5) * 100) / 100,
    Math.round(((clientY - r.top) * state.frame.height / r.height - 0.5) * 100) / 100,
  ];
}

function setupView() {
  const fv = $("frame-view");
  let drag = null;
  fv.addEventListener("pointerdown", (e) => { drag = { x: e.clientX, y: e.clientY, vx: view.x, vy: view.y, moved: false }; fv.setPointerCapture(e.pointerId); });
  fv.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    if (Math.abs(dx) + Math.abs(dy) > 4) drag.moved = true;
    if (drag.moved) { view.x = drag.vx + dx; view.y = drag.vy + dy; applyView(); }
  });
  fv.addEventListener("pointerup", (e) => {
    const d = drag; drag = null;
    if (d && !d.moved && state.frame) frameClick(toFrame(e.clientX, e.clientY));
  });
  fv.addEventListener("wheel", (e) => { e.preventDefault(); zoomAt(e.deltaY < 0 ? 1.2 : 1 / 1.2, e.clientX, e.clientY); }, { passive: false });
  fv.addEventListener("dragover", (e) => { e.preventDefault(); fv.classList.add("drop"); });
  fv.addEventListener("dragleave", () => fv.classList.remove("drop"));
  fv.addEventListener("drop", (e) => { e.preventDefault(); fv.classList.remove("drop"); openFile(e.dataTransfer.files[0]); });
  window.addEventListener("resize", fit);
}

// ---------- clicks ----------
function frameClick(px) {
  switch (state.mode) {
    case "landmark": state.pending = px; drawMarks(); status(`Point at (${px[0]}, ${px[1]}): now pick its landmark on the diagram or in the list.`); break;
    case "attacker": change((s) => s.attackers.push(px)); break;
    case "defender": change((s) => s.defenders.push(px)); break;
    case "ball": change((s) => { s.ball = px; }); break;
    case "distance":
      if (!state.distFrom) { state.distFrom = px; drawMarks(); status("Distance: click the other end."); }
      else { const from = state.distFrom; state.distFrom = null; change((s) => s.distances.push({ name: `distance ${s.distances.length + 1}`, from, to: px })); }
      break;
  }
}
function pickLandmark(name) {
  if (!state.pending) { status(`Click the frame first, then ${name}.`); return; }
  const px = state.pending; state.pending = null;
  change((s) => { s.clicks = s.clicks.filter((c) => c.landmark !== name); s.clicks.push({ landmark: name, px }); });
}
function setMode(m) {
  state.mode = m; state.pending = state.distFrom = null;
  document.querySelectorAll("#modes button").forEach((b) => b.classList.toggle("active", b.dataset.mode === m));
  drawMarks();
}
function status(msg) { $("status").textContent = msg; }

// ---------- drawing the clicks (SVG over the frame; constant screen size) ----------
function drawMarks() {
  const svg = $("marks");
  svg.replaceChildren();
  if (!state.frame) return;
  const r = 6 / view.zoom, sw = 2 / view.zoom;
  const dot = (p, colour, title, shape) => {
    const el = document.createElementNS(SVGNS, shape === "square" ? "rect" : "circle");
    const x = p[0] + 0.5, y = p[1] + 0.5;
    if (shape === "square") { el.setAttribute("x", x - r); el.setAttribute("y", y - r); el.setAttribute("width", 2 * r); el.setAttribute("height", 2 * r); }
    else { el.setAttribute("cx", x); el.setAttribute("cy", y); el.setAttribute("r", r); }
    el.setAttribute("fill", "none"); el.setAttribute("stroke", colour); el.setAttribute("stroke-width", sw);
    const t = document.createElementNS(SVGNS, "title"); t.textContent = title; el.appendChild(t);
    svg.appendChild(el);
  };
  const s = state.scene;
  s.clicks.forEach((c) => dot(c.px, "#ffe600", c.landmark));
  s.attackers.forEach((p, i) => dot(p, "#ff9600", `attacker ${i}`, "square"));
  s.defenders.forEach((p, i) => dot(p, "#ff2828", `defender ${i}`, "square"));
  if (s.ball) dot(s.ball, "#ffffff", "ball");
  s.distances.forEach((d) => { dot(d.from, "#8fd3ff", d.name); dot(d.to, "#8fd3ff", d.name); });
  if (state.pending) dot(state.pending, "#ff00ff", "pending");
  if (state.distFrom) dot(state.distFrom, "#8fd3ff", "distance start");
}

// ---------- pitch diagram and landmark list ----------
async function loadPitch() {
  const r = await fetch("/api/landmarks");
  if (!r.ok) { showError(await apiError(r)); return; }
  pitchInfo = await r.json();
  const { length, width } = pitchInfo.pitch, m = 3;
  const svg = $("pitch-svg");
  svg.setAttribute("viewBox", `${-m} ${-m} ${length + 2 * m} ${width + 2 * m}`);
  const Y = (y) => width - y; // y up on the pitch, down in SVG
  for (const mk of pitchInfo.markings) {
    if (mk.points.length === 1) {
      const c = document.createElementNS(SVGNS, "circle");
      c.setAttribute("cx", mk.points[0][0]); c.setAttribute("cy", Y(mk.points[0][1])); c.setAttribute("r", 0.3); c.setAttribute("fill", "#fff");
      svg.appendChild(c); continue;
    }
    const pl = document.createElementNS(SVGNS, "polyline");
    pl.setAttribute("points", mk.points.map((p) => `${p[0]},${Y(p[1])}`).join(" "));
    pl.setAttribute("fill", "none"); pl.setAttribute("stroke", "#fff"); pl.setAttribute("stroke-width", 0.25);
    svg.appendChild(pl);
  }
  for (const lm of pitchInfo.landmarks) {
    const c = document.createElementNS(SVGNS, "circle");
    c.setAttribute("cx", lm.x); c.setAttribute("cy", Y(lm.y)); c.setAttribute("r", 0.9);
    c.setAttribute("class", "lm"); c.dataset.name = lm.name;
    const t = document.createElementNS(SVGNS, "title"); t.textContent = lm.name; c.appendChild(t);
    c.addEventListener("click", () => pickLandmark(lm.name));
    svg.appendChild(c);
  }
  renderList();
}
function renderList() {
  const q = $("lm-search").value.trim().toLowerCase().replace(/\s+/g, "_");
  const ul = $("lm-list");
  ul.replaceChildren();
  for (const lm of pitchInfo ? pitchInfo.landmarks : []) {
    if (q && !lm.name.includes(q)) continue;
    const li = document.createElement("li"), b = document.createElement("button");
    b.textContent = lm.name; b.dataset.name = lm.name;
    b.addEventListener("click", () => pickLandmark(lm.name));
    li.appendChild(b); ul.appendChild(li);
  }
}

// ---------- results ----------
function setVerdict(text, cls) { const v = $("verdict"); v.textContent = text; v.className = "verdict " + (cls || ""); }
function clearResults() {
  setVerdict("–"); $("margin").textContent = "–"; $("ci95").textContent = "–"; $("defined-by").textContent = "–";
  $("residuals").tBodies[0].replaceChildren(); $("distances").replaceChildren();
}
function fmt(x) { return (x > 0 ? "+" : "") + x.toFixed(2); }

async function refresh() {
  drawMarks();
  document.querySelectorAll("#pitch-svg .lm").forEach((c) => c.classList.toggle("used", state.scene.clicks.some((k) => k.landmark === c.dataset.name)));
  $("dir").value = state.scene.attacking;
  $("circle").checked = state.scene.circle;
  if (!state.frame) return;
  const seq = ++requestSeq;
  const n = state.scene.clicks.length;
  if (n < 4) {
    clearResults();
    $("frame-img").src = "/api/frame/" + state.frame.id;
    $("birds").removeAttribute("src");
    status(`${n} landmark${n === 1 ? "" : "s"} clicked: ${4 - n} more to calibrate.`);
    document.body.dataset.rendered = String(seq);
    return;
  }
  try {
    const rep = await (await postScene("/api/solve")).json();
    if (seq !== requestSeq) return;
    clearError();
    showReport(rep);
    const circle = state.scene.circle ? "&circle=1" : "";
    const [ov, be] = await Promise.all([
      postScene(`/api/overlay.png?frame=${state.frame.id}${circle}`).then((r) => r.blob()),
      postScene(`/api/birds_eye.png?frame=${state.frame.id}${circle}`).then((r) => r.blob()),
    ]);
    if (seq !== requestSeq) return;
    swapSrc($("frame-img"), URL.createObjectURL(ov));
    swapSrc($("birds"), URL.createObjectURL(be));
    document.body.dataset.rendered = String(seq);
  } catch (e) {
    if (seq !== requestSeq) return;
    clearResults();
    $("frame-img").src = "/api/frame/" + state.frame.id;
    showError(e.message);
    document.body.dataset.rendered = String(seq);
  }
}
function swapSrc(img, url) {
  const old = img.src;
  img.src = url;
  if (old.startsWith("blob:")) URL.revokeObjectURL(old);
}
function showReport(rep) {
  const cal = rep.calibration, tb = $("residuals").tBodies[0];
  tb.replaceChildren();
  cal.clicks.forEach((c, i) => {
    const tr = document.createElement("tr");
    if (i === rep.worst_click) tr.className = "worst";
    for (const t of [String(i + 1), c.landmark || `(${c.pitch[0]}, ${c.pitch[1]}) m`, c.residual_px.toFixed(2)]) {
      const td = document.createElement("td"); td.textContent = t; tr.appendChild(td);
    }
    tb.appendChild(tr);
  });
  const v = rep.verdicts[0];
  if (v) {
    const text = v.too_close_to_call ? "TOO CLOSE TO CALL" : v.offside ? "OFFSIDE" : "ONSIDE";
    setVerdict(text, v.too_close_to_call ? "close" : v.offside ? "offside" : "onside");
    const m = $("margin"), c = $("ci95");
    m.textContent = fmt(v.margin.value) + " m"; m.dataset.value = v.margin.value;
    c.textContent = `[${fmt(v.margin.ci95[0])}, ${fmt(v.margin.ci95[1])}] m`; c.dataset.lo = v.margin.ci95[0]; c.dataset.hi = v.margin.ci95[1];
    $("defined-by").textContent = v.defined_by;
    status(`Calibrated from ${cal.num_clicks} landmarks (rms ${cal.rms_px.toFixed(2)} px, ${cal.uncertainty}).`);
  } else {
    setVerdict("calibrated", "");
    $("margin").textContent = "–"; $("ci95").textContent = "–"; $("defined-by").textContent = "–";
    status(`Calibrated from ${cal.num_clicks} landmarks (rms ${cal.rms_px.toFixed(2)} px). Click attacker and defenders for a verdict.`);
  }
  const ul = $("distances");
  ul.replaceChildren();
  for (const d of rep.distances) {
    const li = document.createElement("li");
    li.textContent = `${d.name}: ${d.value.toFixed(2)} m (95 % ${d.ci95[0].toFixed(2)} … ${d.ci95[1].toFixed(2)})`;
    ul.appendChild(li);
  }
}

// ---------- export ----------
async function download(url, name) {
  try {
    const r = await postScene(url);
    const a = document.createElement("a");
    a.href = URL.createObjectURL(await r.blob()); a.download = name;
    document.body.appendChild(a); a.click(); a.remove();
  } catch (e) { showError(e.message); }
}
const exportPng = () => state.frame && download(`/api/overlay.png?frame=${state.frame.id}${state.scene.circle ? "&circle=1" : ""}`, "overlay.png");
const exportScene = () => download("/api/scene", "scene.json");

// ---------- keyboard ----------
function setupKeys() {
  document.addEventListener("keydown", (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== "checkbox") {
      if (e.key === "Escape") e.target.blur();
      return;
    }
    const k = e.key.toLowerCase();
    if ((e.ctrlKey || e.metaKey) && k === "z") { e.preventDefault(); e.shiftKey ? redo() : undo(); return; }
    if ((e.ctrlKey || e.metaKey) && k === "y") { e.preventDefault(); redo(); return; }
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const modes = { l: "landmark", a: "attacker", d: "defender", b: "ball", m: "distance" };
    if (modes[k]) setMode(modes[k]);
    else if (k === "r") change((s) => { s.attacking = s.attacking === "right" ? "left" : "right"; });
    else if (k === "c") change((s) => { s.circle = !s.circle; });
    else if (k === "+" || k === "=") { const v = $("frame-view").getBoundingClientRect(); zoomAt(1.25, v.left + v.width / 2, v.top + v.height / 2); }
    else if (k === "-") { const v = $("frame-view").getBoundingClientRect(); zoomAt(0.8, v.left + v.width / 2, v.top + v.height / 2); }
    else if (k === "0") fit();
    else if (k === "/") { e.preventDefault(); $("lm-search").focus(); }
    else if (k === "e") exportPng();
    else if (k === "s") exportScene();
    else if (k === "?") $("help").showModal();
    else if (k === "escape") { state.pending = state.distFrom = null; drawMarks(); }
  });
}

// ---------- start ----------
$("file").addEventListener("change", (e) => { openFile(e.target.files[0]); e.target.value = ""; });
$("demo").addEventListener("click", openDemo);
document.querySelectorAll("#modes button").forEach((b) => b.addEventListener("click", () => setMode(b.dataset.mode)));
$("dir").addEventListener("change", (e) => change((s) => { s.attacking = e.target.value; }));
$("circle").addEventListener("change", (e) => change((s) => { s.circle = e.target.checked; }));
$("undo").addEventListener("click", undo);
$("redo").addEventListener("click", redo);
$("export-png").addEventListener("click", exportPng);
$("export-scene").addEventListener("click", exportScene);
$("help-button").addEventListener("click", () => $("help").showModal());
$("lm-search").addEventListener("input", renderList);
$("lm-search").addEventListener("keydown", (e) => { if (e.key === "Enter") { const b = $("lm-list").querySelector("button"); if (b) pickLandmark(b.dataset.name); } });
setupView();
setupKeys();
setMode("landmark");
loadPitch();
