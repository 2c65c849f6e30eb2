// leaffab serve: the form is built from /api/schema (the loader's own declaration); every change
// sends the whole design to the server, which answers with the views or with the loader's message
// for the field it names. Slow work (the build ZIP, the capture window) runs as a job the page
// polls, with its progress, and can cancel. Nothing is loaded from anywhere but this server.
"use strict";

const S = { schema: null, dataId: null, pendingData: null, seq: 0, shownViews: 0, shownLayers: 0, refreshing: 0,
            errors: { views: [], layers: [], other: [] }, lastGood: null,
            fold: null, foldKey: null, yaw: -0.7, pitch: 1.0, timer: null, t0: 0, jobs: {} };
// Test and benchmark hooks: whether the latest change's views are still to come, and timings.
window.leaffab = { timings: [], viewsSeq: 0, layersSeq: 0, foldSeq: 0, seq: 0, pendingViews: true, pendingLayers: true,
                   jobs: {} };

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") e.textContent = v; else if (v !== null && v !== undefined) e.setAttribute(k, v);
  }
  for (const kid of kids) if (kid) e.append(kid);
  return e;
};
const fid = (section, key, index) => `f-${section.replace(/\./g, "_")}${index === undefined || index === null ? "" : "-" + index}-${key}`;
const errKey = (section, key, index) => [section, index, key].filter((x) => x !== null && x !== undefined).join(".");
// One spelling of each number wherever the page shows it (summary, trigger panel, landscape).
const mJ = (J) => `${(J * 1000).toFixed(3)} mJ`;
const mm = (m) => `${(m * 1000).toFixed(1)} mm`;

// The hint under each field: the README's design-file reference, word for word (default, range).
function hintText(k) {
  let def;
  if (k.required) def = "required";
  else if (k.default_text === "—") {
    const m = /default:?\s+(.*)$/i.exec(k.doc || "");
    def = m ? "default " + m[1] : "optional";
  } else def = "default " + k.default_text;
  return [def, k.range_text].filter(Boolean).join("; ");
}

function keyField(section, k, index) {
  const id = fid(section.name, k.name, index);
  const label = el("label", { for: id }, k.name, k.unit ? el("span", { class: "unit", text: ` (${k.unit})` }) : null);
  label.title = k.doc;
  let input;
  const data = { "data-section": section.name, "data-key": k.name, "data-kind": k.kind, "data-index": index };
  if (k.kind === "str_list" && k.choices) {
    input = el("span", { class: "checks", id, ...data });
    for (const c of k.choices) {
      input.append(el("label", {}, el("input", { type: "checkbox", value: c, "data-choice": c }), " " + c));
    }
  } else if (k.kind === "float_pair") {
    input = el("span", { class: "pair", id, ...data },
      el("input", { type: "text", inputmode: "decimal", "aria-label": k.name + " 1" }),
      el("input", { type: "text", inputmode: "decimal", "aria-label": k.name + " 2" }));
  } else if (k.choices) {
    input = el("select", { id, ...data });
    for (const c of k.choices) input.append(el("option", { value: c, text: c }));
  } else if (k.kind === "path") {
    input = el("span", { class: "pair" },
      el("input", { type: "text", id, readonly: "", placeholder: "none", ...data }),
      el("label", { class: "button" }, "Upload", el("input", { type: "file", id: "up-data", hidden: "",
        accept: ".csv,.tsv,.txt,.dat,.xlsx,.xlsm,.xls,.ods" })),
      el("button", { type: "button", id: "no-cal", title: "remove [calibration]" }, "×"));
  } else {
    const numeric = k.kind === "int" || k.kind === "float";
    input = el("input", { type: "text", id, inputmode: numeric ? (k.kind === "int" ? "numeric" : "decimal") : null, ...data });
  }
  return el("div", { class: "field" }, label, input, el("span", { class: "hint", text: hintText(k) }),
            el("span", { class: "err", "data-err": errKey(section.name, k.name, index) }));
}

