// brdfkit view: the page. Every number comes from the JSON API (docs/view.md); this file
// only builds the controls and draws. window.brdfkitView exposes the drawn data for tests.
"use strict";

const PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2"];
const LOG_DECADES = 4;
const state = {
  catalog: [],          // GET /api/models
  brdfs: [],            // {id, colour, visible, desc, polar, points, albedo}
  selected: null,       // id of the BRDF whose slice is shown
  thetaI: 30, phiI: 0, radial: "linear", quantity: "fr",
  thetaL: 30, phiL: 45, irradiance: 3.14159, env: "none", sphere: null,
  nextId: 1, seq: 0, running: false, dirty: false,
  redraws: 0, lastRedrawMs: null, pendingSince: null, lastLoad: null, loadSince: null, lobe: null, lobeKey: null, redrawTimes: [], redrawPhases: [], slice: null,
};

const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (k === "text") e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const k of kids) e.append(k);
  return e;
};

function status(text) { $("status").textContent = text || ""; }

async function api(path, body) {
  const opts = body === undefined ? {} : { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) };
  const r = await fetch(path, opts);
  const type = r.headers.get("Content-Type") || "";
  const data = type.startsWith("application/json") ? await r.json() : await r.text();
  if (!r.ok) throw new Error(data && data.error ? data.error : `${path}: HTTP ${r.status}`);
  return data;
}

// ---------- the model descriptors ----------

function modelEntry(name) { return state.catalog.find((m) => m.model === name); }
function variantEntry(desc) {
  const m = modelEntry(desc.model);
  return m && (m.variants.find((v) => v.name === desc.variant) || m.variants[0]);
}
function isModel(b) { return b.desc.kind === "model" || b.desc.kind === "fit"; }
function evaluable(b) { return isModel(b) || b.desc.evaluable; }
function apiBrdf(b) {
  if (!isModel(b)) return { file: b.desc.file };
  const d = { model: b.desc.model, variant: b.desc.variant, params: b.desc.params, choices: b.desc.choices };
  if (b.desc.report) d.report = b.desc.report;
  return d;
}

function defaultsOf(model, variant) {
  const v = modelEntry(model).variants.find((x) => x.name === variant);
  const params = {};
  for (const s of v.params) params[s.name] = s.kind === "rgb" ? [s.default, s.default, s.default] : s.default;
  const choices = {};
  for (const c of modelEntry(model).choices) choices[c.name] = c.default;
  return { kind: "model", model, variant, params, choices, label: model };
}

function addBrdf(desc) {
  const id = state.nextId++;
  const b = { id, colour: PALETTE[(id - 1) % PALETTE.length], visible: true, desc };
  state.brdfs.push(b);
  if (state.selected === null && evaluable(b)) state.selected = id;
  renderList();
  schedule();
  return b;
}

// ---------- sliders ----------

const srgbToLinear = (c) => (c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4));
const linearToSrgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * Math.pow(c, 1 / 2.4) - 0.055);
const hex2 = (x) => Math.round(Math.min(1, Math.max(0, x)) * 255).toString(16).padStart(2, "0");
const fmt = (x) => (Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(3) : String(+x.toPrecision(4)));

// A slider's position in [0, 1000] and the value it stands for: log-scale parameters move
// through ln(value) (a roughness from 0.01 to 1 gets equal travel per decade).
function sliderMap(spec) {
  const log = spec.scale === "log" && spec.min > 0;
  const lo = log ? Math.log(spec.min) : spec.min, hi = log ? Math.log(spec.max) : spec.max;
  return {
    toPos: (v) => Math.round(1000 * ((log ? Math.log(v) : v) - lo) / (hi - lo)),
    toValue: (p) => { const x = lo + (hi - lo) * p / 1000; return log ? Math.exp(x) : x; },
  };
}

function paramRow(b, spec) {
  const p = b.desc.params;
  const setValue = (v) => { p[spec.name] = v; b.desc.label = null; schedule(); };
  if (spec.kind === "rgb") {
    const v = p[spec.name];
    const picker = el("input", { type: "color", title: `${spec.name}: ${spec.doc} (linear RGB)` });
    const text = el("input", { type: "text", title: "r,g,b (linear)" });
    const show = () => {
      picker.value = "#" + p[spec.name].map((c) => hex2(linearToSrgb(c / Math.max(1, spec.max)))).join("");
      text.value = p[spec.name].map(fmt).join(",");
    };
    picker.addEventListener("input", () => {
      const h = picker.value;
      const rgb = [1, 3, 5].map((k) => srgbToLinear(parseInt(h.slice(k, k + 2), 16) / 255) * Math.max(1, spec.max));
      setValue(rgb.map((c) => Math.min(spec.max, Math.max(spec.min, c))));
      text.value = p[spec.name].map(fmt).join(",");
    });
    text.addEventListener("change", () => {
      const parts = text.value.split(",").map(Number);
      const rgb = parts.length === 1 ? [parts[0], parts[0], parts[0]] : parts;
      if (rgb.length !== 3 || rgb.some((x) => !Number.isFinite(x))) { status(`${spec.name}: expected r,g,b or one number`); show(); return; }
      setValue(rgb); show();
    });
    show();
    void v;
    return el("div", { class: "param" }, el("span", { text: spec.name, title: spec.doc }), picker, text);
  }
  const map = sliderMap(spec);
  const slider = el("input", { type: "range", min: "0", max: "1000", step: "1", "data-param": spec.name, title: `${spec.doc} [${spec.min}, ${spec.max}]${spec.scale === "log" ? ", log slider" : ""}` });
  const num = el("input", { type: "number", step: "any", min: String(spec.min), max: String(spec.max), "data-param-entry": spec.name });
  slider.value = String(map.toPos(p[spec.name]));
  num.value = fmt(p[spec.name]);
  slider.addEventListener("input", () => {
    const v = map.toValue(Number(slider.value));
    num.value = fmt(v);
    setValue(+v.toPrecision(6));
  });
  num.addEventListener("change", () => {
    const v = Number(num.value);
    if (!Number.isFinite(v) || v < spec.min || v > spec.max) { status(`${spec.name}: expected a number in [${spec.min}, ${spec.max}]`); num.value = fmt(p[spec.name]); return; }
    slider.value = String(map.toPos(v));
    setValue(v);
  });
  return el("div", { class: "param" }, el("span", { text: spec.name, title: spec.doc }), slider, num);
}

function choiceRow(label, options, value, onChange) {
  const s = el("select", { "data-choice": label });
  for (const o of options) s.append(el("option", { value: o, text: o }));
  s.value = value;
  s.addEventListener("change", () => onChange(s.value));
  return el("div", { class: "choice" }, el("span", { text: label }), s);
}

