// What-if's A/B overlay on the field: the recorded targets (A, filled) and the re-planned ones
// (B, rings) side by side, joined where they differ, with the changed robots marked.

import type { ReplayHost, WhatIfFrame } from "./types.js";

export class AbOverlay {
  readonly canvas: HTMLCanvasElement;
  frame: WhatIfFrame | null = null;

  constructor(private readonly host: ReplayHost) {
    this.canvas = document.createElement("canvas");
    this.canvas.dataset["testid"] = "whatif-overlay";
    this.canvas.className = "whatif-overlay";
    this.canvas.hidden = true;
  }

  show(frame: WhatIfFrame | null): void {
    this.frame = frame;
    this.canvas.hidden = frame === null;
    this.canvas.dataset["changed"] = frame ? frame.changed_robots.join(",") : "";
    this.draw();
  }

  draw(): void {
    const field = this.host.fieldCanvas();
    if (!field || !this.frame) return;
    if (!this.canvas.isConnected) field.insertAdjacentElement("afterend", this.canvas);
    const c = this.canvas;
    c.width = field.width;
    c.height = field.height;
    c.style.left = `${field.offsetLeft}px`;
    c.style.top = `${field.offsetTop}px`;
    c.style.width = `${field.clientWidth}px`;
    c.style.height = `${field.clientHeight}px`;
    const ctx = c.getContext("2d");
    if (!ctx) return;
    ctx.clearRect(0, 0, c.width, c.height);
    const ratio = window.devicePixelRatio || 1;
    const radius = 7 * ratio;
    const after = new Map(this.frame.replanned.robots.map((r) => [r.id, r]));
    const changed = new Set(this.frame.changed_robots);
    ctx.font = `${11 * ratio}px sans-serif`;
    for (const a of this.frame.recorded.robots) {
      const pa = this.host.toCanvasPx(a.target.x, a.target.y);
      const b = after.get(a.id);
      const pb = b ? this.host.toCanvasPx(b.target.x, b.target.y) : null;
      if (!pa) continue;
      ctx.fillStyle = "rgba(21, 101, 192, 0.85)";
      ctx.beginPath();
      ctx.arc(pa[0], pa[1], radius * 0.7, 0, 2 * Math.PI);
      ctx.fill();
      ctx.fillText(`A${a.id}`, pa[0] + radius, pa[1] - radius);
      if (!pb) continue;
      ctx.strokeStyle = changed.has(a.id) ? "rgba(230, 81, 0, 0.95)" : "rgba(120, 120, 120, 0.8)";
      ctx.lineWidth = 2 * ratio;
      ctx.beginPath();
      ctx.arc(pb[0], pb[1], radius, 0, 2 * Math.PI);
      ctx.stroke();
      if (changed.has(a.id)) {
        ctx.setLineDash([4 * ratio, 3 * ratio]);
        ctx.beginPath();
        ctx.moveTo(pa[0], pa[1]);
        ctx.lineTo(pb[0], pb[1]);
        ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = "rgba(230, 81, 0, 1)";
        ctx.fillText(`B${a.id} ${b?.command ?? ""}`, pb[0] + radius, pb[1] + 2 * radius);
      }
    }
  }
}
