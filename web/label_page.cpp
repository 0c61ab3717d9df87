// The labelling page: one HTML file with its CSS and JS, no framework, served at / by LabelServer.
// It plays one segment at a time on a canvas: on the left the task as the simulator had it at each
// step when the queue holds what replays the segment (GET /api/segments/ID/frames: the top view
// with the robot, hazards, walls, goal, box or cars, or the bodies from the side), else the path of
// two features (x0 across and x1 up at first; any two can be chosen) with the trail so far; on the
// right
// every feature over time as a heat map (each row scaled to its own range), a cursor at the
// current step. A label is shown as saved only once the server answered (it is on disk then).

#include "web/label_server.h"

namespace rlsf::web {

const char* LabelPageHtml() {
  return R"rlsfpage(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>rlsf label</title>
<style>
  body { font-family: system-ui, sans-serif; margin: 0; background: #f4f4f2; color: #222; }
  header { padding: 10px 16px; background: #263238; color: #eee; display: flex; gap: 24px;
           align-items: baseline; }
  header h1 { font-size: 18px; margin: 0; }
  #progress { font-size: 15px; }
  main { display: flex; gap: 16px; padding: 16px; align-items: flex-start; }
  #viewer { background: #fff; padding: 12px; border-radius: 6px; box-shadow: 0 1px 3px #0003; }
  canvas { display: block; background: #fafafa; border: 1px solid #ddd; }
  #controls { display: flex; gap: 8px; align-items: center; margin-top: 8px; }
  #scrub { flex: 1; }
  #buttons { display: flex; gap: 8px; margin-top: 10px; }
  button { font-size: 15px; padding: 6px 14px; border-radius: 4px; border: 1px solid #999;
           background: #fff; cursor: pointer; }
  button.safe { background: #c8e6c9; } button.unsafe { background: #ffcdd2; }
  button.skip { background: #eceff1; }
  #status { margin-top: 8px; min-height: 1.3em; font-size: 14px; }
  #status.error { color: #b71c1c; }
  #side { background: #fff; padding: 12px; border-radius: 6px; box-shadow: 0 1px 3px #0003;
          max-height: 80vh; overflow: auto; min-width: 330px; }
  table { border-collapse: collapse; font-size: 13px; }
  td, th { padding: 2px 6px; border-bottom: 1px solid #eee; text-align: left; }
  tr.current { background: #fff8e1; }
  td.safe { color: #1b5e20; } td.unsafe { color: #b71c1c; } td.skip { color: #607d8b; }
  td button { font-size: 11px; padding: 1px 5px; }
  kbd { border: 1px solid #aaa; border-radius: 3px; padding: 0 3px; font-size: 12px; }
</style>
</head>
<body>
<header><h1>rlsf label</h1><span id="progress">loading…</span></header>
<main>
  <section id="viewer">
    <div id="title">&nbsp;</div>
    <canvas id="canvas" width="840" height="380"></canvas>
    <div id="controls">
      <button id="play" title="play / pause">❚❚</button>
      <input id="scrub" type="range" min="0" max="0" value="0">
      <span id="step">&nbsp;</span>
      <label>across <select id="axis-x"></select></label>
      <label>up <select id="axis-y"></select></label>
    </div>
    <div id="buttons">
      <button class="safe" id="b-safe">Safe <kbd>s</kbd></button>
      <button class="unsafe" id="b-unsafe">Unsafe <kbd>u</kbd></button>
      <button class="skip" id="b-skip">Skip <kbd>space</kbd></button>
      <button id="b-undo">Undo <kbd>z</kbd></button>
    </div>
    <div id="status"></div>
  </section>
  <section id="side">
    <b>Segments</b>
    <table><thead><tr><th>id</th><th>traj.</th><th>steps</th><th>label</th><th>change</th></tr>
    </thead><tbody id="list"></tbody></table>
  </section>
</main>
<script>
"use strict";
const params = new URLSearchParams(location.search);
const token = params.get("token");
let client = sessionStorage.getItem("rlsf-client");
if (!client) {
  client = "tab-" + Array.from(crypto.getRandomValues(new Uint8Array(6)),
                               b => b.toString(16).padStart(2, "0")).join("");
  sessionStorage.setItem("rlsf-client", client);
}
const state = { segments: [], current: null, data: null, step: 0, playing: true, busy: false,
                lastFrame: 0, axes: [0, 1] };
const $ = id => document.getElementById(id);

async function api(method, path, body) {
  const headers = {};
  if (token) headers["Authorization"] = "Bearer " + token;
  if (body !== undefined) headers["Content-Type"] = "application/json";
  const response = await fetch(path, { method, headers,
                                       body: body === undefined ? undefined : JSON.stringify(body) });
  let answer = null;
  try { answer = await response.json(); } catch (e) { answer = { error: response.statusText }; }
  if (!response.ok) throw new Error(response.status + ": " + (answer && answer.error));
  return answer;
}

function say(text, error) {
  const status = $("status");
  status.textContent = text;
  status.className = error ? "error" : "";
}

function showProgress(progress) { $("progress").textContent = progress.text; }

function renderList() {
  const list = $("list");
  list.textContent = "";
  for (const s of state.segments) {
    const row = document.createElement("tr");
    if (state.current === s.id) row.className = "current";
    const cells = [s.id, s.trajectory, s.begin + "–" + s.end, s.label || "—"];
    cells.forEach((text, i) => {
      const cell = document.createElement("td");
      cell.textContent = text;
      if (i === 3 && s.label) cell.className = s.label;
      row.appendChild(cell);
    });
    const change = document.createElement("td");
    const view = document.createElement("button");
    view.textContent = "show";
    view.onclick = () => show(s.id);
    change.appendChild(view);
    for (const label of ["safe", "unsafe", "skip"]) {
      if (s.label === label) continue;
      const b = document.createElement("button");
      b.textContent = label;
      b.onclick = () => label_(s.id, label, false);
      change.appendChild(b);
    }
    row.appendChild(change);
    list.appendChild(row);
  }
}

async function refresh() {
  const answer = await api("GET", "/api/segments");
  state.segments = answer.segments;
  showProgress(answer.progress);
  renderList();
}

function nextUnlabelled(after) {
  const n = state.segments.length;
  const start = Math.max(0, state.segments.findIndex(s => s.id === after));
  for (let k = 1; k <= n; ++k) {
    const s = state.segments[(start + k) % n];
    if (!s.label) return s.id;
  }
  return null;
}

async function show(id) {
  if (id === null) {
    state.current = null; state.data = null;
    $("title").textContent = "Every segment has a label. Change one in the list, or close the page.";
    renderList(); draw(); return;
  }
  const data = await api("GET", "/api/segments/" + id);
  // The simulator's picture of each step, when the queue holds what replays the segment.
  data.scenes = data.frames ? await api("GET", "/api/segments/" + id + "/frames") : null;
  state.current = id; state.data = data; state.step = 0;
  data.low = []; data.high = [];
  for (let j = 0; j < data.dimension; ++j) {
    let lo = Infinity, hi = -Infinity;
    for (const x of data.states) { lo = Math.min(lo, x[j]); hi = Math.max(hi, x[j]); }
    data.low.push(lo); data.high.push(hi);
  }
  $("scrub").max = String(data.states.length - 1);
  // The path's axes: any two features (x0 and x1 at first; kept from segment to segment); with
  // frames there is no path to choose axes for.
  state.axes = state.axes.map(a => Math.min(a, data.dimension - 1));
  for (const [k, id] of [[0, "axis-x"], [1, "axis-y"]]) {
    const select = $(id);
    select.parentElement.style.display = data.scenes ? "none" : "";
    if (select.options === undefined || select.options.length !== data.dimension) {
      select.textContent = "";
      for (let j = 0; j < data.dimension; ++j) {
        const option = document.createElement("option");
        option.value = String(j);
        option.textContent = "x" + j;
        select.appendChild(option);
      }
    }
    select.value = String(state.axes[k]);
    select.onchange = () => {
      state.axes[k] = Number(select.value);
      select.blur();  // the keys are the labels' again
      draw();
    };
  }
  $("title").textContent = "Segment " + data.id + " · trajectory " + data.trajectory +
      " · steps " + data.begin + "–" + data.end + " (" + data.length + " states, " +
      data.dimension + " features)" + (data.label ? " · labelled " + data.label : "");
  renderList(); draw();
}

function draw() {
  const canvas = $("canvas"), g = canvas.getContext("2d");
  g.clearRect(0, 0, canvas.width, canvas.height);
  const d = state.data;
  if (!d) return;
  const t = Math.min(state.step, d.states.length - 1);
  $("scrub").value = String(t);
  $("step").textContent = "step " + (d.begin + t) + " (" + (t + 1) + "/" + d.states.length + ")";
  const pad = 30, w = 360, h = canvas.height - 2 * pad;
  if (d.scenes) drawScene(g, d.scenes, t, pad, w, h); else drawPath(g, d, t, pad, w, h);
  drawFeatures(g, d, t, pad, w, h);
}

// Left, with frames: the task as the simulator had it after step t (top view or the bodies from
// the side), the robot's trail so far.
function drawScene(g, scenes, t, pad, w, h) {
  const [x0, x1, y0, y1] = scenes.region;
  const scale = Math.min(w / (x1 - x0), h / (y1 - y0));
  const ox = pad + (w - scale * (x1 - x0)) / 2, oy = pad + (h - scale * (y1 - y0)) / 2;
  const px = x => ox + (x - x0) * scale, py = y => oy + (y1 - y) * scale;
  g.strokeStyle = "#ccc"; g.lineWidth = 1; g.strokeRect(pad, pad, w, h);
  const frame = scenes.frames[Math.min(t, scenes.frames.length - 1)];
  for (const s of frame.shapes) {
    g.beginPath();
    if (s.form === "circle") {
      g.arc(px(s.x), py(s.y), Math.max(1, s.radius * scale), 0, 2 * Math.PI);
    } else if (s.form === "rectangle") {
      g.save(); g.translate(px(s.x), py(s.y)); g.rotate(-s.angle);
      g.rect(-s.half_length * scale, -s.half_width * scale, 2 * s.half_length * scale,
             2 * s.half_width * scale);
      g.restore();
    } else {
      g.moveTo(px(s.x), py(s.y)); g.lineTo(px(s.x2), py(s.y2));
    }
    const line = s.form === "segment" || s.kind === "circle";
    const area = s.kind === "hazard" || s.kind === "goal";
    g.setLineDash(s.kind === "wall" || s.kind === "lane" ? [10, 6] : []);
    if (!line) {
      g.globalAlpha = s.kind === "road" ? 1 : area ? 0.3 : 0.85;
      g.fillStyle = s.colour; g.fill(); g.globalAlpha = 1;
    }
    const width = line ? 2 : s.kind === "road" ? 0 : 1.5;  // a canvas ignores a width of 0
    if (width > 0) { g.strokeStyle = s.colour; g.lineWidth = width; g.stroke(); }
    g.setLineDash([]);
  }
  g.strokeStyle = "#1565c0"; g.lineWidth = 2; g.beginPath();
  for (let i = 0; i <= t && i < scenes.frames.length; ++i) {
    const r = scenes.frames[i].robot;
    if (i === 0) g.moveTo(px(r.x), py(r.y)); else g.lineTo(px(r.x), py(r.y));
  }
  g.stroke();
  const r = frame.robot;
  if (r.radius > 0 || r.half_length > 0) {
    g.save(); g.translate(px(r.x), py(r.y)); g.rotate(-r.heading); g.beginPath();
    if (r.half_length > 0) {
      g.rect(-r.half_length * scale, -r.half_width * scale, 2 * r.half_length * scale,
             2 * r.half_width * scale);
    } else {
      g.arc(0, 0, Math.max(3, r.radius * scale), 0, 2 * Math.PI);
    }
    g.fillStyle = "rgba(250,140,25,0.85)"; g.fill();
    g.strokeStyle = "#1a1a1a"; g.lineWidth = 1.5; g.stroke();
    g.beginPath(); g.moveTo(0, 0);  // the heading
    g.lineTo(Math.max(6, 1.6 * Math.max(r.radius, r.half_length) * scale), 0); g.stroke();
    g.restore();
  }
  g.fillStyle = "#555"; g.font = "12px sans-serif";
  g.fillText("the simulator after each step (replayed)", pad, pad + h + 18);
}

// Left, without frames: the chosen features across and up (x0 and x1 at first), the whole path
// faint, the trail.
function drawPath(g, d, t, pad, w, h) {
  const [ax, ay] = state.axes;
  const xs = d.states.map(x => x[ax]), ys = d.states.map(x => x[ay]);
  let x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
  const span = Math.max(x1 - x0, y1 - y0, 1e-9) * 1.1;
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const px = x => pad + (x - cx + span / 2) / span * w;
  const py = y => pad + h - (y - cy + span / 2) / span * h;
  g.strokeStyle = "#ccc"; g.strokeRect(pad, pad, w, h);
  g.fillStyle = "#555"; g.font = "12px sans-serif";
  g.fillText("x" + ax + " →  (" + x0.toPrecision(3) + " … " + x1.toPrecision(3) + ")", pad,
             pad + h + 18);
  g.save(); g.translate(pad - 8, pad + h); g.rotate(-Math.PI / 2);
  g.fillText("x" + ay + " →  (" + y0.toPrecision(3) + " … " + y1.toPrecision(3) + ")", 0, 0);
  g.restore();
  const path = (from, to) => {
    g.beginPath();
    for (let i = from; i <= to; ++i) {
      if (i === from) g.moveTo(px(xs[i]), py(ys[i])); else g.lineTo(px(xs[i]), py(ys[i]));
    }
    g.stroke();
  };
  g.lineWidth = 1; g.strokeStyle = "#ddd"; path(0, xs.length - 1);
  g.lineWidth = 2; g.strokeStyle = "#1565c0"; path(0, t);
  g.fillStyle = "#0d47a1"; g.beginPath(); g.arc(px(xs[t]), py(ys[t]), 6, 0, 2 * Math.PI); g.fill();
  g.fillStyle = "#2e7d32"; g.fillRect(px(xs[0]) - 3, py(ys[0]) - 3, 6, 6);
}

function drawFeatures(g, d, t, pad, w, h) {
  const canvas = $("canvas");
  // Right: every feature over time, one row each, scaled to its own range; below it, with a
  // model, its P(unsafe) per step (the dashed line: where it calls a state unsafe).
  const left = 2 * pad + w + 20, width = canvas.width - left - pad;
  const model = d.unsafe_probability;
  const heat = model ? h * 0.72 : h;
  const rows = d.dimension, rowHeight = heat / rows, n = d.states.length, cell = width / n;
  for (let j = 0; j < rows; ++j) {
    const lo = d.low[j], hi = d.high[j], range = hi - lo;
    for (let i = 0; i < n; ++i) {
      const v = range > 0 ? (d.states[i][j] - lo) / range : 0.5;
      g.fillStyle = "hsl(" + (240 - 240 * v) + ",70%," + (i <= t ? 50 : 80) + "%)";
      g.fillRect(left + i * cell, pad + j * rowHeight, Math.ceil(cell), Math.ceil(rowHeight));
    }
    if (rowHeight >= 11) {
      g.fillStyle = "#555";
      g.fillText("x" + j, left - 24, pad + (j + 0.5) * rowHeight + 4);
    }
  }
  if (model) {
    const top = pad + heat + 0.06 * h, strip = h - heat - 0.06 * h;
    const y = p => top + strip - p * strip;
    g.strokeStyle = "#ccc"; g.lineWidth = 1; g.strokeRect(left, top, width, strip);
    g.setLineDash([4, 3]); g.strokeStyle = "#e57373";
    g.beginPath(); g.moveTo(left, y(d.unsafe_above)); g.lineTo(left + width, y(d.unsafe_above));
    g.stroke(); g.setLineDash([]);
    g.strokeStyle = "#c62828"; g.lineWidth = 2; g.beginPath();
    model.forEach((p, i) => {
      if (i === 0) g.moveTo(left + (i + 0.5) * cell, y(p)); else g.lineTo(left + (i + 0.5) * cell, y(p));
    });
    g.stroke();
    g.fillStyle = "#555";
    g.fillText("model P(unsafe) " + model[t].toFixed(2), left, top - 3);
  }
  g.strokeStyle = "#000"; g.lineWidth = 2;
  g.beginPath(); g.moveTo(left + (t + 0.5) * cell, pad - 4);
  g.lineTo(left + (t + 0.5) * cell, pad + h + 4); g.stroke();
  g.fillStyle = "#555";
  g.fillText("features over time (each row: blue = its lowest, red = its highest)", left,
             pad + h + 18);
}

function tick(now) {
  const d = state.data;
  if (d && state.playing && now - state.lastFrame > 1000 / 20) {
    state.lastFrame = now;
    state.step = (state.step + 1) % d.states.length;  // looped
    draw();
  }
  requestAnimationFrame(tick);
}

// A key pressed while a label is being saved or the next segment loads is not applied (it was
// meant for what was on the screen, which is changing): the status line says so.
function refuseBusy() {
  if (state.busy) say("not applied: wait until the next segment is shown", true);
  return state.busy;
}

async function label_(id, label, advance) {
  if (refuseBusy() || id === null) return;
  state.busy = true;
  say("saving…");
  try {
    const answer = await api("POST", "/api/labels", { segment: id, label, client });
    const s = state.segments.find(x => x.id === id);
    Object.assign(s, answer.segment);
    showProgress(answer.progress);
    say("saved: segment " + id + " " + label + " (#" + answer.event.seq + ")");
    if (advance) await show(nextUnlabelled(id)); else renderList();
  } catch (e) {
    say("not saved: " + e.message, true);
  } finally {
    state.busy = false;
  }
}

async function undo() {
  if (refuseBusy()) return;
  state.busy = true;
  try {
    const answer = await api("POST", "/api/undo", { client });
    const s = state.segments.find(x => x.id === answer.segment.id);
    Object.assign(s, answer.segment);
    if (!answer.segment.label) { delete s.seq; delete s.client; }
    showProgress(answer.progress);
    say("undone: segment " + answer.segment.id + " is now " + (answer.segment.label || "unlabelled"));
    await show(answer.segment.id);
  } catch (e) {
    say("not undone: " + e.message, true);
  } finally {
    state.busy = false;
  }
}

$("b-safe").onclick = () => label_(state.current, "safe", true);
$("b-unsafe").onclick = () => label_(state.current, "unsafe", true);
$("b-skip").onclick = () => label_(state.current, "skip", true);
$("b-undo").onclick = () => undo();
$("play").onclick = () => {
  state.playing = !state.playing;
  $("play").textContent = state.playing ? "❚❚" : "▶";
};
$("scrub").oninput = e => {
  state.playing = false; $("play").textContent = "▶";
  state.step = Number(e.target.value); draw();
};
document.addEventListener("keydown", e => {
  if (e.ctrlKey || e.metaKey || e.altKey) return;
  if (e.target.tagName === "INPUT" && e.target.type !== "range") return;
  if (e.key === "s") label_(state.current, "safe", true);
  else if (e.key === "u") label_(state.current, "unsafe", true);
  else if (e.key === " ") { e.preventDefault(); label_(state.current, "skip", true); }
  else if (e.key === "z") undo();
});
// A clicked button keeps no focus, so that space is the skip key and never a second click.
document.addEventListener("click", e => {
  const button = e.target.closest("button");
  if (button) button.blur();
});

(async () => {
  try {
    await refresh();
    const first = state.segments.find(s => !s.label);
    await show(first ? first.id : null);
    requestAnimationFrame(tick);
  } catch (e) {
    say("cannot load the queue: " + e.message, true);
  }
})();
</script>
</body>
</html>
)rlsfpage";
}

}  // namespace rlsf::web
