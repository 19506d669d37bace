// The sk8o tree page: polls /api/tree (about 12 Hz) and draws the server's layout as SVG.
// Boxes are rebuilt only when the tree's shape changes; otherwise each tick recolours and re-labels them.
"use strict";

const SVG_NS = "http://www.w3.org/2000/svg";
const POLL_MS = 80;
const RETRY_MS = 1000;
const STALE_S = 1.0; // a live tree older than this is shown as stale

const $ = (id) => document.getElementById(id);
const svg = $("tree");
let shape = "";          // the drawn layout's shape (orientation, ids, positions)
let boxes = new Map();   // node id -> {group, rect, stripe, texts, title}
let dragging = false;    // the slider is held: polls do not move it
let lastTime = null;     // the last answer's time info

function el(name, attrs, parent) {
  const node = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function shapeOf(layout) {
  return layout.orientation + "|" + layout.nodes.map((n) => `${n.id}:${n.x},${n.y}`).join(";");
}

function build(layout) {
  svg.replaceChildren();
  boxes = new Map();
  svg.setAttribute("viewBox", `0 0 ${layout.width} ${layout.height}`);
  svg.setAttribute("width", layout.width);
  svg.setAttribute("height", layout.height);
  for (const e of layout.edges) {
    el("polyline", {class: "edge", points: e.points.map((p) => p.join(",")).join(" ")}, svg);
  }
  for (const n of layout.nodes) {
    const group = el("g", {class: "node", "data-id": n.id}, svg);
    const title = el("title", {}, group);
    const rect = el("rect", {x: n.x, y: n.y, width: n.w, height: n.h, rx: 3, "stroke-width": 2}, group);
    const stripe = el("rect", {x: n.x, y: n.y, width: 6, height: n.h}, group);
    const texts = [0, 1, 2].map((i) => el("text", {x: n.x + 10, y: n.y + 18 + 15 * i + (i ? 3 : 0),
                                                   class: i ? "body" : "name"}, group));
    boxes.set(n.id, {group, rect, stripe, texts, title});
  }
}

function update(layout) {
  for (const n of layout.nodes) {
    const b = boxes.get(n.id);
    const colour = layout.colours[n.status] || layout.colours.INVALID;
    b.group.setAttribute("data-name", n.name);
    b.group.setAttribute("data-status", n.status);
    b.rect.setAttribute("fill", layout.tints[n.status] || layout.tints.INVALID);
    b.rect.setAttribute("stroke", colour);
    b.stripe.setAttribute("fill", colour);
    b.texts.forEach((t, i) => { t.textContent = n.lines[i] || ""; });
    b.title.textContent = `${n.name} (${n.kind}): ${n.status}` + (n.feedback ? `\n${n.feedback}` : "");
  }
}

function legend(layout) {
  if ($("legend").childElementCount) return;
  for (const [status, colour] of Object.entries(layout.colours)) {
    const item = document.createElement("span");
    const swatch = document.createElement("i");
    swatch.style.background = colour;
    item.append(swatch, status);
    $("legend").append(item);
  }
}

function showTime(time, layout) {
  lastTime = time;
  let clock = "";
  if (time.kind === "recording") {
    $("playback").hidden = false;
    $("play").textContent = time.playing ? "pause" : "play";
    $("play").disabled = $("slider").disabled = $("rate").disabled = !time.controllable;
    $("slider").min = time.start_s;
    $("slider").max = time.end_s;
    if (!dragging) $("slider").value = time.t_s;
    clock = `t = ${time.t_s.toFixed(2)} s of ${time.end_s.toFixed(2)} s` + (time.following ? " (following)" : "");
  } else if (time.age_s !== null) {
    clock = `live, last snapshot ${time.age_s.toFixed(1)} s ago`;
  } else {
    clock = "live, no snapshot yet";
  }
  $("clock").textContent = clock;
  const stale = time.kind === "live" && (time.age_s === null || time.age_s > STALE_S);
  setConnection(stale ? "stale" : "connected");
  $("tick").textContent = layout ? layout.tick : "-";
  $("mission").textContent = layout && layout.mission ? layout.mission : "sk8o tree";
  $("root").textContent = layout ? layout.root_status : "-";
  $("root").style.color = layout ? layout.colours[layout.root_status] || "" : "";
}

function setConnection(state) {
  $("connection").className = state;
  $("connection").textContent = state;
  document.body.classList.toggle("disconnected", state === "disconnected");
}

function render(doc) {
  window.__tree = doc;  // the last answer and how many arrived: for the console and the browser tests
  window.__polls = (window.__polls || 0) + 1;
  const layout = doc.layout;
  $("empty").hidden = !!layout;
  svg.style.display = layout ? "" : "none";
  if (layout) {
    const s = shapeOf(layout);
    if (s !== shape) { build(layout); shape = s; }
    update(layout);
    legend(layout);
  }
  showTime(doc.time, layout);
}

async function poll() {
  let wait = POLL_MS;
  try {
    const answer = await fetch("api/tree", {cache: "no-store"});
    if (!answer.ok) throw new Error(`server answered ${answer.status}`);
    render(await answer.json());
  } catch (err) {
    setConnection("disconnected");
    $("clock").textContent = `disconnected: ${err.message}; retrying`;
    wait = RETRY_MS;
  }
  setTimeout(poll, wait);
}

async function playback(request) {
  try {
    const answer = await fetch("api/playback", {method: "POST", headers: {"Content-Type": "application/json"},
                                               body: JSON.stringify(request)});
    if (!answer.ok) $("clock").textContent = (await answer.json()).error;
  } catch (err) {
    setConnection("disconnected");
  }
}

$("play").addEventListener("click", () => playback({command: lastTime && lastTime.playing ? "pause" : "play"}));
$("slider").addEventListener("input", () => {
  dragging = true;
  playback({command: "pause", seek_s: Number($("slider").value)});
});
$("slider").addEventListener("change", () => { dragging = false; });
$("rate").addEventListener("change", () => playback({rate: Number($("rate").value)}));
$("fit").addEventListener("change", () => svg.classList.toggle("fit", $("fit").checked));
document.addEventListener("keydown", (e) => {
  if (e.code === "Space" && lastTime && lastTime.kind === "recording" && e.target.tagName !== "INPUT") {
    e.preventDefault();
    $("play").click();
  }
});
svg.classList.toggle("fit", $("fit").checked);
poll();