function download(name, blob) {
  const a = el("a", { href: URL.createObjectURL(blob), download: name });
  document.body.append(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

async function exportAs(b, format) {
  try {
    const text = await api("/api/export", { brdf: apiBrdf(b), format });
    const ext = { brdf: "brdf", mitsuba: "xml", fit: "json" }[format];
    download(`${b.desc.model}.${ext}`, new Blob([typeof text === "string" ? text : JSON.stringify(text, null, 2)]));
    status("");
  } catch (e) { status(e.message); }
}

async function startFit(b, model, progress) {
  try {
    const { job } = await api("/api/fit", { file: b.desc.file, model });
    for (;;) {
      await new Promise((r) => setTimeout(r, 150));
      const s = await api(`/api/fit?job=${job}`);
      progress.value = s.total ? s.done / s.total : 0;
      if (s.state === "done") { addBrdf(s.brdf); status(""); return; }
      if (s.state === "failed") { status(s.error); return; }
    }
  } catch (e) { status(e.message); }
}

function renderList() {
  const ul = $("brdfs");
  ul.replaceChildren();
  for (const b of state.brdfs) {
    const li = el("li", { style: `--c: ${b.colour}`, "data-id": String(b.id), class: b.id === state.selected ? "selected" : "" });
    const vis = el("input", { type: "checkbox", title: "visible" });
    vis.checked = b.visible;
    vis.addEventListener("change", () => { b.visible = vis.checked; schedule(); });
    const label = el("span", { class: "label", text: b.desc.label || b.desc.model, title: "show its slice" });
    label.addEventListener("click", () => { if (evaluable(b)) { state.selected = b.id; renderList(); schedule(); } });
    const remove = el("button", { type: "button", text: "×", title: "remove" });
    remove.addEventListener("click", () => {
      state.brdfs = state.brdfs.filter((x) => x !== b);
      if (state.selected === b.id) state.selected = (state.brdfs.find(evaluable) || { id: null }).id;
      renderList(); schedule();
    });
    li.append(el("div", { class: "head" }, vis, label, remove));
    if (isModel(b)) {
      const m = modelEntry(b.desc.model);
      if (m.variants.length > 1) {
        li.append(choiceRow("variant", m.variants.map((v) => v.name), b.desc.variant, (v) => {
          const fresh = defaultsOf(b.desc.model, v);
          for (const k of Object.keys(fresh.params)) if (k in b.desc.params) fresh.params[k] = b.desc.params[k];
          b.desc = { ...fresh, choices: b.desc.choices, report: undefined, kind: "model" };
          renderList(); schedule();
        }));
      }
      for (const c of m.choices) {
        li.append(choiceRow(c.name, c.options, b.desc.choices[c.name] || c.default, (v) => { b.desc.choices[c.name] = v; schedule(); }));
      }
      for (const spec of variantEntry(b.desc).params) li.append(paramRow(b, spec));
      const acts = el("div", { class: "actions" });
      for (const f of ["brdf", "mitsuba"].concat(b.desc.report ? ["fit"] : [])) {
        acts.append(el("button", { type: "button", text: `export ${f}`, onclick: () => exportAs(b, f) }));
      }
      li.append(acts);
    } else {
      const pick = el("select", { title: "model to fit" });
      for (const m of state.catalog) pick.append(el("option", { value: m.model, text: m.model }));
      pick.value = "ggx";
      const progress = el("progress", { max: "1", value: "0" });
      const go = el("button", { type: "button", text: "fit" });
      go.addEventListener("click", () => startFit(b, pick.value, progress));
      li.append(el("div", { class: "actions" }, pick, go, progress));
    }
    ul.append(li);
  }
}

// ---------- the redraw ----------

function schedule() {
  // The redraw time counts from the first input it answers, not from the frame it starts in.
  if (state.pendingSince === null) state.pendingSince = performance.now();
  state.dirty = true;
  if (!state.running) requestAnimationFrame(redraw);
}

async function redraw() {
  if (state.running || !state.dirty) return;
  state.running = true;
  state.dirty = false;
  const t0 = state.pendingSince === null ? performance.now() : state.pendingSince;
  // Where the time went (ms from t0): the frame started, the server answered, the 2D views,
  // the sphere and the lobe issued, the GPU done.
  const phase = {}, mark = (k) => { phase[k] = performance.now() - t0; };
  mark("frame");
  state.pendingSince = null;
  const seq = ++state.seq;
  const shown = state.brdfs.filter((b) => b.visible);
  const common = { theta_i: state.thetaI, phi_i: state.phiI, quantity: state.quantity };
  try {
    const sel = state.brdfs.find((b) => b.id === state.selected && evaluable(b));
    // One round trip for everything the curves need, asking only for what changed since it
    // was last drawn (a slider of one BRDF leaves the others' curves and every albedo but its
    // own as they were; a θi move leaves every albedo and the slice).
    const wanted = [];
    const want = (route, body, done) => {
      const key = JSON.stringify([route, body]);
      return { key, route, body, done };
    };
    for (const b of shown) {
      b.want = [];
      if (evaluable(b)) {
        b.want.push(want("/api/polar", { brdf: apiBrdf(b), ...common }, (v) => { b.polar = v; }));
        b.want.push(want("/api/albedo", { brdf: apiBrdf(b) }, (v) => { b.albedo = v; }));
      }
      if (!isModel(b)) b.want.push(want("/api/points", { file: b.desc.file, theta_i: state.thetaI, quantity: state.quantity }, (v) => { b.points = v; }));
      b.have = b.have || {};
      for (const w of b.want) if (b.have[w.route] !== w.key) wanted.push(w);
    }
    const sliceWant = sel ? want("/api/slice", { brdf: apiBrdf(sel) }, (v) => { state.slice = { ...v, colour: sel.colour }; }) : null;
    if (sliceWant && state.sliceKey !== sliceWant.key) wanted.push(sliceWant);
    // A measured file has no shader: its 3D lobe is drawn from the server's f_r on the grid.
    const lobeWant = sel && !isModel(sel)
      ? want("/api/eval", { brdf: apiBrdf(sel), grid: { theta_i: state.thetaI, phi_i: state.phiI, theta_steps: LOBE_STEPS[0], phi_steps: LOBE_STEPS[1] } }, (v) => { state.lobe = { ...v, id: sel.id, desc: apiBrdf(sel) }; })
      : null;
    if (lobeWant && state.lobeKey !== lobeWant.key) wanted.push(lobeWant);
    // The sphere needs no answer from the server (its shader is cached after the first
    // draw): its GPU work runs while the server evaluates the curves.
    const sphereJob = drawSphere(sel);
    if (wanted.length) {
      const { responses } = await api("/api/batch", { requests: wanted.map(({ route, body }) => ({ route, body })) });
      responses.forEach((r, k) => {
        if (r.status !== 200) throw new Error(r.body && r.body.error ? r.body.error : `${wanted[k].route}: HTTP ${r.status}`);
      });
      responses.forEach((r, k) => wanted[k].done(r.body));
    }
    mark("server");
    for (const b of shown) {
      for (const w of b.want) b.have[w.route] = w.key;
      // A fit keeps saying so after its sliders move.
      if (b.polar && isModel(b)) b.desc.label = (b.desc.kind === "fit" ? "fit: " : "") + b.polar.label;
    }
    if (sliceWant) state.sliceKey = sliceWant.key; else { state.slice = null; state.sliceKey = null; }
    if (lobeWant) state.lobeKey = lobeWant.key; else { state.lobe = null; state.lobeKey = null; }
    if (state.slice && sel) state.slice.colour = sel.colour;
    const slice = state.slice;
    drawPolar(shown);
    drawSlice(slice);
    drawAlbedo(shown);
    mark("views2d");
    $("sphere-label").textContent = await sphereJob;
    $("lobe3d-label").textContent = await drawLobe3d(sel);
    mark("gpu_issued");
    // The redraw ends when the GPU has drawn both (a one-pixel read waits for it).
    for (const ctx of [gpu.sphere, gpu.lobe]) if (ctx) sync(ctx.gl);
    mark("gpu_done");
    for (const li of document.querySelectorAll("#brdfs > li")) {
      const b = state.brdfs.find((x) => String(x.id) === li.dataset.id);
      if (b) li.querySelector(".label").textContent = b.desc.label || b.desc.model;
    }
    $("slice-label").textContent = sel ? (sel.desc.label || sel.desc.model) : "—";
    status("");
  } catch (e) {
    status(e.message);
  }
  const ms = performance.now() - t0;
  if (state.loadSince !== null && t0 >= state.loadSince) { state.lastLoad.drawn_ms = performance.now() - state.loadSince; state.loadSince = null; }
  state.lastRedrawMs = ms;
  state.redrawTimes.push(ms);
  state.redrawPhases.push(phase);
  state.redraws = seq;
  $("timing").textContent = `redrawn in ${ms.toFixed(1)} ms`;
  state.running = false;
  if (state.dirty) requestAnimationFrame(redraw);
}

// ---------- the polar plot ----------

function radius(v, max) {
  if (!(v > 0) || !(max > 0)) return 0;
  if (state.radial === "linear") return v / max;
  return Math.max(0, (Math.log10(v) - (Math.log10(max) - LOG_DECADES)) / LOG_DECADES);
}

function polarGeometry(canvas, k) {
  const w = canvas.width / 2, h = canvas.height;
  const R = Math.min(w * 0.44, h * 0.8);
  return { cx: w * k + w / 2, cy: h * 0.9, R };
}

function drawPolar(shown) {
  const c = $("polar"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  let max = 0;
  for (const b of shown) {
    if (b.polar) for (const p of Object.values(b.polar.planes)) for (const v of p.lum) if (Number.isFinite(v)) max = Math.max(max, v);
    if (b.points) for (const p of Object.values(b.points.planes)) for (const v of p.lum) max = Math.max(max, v);
  }
  const names = ["incidence", "perpendicular"];
  names.forEach((plane, k) => {
    const { cx, cy, R } = polarGeometry(c, k);
    g.strokeStyle = "#ccc"; g.fillStyle = "#777"; g.lineWidth = 1; g.font = "12px sans-serif";
    for (let q = 1; q <= 4; q++) { g.beginPath(); g.arc(cx, cy, R * q / 4, Math.PI, 2 * Math.PI); g.stroke(); }
    for (let a = -90; a <= 90; a += 30) {
      const t = a * Math.PI / 180;
      g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + R * Math.sin(t), cy - R * Math.cos(t)); g.stroke();
      g.fillText(`${a}°`, cx + (R + 14) * Math.sin(t) - 10, cy - (R + 14) * Math.cos(t));
    }
    g.fillStyle = "#333";
    g.fillText(plane === "incidence" ? `plane of incidence, θi = ${state.thetaI}°` : "perpendicular plane", cx - R, 16);
    const scale = state.radial === "linear" ? `outer ring ${fmt(max)} 1/sr` : `outer ring ${fmt(max)} 1/sr, ${LOG_DECADES} decades`;
    g.fillStyle = "#777"; g.fillText(scale, cx - R, 32);
    if (plane === "incidence") {
      const t = -state.thetaI * Math.PI / 180;
      g.strokeStyle = "#e0a000"; g.lineWidth = 2;
      g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + R * Math.sin(t), cy - R * Math.cos(t)); g.stroke();
    }
    for (const b of shown) {
      if (b.polar) {
        const lum = b.polar.planes[plane].lum;
        g.strokeStyle = b.colour; g.lineWidth = 2; g.beginPath();
        b.polar.theta_o.forEach((a, i) => {
          const t = a * Math.PI / 180, r = R * radius(lum[i], max);
          const x = cx + r * Math.sin(t), y = cy - r * Math.cos(t);
          if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
        });
        g.stroke();
      }
      if (b.points) {
        const p = b.points.planes[plane];
        g.fillStyle = b.colour;
        p.theta_o.forEach((a, i) => {
          const t = a * Math.PI / 180, r = R * radius(p.lum[i], max);
          g.beginPath(); g.arc(cx + r * Math.sin(t), cy - r * Math.cos(t), 2.5, 0, 2 * Math.PI); g.fill();
        });
      }
    }
  });
}

// Dragging on the plane of incidence moves the light: θi is the angle of the pointer.
function dragTheta(ev) {
  const c = $("polar"), box = c.getBoundingClientRect();
  const x = (ev.clientX - box.left) * c.width / box.width, y = (ev.clientY - box.top) * c.height / box.height;
  const { cx, cy } = polarGeometry(c, 0);
  if (x > c.width / 2) return;
  const t = Math.abs(Math.atan2(x - cx, cy - y)) * 180 / Math.PI;
  setTheta(Math.min(89, Math.round(t * 2) / 2));
}

function setTheta(t) {
  state.thetaI = t;
  $("theta-i").value = String(t);
  $("theta-i-out").textContent = `${t}°`;
  schedule();
}

// ---------- the slice and the albedo ----------

// A perceptual ramp (viridis at 6 stops, linearly blended).
const RAMP = [[68, 1, 84], [65, 68, 135], [42, 120, 142], [34, 168, 132], [122, 209, 81], [253, 231, 37]];
function ramp(u) {
  const x = Math.min(1, Math.max(0, u)) * (RAMP.length - 1), k = Math.min(RAMP.length - 2, Math.floor(x)), f = x - k;
  return RAMP[k].map((c, i) => Math.round(c + (RAMP[k + 1][i] - c) * f));
}

function drawSlice(s) {
  const c = $("slice"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  if (!s) return;
  const n = s.resolution, size = Math.min(c.width - 110, c.height - 50), x0 = 40, y0 = 10;
  const img = g.createImageData(n, n);
  const [lo, hi] = s.range, llo = Math.log10(lo), lhi = Math.log10(hi);
  for (let d = 0; d < n; d++) for (let h = 0; h < n; h++) {
    const v = s.values[d * n + h], o = ((n - 1 - d) * n + h) * 4;
    const rgb = s.below_horizon[d * n + h] ? [220, 220, 220] : ramp(v > 0 ? (Math.log10(Math.max(v, lo)) - llo) / (lhi - llo) : 0);
    img.data.set([...rgb, 255], o);
  }
  const off = document.createElement("canvas");
  off.width = n; off.height = n; off.getContext("2d").putImageData(img, 0, 0);
  g.imageSmoothingEnabled = false;
  g.drawImage(off, x0, y0, size, size);
  g.fillStyle = "#333"; g.font = "12px sans-serif";
  g.fillText("θh →  0° … 90°", x0, y0 + size + 16);
  g.save(); g.translate(x0 - 8, y0 + size); g.rotate(-Math.PI / 2); g.fillText("θd →  0° … 90°", 0, 0); g.restore();
  const bx = x0 + size + 14;
  for (let k = 0; k < size; k++) { g.fillStyle = `rgb(${ramp(1 - k / size).join(",")})`; g.fillRect(bx, y0 + k, 14, 1); }
  g.fillStyle = "#333";
  g.fillText(`${fmt(hi)} 1/sr`, bx + 18, y0 + 10);
  g.fillText(`${fmt(lo)} 1/sr`, bx + 18, y0 + size);
}

function drawAlbedo(shown) {
  const c = $("albedo"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const x0 = 46, y0 = 12, w = c.width - 60, h = c.height - 50;
  let max = 1;
  for (const b of shown) if (b.albedo) for (const v of b.albedo.lum) max = Math.max(max, v);
  g.strokeStyle = "#ccc"; g.fillStyle = "#555"; g.font = "12px sans-serif"; g.lineWidth = 1;
  for (let k = 0; k <= 4; k++) {
    const y = y0 + h - h * k / 4;
    g.beginPath(); g.moveTo(x0, y); g.lineTo(x0 + w, y); g.stroke();
    g.fillText(fmt(max * k / 4), 4, y + 4);
  }
  for (let a = 0; a <= 90; a += 15) g.fillText(`${a}°`, x0 + w * a / 90 - 8, y0 + h + 16);
  g.fillText("θo", x0 + w / 2, y0 + h + 32);
  for (const b of shown) {
    if (!b.albedo) continue;
    g.strokeStyle = b.colour; g.lineWidth = 2; g.beginPath();
    b.albedo.theta_o.forEach((a, i) => {
      const x = x0 + w * a / 90, y = y0 + h - h * b.albedo.lum[i] / max;
      if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
    });
    g.stroke();
  }
}

// ---------- the GPU views: the lit sphere and the 3D lobe (WebGL2) ----------
//
// Both compile the model's own shader: POST /api/shader returns the GLSL ES 3.00 form of its
// brdfs/ body (`vec3 BRDF(L, V, N, X, Y)`, the parameters as uniforms), and the page adds a
// `main`. Measured files, other variants and other choices have no shader and are not drawn.

const LUMINANCE = "vec3(0.2126, 0.7152, 0.0722)";
const gpu = { sphere: null, lobe: null, shaders: new Map(), env: null, orbitFrame: false, orbit: { yaw: -0.9, pitch: 0.45 } };

function glOf(id) {
  const c = $(id);
  const gl = c.getContext("webgl2", { preserveDrawingBuffer: true, antialias: false, premultipliedAlpha: false });
  if (!gl) throw new Error(`${id}: WebGL2 is not available in this browser`);
  return { gl, canvas: c, programs: new Map() };
}

function compile(gl, type, text) {
  const s = gl.createShader(type);
  gl.shaderSource(s, text);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
    const log = gl.getShaderInfoLog(s);
    gl.deleteShader(s);
    throw new Error(`shader compile: ${log}`);
  }
  return s;
}

function link(gl, vs, fs) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`shader link: ${gl.getProgramInfoLog(p)}`);
  return p;
}

