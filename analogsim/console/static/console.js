// analogsim console page: draws what the server's machine sends (server-sent events) and
// posts the operator's commands. No libraries, no network beyond the console's own server.
"use strict";

const $ = (id) => document.getElementById(id);
const COLOURS = ["#7CFC8A", "#ffcc33", "#66ccff", "#ff7f66", "#d59cff", "#b8e986"];
const MAX_POINTS = 20000;     // per strip-chart channel and per X-Y trace
const PAPER = 60;             // machine seconds of strip-chart paper shown at most
const SVGNS = "http://www.w3.org/2000/svg";

let info = null;              // /api/info: the patch, its pots, lamps, recorders
let now = [];                 // every signal now, in info.signals order
let dvm = null;               // the signal on the DVM ("I01.out")
let chart = [];               // per channel: [[t, v], ...]
let trace = [], ghost = [];   // X-Y: this run (or rep-op cycle), the previous cycle
let dragging = null;          // the pot dial being dragged

async function post(body) {
  let answer;
  try {
    const r = await fetch("/api/command", {method: "POST", body: JSON.stringify(body)});
    answer = await r.json();
  } catch (e) {
    answer = {error: "the console is not answering (stopped?)"};
  }
  $("error").textContent = answer.error || "";
  return answer;
}

// -- the patch drawing, with lamps, live pot settings and DVM hit areas laid over it --------
function fitLayout(svg) {
  // draw.py's layout units -> SVG units, fitted on the block names the drawing prints
  const texts = {};
  for (const t of svg.querySelectorAll("text")) {
    const name = t.textContent.trim();
    if (name in info.blocks && !(name in texts)) texts[name] = t;
  }
  const pts = [];
  for (const [name, t] of Object.entries(texts)) {
    const [x, y, , h] = info.blocks[name];
    const b = t.getBBox();
    pts.push([x, b.x + b.width / 2, y - h / 2, b.y + b.height]);
  }
  const fit = (i, j) => {           // least squares j = a i + c
    const n = pts.length;
    if (n < 2) return [36, 0];
    let si = 0, sj = 0, sii = 0, sij = 0;
    for (const p of pts) { si += p[i]; sj += p[j]; sii += p[i] * p[i]; sij += p[i] * p[j]; }
    const d = n * sii - si * si;
    const a = d ? (n * sij - si * sj) / d : 36;
    return [a, (sj - a * si) / n];
  };
  const [ax, cx] = fit(0, 1), [ay, cy] = fit(2, 3);
  return {x: (u) => ax * u + cx, y: (u) => ay * u + cy, s: Math.abs(ax)};
}

function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

function drawPatch() {
  const box = $("patch");
  box.innerHTML = info.svg;
  const svg = box.querySelector("svg");
  svg.dataset.width = svg.viewBox.baseVal.width;
  const map = fitLayout(svg);
  const g = el("g", {id: "overlay"}, svg);
  const lampOf = {};
  for (const [sig, comp] of Object.entries(info.amplifiers)) lampOf[comp] = lampOf[comp] || sig;
  for (const [name, [x, y, w, h, kind]] of Object.entries(info.blocks)) {
    const x0 = map.x(x - w / 2), y0 = map.y(y - h / 2), W = w * map.s, H = h * map.s;
    if (kind === "pot") {
      el("circle", {cx: map.x(x), cy: map.y(y), r: 0.46 * W, class: "ov-pot"}, g);
      const t = el("text", {x: map.x(x), y: map.y(y), class: "ov-pottext", id: "ovp-" + name}, g);
      t.textContent = "";
    }
    if (name in lampOf) {
      el("circle", {cx: x0 + W + 0.12 * map.s, cy: y0, r: 0.1 * map.s, class: "ov-lamp",
                    id: "lamp-" + name, "data-signal": lampOf[name]}, g);
    }
    const hit = el("rect", {x: x0, y: y0, width: W, height: H, class: "ov-hit",
                            id: "hit-" + name, "data-name": name}, g);
    hit.addEventListener("click", () => setDvm(info.defaults[name]));
  }
  zoom();
}

