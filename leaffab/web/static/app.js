// leaffab serve: the form is built from /api/schema (the loader's own declaration); every change
// sends the whole design to the server, which answers with the views or with the loader's message
// for the field it names. Nothing is loaded from anywhere but this server.
"use strict";

const S = { schema: null, dataId: null, seq: 0, shownViews: 0, shownLayers: 0, errors: { views: [], layers: [] },
            fold: null, foldKey: null, yaw: -0.7, pitch: 1.0, timer: null, t0: 0 };
// Test and benchmark hooks: whether the latest change's views are still to come, and timings.
window.leaffab = { timings: [], viewsSeq: 0, layersSeq: 0, pendingViews: true, pendingLayers: true };

const $ = (sel) => document.querySelector(sel);
const el = (tag, attrs = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") e.textContent = v; else if (v !== null && v !== undefined) e.setAttribute(k, v);
  }
  for (const kid of kids) if (kid) e.append(kid);
  return e;
};
const fid = (section, key, index) => `f-${section.replace(/\./g, "_")}${index === undefined ? "" : "-" + index}-${key}`;
const errKey = (section, key, index) => [section, index, key].filter((x) => x !== null && x !== undefined).join(".");

function rangeText(k) {
  const parts = [];
  if (k.minimum !== null) parts.push((k.minimum_exclusive ? "> " : "≥ ") + k.minimum);
  if (k.maximum !== null) parts.push((k.maximum_exclusive ? "< " : "≤ ") + k.maximum);
  if (k.choices) parts.push("one of " + k.choices.join(", "));
  const def = k.required ? "required" : (k.default === null ? "default: none" : "default " + JSON.stringify(k.default));
  return [def, ...parts].join("; ");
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
        accept: ".csv,.tsv,.txt,.xlsx,.xls,.ods" })),
      el("button", { type: "button", id: "no-cal", title: "remove [calibration]" }, "×"));
  } else {
    const numeric = k.kind === "int" || k.kind === "float";
    input = el("input", { type: "text", id, inputmode: numeric ? (k.kind === "int" ? "numeric" : "decimal") : null, ...data });
  }
  return el("div", { class: "field" }, label, input, el("span", { class: "hint", text: rangeText(k) }),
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
    S.dataId = null; changed();
  });
  form.addEventListener("input", changed);
  form.addEventListener("change", changed);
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
function parseNumber(text, kind) {
  const t = text.trim();
  if (t === "") return null;
  if (!NUMBER.test(t)) return t;  // the loader names the key and says what it expected
  const v = Number(t);
  return kind === "float" && Number.isInteger(v) && !/[.eE]/.test(t) ? v : v;
}