// The shader of a BRDF (cached by model, variant and choices): {available, source, uniforms} or {available: false, reason}.
async function shaderOf(b) {
  const d = apiBrdf(b);
  const key = JSON.stringify([d.model, d.variant, d.choices, d.file]);
  if (!gpu.shaders.has(key)) gpu.shaders.set(key, await api("/api/shader", { brdf: { ...d, report: undefined } }));
  return { key, ...gpu.shaders.get(key) };
}

function setParams(gl, prog, sh, params) {
  for (const u of sh.uniforms) {
    const loc = gl.getUniformLocation(prog, u.name);
    if (loc === null) continue; // unused by this body
    const v = params[u.name];
    if (u.type === "vec3") gl.uniform3f(loc, v[0], v[1], v[2]); else gl.uniform1f(loc, v);
  }
}

const FULLSCREEN_VS = `#version 300 es
in vec2 bkv_pos;
void main() { gl_Position = vec4(bkv_pos, 0.0, 1.0); }
`;

// The sphere: orthographic, unit radius filling the canvas, the viewer along +z (V = (0, 0, 1)),
// y up. At the pixel centre p in [-1, 1]^2: N = (p, sqrt(1 - |p|^2)), tangent X = normalize(N.z, 0,
// -N.x) (around the vertical axis), Y = N x X. Output: sRGB of clamp(E f_r(L, V) cos θL [+ IBL]).
function sphereFragment(sh) {
  return `#version 300 es
precision highp float;
precision highp int;
precision highp sampler2DArray;
${sh.source}
uniform vec2 bkv_size;
uniform vec3 bkv_light;
uniform float bkv_irradiance;
uniform int bkv_env;
uniform float bkv_rough;
uniform vec3 bkv_spec;
uniform vec3 bkv_f0;
uniform vec3 bkv_diff;
uniform sampler2D bkv_dfg;
uniform sampler2DArray bkv_envmap;
uniform float bkv_levels;
out vec4 bkv_out;
float bkv_srgb(float c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055; }
vec2 bkv_equirect(vec3 d) { return vec2(atan(d.x, -d.z) / (2.0 * BK_PI) + 0.5, acos(clamp(d.y, -1.0, 1.0)) / BK_PI); }
vec3 bkv_envlevel(vec3 d, float level) {
  vec2 uv = bkv_equirect(d);
  float l0 = floor(level), l1 = min(l0 + 1.0, bkv_levels - 1.0);
  return mix(texture(bkv_envmap, vec3(uv, l0)).rgb, texture(bkv_envmap, vec3(uv, l1)).rgb, level - l0);
}
void main() {
  vec2 p = 2.0 * gl_FragCoord.xy / bkv_size - 1.0;
  float r2 = dot(p, p);
  if (r2 >= 1.0) { bkv_out = vec4(1.0); return; }
  vec3 N = vec3(p, sqrt(1.0 - r2));
  vec3 X = normalize(vec3(N.z, 0.0, -N.x));
  vec3 Y = cross(N, X);
  vec3 V = vec3(0.0, 0.0, 1.0);
  vec3 c = BRDF(bkv_light, V, N, X, Y) * (max(dot(N, bkv_light), 0.0) * bkv_irradiance);
  if (bkv_env == 1) {
    // Split sum: prefiltered radiance at the mirror direction times (F0 A + B) from the DFG
    // table, plus the diffuse albedo times the cosine-weighted environment (last layer).
    float mu = max(N.z, 1e-4);
    vec2 ab = texture(bkv_dfg, vec2(mu, bkv_rough)).rg;
    vec3 R = reflect(-V, N);
    vec3 spec = bkv_envlevel(R, bkv_rough * (bkv_levels - 2.0)) * (bkv_f0 * ab.x + ab.y) * bkv_spec;
    vec3 diff = bkv_diff * texture(bkv_envmap, vec3(bkv_equirect(N), bkv_levels - 1.0)).rgb;
    c += spec + diff;
  }
  c = clamp(c, 0.0, 1.0);
  bkv_out = vec4(bkv_srgb(c.r), bkv_srgb(c.g), bkv_srgb(c.b), 1.0);
}
`;
}