function zoom() {
  const svg = $("patch").querySelector("svg");
  if (!svg) return;
  const natural = +svg.dataset.width * 4 / 3;          // pt -> px
  let z = $("zoom").value;
  if (z === "fit") z = Math.max($("patch").clientWidth / natural, 0.6 * (natural > 4000));
  svg.style.width = (natural * z) + "px";
}

// -- pots: a dial and a four-digit entry each --------------------------------------------------
function dialSvg(name) {
  const s = el("svg", {width: 64, height: 64, viewBox: "-32 -32 64 64"});
  el("circle", {r: 29, fill: "#0b0c0d", stroke: "#000"}, s);
  for (let k = 0; k <= 10; k++) {
    const a = (-135 + 27 * k) * Math.PI / 180;
    el("line", {x1: 26 * Math.sin(a), y1: -26 * Math.cos(a), x2: 29 * Math.sin(a),
                y2: -29 * Math.cos(a), stroke: "#9a9", "stroke-width": k % 5 ? 1 : 2}, s);
  }
  el("circle", {r: 21, fill: "#3b3f44", stroke: "#000"}, s);
  el("line", {id: "needle-" + name, x1: 0, y1: 0, x2: 0, y2: -19, stroke: "#ffb000",
              "stroke-width": 3, "stroke-linecap": "round"}, s);
  return s;
}

function showPot(name, v) {
  const needle = $("needle-" + name);
  if (needle) needle.setAttribute("transform", `rotate(${-135 + 270 * v})`);
  const input = $("pot-" + name);
  if (input && document.activeElement !== input && dragging?.name !== name) {
    input.value = v.toFixed(4);
    input.classList.remove("bad");
  }
  const ov = $("ovp-" + name);
  if (ov) ov.textContent = v.toFixed(4);
}

async function setPot(name, value) {
  const a = await post({cmd: "pot", name, value});
  const input = $("pot-" + name);
  if (a.error) { input.classList.add("bad"); return; }
  input.classList.remove("bad");
  showPot(name, a.setting);
}

function buildPots() {
  const box = $("pots");
  box.innerHTML = "";
  for (const p of info.pots) {
    const d = document.createElement("div");
    d.className = "pot";
    d.title = p.note || p.name;
    d.innerHTML = `<div class="name">${p.name}</div>`;
    const dial = dialSvg(p.name);
    d.appendChild(dial);
    const input = document.createElement("input");
    input.id = "pot-" + p.name;
    input.className = "num";
    input.addEventListener("keydown", (e) => { if (e.key === "Enter") setPot(p.name, input.value); });
    d.appendChild(input);
    dial.addEventListener("pointerdown", (e) => {
      dial.setPointerCapture(e.pointerId);
      dragging = {name: p.name, y: e.clientY, v: +input.value, input};
    });
    dial.addEventListener("pointermove", (e) => {
      if (!dragging || dragging.name !== p.name) return;
      const step = e.shiftKey ? 0.0001 : 0.002;
      const v = Math.min(1, Math.max(0, dragging.v + (dragging.y - e.clientY) * step));
      input.value = v.toFixed(4);
      showPot(p.name, v);
    });
    dial.addEventListener("pointerup", () => {
      if (!dragging) return;
      dragging = null;
      setPot(p.name, input.value);
    });
    box.appendChild(d);
    showPot(p.name, p.setting);
  }
}

// -- DVM, strip chart, X-Y plotter -----------------------------------------------------------
function setDvm(sig) {
  dvm = sig;
  $("dvmsel").value = sig;
  for (const e of document.querySelectorAll(".ov-hit.sel")) e.classList.remove("sel");
  const hit = $("hit-" + sig.split(".")[0]);
  if (hit) hit.classList.add("sel");
  showDvm();
}

