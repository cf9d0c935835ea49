// The dashboard: the live stream (stream.ts) into the field view and overlays, the hover probe
// (probe.ts), health and timing (health.ts); the weight, preset and match controls over the REST API.

import { $, Api, feedback, takeToken } from "./api.js";
import { MatchControls } from "./controls.js";
import { FieldPainter } from "./field_view.js";
import { cellOf, type FieldSpec, toCanvas, toField } from "./geometry.js";
import { pollHealth, showEvents, showHealth, showRunState } from "./health.js";
import { Overlays, buildPicker } from "./overlays.js";
import { ParamsPanel, Presets } from "./params.js";
import { Probe } from "./probe.js";
import type { FrameBody, Grid, Hello, ParamSpec } from "./protocol.js";
import { mountReplay } from "./replay/panel.js";
import { type ConnectionState, LIVE_PATH, LiveStream } from "./stream.js";
import type { DashboardInfo, Health, ReplayHello } from "./wire.gen.js";

const api = new Api(takeToken());
const stats = {
  renderFps: 0,
  streamFps: 0,
  frames: 0,
  draws: 0,
  drawMs: 0,
  /** Where a field point is on the page (for tests and operators' scripts). */
  pagePoint: (x_m: number, y_m: number): [number, number] | null => {
    if (!painter) return null;
    const ratio = window.devicePixelRatio || 1;
    const rect = painter.canvas.getBoundingClientRect();
    const [x, y] = toCanvas(painter.view, x_m, y_m);
    return [rect.left + x / ratio, rect.top + y / ratio];
  },
  chosen: (key: string): [number, number] | null => overlays?.layers.find((l) => l.key === key)?.chosen ?? null,
};
(window as unknown as { __maps: typeof stats }).__maps = stats;

let hello: Hello | null = null;
let frame: FrameBody | null = null;
let lastFrameMs = 0;
let painter: FieldPainter | null = null;
let overlays: Overlays | null = null;
let dirty = true;
let streamCount = 0;
const panel = new ParamsPanel(api, $("params"), $("change-log"));
const controls = new MatchControls(api);
const presets = new Presets(api, $("preset-select") as HTMLSelectElement, (p: ParamSpec[]) => panel.update(p, true));
const probe = new Probe(api, $("probe"));
let review = false;
const stream = new LiveStream({
  hello: (h) => {
    const first = hello === null;
    hello = h;
    if (first) setUp(h);
    if ("replay" in h) replay.onHello(h as ReplayHello);
  },
  frame: onFrame,
  connection: setConnection,
  replay: (status) => replay.onStatus(status),
});
// Replay feeds this page's one renderer: its stream sends the live frames' format.
const replay = mountReplay($("replay"), {
  api,
  streamFrom: (path) => stream.switchTo(path ?? (review ? null : LIVE_PATH)),
  send: (message) => stream.send(message),
  fieldCanvas: () => painter?.canvas ?? null,
  toCanvasPx: (x_m, y_m) => (painter ? toCanvas(painter.view, x_m, y_m) : null),
  live: () => !review,
  feedback,
});
// In replay the probe's exact values are the replayed tick's, not the live one's.
probe.detailUrl = (key) => replay.fieldsUrl(key) ?? `/api/fields?key=${encodeURIComponent(key)}`;

function setConnection(text: string, state: ConnectionState): void {
  const node = $("connection");
  node.textContent = text;
  node.dataset["state"] = state;
}

function onFrame(body: FrameBody, grids: Map<string, Grid>): void {
  frame = body;
  lastFrameMs = performance.now();
  streamCount++;
  stats.frames++;
  painter?.pushBall(body.world.ball);
  if (overlays) {
    for (const layer of overlays.layers) {
      const grid = grids.get(layer.key);
      if (grid) {
        layer.grid = grid; // a frame without it (paused, halted) keeps the last one
        layer.chosen = body.chosen?.[layer.key] ?? null;
      }
    }
  }
  replay.onFrame(body);
  if (body.events?.some((e) => e.kind === "params") && stream.path === LIVE_PATH) void panel.poll();
  if (body.events) showEvents(body.events);
  controls.setRobots(body.world.home.map((r) => r[0]));
  showRunState(body.state);
  dirty = true;
}

// --- set-up once the hello has come -----------------------------------------------------------