// The 3D lobe: a (θo, φo) grid over the upper hemisphere, each vertex at radius
// r(luminance of f_r(wi, wo) [· cos θo]) along wo, in the local frame (z the normal), with the
// polar plot's radial scale and its maximum.
function lobeVertex(sh) {
  return lobeVertexSource(`precision highp int;\n${sh.source}`,
    `dot(BRDF(bkv_wi, wo, vec3(0.0, 0.0, 1.0), vec3(1.0, 0.0, 0.0), vec3(0.0, 1.0, 0.0)), ${LUMINANCE})`);
}

// The lobe's vertex shader around `q`, the luminance at wo: `head` declares what `q` reads.
function lobeVertexSource(head, q) {
  return `#version 300 es
precision highp float;
${head}
in vec2 bkv_angles;
uniform vec3 bkv_wi;
uniform float bkv_max;
uniform int bkv_log;
uniform int bkv_cos;
uniform mat4 bkv_mvp;
out vec3 bkv_world;
void main() {
  float t = bkv_angles.x, f = bkv_angles.y;
  vec3 wo = vec3(sin(t) * cos(f), sin(t) * sin(f), cos(t));
  float q = ${q};
  if (bkv_cos == 1) q *= max(wo.z, 0.0);
  float r = 0.0;
  if (q > 0.0 && bkv_max > 0.0) {
    r = bkv_log == 1 ? max(0.0, (log(q / bkv_max) / log(10.0) + ${LOG_DECADES}.0) / ${LOG_DECADES}.0) : q / bkv_max;
  }
  bkv_world = r * wo;
  gl_Position = bkv_mvp * vec4(bkv_world, 1.0);
}
`;
}

