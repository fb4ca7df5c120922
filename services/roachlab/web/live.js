// roachlab live view. Speaks the Foxglove WebSocket protocol v1 to `roachlab foxglove` (the
// server that served this page) and subscribes to its JSON views, roachlab/view/*: the robot's
// pose and trail, the planner's desired path and predicted trajectory, the leg-rate commands and
// the lab status. window.roachlabView exposes what was drawn, for tests and for the console.
"use strict";

const view = {
  connected: false,
  messages: 0,
  robot: null,        // {x, y, yaw}
  trail: [],          // [{x, y}]
  path: [],
  predicted: [],
  commands: [],       // [{t, left, right}]
  status: null,
  errors: [],
};
window.roachlabView = view;

const yawOf = (q) => Math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z));
const points = (msg) => msg.poses.map((p) => ({ x: p.position.x, y: p.position.y }));
const seconds = (t) => t.sec + t.nsec * 1e-9;

const handlers = {
  "roachlab/view/robot": (m) => {
    view.robot = { x: m.pose.position.x, y: m.pose.position.y, yaw: yawOf(m.pose.orientation) };
  },
  "roachlab/view/trail": (m) => { view.trail = points(m); },
  "roachlab/view/desired_path": (m) => { view.path = points(m); },
  "roachlab/view/predicted_trajectory": (m) => { view.predicted = points(m); },
  "roachlab/view/command": (m) => {
    view.commands.push({ t: seconds(m.timestamp), left: m.left_rate_hz, right: m.right_rate_hz });
    const cutoff = view.commands[view.commands.length - 1].t - 20;
    while (view.commands.length && view.commands[0].t < cutoff) view.commands.shift();
  },
  "roachlab/view/status": (m) => { view.status = m; },
};

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
  ws.binaryType = "arraybuffer";
  const bySubscription = new Map();
  ws.onopen = () => { view.connected = true; };
  ws.onclose = () => {
    view.connected = false;
    setTimeout(connect, 1000);
  };
  ws.onmessage = (event) => {
    if (typeof event.data === "string") {
      const msg = JSON.parse(event.data);
      if (msg.op === "advertise") {
        const subscriptions = [];
        for (const ch of msg.channels) {
          if (handlers[ch.topic]) {
            const id = subscriptions.length + 1;
            bySubscription.set(id, ch.topic);
            subscriptions.push({ id, channelId: ch.id });
          }
        }
        ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
      } else if (msg.op === "status" && msg.level >= 1) {
        view.errors.push(msg.message);
      }
      return;
    }
    const data = new DataView(event.data);
    if (data.getUint8(0) !== 0x01) return;
    const topic = bySubscription.get(data.getUint32(1, true));
    const text = new TextDecoder().decode(new Uint8Array(event.data, 13));
    view.messages += 1;
    handlers[topic](JSON.parse(text));
  };
}

// ---- drawing
function bounds() {
  const all = [...view.path, ...view.trail, ...view.predicted];
  if (view.robot) all.push(view.robot);
  if (!all.length) return { x0: -1, x1: 1, y0: -1, y1: 1 };
  let x0 = Math.min(...all.map((p) => p.x)), x1 = Math.max(...all.map((p) => p.x));
  let y0 = Math.min(...all.map((p) => p.y)), y1 = Math.max(...all.map((p) => p.y));
  const pad = 0.3 + 0.05 * Math.max(x1 - x0, y1 - y0);
  return { x0: x0 - pad, x1: x1 + pad, y0: y0 - pad, y1: y1 + pad };
}