function buildForm() {
  const form = $("#design-form");
  form.replaceChildren();
  for (const s of S.schema.sections) {
    const fs = el("fieldset", { id: "s-" + s.name.replace(/\./g, "_") },
      el("legend", { text: s.array ? `[[${s.name}]]` : `[${s.name}]` }), el("p", { class: "doc", text: s.doc }),
      el("div", { class: "err", "data-err": s.name }));
    if (s.array) {
      fs.append(el("div", { id: "layer-rows" }), el("button", { type: "button", id: "add-layer" }, "Add layer"));
    } else {
      for (const k of s.keys) fs.append(keyField(s, k));
    }
    form.append(fs);
  }
  $("#add-layer").addEventListener("click", () => { addLayerRow({}); changed(); });
  $("#up-data").addEventListener("change", uploadData);
  $("#no-cal").addEventListener("click", () => {
    for (const k of section("calibration").keys) setValue(document.getElementById(fid("calibration", k.name)), k, null);
    S.dataId = null; S.pendingData = null; changed();
  });
  form.addEventListener("input", changed);
  // A text field's "change" (on leaving it) repeats its "input" events: only the other controls'
  // count, or a click right after typing would redraw (and move) the page under the pointer.
  form.addEventListener("change", (e) => { if (!(e.target.matches("input[type=text]"))) changed(); });
}

const section = (name) => S.schema.sections.find((s) => s.name === name);

function addLayerRow(values) {
  const s = section("layers");
  const rows = $("#layer-rows");
  const i = rows.children.length;
  const row = el("div", { class: "layer", "data-row": i },
    el("div", { class: "layer-head" }, el("span", { text: `#${i + 1}` }),
      el("button", { type: "button", title: "remove this layer" }, "remove")));
  row.querySelector("button").addEventListener("click", () => {
    const all = collectLayers();
    all.splice(i, 1);
    setLayers(all);
    changed();
  });
  for (const k of s.keys) {
    const f = keyField(s, k, i);
    row.append(f);
    setValue(f.querySelector("[data-key]"), k, values[k.name] === undefined ? null : values[k.name]);
  }
  row.append(el("div", { class: "err", "data-err": `layers.${i}` }));
  rows.append(row);
}

function setLayers(layers) {
  $("#layer-rows").replaceChildren();
  for (const v of layers) addLayerRow(v);
}

function setValue(input, k, v) {
  if (k.kind === "str_list" && k.choices) {
    for (const c of input.querySelectorAll("input")) c.checked = Array.isArray(v) && v.includes(c.value);
  } else if (k.kind === "float_pair") {
    const [a, b] = input.querySelectorAll("input");
    a.value = v ? String(v[0]) : ""; b.value = v ? String(v[1]) : "";
  } else {
    input.value = v === null || v === undefined ? "" : String(v);
  }
}

const NUMBER = /^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$/;
function parseNumber(text) {
  const t = text.trim();
  if (t === "") return null;
  if (!NUMBER.test(t)) return t;  // the loader names the key and says what it expected
  return Number(t);
}

function getValue(input, k) {
  if (k.kind === "str_list" && k.choices) {
    return [...input.querySelectorAll("input")].filter((c) => c.checked).map((c) => c.value);
  }
  if (k.kind === "float_pair") {
    const [a, b] = [...input.querySelectorAll("input")].map((x) => parseNumber(x.value));
    return a === null && b === null ? null : [a, b];
  }
  if (k.kind === "int" || k.kind === "float") return parseNumber(input.value);
  return input.value === "" ? null : input.value;
}

function collectLayers() {
  const s = section("layers");
  return [...$("#layer-rows").children].map((row, i) => {
    const out = {};
    for (const k of s.keys) {
      const v = getValue(document.getElementById(fid("layers", k.name, i)), k);
      if (v !== null) out[k.name] = v;
    }
    return out;
  });
}

// The design table of the form. For the views, a [calibration] whose test data are not uploaded
// here is left out (the views then use the design's own PET values, and the banner says so); the
// design TOML keeps it, with its file name.
function collectDesign({ forViews = true } = {}) {
  const design = {};
  for (const s of S.schema.sections) {
    if (s.array) { design[s.name] = collectLayers(); continue; }
    const table = {};
    for (const k of s.keys) {
      const v = getValue(document.getElementById(fid(s.name, k.name)), k);
      if (v !== null) table[k.name] = v;
    }
    if (s.name === "calibration" && (table.data === undefined || (forViews && !S.dataId))) continue;
    if (Object.keys(table).length === 0) continue;
    const parts = s.name.split(".");
    let node = design;
    for (const p of parts.slice(0, -1)) node = node[p] = node[p] || {};
    node[parts[parts.length - 1]] = Object.assign(node[parts[parts.length - 1]] || {}, table);
  }
  return { design, data_id: S.dataId };
}

