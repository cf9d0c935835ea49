// The dashboard: the panels (layout.ts) and the live stream (stream.ts) into the field view, its
// state marks and legend, the overlays, the hover probe, the robots and health; the weight, preset
// and match controls over the REST API; the keyboard (shortcuts.ts).

import { $, Api, feedback, takeToken } from "./api.js";
import { MatchControls } from "./controls.js";
import { FieldNav } from "./field_nav.js";
import { drawState, fieldState } from "./field_state.js";
import { FieldPainter } from "./field_view.js";
import { cellOf, type FieldSpec, toCanvas } from "./geometry.js";
import { pollHealth, showEvents, showHealth, showRunState } from "./health.js";
import { startLayout, registerPanel } from "./layout.js";
import { buildLegend, showColourBar } from "./legend.js";
import { Overlays, buildPicker } from "./overlays.js";
import { ParamsPanel, Presets } from "./params.js";
import { Probe } from "./probe.js";
import type { FrameBody, Grid, Hello, ParamSpec } from "./protocol.js";
import { mountReplay } from "./replay/panel.js";
import { RobotsPanel } from "./robots.js";
import { bindShortcuts } from "./shortcuts.js";
import { type ConnectionState, LIVE_PATH, LiveStream } from "./stream.js";
import { mountTune } from "./tune.js";
import type { DashboardInfo, Health, ReplayHello } from "./wire.gen.js";

/** The core panels; other modules (replay, tune) add theirs with registerPanel too. */
function registerCorePanels(): void {
  const body = (id: string): HTMLElement => $(`panel-${id}`);
  registerPanel({ id: "field", title: "Field", element: body("field"), phoneOrder: 0 });
  registerPanel({ id: "weights", title: "Weights", element: body("weights"), place: { near: "field", direction: "right" }, width_px: Math.min(470, Math.round(window.innerWidth * 0.36)) });
  registerPanel({ id: "match", title: "Match", element: body("match"), place: { near: "weights", direction: "above" }, height_px: 250, phoneOrder: 1 });
  registerPanel({ id: "health", title: "Health", element: body("health"), place: { near: "match", direction: "within" }, phoneOrder: 3 });
  registerPanel({ id: "log", title: "Log", element: body("log"), place: { near: "weights", direction: "below" }, height_px: 120 });
  registerPanel({ id: "overlays", title: "Overlays", element: body("overlays"), place: { near: "field", direction: "below" }, height_px: 250 });
  registerPanel({ id: "robots", title: "Robots", element: body("robots"), place: { near: "overlays", direction: "within" }, phoneOrder: 2 });
  registerPanel({ id: "probe", title: "Probe", element: body("probe"), place: { near: "overlays", direction: "right" }, width_px: 300 });
  registerPanel({ id: "replay", title: "Replay", element: body("replay"), place: { near: "overlays", direction: "within" }, phoneOrder: 4 });
  registerPanel({ id: "tune", title: "Tune", element: body("tune"), place: { near: "weights", direction: "within" } });
}

const api = new Api(takeToken());
let painter: FieldPainter | null = null;
let overlays: Overlays | null = null;
let nav: FieldNav | null = null;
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
  state: (): string => currentState().kind,
  /** Where a home robot of the latest frame is drawn on the page. */
  robotPoint: (id: number): [number, number] | null => {
    const robot = frame?.world.home.find((r) => r[0] === id);
    return robot ? stats.pagePoint(robot[1] / 1000, robot[2] / 1000) : null;
  },
  layout: (): string | null => layout.mode(),
};
(window as unknown as { __maps: typeof stats }).__maps = stats;

let hello: Hello | null = null;
let frame: FrameBody | null = null;
let lastFrameMs = 0;
let live = false;
let resettingSinceMs: number | null = null;
let dirty = true;
let streamCount = 0;
registerCorePanels();
const layout = startLayout($("layout"));
const panel = new ParamsPanel(api, $("params"), $("change-log"));
const controls = new MatchControls(api);
const presets = new Presets(api, $("preset-select") as HTMLSelectElement, (p: ParamSpec[]) => panel.update(p, true));
const probe = new Probe(api, $("probe"));
const robots = new RobotsPanel();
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
  streamFrom: (path) => {
    if (path !== null) layout.show("replay"); // a replay's controls in front while it plays
    stream.switchTo(path ?? (review ? null : LIVE_PATH));
  },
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
  live = state === "live";
  if (!live) {
    // The last state heard is history now: the header must not keep saying "running".
    showRunState("unknown");
  }
  dirty = true;
}