function showDvm() {
  const i = info.signals.indexOf(dvm);
  if (i < 0 || now[i] === undefined) return;
  const v = now[i];
  const s = v === null ? "  ----  " : (v < 0 ? "-" : "+") + Math.abs(v).toFixed(3).padStart(7, "0");
  $("dvmval").textContent = s;
  $("dvmval").dataset.volts = v === null ? "nan" : String(v);
}

function windowSeconds() {
  const st = info.state;
  return Math.min(st.repop ? st.period : (st.stop_at || info.duration), PAPER);
}

function grid(ctx, W, H, xs, ys) {
  ctx.fillStyle = "#0d1410";
  ctx.fillRect(0, 0, W, H);
  ctx.strokeStyle = "#1f3326";
  ctx.lineWidth = 1;
  ctx.beginPath();
  for (let k = 0; k <= xs; k++) { ctx.moveTo(k * W / xs, 0); ctx.lineTo(k * W / xs, H); }
  for (let k = 0; k <= ys; k++) { ctx.moveTo(0, k * H / ys); ctx.lineTo(W, k * H / ys); }
  ctx.stroke();
  ctx.strokeStyle = "#2f5a3c";
  ctx.beginPath();
  ctx.moveTo(0, H / 2); ctx.lineTo(W, H / 2);
  ctx.stroke();
}

function drawChart() {
  const c = $("chart"), ctx = c.getContext("2d"), W = c.width, H = c.height;
  grid(ctx, W, H, 10, 8);
  const span = windowSeconds();
  const last = chart.length && chart[0].length ? chart[0][chart[0].length - 1][0] : 0;
  const t0 = Math.max(0, last - span);
  const vr = info.v_ref || 100;
  chart.forEach((pts, k) => {
    ctx.strokeStyle = COLOURS[k % COLOURS.length];
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    let first = true;
    for (const [t, v] of pts) {
      if (t < t0 || v === null) continue;
      const x = (t - t0) / span * W, y = H / 2 - v / vr * H / 2;
      if (first) { ctx.moveTo(x, y); first = false; } else ctx.lineTo(x, y);
    }
    ctx.stroke();
  });
  c.dataset.points = chart.reduce((n, p) => n + p.length, 0);
  ctx.fillStyle = "#6f8f78";
  ctx.font = "10px DejaVu Sans Mono";
  ctx.fillText(`+${vr} V`, 4, 11);
  ctx.fillText(`${t0.toFixed(2)} s`, 4, H - 4);
  ctx.fillText(`${(t0 + span).toFixed(2)} s`, W - 60, H - 4);
}

function drawXY() {
  const c = $("xy"), ctx = c.getContext("2d"), W = c.width, H = c.height;
  grid(ctx, W, H, 10, 8);
  const vr = info.v_ref || 100;
  const line = (pts, colour, width) => {
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    pts.forEach(([x, y], k) => {
      const px = W / 2 + x / vr * W / 2, py = H / 2 - y / vr * H / 2;
      if (k) ctx.lineTo(px, py); else ctx.moveTo(px, py);
    });
    ctx.stroke();
  };
  line(ghost, "#2e6b3f", 1);
  line(trace, "#7CFC8A", 1.6);
  c.dataset.points = trace.length;
  c.dataset.first = trace.length ? trace[0].join(",") : "";
  c.dataset.last = trace.length ? trace[trace.length - 1].join(",") : "";
}

