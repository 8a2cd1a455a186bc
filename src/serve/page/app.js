// texbake serve's page: previews of the outputs, a control per parameter
// built from the registry (the /api/graph "types"), overrides posted to
// /api/set, a new preview on each server-sent event (/api/events).
"use strict";

const $ = (id) => document.getElementById(id);
let state = null;        // the last /api/graph
let fileVersion = -1;    // the graph file's reading the controls were built from
let eventCount = 0;

function srgbEncode(v) { v = Math.min(1, Math.max(0, v)); return v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055; }
function srgbDecode(v) { return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); }
function toHex(rgb) {
  return "#" + rgb.map((c) => Math.round(srgbEncode(c) * 255).toString(16).padStart(2, "0")).join("");
}
function fromHex(hex) {
  return [1, 3, 5].map((i) => Number(srgbDecode(parseInt(hex.substr(i, 2), 16) / 255).toFixed(5)));
}

async function fetchGraph() {
  const r = await fetch("/api/graph");
  state = await r.json();
  fileVersion = state.file_version;
  $("file").textContent = state.file;
  $("command").textContent = state.command;
  showGraph(state.error ? state.error.where : null);
  showError(state.error || null);
}

function showError(e) {
  $("error").hidden = !e;
  if (!e) return;
  $("error-where").textContent = e.where || "(the graph)";
  $("error-text").textContent = e.message || e.error;
  showGraph(e.where);
}

