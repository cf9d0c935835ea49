// The dashboard: the live stream (with automatic reconnect) into the field view, overlays,
// hover probe, health and timing; the weight, preset and match controls over the REST API.

import { $, Api, el, feedback, takeToken } from "./api.js";
import { MatchControls } from "./controls.js";
import { FieldPainter } from "./field_view.js";
import { cellOf, type FieldSpec, toCanvas, toField } from "./geometry.js";
import { Overlays, buildPicker } from "./overlays.js";
import { ParamsPanel, Presets } from "./params.js";
import { type FrameBody, type Hello, type ParamSpec, decodeFrame, parseKey } from "./protocol.js";

interface FieldDetail {
  key: string;
  seq: number;
  chosen: [number, number] | null;
  total: number[][];
  elements: Record<string, number[][]>;
  fetched_ms: number;
}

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
let socket: WebSocket | null = null;
let probeCell: [number, number] | null = null;
let detail: FieldDetail | null = null;
let detailPending = false;
let dirty = true;
const panel = new ParamsPanel(api, $("params"), $("change-log"));
const controls = new MatchControls(api);
const presets = new Presets(api, $("preset-select") as HTMLSelectElement, (p: ParamSpec[]) => panel.update(p, true));

function setConnection(text: string, state: "live" | "down" | "connecting"): void {
  const node = $("connection");
  node.textContent = text;
  node.dataset["state"] = state;
}

// --- the stream -----------------------------------------------------------------------------