// The 3D lobe of a measured file: the same grid, each vertex's luminance from the server
// (POST /api/eval, grid form) instead of a shader's BRDF.
const LOBE_STEPS = [36, 72];
const MEASURED_LOBE_VS = lobeVertexSource("in float bkv_q;", "bkv_q");

const LOBE_FS = `#version 300 es
precision highp float;
in vec3 bkv_world;
uniform vec3 bkv_colour;
out vec4 bkv_out;
void main() {
  vec3 n = normalize(cross(dFdx(bkv_world), dFdy(bkv_world)));
  float shade = 0.35 + 0.65 * abs(dot(n, normalize(vec3(0.4, 0.3, 1.0))));
  bkv_out = vec4(bkv_colour * shade, 1.0);
}
`;

const LINES_VS = `#version 300 es
in vec3 bkv_pos;
in vec3 bkv_rgb;
uniform mat4 bkv_mvp;
out vec3 bkv_c;
void main() { bkv_c = bkv_rgb; gl_Position = bkv_mvp * vec4(bkv_pos, 1.0); }
`;
const LINES_FS = `#version 300 es
precision highp float;
in vec3 bkv_c;
out vec4 bkv_out;
void main() { bkv_out = vec4(bkv_c, 1.0); }
`;

function program(ctx, key, vs, fs) {
  if (!ctx.programs.has(key)) ctx.programs.set(key, link(ctx.gl, vs, fs));
  return ctx.programs.get(key);
}

function buffer(gl, data) {
  const buf = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, buf);
  gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
  return buf;
}

function attrib(gl, prog, name, buf, size, stride = 0, offset = 0) {
  const loc = gl.getAttribLocation(prog, name);
  if (loc < 0) return;
  gl.bindBuffer(gl.ARRAY_BUFFER, buf);
  gl.enableVertexAttribArray(loc);
  gl.vertexAttribPointer(loc, size, gl.FLOAT, false, stride, offset);
}

// Waits for the GPU (a one-pixel read), so that the redraw time includes its work.
function sync(gl) { gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4)); }

function lightDirection() {
  const t = state.thetaL * Math.PI / 180, p = state.phiL * Math.PI / 180;
  return [Math.sin(t) * Math.cos(p), Math.sin(t) * Math.sin(p), Math.cos(t)];
}

// The split-sum inputs of a BRDF: perceptual roughness r (α = r²) of its lobe, the
// specular colour, F0 of a Schlick Fresnel (1 where the model has none) and the diffuse albedo.
function iblInputs(desc) {
  const p = desc.params, one = [1, 1, 1], zero = [0, 0, 0];
  const clampR = (r) => Math.min(1, Math.max(0, r));
  if (desc.model === "gltf") {
    const base = p.base_color, m = p.metallic;
    return { rough: clampR(p.roughness), spec: one, f0: base.map((c) => 0.04 + (c - 0.04) * m), diff: base.map((c) => c * (1 - m)) };
  }
  let alpha = null;
  if ("alpha_x" in p) alpha = Math.sqrt(p.alpha_x * p.alpha_y);
  else if ("alpha" in p) alpha = p.alpha;
  else if ("m_x" in p) alpha = Math.sqrt(p.m_x * p.m_y);
  else if ("m" in p) alpha = p.m;
  else if ("n" in p) alpha = Math.sqrt(2 / (p.n + 2));
  return { rough: alpha === null ? 1 : clampR(Math.sqrt(alpha)), spec: alpha === null ? zero : (p.ks || one), f0: one, diff: p.kd || zero };
}