// The graph as indented JSON, one line per value, each line knowing its
// JSON Pointer, so an error's pointer can be highlighted.
function jsonLines(value, pointer, indent, prefix, lines, last) {
  const pad = "  ".repeat(indent);
  const comma = last ? "" : ",";
  const isObj = value && typeof value === "object";
  if (!isObj || (Array.isArray(value) && value.every((v) => typeof v !== "object" || v === null))) {
    lines.push({ text: pad + prefix + JSON.stringify(value) + comma, pointer });
    return;
  }
  const entries = Array.isArray(value) ? value.map((v, i) => [String(i), v]) : Object.entries(value);
  lines.push({ text: pad + prefix + (Array.isArray(value) ? "[" : "{"), pointer });
  entries.forEach(([k, v], i) => {
    const key = k.replace(/~/g, "~0").replace(/\//g, "~1");
    jsonLines(v, pointer + "/" + key, indent + 1, Array.isArray(value) ? "" : JSON.stringify(k) + ": ", lines,
              i === entries.length - 1);
  });
  lines.push({ text: pad + (Array.isArray(value) ? "]" : "}") + comma, pointer });
}

function showGraph(where) {
  if (!state) return;
  const lines = [];
  jsonLines(state.graph, "", 0, "", lines, true);
  // The deepest line whose pointer is the error's or a parent of it.
  let best = -1, bestLen = -1;
  if (where) lines.forEach((l, i) => {
    if ((where === l.pointer || where.startsWith(l.pointer + "/")) && l.pointer.length > bestLen) { best = i; bestLen = l.pointer.length; }
  });
  const pre = $("graph");
  pre.textContent = "";
  lines.forEach((l, i) => {
    const span = document.createElement("span");
    span.textContent = l.text + "\n";
    span.dataset.pointer = l.pointer;
    if (i === best) span.className = "bad";
    pre.appendChild(span);
  });
  const bad = pre.querySelector(".bad");
  if (bad) bad.scrollIntoView({ block: "nearest" });
}

function buildOutputs() {
  const box = $("outputs");
  box.textContent = "";
  for (const o of state.outputs) {
    const fig = document.createElement("figure");
    const cap = document.createElement("figcaption");
    cap.textContent = o.file + (o.preview ? "" : " (layered EXR: no preview)");
    if (o.preview) {
      const wrap = document.createElement("div");
      wrap.className = "split";
      const img = document.createElement("img");
      img.className = "preview";
      img.dataset.file = o.file;
      img.alt = o.file;
      img.addEventListener("mousemove", (ev) => probeAt(o, img, ev));
      wrap.appendChild(img);
      if (o.golden) {
        const g = document.createElement("img");
        g.className = "golden";
        g.src = "/api/golden/" + o.file;
        wrap.appendChild(g);
        const slider = document.createElement("input");
        slider.type = "range"; slider.min = 0; slider.max = 100; slider.value = 50;
        slider.className = "splitter";
        const clip = () => { g.style.clipPath = `inset(0 0 0 ${slider.value}%)`; };
        slider.addEventListener("input", clip);
        clip();
        fig.appendChild(wrap);
        fig.appendChild(slider);
        const verdict = document.createElement("div");
        verdict.className = "verdict";
        verdict.dataset.file = o.file;
        fig.appendChild(verdict);
      } else {
        fig.appendChild(wrap);
      }
    }
    fig.appendChild(cap);
    box.appendChild(fig);
  }
}

function refreshImages() {
  for (const img of document.querySelectorAll("img.preview")) {
    img.src = "/api/outputs/" + img.dataset.file + "?e=" + eventCount;
  }
  for (const v of document.querySelectorAll(".verdict")) {
    fetch("/api/diff/" + v.dataset.file).then((r) => r.json()).then((d) => {
      v.className = "verdict " + (d.result || "");
      v.textContent = d.result ? `golden (right of the split): ${d.result}, RMS ${Number(d.rms_error).toPrecision(3)}, ` +
        `${d.fail_pixels} pixels over ${d.fail_threshold}` : d.error;
    });
  }
}

let probeTimer = null;
function probeAt(output, img, ev) {
  if (!output.node) { $("probe").textContent = "probe: packed outputs have no one node"; return; }
  const x = Math.floor(ev.offsetX * img.naturalWidth / img.clientWidth);
  const y = Math.floor(ev.offsetY * img.naturalHeight / img.clientHeight);
  clearTimeout(probeTimer);
  probeTimer = setTimeout(async () => {
    const r = await fetch(`/api/probe?node=${encodeURIComponent(output.node)}&x=${x}&y=${y}`);
    const p = await r.json();
    if (p.error) { $("probe").textContent = p.error; return; }
    const f = (v) => (v === null ? "null" : Array.isArray(v) ? "[" + v.map(f).join(", ") + "]" : Number(v).toPrecision(4));
    $("probe").textContent = `${output.node} at pixel ${x}, ${y}${p.hit ? "" : " (background)"}\n` +
      `value ${f(p.value)}\nuv    ${f(p.u)}, ${f(p.v)}\nduv/dx ${f(p.dudx)}, ${f(p.dvdx)}\nduv/dy ${f(p.dudy)}, ${f(p.dvdy)}`;
  }, 40);
}

// One control per parameter that a control can edit: numbers (a slider over
// the registry's range, else a number field), RGB values (a colour picker),
// choices, booleans, vectors. References to nodes and mappings are shown as text.
function buildControls() {
  const box = $("controls");
  box.textContent = "";
  const types = {};  // "mapping uv" and "uv" (the texture) apart
  for (const t of state.types || []) types[(t.type === "mapping" ? "mapping " : "") + t.name] = t;
  const nodes = (state.graph && state.graph.nodes) || {};
  for (const [name, node] of Object.entries(nodes)) {
    if (!node || typeof node !== "object") continue;
    const typeName = node.type === "mapping" ? node.kind : node.type;
    const type = types[(node.type === "mapping" ? "mapping " : "") + typeName];
    if (!type) continue;
    const fs = document.createElement("fieldset");
    const legend = document.createElement("legend");
    legend.textContent = `${name} (${typeName})`;
    fs.appendChild(legend);
    for (const p of type.params) {
      const value = p.name in node ? node[p.name] : p.default;
      const c = control(name + "." + p.name, p, value);
      if (c) fs.appendChild(c);
    }
    box.appendChild(fs);
  }
}

function control(key, p, value) {
  const label = document.createElement("label");
  label.title = p.doc;
  const text = document.createElement("span");
  text.textContent = p.name;
  label.appendChild(text);
  const shown = document.createElement("output");
  let input;
  const numberish = ["float", "int", "texture (float|rgb)", "float texture", "float|rgb literal"].includes(p.kind);
  if (numberish && typeof value === "number") {
    input = document.createElement("input");
    const ranged = p.min !== undefined && p.max !== undefined && isFinite(p.min) && isFinite(p.max);
    input.type = ranged ? "range" : "number";
    if (ranged) { input.min = p.min; input.max = p.max; }
    input.step = p.kind === "int" ? 1 : ranged ? (p.max - p.min) / 1000 : "any";
    input.value = value;
    shown.textContent = value;
    input.addEventListener("input", () => {
      const v = p.kind === "int" ? parseInt(input.value, 10) : parseFloat(input.value);
      shown.textContent = v;
      if (Number.isFinite(v)) edit(key, v);
    });
  } else if (numberish && Array.isArray(value) && value.length === 3 && value.every((c) => typeof c === "number")) {
    input = document.createElement("input");
    input.type = "color";
    input.value = toHex(value);
    const rgb = (v) => v.map((c) => c.toFixed(2)).join(",");
    shown.textContent = rgb(value);
    input.addEventListener("input", () => { const v = fromHex(input.value); shown.textContent = rgb(v); edit(key, v); });
  } else if (p.kind === "enum") {
    input = document.createElement("select");
    for (const c of p.choices) { const o = document.createElement("option"); o.value = o.textContent = c; input.appendChild(o); }
    input.value = value;
    input.addEventListener("change", () => edit(key, input.value));
  } else if (p.kind === "bool") {
    input = document.createElement("input");
    input.type = "checkbox";
    input.checked = !!value;
    input.addEventListener("change", () => edit(key, input.checked));
  } else if (p.kind === "vector3" && Array.isArray(value)) {
    input = document.createElement("span");
    input.className = "vec";
    const fields = value.map((c) => { const f = document.createElement("input"); f.type = "number"; f.step = "any"; f.value = c; input.appendChild(f); return f; });
    for (const f of fields) f.addEventListener("change", () => edit(key, fields.map((g) => parseFloat(g.value))));
  } else {
    if (value === null || value === undefined) return null;
    input = document.createElement("code");
    const t = typeof value === "string" ? "→ " + value : JSON.stringify(value);
    input.textContent = t.length > 28 ? t.slice(0, 27) + "…" : t;
    input.title = JSON.stringify(value);
  }
  input.dataset.key = key;
  label.appendChild(input);
  label.appendChild(shown);
  return label;
}

// Edits are sent as they come, the latest winning: at most one request in
// flight, the newest pending value of each key sent next.
let pending = {}, inFlight = false;
function edit(key, value) {
  pending[key] = value;
  if (!inFlight) flush();
}
async function flush() {
  const body = pending;
  pending = {};
  inFlight = true;
  $("status").textContent = "baking…";
  $("status").className = "busy";
  try {
    const r = await fetch("/api/set", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    const j = await r.json();
    if (!r.ok) { showError(j); $("status").textContent = "error"; }
    else {
      showError(null);
      const g = await (await fetch("/api/graph")).json();
      state = g;
      $("command").textContent = state.command;
      showGraph(null);
    }
  } finally {
    inFlight = false;
    if (Object.keys(pending).length) flush();
  }
}

$("save").addEventListener("click", async () => {
  const r = await fetch("/api/save", { method: "POST" });
  const j = await r.json();
  $("status").textContent = r.ok ? "saved to " + j.file : "save failed: " + j.error;
  await fetchGraph();
});

function listen() {
  const es = new EventSource("/api/events");
  es.onmessage = async (m) => {
    const ev = JSON.parse(m.data);
    eventCount = ev.event;
    if (ev.file_version !== fileVersion) {  // the file changed (not our own edits): controls anew
      await fetchGraph();
      buildOutputs();
      buildControls();
    }
    if (ev.error) {
      showError(ev.error);
      $("status").textContent = "error";
      $("status").className = "";
      return;
    }
    showError(null);
    $("status").textContent = (ev.quick ? "quick preview" : "baked") + ` in ${ev.ms.toFixed(0)} ms`;
    $("status").className = ev.quick ? "busy" : "";
    document.body.dataset.event = ev.event;
    document.body.dataset.quick = ev.quick;
    refreshImages();
  };
  es.onerror = () => { $("status").textContent = "disconnected"; };
}

fetchGraph().then(() => { buildOutputs(); buildControls(); refreshImages(); listen(); });
