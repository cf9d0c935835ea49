// What the field view must say about the match beyond positions: each robot's health (the
// planner's, or the simulator's failed list), and the run state (running, paused, resetting,
// halted, or the stream gone) as a banner and a veil. The marks' colours live here once, so the
// legend and the painter cannot disagree.

import type { FrameBody } from "./protocol.js";

export const MARK = {
  home: "#f5cf00",
  opponent: "#2f6fe0",
  ball: "#ff7a00",
  heading: "#d0207a",
  goto: "rgb(140,230,255)",
  kick: "#ff4040",
  chosen: "#ff3df2",
  probe: "#ffffff",
  failed: "#ff1f1f",
  failedFill: "#6e6e6e",
  unhealthy: "#ff8c00",
  halted: "#e0102a",
  paused: "#ffb000",
  resetting: "#00c8ff",
  disconnected: "#9aa4ae",
} as const;

export type FieldStateKind = "running" | "paused" | "resetting" | "halted" | "disconnected";

export interface FieldState {
  kind: FieldStateKind;
  /** Seconds since the last frame (shown when disconnected). */
  age_s: number;
}

/** The state to draw: the stream's absence first, then HALT, then a reset waiting for vision. */
export function fieldState(frame: FrameBody | null, live: boolean, age_s: number, resetting: boolean): FieldState {
  if (!live || frame === null) return { kind: "disconnected", age_s };
  if (frame.state === "halted") return { kind: "halted", age_s };
  if (resetting) return { kind: "resetting", age_s };
  if (frame.state === "paused") return { kind: "paused", age_s };
  return { kind: "running", age_s };
}

/** Each home robot's health: the plan's own (when the planner reports it), else the simulator's
 * failed list; "ok" for the rest. */
export function robotHealth(frame: FrameBody): Map<number, string> {
  const health = new Map<number, string>();
  for (const [id] of frame.world.home) health.set(id, "ok");
  for (const robot of frame.plan?.robots ?? []) {
    const given = planHealth(robot);
    if (given) health.set(robot[0], given);
  }
  for (const id of frame.sim?.failed ?? []) if ((health.get(id) ?? "ok") === "ok") health.set(id, "failed");
  return health;
}

/** A plan robot's health, in the tuple form (a fifth element) or as an object's field. */
function planHealth(robot: unknown): string | null {
  if (Array.isArray(robot)) return typeof robot[4] === "string" ? robot[4] : null;
  if (robot && typeof robot === "object" && "health" in robot) {
    const value = (robot as { health: unknown }).health;
    return typeof value === "string" ? value : null;
  }
  return null;
}

const BANNER: Record<Exclude<FieldStateKind, "running">, [string, string]> = {
  halted: [MARK.halted, "HALTED: nothing is sent to the robots (Start resumes)"],
  paused: [MARK.paused, "PAUSED: the simulator is frozen"],
  resetting: [MARK.resetting, "RESETTING: waiting for vision to see the new kick-off (paused: Start shows it)"],
  disconnected: [MARK.disconnected, "DISCONNECTED"],
};

/** The banner across the top (and the frame round the view) for a state that is not running;
 * the mode tag for one that is. Disconnected also dims the whole view. */
export function drawState(ctx: CanvasRenderingContext2D, state: FieldState, mode: string | null, ratio: number): void {
  const { width, height } = ctx.canvas;
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  const size = Math.max(11, Math.min(16, width / ratio / 45)) * ratio;
  ctx.font = `bold ${Math.round(size)}px system-ui, sans-serif`;
  ctx.textBaseline = "middle";
  if (state.kind === "running") {
    const text = (mode ?? "—").toUpperCase();
    ctx.textAlign = "left";
    ctx.fillStyle = "rgba(0,0,0,0.6)";
    ctx.fillRect(6 * ratio, 4 * ratio, ctx.measureText(text).width + 14 * ratio, size * 1.6);
    ctx.fillStyle = mode === "attack" ? "#ff7f50" : "#35b0ff"; // not the paused amber
    ctx.fillText(text, 13 * ratio, 4 * ratio + size * 0.8);
    return;
  }
  if (state.kind === "disconnected") {
    ctx.fillStyle = "rgba(13,17,23,0.68)";
    ctx.fillRect(0, 0, width, height);
  }
  const [colour, label] = BANNER[state.kind];
  const text = state.kind === "disconnected" ? `${label}: last frame ${formatAge(state.age_s)} ago` : label;
  const band = size * 2;
  ctx.fillStyle = colour;
  ctx.fillRect(0, 0, width, band);
  ctx.lineWidth = 5 * ratio;
  ctx.strokeStyle = colour;
  ctx.strokeRect(2.5 * ratio, 2.5 * ratio, width - 5 * ratio, height - 5 * ratio);
  ctx.fillStyle = state.kind === "halted" ? "#fff" : "#000";
  ctx.textAlign = "center";
  ctx.fillText(text, width / 2, band / 2, width - 10 * ratio);
}

export function formatAge(age_s: number): string {
  if (!Number.isFinite(age_s)) return "∞";
  if (age_s < 60) return `${age_s.toFixed(1)} s`;
  return `${Math.floor(age_s / 60)} min ${Math.round(age_s % 60)} s`;
}