function setUp(h: Hello): void {
  const field: FieldSpec = h.field;
  painter = new FieldPainter($("field") as HTMLCanvasElement, field);
  const layers = new Overlays($("layers"), field);
  overlays = layers;
  layers.onChange = () => {
    stream.subscribe(layers.keys());
    probe.forget();
    dirty = true;
  };
  probe.attach(field, layers);
  panel.build(h.params);
  const pick = buildPicker(h, $("field-kind") as HTMLSelectElement, $("field-robot") as HTMLSelectElement, $("field-element") as HTMLSelectElement);
  $("add-layer").addEventListener("click", () => {
    if (!layers.add(pick())) feedback("at most 8 overlays: remove one first", false);
  });
  layers.add("kick_to");
  probe.show();
  const canvas = painter.canvas;
  canvas.addEventListener("mousemove", (event) => {
    if (!painter) return;
    const ratio = window.devicePixelRatio || 1;
    const rect = canvas.getBoundingClientRect();
    const [x_m, y_m] = toField(painter.view, (event.clientX - rect.left) * ratio, (event.clientY - rect.top) * ratio);
    const inside = Math.abs(x_m) <= field.length_m / 2 && Math.abs(y_m) <= field.width_m / 2;
    if (probe.moveTo(inside ? cellOf(field, x_m, y_m) : null)) dirty = true;
  });
  canvas.addEventListener("mouseleave", () => {
    probe.moveTo(null);
    dirty = true;
  });
}

// --- the render loop --------------------------------------------------------------------------

let windowStart = performance.now();
let drawTotal = 0;
let drawCount = 0;
function render(now: number): void {
  if (dirty && painter && overlays) {
    const t0 = performance.now();
    painter.resize();
    painter.draw(frame, overlays.layers, overlays.active, probe.cell, true);
    // The small views follow at a quarter of the rate: they are for glancing, the main view is live.
    if (stats.draws % 4 === 0) overlays.draw(frame);
    drawTotal += performance.now() - t0;
    drawCount++;
    stats.draws++;
    dirty = false;
  }
  if (now - windowStart >= 1000) {
    const seconds = (now - windowStart) / 1000;
    stats.renderFps = drawCount / seconds;
    stats.streamFps = streamCount / seconds;
    stats.drawMs = drawCount ? drawTotal / drawCount : 0;
    drawCount = streamCount = drawTotal = 0;
    windowStart = now;
    if (frame) showHealth(frame, stats, lastFrameMs, controls);
    if (probe.cell) probe.show();
  }
  requestAnimationFrame(render);
}

// --- start ------------------------------------------------------------------------------------

async function start(): Promise<void> {
  let authorised = false;
  if (api.token) {
    try {
      await api.get("/api/session");
      authorised = true;
    } catch {
      feedback("the token in the link is wrong: the controls are read-only", false);
    }
  }
  $("access").textContent = authorised ? "operator (token accepted)" : "read-only: open the link with ?token= that the console printed";
  $("access").dataset["ok"] = String(authorised);
  document.body.dataset["authorised"] = String(authorised);
  panel.setEnabled(authorised);
  controls.setEnabled(authorised);
  ($("param-search") as HTMLInputElement).addEventListener("input", (e) => panel.filter((e.target as HTMLInputElement).value));
  $("params-reset-all").addEventListener("click", () => void panel.resetAll());
  $("preset-save").addEventListener("click", () => void presets.save(($("preset-name") as HTMLInputElement).value.trim()));
  $("preset-load").addEventListener("click", () => void presets.load(($("preset-select") as HTMLSelectElement).value));
  window.addEventListener("resize", () => (dirty = true));
  try {
    const info = await api.get<DashboardInfo>("/api/dashboard");
    controls.setOpponents(info.opponents);
    const link = $("viser-link") as HTMLAnchorElement;
    if (info.viser_url) {
      link.href = info.viser_url;
      link.textContent = "3D view ↗";
    } else {
      link.textContent = "3D view off";
      link.removeAttribute("href");
    }
    await presets.refresh();
  } catch (error) {
    feedback(`could not read the dashboard settings: ${String(error)}`, false);
  }
  try {
    review = (await api.get<Health>("/api/health")).mode === "review";
  } catch {
    review = false;
  }
  document.body.dataset["mode"] = review ? "review" : "live";
  if (!replay.openFromUrl()) {
    if (review) stream.switchTo(null);
    else stream.connect();
  }
  void panel.poll();
  void pollHealth(api);
  window.setInterval(() => void panel.poll(), 1000);
  window.setInterval(() => void pollHealth(api), 2000);
  requestAnimationFrame(render);
}

void start();