// A small procedural environment in equirect 64 x 32, view space with y up: "sky" (sky,
// ground, a sun) or "white" (radiance 1 everywhere: the white furnace, where the sphere shows
// the directional albedo, so energy lost or gained is seen). Prefiltered on the CPU once:
// layers 0..L-1 for r = 0, 1/(L-1), ..., 1 (a Phong-like lobe of exponent 2/α² − 2 around the
// mirror direction), the last layer the cosine-weighted mean (irradiance / π).
function bakeEnvironment(kind) {
  const W = 64, H = 32, L = 5, sun = [0.45, 0.75, 0.48], sl = Math.hypot(...sun);
  const dir = (i, j) => {
    const phi = ((i + 0.5) / W - 0.5) * 2 * Math.PI, th = (j + 0.5) / H * Math.PI;
    return [Math.sin(th) * Math.sin(phi), Math.cos(th), -Math.sin(th) * Math.cos(phi)];
  };
  const radiance = (d) => {
    if (kind === "white") return [1, 1, 1];
    const s = (d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2]) / sl;
    const sunL = s > 0.995 ? 12 : 0;
    if (d[1] >= 0) {
      const t = Math.sqrt(d[1]);
      return [0.9 + (0.25 - 0.9) * t + sunL, 0.95 + (0.45 - 0.95) * t + sunL, 1.0 + (0.85 - 1.0) * t + sunL * 0.9];
    }
    return [0.3, 0.25, 0.2];
  };
  const dirs = [], rad = [], omega = [];
  for (let j = 0; j < H; j++) for (let i = 0; i < W; i++) {
    const d = dir(i, j); dirs.push(d); rad.push(radiance(d));
    omega.push(Math.sin((j + 0.5) / H * Math.PI));
  }
  const data = new Float32Array(W * H * 4 * (L + 1));
  for (let l = 0; l <= L; l++) {
    const alpha = Math.max(1e-3, (l / (L - 1)) ** 2), e = l === L ? 1 : 2 / (alpha * alpha) - 2;
    for (let k = 0; k < W * H; k++) {
      const o = (l * W * H + k) * 4;
      if (l === 0) { data.set([...rad[k], 1], o); continue; }
      let sum = [0, 0, 0], wsum = 0;
      const c = dirs[k];
      for (let q = 0; q < W * H; q++) {
        const d = dirs[q], cos = c[0] * d[0] + c[1] * d[1] + c[2] * d[2];
        if (cos <= 0) continue;
        const w = Math.pow(cos, e) * omega[q];
        if (w < 1e-12) continue;
        sum[0] += w * rad[q][0]; sum[1] += w * rad[q][1]; sum[2] += w * rad[q][2]; wsum += w;
      }
      data.set(wsum > 0 ? [sum[0] / wsum, sum[1] / wsum, sum[2] / wsum, 1] : [...rad[k], 1], o);
    }
  }
  return { W, H, layers: L + 1, data };
}

async function environmentTextures(gl) {
  if (gpu.env && gpu.env.gl === gl && gpu.env.kind === state.env) return gpu.env;
  if (gpu.env && gpu.env.gl === gl) { gl.deleteTexture(gpu.env.dfgTex); gl.deleteTexture(gpu.env.envTex); }
  const kind = state.env;
  const dfg = await api("/api/dfg?model=ggx&size=32");
  const env = bakeEnvironment(kind);
  const dfgTex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, dfgTex);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RG16F, dfg.width, dfg.height, 0, gl.RG, gl.FLOAT, new Float32Array(dfg.data));
  for (const [k, v] of [[gl.TEXTURE_MIN_FILTER, gl.LINEAR], [gl.TEXTURE_MAG_FILTER, gl.LINEAR], [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]]) gl.texParameteri(gl.TEXTURE_2D, k, v);
  const envTex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D_ARRAY, envTex);
  gl.texImage3D(gl.TEXTURE_2D_ARRAY, 0, gl.RGBA16F, env.W, env.H, env.layers, 0, gl.RGBA, gl.FLOAT, env.data);
  for (const [k, v] of [[gl.TEXTURE_MIN_FILTER, gl.LINEAR], [gl.TEXTURE_MAG_FILTER, gl.LINEAR], [gl.TEXTURE_WRAP_S, gl.REPEAT], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]]) gl.texParameteri(gl.TEXTURE_2D_ARRAY, k, v);
  gpu.env = { gl, kind, dfgTex, envTex, layers: env.layers };
  return gpu.env;
}

// Each GPU view is drawn again only when what it shows has changed (a θi move leaves the
// sphere as it is, a slider of another BRDF leaves both).
async function drawSphere(sel) {
  const key = JSON.stringify([sel ? sel.id : null, sel ? apiBrdf(sel) : null, lightDirection(), state.irradiance, state.env]);
  if (gpu.sphere && gpu.sphere.drawn === key) return gpu.sphere.label;
  const label = await drawSphereNow(sel);
  Object.assign(gpu.sphere, { drawn: key, label });
  return label;
}

async function drawLobe3d(sel) {
  const key = JSON.stringify(sel && sel.polar ? [sel.id, apiBrdf(sel), sel.colour, sel.polar.wi, polarMax(sel), state.radial, state.quantity, gpu.orbit, state.lobeKey] : null);
  if (gpu.lobe && gpu.lobe.drawn === key) return gpu.lobe.label;
  const label = await drawLobe3dNow(sel);
  Object.assign(gpu.lobe, { drawn: key, label });
  return label;
}

function polarMax(b) {
  let max = 0;
  for (const p of Object.values(b.polar.planes)) for (const v of p.lum) if (Number.isFinite(v)) max = Math.max(max, v);
  return max;
}

// A GPU view's context (made on first use), cleared to white for a new frame.
function frame(name, depth) {
  if (!gpu[name]) gpu[name] = glOf(name === "lobe" ? "lobe3d" : name);
  const ctx = gpu[name], gl = ctx.gl;
  gl.viewport(0, 0, ctx.canvas.width, ctx.canvas.height);
  gl.clearColor(1, 1, 1, 1);
  if (depth) gl.enable(gl.DEPTH_TEST);
  gl.clear(gl.COLOR_BUFFER_BIT | (depth ? gl.DEPTH_BUFFER_BIT : 0));
  return ctx;
}