/** A reset shows as resetting until vision sees the new kick-off (or 5 s pass). Paused, the
 * console looks once at the new kick-off and vision cannot turn fresh until Start: that one
 * frame is the kick-off, drawn as paused. */
function resetting(now: number): boolean {
  if (resettingSinceMs === null) return false;
  const age = now - resettingSinceMs;
  const seen = frame !== null && (!frame.vision.stale || frame.state === "paused");
  if (age > 5000 || (seen && age > 300)) resettingSinceMs = null;
  return resettingSinceMs !== null;
}

function currentState(): ReturnType<typeof fieldState> {
  const now = performance.now();
  return fieldState(frame, live, (now - lastFrameMs) / 1000, resetting(now));
}

function onFrame(body: FrameBody, grids: Map<string, Grid>): void {
  frame = body;
  lastFrameMs = performance.now();
  streamCount++;
  stats.frames++;
  painter?.pushBall(body.world.ball);
  robots.track(body);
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
  if (body.events?.some((e) => e.kind === "reset")) {
    resettingSinceMs = performance.now();
    painter?.trail.splice(0); // the old ball's trail is of the match that was reset
  }
  if (body.events) showEvents(body.events);
  controls.setRobots(body.world.home.map((r) => r[0]));
  showRunState(body.state);
  dirty = true;
}

// --- set-up once the hello has come -----------------------------------------------------------

function setUp(h: Hello): void {
  const field: FieldSpec = h.field;
  const view = new FieldPainter($("field") as HTMLCanvasElement, field, true);
  painter = view;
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
  const inside = (x_m: number, y_m: number): boolean => Math.abs(x_m) <= field.length_m / 2 && Math.abs(y_m) <= field.width_m / 2;
  nav = new FieldNav(
    view,
    (p) => {
      if (probe.moveTo(p && inside(p[0], p[1]) ? cellOf(field, p[0], p[1]) : null)) dirty = true;
    },
    () => (dirty = true),
  );
  const move = nav;
  bindShortcuts({
    start: () => void controls.start(),
    pause: () => void controls.pause(),
    nextOverlay: () => layers.next(),
    flip: () => move.flip(),
    fit: () => move.fit(),
  });
}

// --- the render loop --------------------------------------------------------------------------

let windowStart = performance.now();
let lastSmallMs = 0;
let lastStateMs = 0;
let drawTotal = 0;
let drawCount = 0;
function render(now: number): void {
  // While the stream is down the view redraws 4 times a second: the frame's age keeps counting.
  if (!live && now - lastStateMs > 250) dirty = true;
  if (dirty && painter && overlays && painter.resize()) {
    const t0 = performance.now();
    const state = currentState();
    lastStateMs = now;
    painter.draw(frame, overlays.layers, overlays.active, probe.cell, state);
    nav?.draw();
    drawState(painter.context, state, frame?.plan?.mode ?? null, painter.ratio);
    // The small views and the tables follow at 2 Hz: they are for glancing, the main view is live.
    if (now - lastSmallMs > 500) {
      lastSmallMs = now;
      overlays.draw();
      const shown = overlays.activeLayer();
      showColourBar(shown?.visible ? shown : null, frame === null || (shown !== null && shown.grid === null && !overlays.late(shown.key)));
      if (frame) robots.show(frame);
    }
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
    if (frame) showHealth(frame, stats, lastFrameMs, controls, live);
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
  $("access").textContent = authorised ? "operator" : "read-only: open the link with ?token= that the console printed";
  $("access").title = authorised ? "the token was accepted: the controls are live" : "";
  $("access").dataset["ok"] = String(authorised);
  document.body.dataset["authorised"] = String(authorised);
  panel.setEnabled(authorised);
  controls.setEnabled(authorised);
  buildLegend();
  // The legend starts open where there is room for it beside a large field view.
  ($("legend-box") as HTMLDetailsElement).open = window.innerWidth >= 1400 && window.innerHeight >= 900;
  ($("param-search") as HTMLInputElement).addEventListener("input", (e) => panel.filter((e.target as HTMLInputElement).value));
  $("params-reset-all").addEventListener("click", () => void panel.resetAll());
  $("params-undo").addEventListener("click", () => void panel.undoReset());
  $("preset-save").addEventListener("click", () => void presets.save(($("preset-name") as HTMLInputElement).value.trim()));
  $("preset-load").addEventListener("click", () => void presets.load(($("preset-select") as HTMLSelectElement).value));
  $("layout-reset").addEventListener("click", () => {
    layout.reset();
    feedback("layout back to the default", true);
  });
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
  if (review) layout.show("replay"); // reviewing recordings: the list is what the page is for
  mountTune($("tune"), api);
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
