// Minimal live view: decodes the console's binary stream frames (docs/console.md) and draws them.
"use strict";

const token = new URLSearchParams(location.search).get("token") || "";
const canvas = document.getElementById("field");
const ctx = canvas.getContext("2d");
const text = (id, value) => { document.getElementById(id).textContent = value; };
let field = { length_m: 2.74, width_m: 1.525, goal_width_m: 0.5, goal_depth_m: 0.18 };
let frames = 0;
let lastRateAt = performance.now();

// Frame layout: "MF" | u8 version | u8 n_grids | u32 json_len | JSON | grids.
function decodeFrame(buffer) {
  const view = new DataView(buffer);
  if (view.getUint8(0) !== 0x4d || view.getUint8(1) !== 0x46) throw new Error("not a frame");
  const jsonLen = view.getUint32(4, true);
  const body = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 8, jsonLen)));
  return body;
}

function toPx(xMm, yMm) {
  const margin = 0.2;
  const scale = canvas.width / (field.length_m + 2 * margin);
  return [
    (xMm / 1000 + field.length_m / 2 + margin) * scale,
    (field.width_m / 2 + margin - yMm / 1000) * scale,
    scale,
  ];
}

function draw(body) {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const [x0, y0, scale] = toPx(-field.length_m * 500, field.width_m * 500);
  ctx.strokeStyle = "white";
  ctx.lineWidth = 2;
  ctx.strokeRect(x0, y0, field.length_m * scale, field.width_m * scale);
  ctx.beginPath();
  ctx.moveTo(x0 + field.length_m * scale / 2, y0);
  ctx.lineTo(x0 + field.length_m * scale / 2, y0 + field.width_m * scale);
  ctx.stroke();
  const world = body.world;
  const dot = (xMm, yMm, rM, colour) => {
    const [x, y] = toPx(xMm, yMm);
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.arc(x, y, rM * scale, 0, 2 * Math.PI);
    ctx.fill();
  };
  for (const [x, y] of world.opponents) dot(x, y, 0.075, "#2060dc");
  const targets = new Map();
  if (body.plan) for (const [id, cmd, tx, ty] of body.plan.robots) targets.set(id, [cmd, tx, ty]);
  for (const [id, x, y, thetaMrad] of world.home) {
    dot(x, y, 0.075, "#e6dc00");
    const [px, py] = toPx(x, y);
    const theta = thetaMrad / 1000;
    ctx.strokeStyle = "#fa50b4";
    ctx.beginPath();
    ctx.moveTo(px, py);
    ctx.lineTo(px + Math.cos(theta) * 0.09 * scale, py - Math.sin(theta) * 0.09 * scale);
    ctx.stroke();
    ctx.fillStyle = "black";
    ctx.fillText(String(id), px - 3, py + 4);
    const target = targets.get(id);
    if (target && target[0] !== "halt") {
      const [tx, ty] = toPx(target[1], target[2]);
      ctx.strokeStyle = target[0] === "kick" ? "#ff7800" : "rgba(255,255,255,0.6)";
      ctx.setLineDash([4, 4]);
      ctx.beginPath();
      ctx.moveTo(px, py);
      ctx.lineTo(tx, ty);
      ctx.stroke();
      ctx.setLineDash([]);
    }
  }
  if (world.ball) dot(world.ball[0], world.ball[1], 0.0214, "#ff7800");
}

function show(body) {
  frames += 1;
  const now = performance.now();
  if (now - lastRateAt >= 1000) {
    text("stream-rate", `${(frames * 1000 / (now - lastRateAt)).toFixed(1)} frames/s`);
    frames = 0;
    lastRateAt = now;
  }
  text("loop-rate", `${body.loop_hz} Hz, total p99 ${body.timings.total[2]} us`);
  text("run-state", body.sent ? body.state : `${body.state} (robots held)`);
  text("plan-mode", body.plan ? `${body.plan.mode}, kicker ${body.plan.kicker}` : "–");
  text("vision-status", `${body.vision.status}${body.vision.stale ? " (stale)" : ""}, ` +
    `${body.vision.home_seen} robots seen`);
  text("radio-status", `${body.radio.link_up ? "up" : "down"}, ${body.radio.frames_per_s} frames/s`);
  text("score", body.sim ? `${body.sim.score[0]} : ${body.sim.score[1]} (${body.sim.clock_s} s)` : "–");
  text("frame-seq", String(body.seq));
  draw(body);
}

function connect() {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${scheme}://${location.host}/ws/live`);
  ws.binaryType = "arraybuffer";
  ws.onopen = () => text("connection", "live");
  ws.onclose = (event) => {
    text("connection", `disconnected (${event.code}); retrying`);
    setTimeout(connect, 1000);
  };
  ws.onmessage = (event) => {
    if (typeof event.data === "string") {
      const message = JSON.parse(event.data);
      if (message.type === "hello") field = message.field;
      return;
    }
    show(decodeFrame(event.data));
  };
}

async function control(action) {
  const response = await fetch(`/api/match/${action}`, {
    method: "POST",
    headers: { Authorization: `Bearer ${token}` },
  });
  const body = await response.json();
  text("message", response.ok ? `${action}: ${body.state}` : `${action}: ${body.detail}`);
}

document.getElementById("halt").onclick = () => control("halt");
document.getElementById("start").onclick = () => control("start");
document.getElementById("pause").onclick = () => control("pause");
connect();