async function drawSphereNow(sel) {
  const ctx = frame("sphere", false), gl = ctx.gl;
  state.sphere = null;
  if (!sel) return "—";
  const sh = await shaderOf(sel);
  if (!sh.available) return `${sel.desc.label || sel.desc.model}: not drawn (${sh.reason})`;
  const prog = program(ctx, sh.key, FULLSCREEN_VS, sphereFragment(sh));
  gl.useProgram(prog);
  if (!ctx.quad) ctx.quad = buffer(gl, new Float32Array([-1, -1, 3, -1, -1, 3]));
  attrib(gl, prog, "bkv_pos", ctx.quad, 2);
  setParams(gl, prog, sh, sel.desc.params);
  const L = lightDirection(), u = (n) => gl.getUniformLocation(prog, n);
  gl.uniform2f(u("bkv_size"), ctx.canvas.width, ctx.canvas.height);
  gl.uniform3f(u("bkv_light"), ...L);
  gl.uniform1f(u("bkv_irradiance"), state.irradiance);
  gl.uniform1i(u("bkv_env"), state.env !== "none" ? 1 : 0);
  // The two samplers on their own units even when unused (one unit may not hold two types).
  gl.uniform1i(u("bkv_dfg"), 0); gl.uniform1i(u("bkv_envmap"), 1);
  if (state.env !== "none") {
    const env = await environmentTextures(gl);
    const ibl = iblInputs(sel.desc);
    gl.activeTexture(gl.TEXTURE0); gl.bindTexture(gl.TEXTURE_2D, env.dfgTex);
    gl.activeTexture(gl.TEXTURE1); gl.bindTexture(gl.TEXTURE_2D_ARRAY, env.envTex);
    gl.uniform1f(u("bkv_levels"), env.layers);
    gl.uniform1f(u("bkv_rough"), ibl.rough);
    gl.uniform3f(u("bkv_spec"), ...ibl.spec); gl.uniform3f(u("bkv_f0"), ...ibl.f0); gl.uniform3f(u("bkv_diff"), ...ibl.diff);
  }
  gl.drawArrays(gl.TRIANGLES, 0, 3);
  gl.flush();
  state.sphere = { id: sel.id, desc: apiBrdf(sel), light: L, irradiance: state.irradiance, env: state.env, width: ctx.canvas.width, height: ctx.canvas.height };
  return sel.desc.label || sel.desc.model;
}

// Column-major 4x4 matrices.
function mul(a, b) {
  const o = new Float32Array(16);
  for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
    o[c * 4 + r] = s;
  }
  return o;
}

// The orbit camera: orthographic, looking at the origin from (yaw, pitch), z (the normal) up.
function orbitMatrix(aspect) {
  const { yaw, pitch } = gpu.orbit;
  const f = [-Math.cos(pitch) * Math.cos(yaw), -Math.cos(pitch) * Math.sin(yaw), -Math.sin(pitch)];
  const norm = (v) => { const l = Math.hypot(...v); return v.map((x) => x / l); };
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const s = norm(cross(f, [0, 0, 1])), up = cross(s, f);
  const view = new Float32Array([s[0], up[0], -f[0], 0, s[1], up[1], -f[1], 0, s[2], up[2], -f[2], 0, 0, 0, 0, 1]);
  const k = 1 / 1.15;
  const proj = new Float32Array([k / aspect, 0, 0, 0, 0, k, 0, 0, 0, 0, -0.5, 0, 0, -0.35 * k, 0, 1]);
  return mul(proj, view);
}

function lobeGrid(nt, np) {
  const v = [];
  const at = (i, j) => [(Math.PI / 2) * i / nt, 2 * Math.PI * j / np];
  for (let i = 0; i < nt; i++) for (let j = 0; j < np; j++) {
    const a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
    v.push(...a, ...b, ...c, ...a, ...c, ...d);
  }
  return new Float32Array(v);
}

// The grid's values (row-major by θo, (nt + 1) × (np + 1)) in lobeGrid's vertex order.
function lobeGridValues(lum, nt, np) {
  const v = [], at = (i, j) => lum[i * (np + 1) + j];
  for (let i = 0; i < nt; i++) for (let j = 0; j < np; j++) {
    v.push(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1));
  }
  return new Float32Array(v);
}

function guideLines(wi) {
  const v = [], grey = [0.6, 0.6, 0.6], line = (a, b, c) => v.push(...a, ...c, ...b, ...c);
  for (let k = 0; k < 64; k++) {
    const a = 2 * Math.PI * k / 64, b = 2 * Math.PI * (k + 1) / 64;
    line([Math.cos(a), Math.sin(a), 0], [Math.cos(b), Math.sin(b), 0], grey);
  }
  line([0, 0, 0], [1.1, 0, 0], [0.8, 0.2, 0.2]);
  line([0, 0, 0], [0, 1.1, 0], [0.2, 0.6, 0.2]);
  line([0, 0, 0], [0, 0, 1.1], [0.2, 0.3, 0.8]);
  line([0, 0, 0], wi.map((x) => 1.1 * x), [0.88, 0.63, 0]);
  return new Float32Array(v);
}

async function drawLobe3dNow(sel) {
  const ctx = frame("lobe", true), gl = ctx.gl;
  if (!sel || !sel.polar) return "—";
  const mvp = orbitMatrix(ctx.canvas.width / ctx.canvas.height);
  const wi = sel.polar.wi;
  const lines = program(ctx, "lines", LINES_VS, LINES_FS);
  gl.useProgram(lines);
  const guideData = guideLines(wi), guide = buffer(gl, guideData);
  attrib(gl, lines, "bkv_pos", guide, 3, 24, 0);
  attrib(gl, lines, "bkv_rgb", guide, 3, 24, 12);
  gl.uniformMatrix4fv(gl.getUniformLocation(lines, "bkv_mvp"), false, mvp);
  gl.drawArrays(gl.LINES, 0, guideData.length / 6);
  gl.deleteBuffer(guide);
  if (!ctx.grid) { ctx.gridData = lobeGrid(...LOBE_STEPS); ctx.grid = buffer(gl, ctx.gridData); }
  const measured = !isModel(sel) && state.lobe && state.lobe.id === sel.id;
  let prog;
  if (measured) {
    prog = program(ctx, "measured-lobe", MEASURED_LOBE_VS, LOBE_FS);
    gl.useProgram(prog);
    if (ctx.valuesKey !== state.lobeKey) {
      if (ctx.values) gl.deleteBuffer(ctx.values);
      ctx.values = buffer(gl, lobeGridValues(state.lobe.lum, ...LOBE_STEPS));
      ctx.valuesKey = state.lobeKey;
    }
    for (let k = 0; k < 3; k++) gl.disableVertexAttribArray(k);
    attrib(gl, prog, "bkv_angles", ctx.grid, 2);
    attrib(gl, prog, "bkv_q", ctx.values, 1);
  } else {
    const sh = await shaderOf(sel);
    if (!sh.available) return `${sel.desc.label || sel.desc.model}: not drawn (${sh.reason})`;
    prog = program(ctx, sh.key, lobeVertex(sh), LOBE_FS);
    gl.useProgram(prog);
    for (let k = 0; k < 3; k++) gl.disableVertexAttribArray(k);
    attrib(gl, prog, "bkv_angles", ctx.grid, 2);
    setParams(gl, prog, sh, sel.desc.params);
  }
  const u = (n) => gl.getUniformLocation(prog, n);
  gl.uniform3f(u("bkv_wi"), ...wi);
  gl.uniform1f(u("bkv_max"), polarMax(sel));
  gl.uniform1i(u("bkv_log"), state.radial === "log" ? 1 : 0);
  gl.uniform1i(u("bkv_cos"), state.quantity === "fr-cos" ? 1 : 0);
  gl.uniformMatrix4fv(u("bkv_mvp"), false, mvp);
  const hex = sel.colour;
  gl.uniform3f(u("bkv_colour"), ...[1, 3, 5].map((k) => parseInt(hex.slice(k, k + 2), 16) / 255));
  gl.drawArrays(gl.TRIANGLES, 0, ctx.gridData.length / 2);
  gl.flush();
  return sel.desc.label || sel.desc.model;
}