function getValue(input, k) {
  if (k.kind === "str_list" && k.choices) {
    return [...input.querySelectorAll("input")].filter((c) => c.checked).map((c) => c.value);
  }
  if (k.kind === "float_pair") {
    const [a, b] = [...input.querySelectorAll("input")].map((x) => parseNumber(x.value, "float"));
    return a === null && b === null ? null : [a, b];
  }
  if (k.kind === "int" || k.kind === "float") return parseNumber(input.value, k.kind);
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

function collectDesign() {
  const design = {};
  for (const s of S.schema.sections) {
    if (s.array) { design[s.name] = collectLayers(); continue; }
    const table = {};
    for (const k of s.keys) {
      const v = getValue(document.getElementById(fid(s.name, k.name)), k);
      if (v !== null) table[k.name] = v;
    }
    if (s.name === "calibration" && table.data === undefined) continue;  // no test data: no [calibration]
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

function showErrors() {
  for (const e of document.querySelectorAll("[data-err]")) e.textContent = "";
  for (const e of document.querySelectorAll(".bad")) { e.classList.remove("bad"); e.removeAttribute("aria-invalid"); }
  for (const err of [...S.errors.views, ...S.errors.layers]) {
    const candidates = [errKey(err.section, err.key, err.index), errKey(err.section, null, err.index), err.section, ""];
    const target = candidates.map((c) => document.querySelector(`[data-err="${c}"]`)).find((x) => x);
    if (target.textContent.includes(err.message)) continue;
    target.textContent = (target.textContent ? target.textContent + " " : "") + err.message;
    if (err.key) {
      const input = document.getElementById(fid(err.section, err.key, err.index === null ? undefined : err.index));
      if (input) {
        const box = input.matches("input, select") ? input : input.querySelector("input");
        if (box) { box.classList.add("bad"); box.setAttribute("aria-invalid", "true"); }
      }
    }
  }
}

async function post(url, body) {
  const r = await fetch(url, { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  const json = r.headers.get("content-type").startsWith("application/json");
  const data = json ? await r.json() : await r.blob();
  return { ok: r.ok && !(json && data.errors), status: r.status, data, headers: r.headers };
}

function changed() {
  window.leaffab.pendingViews = window.leaffab.pendingLayers = true;
  clearTimeout(S.timer);
  S.timer = setTimeout(refresh, 40);
  if (!S.t0) S.t0 = performance.now();
}

async function refresh() {
  S.timer = null;
  const seq = ++S.seq;
  const latest = () => seq === S.seq && S.timer === null;
  const t0 = S.t0 || performance.now();
  S.t0 = 0;
  const doc = collectDesign();
  const timing = { seq, views_ms: null, layers_ms: null };
  window.leaffab.timings.push(timing);
  $("#layers-status").textContent = "cutting…";
  // Pattern, landscape and trigger first: the slower folded shapes and laser layers would
  // otherwise hold the server's interpreter while the quick views wait.
  const r = await post("/api/views", doc);
  if (seq >= S.shownViews) {
    S.shownViews = seq;
    S.errors.views = r.ok ? [] : r.data.errors;
    if (r.ok) renderViews(r.data);
    for (const v of document.querySelectorAll("#pattern-view, #landscape-view, #fold-view, #trigger")) {
      v.classList.toggle("stale", !r.ok);
    }
    showErrors();
    timing.views_ms = performance.now() - t0;
    window.leaffab.viewsSeq = seq;
  }
  if (latest()) window.leaffab.pendingViews = false;
  // The folded shapes depend on [pattern] alone: ask again only when it changed.
  const patternKey = JSON.stringify(doc.design.pattern);
  const folded = !r.ok || patternKey === S.foldKey ? Promise.resolve() : post("/api/folded", doc).then((f) => {
    if (f.ok && seq >= S.shownViews) { S.fold = f.data; S.foldKey = patternKey; setFoldSlider(); drawFold(); }
  });
  const layers = post("/api/layers", doc).then((l) => {
    if (seq < S.shownLayers) return;
    S.shownLayers = seq;
    S.errors.layers = l.ok ? [] : l.data.errors;
    if (l.ok) renderLayers(l.data);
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

function renderViews(v) {
  $("#design-name").textContent = v.name;
  const p = v.pattern;
  $("#crease-count").textContent = `${p.creases} creases (${p.mountain} mountain, ${p.valley} valley)`;
  $("#crease-count").dataset.creases = p.creases;
  $("#pattern-view").replaceChildren(svgNode(p.svg));
  renderLandscape(v.landscape);
  const pr = v.prediction;
  if (pr.ok) {
    const [lo, hi] = pr.threshold_height_interval_m;
    $("#trigger").textContent = `h* = ${(pr.threshold_height_m * 1000).toFixed(1)} mm` +
      (hi > lo ? ` (95%: ${(lo * 1000).toFixed(1)}–${(hi * 1000).toFixed(1)} mm)` : "") +
      ` for a ${pr.ball_mass_g} g ball; ΔE_g = ${(pr.delta_E_g_J * 1000).toFixed(3)} mJ`;
  } else {
    $("#trigger").textContent = "no trigger height: " + pr.note;
  }
  $("#trigger").dataset.heightM = pr.ok ? pr.threshold_height_m : "";
  const c = v.calibration;
  $("#cal-summary").textContent = c ? `Calibrated from ${c.source.file}: κ/w = ${c.kappa_per_width.value.toFixed(4)} ` +
    `N·mm/rad/mm, rest ${c.rest_angle.value.toFixed(2)}° (R² ${c.r_squared.toFixed(4)})` : "No test data: the PET creases use the design's own values.";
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
  const note = ls.bistable ? `bistable: ΔE_g = ${(ls.delta_E_g_J * 1000).toFixed(3)} mJ, ξ = ${ls.xi.toFixed(3)}`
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
    const light = 55 + 30 * Math.min(1, Math.abs(nz) / (s ? 1 : 1) / (r * r) * 2);
    ctx.beginPath();
    face.forEach((v, j) => { const [x, y] = view[v]; const px = cv.width / 2 + s * x, py = cv.height / 2 - s * y; j ? ctx.lineTo(px, py) : ctx.moveTo(px, py); });
    ctx.closePath();
    ctx.fillStyle = `hsl(${(cell * 47) % 360} 35% ${Math.min(90, light)}%)`;
    ctx.strokeStyle = "#334";
    ctx.fill(); ctx.stroke();
  }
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

async function download(url, fallbackName) {
  status("preparing " + fallbackName + "…");
  const r = await post(url, collectDesign());
  if (!r.ok) { S.errors.views = r.data.errors; showErrors(); status("not downloaded: see the message"); return; }
  const m = /filename="([^"]+)"/.exec(r.headers.get("content-disposition") || "");
  const a = el("a", { href: URL.createObjectURL(r.data), download: m ? m[1] : fallbackName });
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 60000);
  status("downloaded " + (m ? m[1] : fallbackName));
}

async function upload(url, file) {
  const r = await fetch(`${url}?name=${encodeURIComponent(file.name)}`, { method: "POST", body: await file.arrayBuffer() });
  const data = await r.json();
  return { ok: r.ok && !data.errors, data };
}

async function uploadDesign(ev) {
  const file = ev.target.files[0]; if (!file) return;
  const r = await upload("/api/upload/design", file);
  ev.target.value = "";
  if (!r.ok) { S.errors.views = r.data.errors; showErrors(); status("not opened: see the message"); return; }
  S.dataId = null;
  fillForm(r.data.design);
  status(`opened ${file.name}` + (r.data.data_name ? `; upload its test data ${r.data.data_name}` : ""));
  changed();
}

async function uploadData(ev) {
  const file = ev.target.files[0]; if (!file) return;
  const r = await upload("/api/upload/data", file);
  ev.target.value = "";
  if (!r.ok) { S.errors.views = r.data.errors; showErrors(); return; }
  S.dataId = r.data.data_id;
  document.getElementById(fid("calibration", "data")).value = r.data.data_name;
  status(`test data ${r.data.data_name} (${r.data.bytes} bytes): fill in width_mm and the fixture`);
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
  $("#dl-toml").addEventListener("click", () => download("/api/design.toml", "design.toml"));
  $("#dl-zip").addEventListener("click", () => download("/api/build.zip", "build.zip"));
  dragToTurn();
  document.body.dataset.ready = "1";
  await refresh();
}

main();