let retryMs = 250;
function connect(): void {
  const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws/live`;
  setConnection("connecting…", "connecting");
  const ws = new WebSocket(url);
  ws.binaryType = "arraybuffer";
  socket = ws;
  ws.onopen = () => {
    retryMs = 250;
  };
  ws.onmessage = (event: MessageEvent) => {
    if (typeof event.data === "string") onText(JSON.parse(event.data) as Record<string, unknown>);
    else onFrame(event.data as ArrayBuffer);
  };
  ws.onclose = () => {
    socket = null;
    const wait = retryMs;
    retryMs = Math.min(retryMs * 2, 3000);
    setConnection(`disconnected: reconnecting in ${(wait / 1000).toFixed(1)} s`, "down");
    window.setTimeout(connect, wait);
  };
}

function subscribe(): void {
  if (socket?.readyState === WebSocket.OPEN && overlays) {
    socket.send(JSON.stringify({ type: "subscribe", fields: overlays.keys() }));
  }
}

function onText(message: Record<string, unknown>): void {
  if (message["type"] === "hello") {
    const first = hello === null;
    hello = message as unknown as Hello;
    setConnection("live", "live");
    if (first) setUp(hello);
    subscribe();
  } else if (message["type"] === "subscribed") {
    const rejected = message["rejected"] as Record<string, string>;
    for (const [key, why] of Object.entries(rejected)) feedback(`overlay ${key} refused: ${why}`, false);
  } else if (message["type"] === "error") {
    feedback(`stream: ${String(message["message"])}`, false);
  }
}

let streamCount = 0;
function onFrame(data: ArrayBuffer): void {
  let decoded;
  try {
    decoded = decodeFrame(data);
  } catch (error) {
    feedback(`a bad stream frame: ${String(error)}`, false);
    return;
  }
  frame = decoded.body;
  lastFrameMs = performance.now();
  streamCount++;
  stats.frames++;
  painter?.pushBall(frame.world.ball);
  if (overlays) {
    for (const layer of overlays.layers) {
      const grid = decoded.grids.get(layer.key);
      if (grid) {
        layer.grid = grid; // a frame without it (paused, halted) keeps the last one
        layer.chosen = frame.chosen?.[layer.key] ?? null;
      }
    }
  }
  if (frame.events?.some((e) => e.kind === "params")) void panel.poll();
  if (frame.events) showEvents(frame.events);
  controls.setRobots(frame.world.home.map((r) => r[0]));
  setText("run-state", frame.state);
  $("run-state").dataset["state"] = frame.state;
  dirty = true;
}

// --- set-up once the hello has come -----------------------------------------------------------

function setUp(h: Hello): void {
  const field: FieldSpec = h.field;
  painter = new FieldPainter($("field") as HTMLCanvasElement, field);
  overlays = new Overlays($("layers"), field);
  overlays.onChange = () => {
    subscribe();
    detail = null;
    dirty = true;
  };
  panel.build(h.params);
  const pick = buildPicker(h, $("field-kind") as HTMLSelectElement, $("field-robot") as HTMLSelectElement, $("field-element") as HTMLSelectElement);
  $("add-layer").addEventListener("click", () => {
    if (!overlays?.add(pick())) feedback("at most 8 overlays: remove one first", false);
  });
  overlays.add("kick_to");
  showProbe();
  const canvas = painter.canvas;
  canvas.addEventListener("mousemove", (event) => {
    if (!painter) return;
    const ratio = window.devicePixelRatio || 1;
    const rect = canvas.getBoundingClientRect();
    const [x_m, y_m] = toField(painter.view, (event.clientX - rect.left) * ratio, (event.clientY - rect.top) * ratio);
    const inside = Math.abs(x_m) <= field.length_m / 2 && Math.abs(y_m) <= field.width_m / 2;
    const cell = inside ? cellOf(field, x_m, y_m) : null;
    if (cell?.[0] !== probeCell?.[0] || cell?.[1] !== probeCell?.[1]) {
      probeCell = cell;
      dirty = true;
      showProbe();
    }
  });
  canvas.addEventListener("mouseleave", () => {
    probeCell = null;
    dirty = true;
    showProbe();
  });
}

// --- hover probe ------------------------------------------------------------------------------

function baseKey(key: string): string {
  return key.split(":")[0] ?? key;
}

async function fetchDetail(key: string): Promise<void> {
  if (detailPending) return;
  detailPending = true;
  try {
    const out = await api.get<Omit<FieldDetail, "fetched_ms">>(`/api/fields?key=${encodeURIComponent(baseKey(key))}`);
    detail = { ...out, fetched_ms: performance.now() };
  } catch {
    detail = null;
  } finally {
    detailPending = false;
    showProbe();
  }
}

function fmt(value: number | undefined): string {
  return value === undefined ? "–" : value.toFixed(2);
}

function showProbe(): void {
  const box = $("probe");
  if (!probeCell || !hello || !overlays) {
    box.replaceChildren(el("span", { class: "hint", text: "hover the field: the value at a cell and what each element adds" }));
    return;
  }
  const [iy, ix] = probeCell;
  const f = hello.field;
  const cx = -f.length_m / 2 + (ix + 0.5) * (f.length_m / f.nx);
  const cy = -f.width_m / 2 + (iy + 0.5) * (f.width_m / f.ny);
  const rows: HTMLElement[] = [
    el("div", { "data-testid": "probe-cell", "data-iy": String(iy), "data-ix": String(ix), text: `cell [${iy}, ${ix}] at (${cx.toFixed(3)}, ${cy.toFixed(3)}) m` }),
  ];
  for (const layer of overlays.layers) {
    if (!layer.grid) continue;
    const value = layer.grid.values[iy * layer.grid.nx + ix];
    const half = (layer.grid.hi - layer.grid.lo) / 510;
    rows.push(
      el("div", { class: layer.key === overlays.active ? "probe-row active" : "probe-row", "data-testid": `probe-value-${layer.key}`, "data-value": String(value) },
        el("span", { class: "swatch", style: `background:${layer.colour}` }),
        el("span", { text: layer.key }),
        el("b", { text: `${fmt(value)} ±${half.toFixed(2)}` })),
    );
  }
  const active = overlays.active;
  if (active) {
    const base = baseKey(active);
    const fresh = detail && detail.key === base && performance.now() - detail.fetched_ms < 500;
    if (!fresh) void fetchDetail(active);
    if (detail && detail.key === base) {
      const parsed = parseKey(active);
      rows.push(el("div", { class: "probe-head", text: `${base} by element (tick ${detail.seq}):` }));
      for (const [name, grid] of Object.entries(detail.elements)) {
        const mark = parsed.element === name ? " ◀" : "";
        rows.push(el("div", { class: "probe-row", "data-testid": `probe-element-${name}`, "data-value": String(grid[iy]?.[ix]) }, el("span", { text: name + mark }), el("b", { text: fmt(grid[iy]?.[ix]) })));
      }
      rows.push(el("div", { class: "probe-row total", "data-testid": "probe-total", "data-value": String(detail.total[iy]?.[ix]) }, el("span", { text: "total" }), el("b", { text: fmt(detail.total[iy]?.[ix]) })));
    }
  }
  box.replaceChildren(...rows);
}

// --- health -------------------------------------------------------------------------------------

const STAGES = ["capture", "vision", "plan", "radio", "record", "publish", "total"];

function showHealth(): void {
  if (!frame) return;
  const body = $("timings");
  body.replaceChildren(
    ...STAGES.filter((s) => frame?.timings[s]).map((stage) => {
      const [last, p50, p99] = frame?.timings[stage] ?? [0, 0, 0];
      const budget = stage === "total" ? 16667 : 5000;
      return el("tr", { "data-testid": `timing-${stage}`, class: p99 > budget ? "slow" : "" }, el("th", { text: stage }), el("td", { text: String(last) }), el("td", { text: String(p50) }), el("td", { text: String(p99) }));
    }),
    el("tr", { "data-testid": "timing-stream" }, el("th", { text: "stream" }), el("td", { text: `${stats.streamFps.toFixed(0)}/s` }), el("td", { text: `age ${(performance.now() - lastFrameMs).toFixed(0)} ms` }), el("td", { text: "" })),
  );
  const v = frame.vision;
  const r = frame.radio;
  const sim = frame.sim;
  setText("loop-rate", `${frame.loop_hz.toFixed(1)} Hz`);
  setText("render-fps", `${stats.renderFps.toFixed(0)} fps (${stats.drawMs.toFixed(1)} ms/draw)`);
  setText("run-state", frame.state);
  $("run-state").dataset["state"] = frame.state;
  setText("plan-mode", frame.plan ? `${frame.plan.mode}, kicker ${frame.plan.kicker ?? "–"}, ${frame.plan.elapsed_us.toFixed(0)} µs` : "no plan");
  setText("vision-status", `${v.status}${v.stale ? " (STALE: robots held)" : ""}; seen ${v.home_seen} home, ball ${v.ball_seen ? "yes" : "no"}; ${String(v["frame_errors"] ?? 0)} bad frames`);
  $("vision-status").dataset["ok"] = String(!v.stale);
  setText("radio-status", `${r.link_up ? "link up" : "LINK DOWN"}; ${r.frames_per_s.toFixed(0)} frames/s, ${r.frames_sent} sent, ${r.dropped_stale} stale dropped${r.last_error ? "; " + r.last_error : ""}${frame.sent ? "" : "; holding (HALT)"}`);
  $("radio-status").dataset["ok"] = String(r.link_up);
  setText("sim-status", sim ? `${sim.clock_s.toFixed(1)} s, score ${sim.score[0]}–${sim.score[1]}, ×${sim.speed}, ${sim.opponents}${sim.failed.length ? ", failed " + sim.failed.join(" ") : ""}${sim.holding ? ", referee holding" : ""}` : "no simulator");
  setText("frame-seq", String(frame.seq));
  if (sim) controls.show({ state: frame.state, coordination: frame.coordination, sim: { speed: sim.speed, opponents: sim.opponents, failed: sim.failed } });
}

function setText(id: string, text: string): void {
  const node = $(id);
  if (node.textContent !== text) node.textContent = text;
}

function showEvents(events: { kind: string; detail: string }[]): void {
  const list = $("events");
  for (const e of events) list.prepend(el("li", { text: `${new Date().toLocaleTimeString()} ${e.kind} ${e.detail}` }));
  while (list.children.length > 30) list.lastElementChild?.remove();
}

async function pollHealth(): Promise<void> {
  try {
    const h = await api.get<{ status: string; stream_clients: number; stream_lagging: number; loop_errors: number }>("/api/health");
    setText("health-status", `${h.status}; ${h.stream_clients} viewers (${h.stream_lagging} lagging); ${h.loop_errors} loop errors`);
    $("health-status").dataset["ok"] = String(h.status === "ok");
  } catch (error) {
    setText("health-status", `unreachable: ${String(error)}`);
    $("health-status").dataset["ok"] = "false";
  }
}

// --- the render loop --------------------------------------------------------------------------

let rafCount = 0;
let windowStart = performance.now();
let drawTotal = 0;
let drawCount = 0;
function render(now: number): void {
  rafCount++;
  if (dirty && painter && overlays) {
    const t0 = performance.now();
    painter.resize();
    painter.draw(frame, overlays.layers, overlays.active, probeCell, true);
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
    rafCount = drawCount = streamCount = drawTotal = 0;
    windowStart = now;
    showHealth();
    if (probeCell) showProbe();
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
    const info = await api.get<{ opponents: string[]; viser_url: string | null }>("/api/dashboard");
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
  connect();
  void panel.poll();
  void pollHealth();
  window.setInterval(() => void panel.poll(), 1000);
  window.setInterval(() => void pollHealth(), 2000);
  requestAnimationFrame(render);
}

void start();