function fillForm(doc) {
  for (const s of S.schema.sections) {
    if (s.array) { setLayers(doc[s.name] || s.defaults); continue; }
    let table = doc;
    for (const p of s.name.split(".")) table = table && typeof table === "object" ? table[p] : undefined;
    for (const k of s.keys) {
      setValue(document.getElementById(fid(s.name, k.name)), k, table && table[k.name] !== undefined ? table[k.name] : null);
    }
  }
}

function inputOf(err) {
  if (!err.key) return null;
  const node = document.getElementById(fid(err.section, err.key, err.index));
  if (!node) return null;
  return node.matches("input, select") ? node : node.querySelector("input");
}

function allErrors() { return [...S.errors.views, ...S.errors.layers, ...S.errors.other]; }

function showErrors() {
  for (const e of document.querySelectorAll("#design-form [data-err]")) e.textContent = "";
  for (const e of document.querySelectorAll(".bad")) { e.classList.remove("bad"); e.removeAttribute("aria-invalid"); }
  for (const err of allErrors()) {
    const candidates = [errKey(err.section, err.key, err.index), errKey(err.section, null, err.index), err.section];
    const target = candidates.filter((c) => c).map((c) => document.querySelector(`#design-form [data-err="${c}"]`)).find((x) => x);
    if (target && !target.textContent.includes(err.message)) {
      target.textContent = (target.textContent ? target.textContent + " " : "") + err.message;
    }
    const box = inputOf(err);
    if (box) { box.classList.add("bad"); box.setAttribute("aria-invalid", "true"); }
  }
  renderBanner();
}

function focusField(box) {
  box.scrollIntoView({ block: "center" });
  box.focus({ preventScroll: true });
}

// The banner at the top: every error, with a link to its field, and what the views are showing
// when it is not the design in the form.
function renderBanner() {
  const banner = $("#banner");
  const items = [];
  const seen = new Set();
  for (const err of allErrors()) {
    if (seen.has(err.message)) continue;
    seen.add(err.message);
    const p = el("p", { class: "error" }, el("span", { class: "msg", text: err.message }));
    const box = inputOf(err) || (err.section ? document.querySelector(`#s-${err.section.replace(/\./g, "_")} input, #s-${err.section.replace(/\./g, "_")} select`) : null);
    if (box) {
      const where = err.key ? `[${err.section}] ${err.key}` : `[${err.section}]`;
      const a = el("a", { href: "#" + box.id, "data-field": box.id, text: `go to ${where}` });
      a.addEventListener("click", (e) => { e.preventDefault(); focusField(box); });
      p.append(a);
    }
    items.push(p);
  }
  if (S.errors.views.length && S.lastGood) {
    items.push(el("p", { class: "notice", text: `The views show the last design that worked (${S.lastGood}); ` +
                         "they follow the form again once the error above is fixed." }));
  }
  if (S.pendingData && !S.dataId) {
    const p = el("p", { class: "notice" }, el("span", { text: `This design's [calibration] data, ${S.pendingData}, is not ` +
      "uploaded here: the views use the design's own PET values until it is." }));
    const a = el("a", { href: "#" + fid("calibration", "data"), "data-field": fid("calibration", "data"), text: "upload it" });
    a.addEventListener("click", (e) => { e.preventDefault(); $("#up-data").click(); });
    p.append(a);
    items.push(p);
  }
  banner.replaceChildren(...items);
  banner.hidden = items.length === 0;
  fitHeader();
}

function fitHeader() {
  document.documentElement.style.setProperty("--header-h", `${$("#top").getBoundingClientRect().height}px`);
}

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  return answer(r);
}

