// The health panel: per-stage timings against their budgets, loop and render rates, vision,
// radio and simulator status from the latest frame, the event list, and GET /api/health.

import { $, type Api, el } from "./api.js";
import type { MatchControls } from "./controls.js";
import type { FrameBody } from "./protocol.js";
import type { Health } from "./wire.gen.js";

const STAGES = ["capture", "vision", "plan", "radio", "record", "publish", "total"];
const MAX_EVENTS = 30;

export interface Rates {
  renderFps: number;
  streamFps: number;
  drawMs: number;
}

export function setText(id: string, text: string): void {
  const node = $(id);
  if (node.textContent !== text) node.textContent = text;
}

export function showRunState(state: string): void {
  const node = $("run-state");
  // Every frame calls this: touch the page only on a change (a write costs a style pass).
  if (node.dataset["state"] === state) return;
  node.textContent = state;
  node.dataset["state"] = state;
}

export function showHealth(frame: FrameBody, rates: Rates, lastFrameMs: number, controls: MatchControls, live: boolean): void {
  $("timings").replaceChildren(
    ...STAGES.filter((s) => frame.timings[s]).map((stage) => {
      const [last, p50, p99] = frame.timings[stage] ?? [0, 0, 0];
      const budget = stage === "total" ? 16667 : 5000;
      return el("tr", { "data-testid": `timing-${stage}`, class: p99 > budget ? "slow" : "" }, el("th", { text: stage }), el("td", { text: String(last) }), el("td", { text: String(p50) }), el("td", { text: String(p99) }));
    }),
    el("tr", { "data-testid": "timing-stream" }, el("th", { text: "stream" }), el("td", { text: `${rates.streamFps.toFixed(0)}/s` }), el("td", { text: `age ${(performance.now() - lastFrameMs).toFixed(0)} ms` }), el("td", { text: "" })),
  );
  const v = frame.vision;
  const r = frame.radio;
  const sim = frame.sim;
  const age_s = (performance.now() - lastFrameMs) / 1000;
  // Without the stream the last loop rate is history, not health: say how old it is.
  setText("loop-rate", live ? `${frame.loop_hz.toFixed(1)} Hz` : `unknown: no frame for ${age_s.toFixed(1)} s (last ${frame.loop_hz.toFixed(1)} Hz)`);
  $("loop-rate").dataset["ok"] = String(live);
  setText("render-fps", `${rates.renderFps.toFixed(0)} fps (${rates.drawMs.toFixed(1)} ms/draw)`);
  showRunState(live ? frame.state : "unknown");
  setText("plan-mode", frame.plan ? `${frame.plan.mode}, kicker ${frame.plan.kicker ?? "–"}, ${frame.plan.elapsed_us.toFixed(0)} µs` : "no plan");
  // Paused or halted, no fresh frames are expected: vision waiting is not a fault then.
  const expected = frame.state !== "running";
  const stale = v.stale ? (expected ? " (waiting: the match is " + frame.state + ")" : " (STALE: robots held)") : "";
  setText("vision-status", `${v.status}${stale}; seen ${v.home_seen} home, ball ${v.ball_seen ? "yes" : "no"}; ${v.frame_errors} bad frames`);
  $("vision-status").dataset["ok"] = String(!v.stale || expected);
  setText("radio-status", `${r.link_up ? "link up" : "LINK DOWN"}; ${r.frames_per_s.toFixed(0)} frames/s, ${r.frames_sent} sent, ${r.dropped_stale} stale dropped${r.last_error ? "; " + r.last_error : ""}${frame.sent ? "" : "; holding (HALT)"}`);
  $("radio-status").dataset["ok"] = String(r.link_up);
  setText("sim-status", sim ? `${sim.clock_s.toFixed(1)} s, score ${sim.score[0]}–${sim.score[1]}, ×${sim.speed}, ${sim.opponents}${sim.failed.length ? ", failed " + sim.failed.join(" ") : ""}${sim.holding ? ", referee holding" : ""}` : "no simulator");
  setText("frame-seq", String(frame.seq));
  if (sim) controls.show({ state: frame.state, coordination: frame.coordination, sim: { speed: sim.speed, opponents: sim.opponents, failed: sim.failed } });
}

export function showEvents(events: { kind: string; detail: string }[]): void {
  const list = $("events");
  for (const e of events) list.prepend(el("li", { text: `${new Date().toLocaleTimeString()} ${e.kind} ${e.detail}` }));
  while (list.children.length > MAX_EVENTS) list.lastElementChild?.remove();
}

export async function pollHealth(api: Api): Promise<void> {
  try {
    const h = await api.get<Health>("/api/health");
    const alarms = h.alarms?.length ? ` ALARM: ${h.alarms.join("; ")};` : "";
    setText("health-status", `${h.status};${alarms} ${h.stream_clients} viewers (${h.stream_lagging} lagging); ${h.loop_errors} loop errors`);
    $("health-status").dataset["ok"] = String(h.status === "ok");
  } catch (error) {
    setText("health-status", `unreachable: ${String(error)}`);
    $("health-status").dataset["ok"] = "false";
  }
}