function orbitControls() {
  const c = $("lobe3d");
  let last = null;
  c.addEventListener("pointerdown", (e) => { last = [e.clientX, e.clientY]; c.setPointerCapture(e.pointerId); });
  c.addEventListener("pointerup", () => { last = null; });
  c.addEventListener("pointermove", (e) => {
    if (!last) return;
    gpu.orbit.yaw -= (e.clientX - last[0]) * 0.01;
    gpu.orbit.pitch = Math.min(1.55, Math.max(-0.3, gpu.orbit.pitch + (e.clientY - last[1]) * 0.01));
    last = [e.clientX, e.clientY];
    // Orbiting changes the lobe only: it is drawn again without asking the server.
    if (gpu.orbitFrame) return;
    gpu.orbitFrame = true;
    requestAnimationFrame(async () => {
      gpu.orbitFrame = false;
      const sel = state.brdfs.find((b) => b.id === state.selected && evaluable(b));
      try { $("lobe3d-label").textContent = await drawLobe3d(sel); } catch (err) { status(err.message); }
    });
  });
}

// The sphere's pixels as drawn (RGBA, 8 bits, row 0 the bottom row) with what they were drawn from.
function spherePixels() {
  if (!gpu.sphere || !state.sphere) return null;
  const gl = gpu.sphere.gl, { width, height } = state.sphere;
  const px = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let bin = "";
  for (let k = 0; k < px.length; k += 0x8000) bin += String.fromCharCode.apply(null, px.subarray(k, k + 0x8000));
  return { ...state.sphere, rgba_base64: btoa(bin) };
}

// ---------- start ----------

async function start() {
  const { models } = await api("/api/models");
  state.catalog = models;
  for (const m of models) $("add-model").append(el("option", { value: m.model, text: m.model }));
  $("add-model").value = "ggx";
  $("add-model-btn").addEventListener("click", () => addBrdf(defaultsOf($("add-model").value, "default")));
  $("add-file-btn").addEventListener("click", async () => {
    // A load's time: until the server's answer, and until the redraw that shows the file ends.
    const t0 = performance.now();
    try {
      const d = await api("/api/load", { path: $("add-file").value.trim() });
      state.lastLoad = { path: d.file || d.path || null, answer_ms: performance.now() - t0, drawn_ms: null };
      state.loadSince = t0;
      addBrdf(d);
      status("");
    } catch (e) { status(e.message); }
  });
  $("theta-i").addEventListener("input", () => setTheta(Number($("theta-i").value)));
  $("phi-i").addEventListener("input", () => { state.phiI = Number($("phi-i").value); $("phi-i-out").textContent = `${state.phiI}°`; schedule(); });
  $("radial").addEventListener("change", () => { state.radial = $("radial").value; schedule(); });
  $("quantity").addEventListener("change", () => { state.quantity = $("quantity").value; schedule(); });
  const angleSlider = (id, key) => $(id).addEventListener("input", () => { state[key] = Number($(id).value); $(`${id}-out`).textContent = `${state[key]}°`; schedule(); });
  angleSlider("theta-l", "thetaL");
  angleSlider("phi-l", "phiL");
  $("irradiance").addEventListener("change", () => {
    const v = Number($("irradiance").value);
    if (!Number.isFinite(v) || v < 0 || v > 100) { status("E: expected a number in [0, 100]"); $("irradiance").value = String(state.irradiance); return; }
    state.irradiance = v; schedule();
  });
  $("env").addEventListener("change", () => { state.env = $("env").value; schedule(); });
  orbitControls();
  const polar = $("polar");
  let dragging = false;
  polar.addEventListener("pointerdown", (e) => { dragging = true; dragTheta(e); });
  window.addEventListener("pointerup", () => { dragging = false; });
  polar.addEventListener("pointermove", (e) => { if (dragging) dragTheta(e); });
  for (const btn of document.querySelectorAll("button.png")) {
    btn.addEventListener("click", () => $(btn.dataset.canvas).toBlob((blob) => download(`brdfkit-${btn.dataset.canvas}.png`, blob)));
  }
  const { brdfs } = await api("/api/initial");
  for (const d of brdfs) addBrdf(d);
  if (!brdfs.length) addBrdf(defaultsOf("ggx", "default"));
}

window.brdfkitView = {
  state,
  // What the polar plot drew, per visible BRDF: its θo grid and both planes (wo, rgb, lum).
  polarData: () => state.brdfs.filter((b) => b.visible && b.polar).map((b) => ({ id: b.id, label: b.desc.label, desc: apiBrdf(b), theta_i: b.polar.theta_i, phi_i: b.polar.phi_i, wi: b.polar.wi, quantity: b.polar.quantity, theta_o: b.polar.theta_o, planes: b.polar.planes })),
  pointsData: () => state.brdfs.filter((b) => b.visible && b.points).map((b) => ({ id: b.id, planes: b.points.planes })),
  albedoData: () => state.brdfs.filter((b) => b.visible && b.albedo).map((b) => ({ id: b.id, theta_o: b.albedo.theta_o, lum: b.albedo.lum })),
  sliceData: () => state.slice,
  // The sphere's pixels (base64 RGBA, bottom row first) and the BRDF, light and E drawn.
  spherePixels,
  redraws: () => state.redraws,
  lastLoad: () => state.lastLoad,
  lobeData: () => state.lobe,
  idle: () => !state.running && !state.dirty,
  lastRedrawMs: () => state.lastRedrawMs,
  redrawTimes: () => state.redrawTimes.slice(),
  redrawPhases: () => state.redrawPhases.slice(),
  ready: false,
};

start().then(() => { window.brdfkitView.ready = true; }, (e) => status(e.message));