async function answer(r) {
  const json = (r.headers.get("content-type") || "").startsWith("application/json");
  const data = json ? await r.json() : await r.blob();
  if (json && !r.ok && !data.errors) data.errors = [{ message: `the server answered ${r.status}`, section: null, key: null, index: null }];
  return { ok: r.ok && !(json && data.errors), status: r.status, data, headers: r.headers };
}

function changed() {
  window.leaffab.pendingViews = window.leaffab.pendingLayers = true;
  clearTimeout(S.timer);
  S.timer = setTimeout(refresh, 40);
  if (!S.t0) S.t0 = performance.now();
  summaryState("updating…");
}

function mark(node, seq) { node.dataset.seq = String(seq); }

async function refresh() {
  S.refreshing += 1;
  try {
    await redraw();
  } finally {
    S.refreshing -= 1;
  }
}

async function redraw() {
  S.timer = null;
  const seq = ++S.seq;
  window.leaffab.seq = seq;
  const latest = () => seq === S.seq && S.timer === null;
  const t0 = S.t0 || performance.now();
  S.t0 = 0;
  const doc = collectDesign();
  const timing = { seq, views_ms: null, layers_ms: null };
  window.leaffab.timings.push(timing);
  $("#layers-status").textContent = "cutting…";
  markWindowStale();
  // Pattern, landscape and trigger first: the slower folded shapes and laser layers would
  // otherwise hold the server's interpreter while the quick views wait.
  const r = await post("/api/views", doc);
  if (seq >= S.shownViews) {
    S.shownViews = seq;
    S.errors.views = r.ok ? [] : r.data.errors;
    if (r.ok) renderViews(r.data, seq);
    for (const v of document.querySelectorAll("#pattern-view, #landscape-view, #fold-view, #trigger")) {
      v.classList.toggle("stale", !r.ok);
    }
    showErrors();
    if (latest()) summaryState(r.ok ? "" : "error: see above");
    timing.views_ms = performance.now() - t0;
    window.leaffab.viewsSeq = seq;
  }
  if (latest()) window.leaffab.pendingViews = false;
  // The folded shapes depend on [pattern] alone: ask again only when it changed.
  const patternKey = JSON.stringify(doc.design.pattern);
  let folded = Promise.resolve();
  if (r.ok && patternKey === S.foldKey) {
    mark($("#fold-view"), seq);
    window.leaffab.foldSeq = Math.max(window.leaffab.foldSeq, seq);
  } else if (r.ok) {
    folded = post("/api/folded", doc).then((f) => {
      if (f.ok && seq >= S.shownViews) {
        S.fold = f.data; S.foldKey = patternKey; setFoldSlider(); drawFold();
        mark($("#fold-view"), seq);
        window.leaffab.foldSeq = Math.max(window.leaffab.foldSeq, seq);
      }
    });
  }
  const layers = post("/api/layers", doc).then((l) => {
    if (seq < S.shownLayers) return;
    S.shownLayers = seq;
    S.errors.layers = l.ok ? [] : l.data.errors;
    if (l.ok) { renderLayers(l.data); mark($("#layers-view"), seq); }
    $("#layers-view").classList.toggle("stale", !l.ok);
    $("#layers-status").textContent = l.ok ? "" : "(last valid design)";
    showErrors();
    timing.layers_ms = performance.now() - t0;
    window.leaffab.layersSeq = seq;
  });
  await Promise.all([folded, layers]);
  if (latest()) window.leaffab.pendingLayers = false;
}

function setFoldSlider() {
  const slider = $("#psi");
  const keep = Number(slider.value) / Math.max(1, Number(slider.max));
  slider.max = String(S.fold.frames.length - 1);
  slider.value = String(Math.round(keep * (S.fold.frames.length - 1)));
}

function svgNode(text) {
  const doc = new DOMParser().parseFromString(text, "image/svg+xml");
  const root = doc.documentElement;
  for (const s of root.querySelectorAll("script")) s.remove();  // our writers emit none; never run any
  return document.importNode(root, true);
}

function summaryState(text) {
  const st = $("#summary .state");
  if (st) st.textContent = text ? ` · ${text}` : "";
}

