// The replay timeline: the recording's span with its events as markers and the cursor; a click
// or a drag seeks. Drawn on a canvas; the markers are also listed as data for tests and scripts.

import type { LoopEvent } from "./types.js";

const COLOURS: Record<string, string> = {
  goal_for: "#2e7d32",
  goal_against: "#c62828",
  free_ball: "#f9a825",
  lock: "#6a1b9a",
  halted: "#d32f2f",
  paused: "#757575",
  running: "#1565c0",
  failure: "#ad1457",
  params: "#00838f",
  bookmark: "#ff6f00",
  recorder_alarm: "#b71c1c",
};

export class Timeline {
  readonly canvas: HTMLCanvasElement;
  start_ns = 0;
  end_ns = 1;
  cursor_ns = 0;
  events: LoopEvent[] = [];
  onSeek: (t_ns: number) => void = () => undefined;
  private dragging = false;

  constructor(container: HTMLElement) {
    this.canvas = document.createElement("canvas");
    this.canvas.dataset["testid"] = "replay-timeline";
    this.canvas.className = "replay-timeline";
    this.canvas.height = 44;
    container.append(this.canvas);
    this.canvas.addEventListener("pointerdown", (e) => {
      this.dragging = true;
      this.canvas.setPointerCapture(e.pointerId);
      this.seekAt(e.clientX);
    });
    this.canvas.addEventListener("pointermove", (e) => {
      if (this.dragging) this.seekAt(e.clientX);
    });
    this.canvas.addEventListener("pointerup", () => (this.dragging = false));
  }

  set(start_ns: number, end_ns: number, events: LoopEvent[]): void {
    this.start_ns = start_ns;
    this.end_ns = Math.max(end_ns, start_ns + 1);
    this.events = events;
    this.canvas.dataset["start"] = String(start_ns);
    this.canvas.dataset["end"] = String(end_ns);
    this.canvas.dataset["markers"] = String(events.length);
    this.draw();
  }

  setCursor(t_ns: number): void {
    this.cursor_ns = t_ns;
    this.canvas.dataset["cursor"] = String(t_ns);
    this.draw();
  }

  /** Where on the page (client x) a log time is, for tests and scripts. */
  clientX(t_ns: number): number {
    const rect = this.canvas.getBoundingClientRect();
    return rect.left + ((t_ns - this.start_ns) / (this.end_ns - this.start_ns)) * rect.width;
  }

  private seekAt(clientX: number): void {
    const rect = this.canvas.getBoundingClientRect();
    const f = Math.min(Math.max((clientX - rect.left) / rect.width, 0), 1);
    this.onSeek(Math.round(this.start_ns + f * (this.end_ns - this.start_ns)));
  }

  draw(): void {
    const c = this.canvas;
    const width = Math.max(c.clientWidth, 100);
    if (c.width !== width) c.width = width;
    const ctx = c.getContext("2d");
    if (!ctx) return;
    const span = this.end_ns - this.start_ns;
    const x = (t: number): number => ((t - this.start_ns) / span) * c.width;
    ctx.clearRect(0, 0, c.width, c.height);
    ctx.fillStyle = "#e0e0e0";
    ctx.fillRect(0, 18, c.width, 8);
    ctx.fillStyle = "#90caf9";
    ctx.fillRect(0, 18, x(this.cursor_ns), 8);
    for (const e of this.events) {
      ctx.fillStyle = COLOURS[e.kind] ?? "#424242";
      ctx.fillRect(Math.round(x(e.t_ns)) - 1, 6, 3, 32);
    }
    ctx.fillStyle = "#000";
    ctx.fillRect(Math.round(x(this.cursor_ns)) - 1, 0, 2, c.height);
  }
}