function drawArena() {
  const c = document.getElementById("arena");
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  // One scale for x and y (the arena is not distorted), the drawing centred on the canvas.
  const b = bounds();
  const s = Math.min(c.width / (b.x1 - b.x0), c.height / (b.y1 - b.y0));
  const cx = (b.x0 + b.x1) / 2, cy = (b.y0 + b.y1) / 2;
  const X = (x) => c.width / 2 + (x - cx) * s;
  const Y = (y) => c.height / 2 - (y - cy) * s;
  // Grid lines every 0.1, 0.2, 0.5, 1, 2, 5 ... m: about ten across the canvas.
  const span = c.width / s;
  const step = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50].find((d) => span / d <= 12) || 100;
  const gx0 = cx - c.width / 2 / s, gy0 = cy - c.height / 2 / s;
  g.strokeStyle = "#eee";
  g.lineWidth = 1;
  for (let gx = Math.ceil(gx0 / step) * step; gx <= gx0 + c.width / s; gx += step) {
    g.beginPath(); g.moveTo(X(gx), 0); g.lineTo(X(gx), c.height); g.stroke();
  }
  for (let gy = Math.ceil(gy0 / step) * step; gy <= gy0 + c.height / s; gy += step) {
    g.beginPath(); g.moveTo(0, Y(gy)); g.lineTo(c.width, Y(gy)); g.stroke();
  }
  g.fillStyle = "#888";
  g.fillText(`grid ${step} m`, 6, c.height - 6);
  const line = (pts, color, width, dash) => {
    if (pts.length < 2) return;
    g.strokeStyle = color; g.lineWidth = width; g.setLineDash(dash || []);
    g.beginPath(); g.moveTo(X(pts[0].x), Y(pts[0].y));
    for (const p of pts.slice(1)) g.lineTo(X(p.x), Y(p.y));
    g.stroke(); g.setLineDash([]);
  };
  line(view.path, "#999", 2, [6, 4]);
  line(view.trail, "#1f77b4", 2);
  line(view.predicted, "#2ca02c", 3);
  if (view.robot) {
    const r = view.robot, L = Math.max(12, 0.12 * s);  // at least 12 px long
    g.fillStyle = "#d62728";
    g.beginPath();
    g.moveTo(X(r.x) + L * Math.cos(r.yaw), Y(r.y) - L * Math.sin(r.yaw));
    g.lineTo(X(r.x) + 0.6 * L * Math.cos(r.yaw + 2.5), Y(r.y) - 0.6 * L * Math.sin(r.yaw + 2.5));
    g.lineTo(X(r.x) + 0.6 * L * Math.cos(r.yaw - 2.5), Y(r.y) - 0.6 * L * Math.sin(r.yaw - 2.5));
    g.closePath(); g.fill();
    document.getElementById("pose").textContent =
      `x ${r.x.toFixed(3)} m   y ${r.y.toFixed(3)} m   yaw ${(r.yaw * 180 / Math.PI).toFixed(1)}°`;
  }
}

function drawCommands() {
  const c = document.getElementById("commands");
  const g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const cmds = view.commands;
  const lim = Math.max(2, ...cmds.map((k) => Math.max(Math.abs(k.left), Math.abs(k.right))));
  const Y = (v) => c.height / 2 - (v / lim) * (c.height / 2 - 10);
  g.strokeStyle = "#ccc"; g.beginPath(); g.moveTo(0, Y(0)); g.lineTo(c.width, Y(0)); g.stroke();
  g.fillStyle = "#666"; g.fillText(`${lim.toFixed(1)}`, 2, 10); g.fillText(`${(-lim).toFixed(1)}`, 2, c.height - 2);
  if (cmds.length < 2) return;
  const t1 = cmds[cmds.length - 1].t, X = (t) => c.width - ((t1 - t) / 20) * c.width;
  for (const [key, color] of [["left", "#1f77b4"], ["right", "#d62728"]]) {
    g.strokeStyle = color; g.lineWidth = 2; g.beginPath();
    cmds.forEach((k, i) => (i ? g.lineTo(X(k.t), Y(k[key])) : g.moveTo(X(k.t), Y(k[key]))));
    g.stroke();
  }
}

function drawStatus() {
  const conn = document.getElementById("connection");
  conn.textContent = view.connected ? `connected (${view.messages} messages)` : "disconnected";
  conn.className = view.connected ? "good" : "bad";
  const s = view.status;
  if (!s) return;
  document.getElementById("terrain").textContent =
    `terrain: ${s.terrain}${s.extractor ? ` (features ${s.extractor})` : ""}`;
  const p = s.planner;
  document.getElementById("planner").textContent = p
    ? `planner ${p.planner}: ${p.active ? "driving" : `stopped (${p.stop_reason})`}, step ${p.step}, ${(p.planning_time_s * 1e3).toFixed(1)} ms`
    : "planner: none";
  const body = document.querySelector("#services tbody");
  body.replaceChildren(...s.services.map((svc) => {
    const tr = document.createElement("tr");
    for (const [text, cls] of [[svc.service], [svc.host], [svc.state, `state-${svc.state}`],
                               [`${svc.age_s.toFixed(1)} s`], [svc.last_error]]) {
      const td = document.createElement("td");
      td.textContent = text;
      if (cls) td.className = cls;
      tr.appendChild(td);
    }
    return tr;
  }));
}

function frame() {
  try {
    drawArena();
    drawCommands();
    drawStatus();
  } catch (e) {
    view.errors.push(String(e));
    throw e;
  }
  requestAnimationFrame(frame);
}

connect();
requestAnimationFrame(frame);