function renderViews(v, seq) {
  S.lastGood = v.name;
  $("#design-name").textContent = v.name;
  mark($("#design-name"), seq);
  document.title = `leaffab: ${v.name}`;
  const p = v.pattern;
  $("#crease-count").textContent = `${p.creases} creases (${p.mountain} mountain, ${p.valley} valley)`;
  $("#crease-count").dataset.creases = p.creases;
  $("#pattern-view").replaceChildren(svgNode(p.svg));
  mark($("#pattern-view"), seq);
  renderLandscape(v.landscape);
  mark($("#landscape-view"), seq);
  const pr = v.prediction;
  if (pr.ok) {
    const [lo, hi] = pr.threshold_height_interval_m;
    $("#trigger").textContent = `h* = ${mm(pr.threshold_height_m)}` +
      (hi > lo ? ` (95 %: ${(lo * 1000).toFixed(1)}–${(hi * 1000).toFixed(1)} mm)` : "") +
      ` for a ${pr.ball_mass_g} g ball; ΔE_g = ${mJ(pr.delta_E_g_J)}`;
  } else {
    $("#trigger").textContent = "no trigger height: " + pr.note;
  }
  $("#trigger").dataset.heightM = pr.ok ? pr.threshold_height_m : "";
  mark($("#trigger"), seq);
  const summary = pr.ok ? `h* = ${mm(pr.threshold_height_m)} · ΔE_g = ${mJ(pr.delta_E_g_J)} · ${p.creases} creases`
                        : `not bistable · ${p.creases} creases`;
  $("#summary").replaceChildren(el("span", { class: "values", text: summary }), el("span", { class: "state" }));
  mark($("#summary"), seq);
  const c = v.calibration;
  $("#cal-summary").textContent = c ? `Calibrated from ${c.source.file}: κ/w = ${c.kappa_per_width.value.toFixed(4)} ` +
    `N*mm/rad/mm, rest ${c.rest_angle.value.toFixed(2)} deg (R² ${c.r_squared.toFixed(4)})`
    : (S.pendingData ? `Not calibrated: upload ${S.pendingData}; the PET creases use the design's own values.`
                     : "No test data: the PET creases use the design's own values.");
}

const SVGNS = "http://www.w3.org/2000/svg";
function svgEl(tag, attrs) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
}