function onFrame(f) {
  if (!info) return;
  if (f.generation !== info.generation) { start(); return; }
  const cols = info.traced.signals, pen = info.traced.xy[0];
  if (f.reset) {
    chart = info.traced.chart.map(() => []);
    if (trace.length) ghost = trace;
    trace = [];
  }
  for (const row of f.rows) {
    const t = row[0];
    info.traced.chart.forEach((ch, k) => {
      chart[k].push([t, row[1 + cols.indexOf(ch.signal)]]);
      if (chart[k].length > MAX_POINTS) chart[k].shift();
    });
    if (pen) {
      trace.push([row[1 + cols.indexOf(pen.x)], row[1 + cols.indexOf(pen.y)]]);
      if (trace.length > MAX_POINTS) trace.shift();
    }
  }
  now = f.now;
  info.state = f.state;
  $("clock").textContent = f.t.toFixed(3);
  $("cycle").textContent = f.state.repop ? `cycle ${f.state.cycle + 1}` : "";
  for (const b of document.querySelectorAll("button.mode"))
    b.classList.toggle("on", b.dataset.mode === f.state.mode);
  $("repop").classList.toggle("on", f.state.repop);
  for (const b of document.querySelectorAll("#timescale button"))
    b.classList.toggle("on", +b.dataset.ts === f.state.time_scale);
  if (document.activeElement !== $("period")) $("period").value = f.state.period;
  if (document.activeElement !== $("stopat")) $("stopat").value = f.state.stop_at ?? "";
  $("pace").value = f.state.pace;
  for (const lamp of document.querySelectorAll(".ov-lamp")) {
    const s = f.lamps[lamp.dataset.signal] || 0;
    lamp.classList.toggle("lit", s === 2);
    lamp.classList.toggle("latched", s === 1);
  }
  for (const [name, v] of Object.entries(f.pots)) showPot(name, v);
  if (f.error) $("error").textContent = f.error;
  showDvm();
  drawChart();
  drawXY();
}

// -- start: the patch once, then the event stream ----------------------------------------------
let source = null;
async function start() {
  info = await (await fetch("/api/info")).json();
  $("title").textContent = `${info.title}  (${info.file}${info.realism !== "ideal" ? ", realism " + info.realism : ""})`;
  document.title = "analogsim console: " + info.title;
  $("saveas").value = info.save_to;
  drawPatch();
  buildPots();
  const sel = $("dvmsel");
  sel.innerHTML = info.signals.filter((s) => !s.startsWith("REF.")).map((s) => `<option>${s}</option>`).join("");
  const ts = $("timescale");
  ts.innerHTML = info.time_scales.map((s) => `<button data-ts="${s}"><i class="lamp"></i>×${s}</button>`).join("");
  for (const b of ts.querySelectorAll("button"))
    b.addEventListener("click", () => post({cmd: "time_scale", value: +b.dataset.ts}));
  $("chartkey").innerHTML = info.traced.chart.map((ch, k) =>
    `<span style="color:${COLOURS[k % COLOURS.length]}">${ch.label} (${ch.signal})</span>`).join("");
  const pen = info.traced.xy[0];
  $("xykey").textContent = pen ? `${pen.label || ""} x ${pen.x}, y ${pen.y}` : "no X-Y plotter patched";
  chart = info.traced.chart.map(() => []);
  trace = []; ghost = [];
  setDvm(info.traced.signals[0] || info.signals[0]);
  if (!source) {
    source = new EventSource("/api/events");
    source.onmessage = (e) => onFrame(JSON.parse(e.data));
  }
}

for (const b of document.querySelectorAll("button.mode"))
  b.addEventListener("click", () => post({cmd: "mode", mode: b.dataset.mode}));
$("repop").addEventListener("click", () =>
  post({cmd: "repop", on: !info.state.repop, period: $("period").value}));
$("period").addEventListener("change", () =>
  post({cmd: "repop", on: info.state.repop, period: $("period").value}));
$("stopat").addEventListener("change", () => post({cmd: "stop_at", value: $("stopat").value}));
$("pace").addEventListener("change", () => post({cmd: "pace", pace: $("pace").value}));
$("dvmsel").addEventListener("change", () => setDvm($("dvmsel").value));
$("zoom").addEventListener("change", zoom);
$("save").addEventListener("click", async () => {
  const a = await post({cmd: "save", file: $("saveas").value});
  $("saved").textContent = a.error ? "" : `wrote ${a.file}`;
});
$("open").addEventListener("click", async () => {
  const a = await post({cmd: "open", file: $("openfile").value});
  if (a.reload) start();
});
window.addEventListener("resize", zoom);
start();