function renderLandscape(ls) {
  const W = 600, H = 300, L = 56, R = 12, T = 12, B = 40;
  const E = ls.energy_J.map((e) => e * 1000);
  const x0 = Math.min(...ls.psi_deg), x1 = Math.max(...ls.psi_deg);
  let y0 = Math.min(...E), y1 = Math.max(...E);
  if (y1 - y0 < 1e-12) { y0 -= 1; y1 += 1; }
  const X = (x) => L + (x - x0) / (x1 - x0) * (W - L - R);
  const Y = (y) => H - B - (y - y0) / (y1 - y0) * (H - T - B);
  const svg = svgEl("svg", { viewBox: `0 0 ${W} ${H}`, role: "img", "aria-label": "energy landscape" });
  svg.append(svgEl("rect", { x: L, y: T, width: W - L - R, height: H - T - B, fill: "none", stroke: "#aab4bc" }));
  for (let i = 0; i <= 4; i++) {
    const xv = x0 + (x1 - x0) * i / 4, yv = y0 + (y1 - y0) * i / 4;
    const tx = svgEl("text", { x: X(xv), y: H - B + 16, "text-anchor": "middle", "font-size": 12 }); tx.textContent = xv.toFixed(0);
    const ty = svgEl("text", { x: L - 6, y: Y(yv) + 4, "text-anchor": "end", "font-size": 12 }); ty.textContent = yv.toFixed(Math.max(0, 2 - Math.floor(Math.log10(y1 - y0))));
    svg.append(tx, ty);
  }
  const xl = svgEl("text", { x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle", "font-size": 13 }); xl.textContent = "ψ (deg)";
  const yl = svgEl("text", { x: 14, y: (T + H - B) / 2, "text-anchor": "middle", "font-size": 13,
                             transform: `rotate(-90 14 ${(T + H - B) / 2})` }); yl.textContent = "E (mJ)";
  svg.append(xl, yl);
  const pts = ls.psi_deg.map((x, i) => `${X(x).toFixed(1)},${Y(E[i]).toFixed(1)}`).join(" ");
  svg.append(svgEl("polyline", { points: pts, fill: "none", stroke: "#1f6f8b", "stroke-width": 2, class: "energy" }));
  for (const m of ls.minima) {
    svg.append(svgEl("circle", { cx: X(m.psi_deg), cy: Y(m.energy_J * 1000), r: 5, fill: "#2e7d32", class: "minimum" }));
  }
  if (ls.peak) svg.append(svgEl("circle", { cx: X(ls.peak.psi_deg), cy: Y(ls.peak.energy_J * 1000), r: 5, fill: "#b3261e", class: "peak" }));
  const note = ls.bistable ? `bistable: ΔE_g = ${mJ(ls.delta_E_g_J)}, ΔE_r = ${mJ(ls.delta_E_r_J)}, ξ = ${ls.xi.toFixed(3)}`
                           : `${ls.stable_states} stable state(s): not bistable`;
  const cap = document.createElement("p"); cap.className = "hint"; cap.textContent = note;
  $("#landscape-view").replaceChildren(svg, cap);
}

function drawFold() {
  const f = S.fold; if (!f) return;
  const i = Math.min(Number($("#psi").value), f.frames.length - 1);
  $("#psi-label").textContent = `ψ = ${f.psi_deg[i].toFixed(1)}°`;
  const P = f.frames[i];
  const cv = $("#fold-view"), ctx = cv.getContext("2d");
  const cy = Math.cos(S.yaw), sy = Math.sin(S.yaw), cp = Math.cos(S.pitch), sp = Math.sin(S.pitch);
  const view = P.map(([x, y, z]) => { const x1 = cy * x - sy * y, y1 = sy * x + cy * y; return [x1, cp * y1 - sp * z, sp * y1 + cp * z]; });
  let r = 1; for (const [x, y] of view) r = Math.max(r, Math.abs(x), Math.abs(y));
  const s = 0.45 * Math.min(cv.width, cv.height) / r;
  ctx.clearRect(0, 0, cv.width, cv.height);
  const faces = f.faces.map((face, k) => ({ face, k, depth: face.reduce((a, v) => a + view[v][2], 0) / face.length }));
  faces.sort((a, b) => a.depth - b.depth);
  for (const { face, k } of faces) {
    const [a, b, c] = face.map((v) => view[v]);
    const nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    const cell = f.faces_cell[k];
    const light = 55 + 30 * Math.min(1, Math.abs(nz) / (r * r) * 2);
    ctx.beginPath();
    face.forEach((v, j) => { const [x, y] = view[v]; const px = cv.width / 2 + s * x, py = cv.height / 2 - s * y; j ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.closePath();
    ctx.fillStyle = `hsl(${(cell * 47) % 360} 35% ${Math.min(90, light)}%)`;
    ctx.strokeStyle = "#334";
    ctx.fill(); ctx.stroke();
  }
  $("#fold-view").dataset.faces = String(f.faces.length);
}

function renderLayers(d) {
  const out = d.layers.map((l) => {
    const fig = el("figure", { "data-layer": l.name }, el("figcaption", { text: `${l.name} (${l.role})` }));
    fig.append(svgNode(l.svg));
    return fig;
  });
  $("#layers-view").replaceChildren(...out);
}

function status(text) { $("#status").textContent = text; }

// --- jobs: the build ZIP and the capture window, with their progress and a Cancel button --------

const clock = (s) => `${Math.floor(s / 60)}:${String(Math.floor(s % 60)).padStart(2, "0")}`;

function showJob(box, st) {
  box.hidden = false;
  const bar = box.querySelector("progress");
  if (st.total) { bar.max = st.total; bar.value = st.done || 0; } else { bar.removeAttribute("value"); }
  const count = st.total ? ` ${st.done}/${st.total}` : "";
  box.querySelector(".job-text").textContent = `${st.stage}${count} · ${clock(st.stage_elapsed_s)} (${clock(st.elapsed_s)} in all)`;
  box.dataset.state = st.state;
}

async function runJob(kind, url, doc, box) {
  const start = await post(url, doc);
  if (!start.ok) return { state: "error", errors: start.data.errors };
  let st = start.data;
  const cancel = box.querySelector(".cancel");
  const onCancel = () => { fetch(`/api/jobs/${st.job}`, { method: "DELETE" }); cancel.disabled = true; };
  cancel.disabled = false;
  cancel.addEventListener("click", onCancel);
  S.jobs[kind] = st.job;
  window.leaffab.jobs[kind] = st;
  try {
    while (st.state === "running") {
      showJob(box, st);
      await new Promise((ok) => setTimeout(ok, 300));
      const r = await answer(await fetch(`/api/jobs/${st.job}`));
      if (!r.ok) return { state: "error", errors: r.data.errors };
      st = r.data;
      window.leaffab.jobs[kind] = st;
    }
    showJob(box, st);
    return st;
  } finally {
    cancel.removeEventListener("click", onCancel);
    box.hidden = true;
  }
}

function jobErrors(errors) {
  S.errors.other = errors;  // each at its field, as the server mapped it
  showErrors();
}

async function downloadToml() {
  status("preparing the design TOML…");
  const r = await post("/api/design.toml", collectDesign({ forViews: false }));
  if (!r.ok) { jobErrors(r.data.errors); status("not downloaded: " + r.data.errors[0].message); return; }
  S.errors.other = []; showErrors();
  save(r.data, r.headers, "design.toml");
}

function save(blob, headers, fallback) {
  const m = /filename="([^"]+)"/.exec(headers.get("content-disposition") || "");
  const a = el("a", { href: URL.createObjectURL(blob), download: m ? m[1] : fallback });
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 60000);
  status("downloaded " + (m ? m[1] : fallback));
}

async function downloadZip() {
  const button = $("#dl-zip");
  button.disabled = true;
  status("building…");
  try {
    const st = await runJob("zip", "/api/jobs/build.zip", collectDesign(), $("#zip-job"));
    if (st.state === "done") {
      const r = await answer(await fetch(`/api/jobs/${st.job}/result`));
      if (!r.ok) { jobErrors(r.data.errors); status("not downloaded: " + r.data.errors[0].message); return; }
      S.errors.other = []; showErrors();
      save(r.data, r.headers, "build.zip");
    } else if (st.state === "cancelled") {
      status("build cancelled");
    } else {
      jobErrors(st.errors);
      status("not downloaded: " + st.errors[0].message);
    }
  } finally {
    button.disabled = false;
  }
}

function markWindowStale() {
  const res = $("#window-result");
  if (res.dataset.seq && res.dataset.seq !== String(S.seq) && !res.classList.contains("stale")) {
    res.classList.add("stale");
    res.append(el("span", { class: "hint", text: " (for an earlier design: find it again)" }));
  }
}

async function findWindow() {
  const button = $("#find-window");
  button.disabled = true;
  const seq = S.seq;
  const res = $("#window-result");
  try {
    const st = await runJob("window", "/api/jobs/window", collectDesign(), $("#window-job"));
    if (st.state === "done") {
      renderWindow(st.result);
      res.classList.remove("stale");
      mark(res, seq);
      if (seq !== S.seq) markWindowStale();
      S.errors.other = []; showErrors();
    } else if (st.state === "cancelled") {
      res.textContent = "Search cancelled.";
      delete res.dataset.seq;
    } else {
      jobErrors(st.errors);
      res.textContent = "No window: " + st.errors[0].message;
      delete res.dataset.seq;
    }
  } finally {
    button.disabled = false;
  }
}

function renderWindow(w) {
  const res = $("#window-result");
  if (!w.ok) { res.textContent = "No window: " + w.note; return; }
  const trig = w.h_trigger_m === null ? "no height up to the search limit triggers" : `triggers from ${mm(w.h_trigger_m)}`;
  const hold = w.h_escape_m === null ? `holds up to the search limit (${mm(w.escape_search_limit_m)})`
                                     : `holds up to ${mm(w.h_escape_m)}`;
  const ends = el("span", { class: "ends", text: `${trig}, ${hold}` });
  ends.dataset.hTriggerM = w.h_trigger_m === null ? "" : String(w.h_trigger_m);
  ends.dataset.hEscapeM = w.h_escape_m === null ? "" : String(w.h_escape_m);
  const sweep = el("ul", { class: "sweep", "aria-label": "drops simulated" });
  for (const s of w.sweep) sweep.append(el("li", { class: s.outcome, text: `${Math.round(s.height_m * 1000)} mm: ${s.outcome.replace(/_/g, " ")}` }));
  res.replaceChildren(ends, el("br"),
    el("span", { class: "hint", text: `quasi-static h* = ${mm(w.h_star_m)}; a ${w.ball_mass_g} g ball on a ${w.leaf_mass_g.toFixed(2)} g ` +
      `leaf, restitution ${w.restitution}, loss factor ${w.loss_factor.toPrecision(3)} (${w.loss_factor_source})` +
      (w.calibration_synthetic ? "; the calibration is SYNTHETIC example data, so are these heights" : "") }), sweep);
}

// --- uploads --------------------------------------------------------------------------------------

async function upload(url, file) {
  const r = await fetch(`${url}?name=${encodeURIComponent(file.name)}`, { method: "POST", body: await file.arrayBuffer() });
  return answer(r);
}

// While a file is on its way the views are pending: what shows is about to be replaced.
function pending(on) {
  // a refused file changes nothing: pending only while a change is still on its way
  const busy = on || S.refreshing > 0 || S.timer !== null;
  window.leaffab.pendingViews = window.leaffab.pendingLayers = busy;
}

async function uploadDesign(ev) {
  const file = ev.target.files[0]; if (!file) return;
  pending(true);
  status(`opening ${file.name}…`);
  const r = await upload("/api/upload/design", file);
  ev.target.value = "";
  if (!r.ok) { pending(false); jobErrors(r.data.errors); status(`not opened: ${r.data.errors[0].message}`); return; }
  S.errors.other = [];
  S.dataId = null;
  S.pendingData = r.data.data_name || null;
  fillForm(r.data.design);
  status(`opened ${file.name}`);
  changed();
}

async function uploadData(ev) {
  const file = ev.target.files[0]; if (!file) return;
  pending(true);
  status(`uploading ${file.name}…`);
  const r = await upload("/api/upload/data", file);
  ev.target.value = "";
  if (!r.ok) { pending(false); jobErrors(r.data.errors); status(`not uploaded: ${r.data.errors[0].message}`); return; }
  S.errors.other = [];
  S.dataId = r.data.data_id;
  S.pendingData = null;
  document.getElementById(fid("calibration", "data")).value = r.data.data_name;
  // Ask only for the fixture values still empty (width always; flap length and initial angle for a
  // force-displacement export).
  const empty = ["width_mm", "flap_length_mm", "initial_angle_deg"].filter(
    (k) => document.getElementById(fid("calibration", k)).value.trim() === "");
  status(`test data ${r.data.data_name} (${r.data.bytes} bytes)` +
         (empty.length ? `: fill in ${empty.join(", ")} of [calibration]` : ": calibrating"));
  changed();
}

function dragToTurn() {
  const cv = $("#fold-view");
  let last = null;
  cv.addEventListener("pointerdown", (e) => { last = [e.clientX, e.clientY]; cv.setPointerCapture(e.pointerId); });
  cv.addEventListener("pointermove", (e) => {
    if (!last) return;
    S.yaw += (e.clientX - last[0]) * 0.01; S.pitch += (e.clientY - last[1]) * 0.01;
    last = [e.clientX, e.clientY]; drawFold();
  });
  cv.addEventListener("pointerup", () => { last = null; });
}

async function main() {
  const [schema, initial] = await Promise.all([fetch("/api/schema").then((r) => r.json()),
                                               fetch("/api/initial").then((r) => r.json())]);
  S.schema = schema;
  buildForm();
  fillForm(initial.design);
  S.dataId = initial.data_id;
  $("#psi").addEventListener("input", drawFold);
  $("#up-design").addEventListener("change", uploadDesign);
  $("#dl-toml").addEventListener("click", downloadToml);
  $("#dl-zip").addEventListener("click", downloadZip);
  $("#find-window").addEventListener("click", findWindow);
  window.addEventListener("resize", fitHeader);
  dragToTurn();
  fitHeader();
  document.body.dataset.ready = "1";
  await refresh();
}

main();
