// The field view: the field to scale, the working-field overlays (heat map + d3-contour lines +
// the chosen cell), the robots with their commands, the ball with its trail. Canvas 2D.

import { contours } from "d3-contour";
import { type FieldSpec, type View, fitView, toCanvas } from "./geometry.js";
import type { FrameBody, Grid } from "./protocol.js";

export interface Layer {
  key: string;
  colour: string;
  visible: boolean;
  grid: Grid | null;
  chosen: [number, number] | null;
}

const ROBOT_RADIUS_M = 0.075;
const BALL_RADIUS_M = 0.0214;
const TRAIL = 45;
const CONTOUR_LEVELS = 10;

// A perceptual ramp (viridis, 9 stops): low (attractive) dark blue, high (repulsive) yellow.
const RAMP: [number, number, number][] = [
  [68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
  [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37],
];

export function rampColour(t: number): [number, number, number] {
  const x = Math.min(Math.max(t, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(x), RAMP.length - 2);
  const f = x - i;
  const a = RAMP[i] ?? [0, 0, 0];
  const b = RAMP[i + 1] ?? a;
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}

export class FieldPainter {
  readonly canvas: HTMLCanvasElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly cells = document.createElement("canvas");
  private readonly contourCache = new Map<Grid, [number, number][][][]>();
  view: View = { scale_px_per_m: 1, origin_x_px: 0, origin_y_px: 0 };
  field: FieldSpec;
  trail: [number, number][] = [];

  constructor(canvas: HTMLCanvasElement, field: FieldSpec) {
    this.canvas = canvas;
    const ctx = canvas.getContext("2d");
    if (!ctx) throw new Error("this browser has no 2D canvas");
    this.ctx = ctx;
    this.field = field;
  }

  /** Match the canvas to its box (and the screen's pixel ratio); the field refits. */
  resize(): void {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.canvas.clientHeight * ratio));
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    this.view = fitView(this.field, width, height, Math.round(14 * ratio));
  }

  pushBall(ball: [number, number] | null): void {
    if (ball === null) return;
    const last = this.trail[this.trail.length - 1];
    if (last && last[0] === ball[0] && last[1] === ball[1]) return;
    this.trail.push(ball);
    if (this.trail.length > TRAIL) this.trail.shift();
  }

  draw(frame: FrameBody | null, layers: Layer[], active: string | null, probe: [number, number] | null, detail: boolean): void {
    const { ctx } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#11161c";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    this.drawPitch();
    const activeLayer = layers.find((l) => l.key === active && l.visible && l.grid) ?? null;
    if (activeLayer?.grid) this.drawHeat(activeLayer.grid, detail ? 0.82 : 0.9);
    for (const layer of layers) {
      if (!layer.visible || !layer.grid) continue;
      const isActive = layer === activeLayer;
      this.drawContours(layer.grid, isActive ? "rgba(255,255,255,0.55)" : layer.colour, isActive ? 1 : 1.6);
      if (layer.chosen) this.drawChosen(layer.chosen, isActive ? "#ff3df2" : layer.colour);
    }
    this.drawLines();
    if (probe) this.drawProbe(probe);
    if (frame) this.drawPlay(frame, detail);
  }

  private px(m: number): number {
    return m * this.view.scale_px_per_m;
  }

  private cellRect(iy: number, ix: number): [number, number, number, number] {
    const f = this.field;
    const cw = f.length_m / f.nx;
    const ch = f.width_m / f.ny;
    const [x, y] = toCanvas(this.view, -f.length_m / 2 + ix * cw, -f.width_m / 2 + (iy + 1) * ch);
    return [x, y, this.px(cw), this.px(ch)];
  }

  private drawPitch(): void {
    const { ctx, field: f } = this;
    const [x0, y0] = toCanvas(this.view, -f.length_m / 2, f.width_m / 2);
    ctx.fillStyle = "#1f6b35";
    ctx.fillRect(x0, y0, this.px(f.length_m), this.px(f.width_m));
    for (const [side, colour] of [[-1, "#e6c200"], [1, "#2f6fe0"]] as const) {
      const gx = side < 0 ? -f.length_m / 2 - f.goal_depth_m : f.length_m / 2;
      const [gx0, gy0] = toCanvas(this.view, gx, f.goal_width_m / 2);
      ctx.fillStyle = colour;
      ctx.globalAlpha = 0.35;
      ctx.fillRect(gx0, gy0, this.px(f.goal_depth_m), this.px(f.goal_width_m));
      ctx.globalAlpha = 1;
    }
  }

  /** Walls, goal mouths, centre line and circle: drawn over the heat map so they stay visible. */
  private drawLines(): void {
    const { ctx, field: f } = this;
    const [x0, y0] = toCanvas(this.view, -f.length_m / 2, f.width_m / 2);
    ctx.lineWidth = Math.max(2, this.px(0.012));
    ctx.strokeStyle = "rgba(255,255,255,0.9)";
    ctx.strokeRect(x0, y0, this.px(f.length_m), this.px(f.width_m));
    ctx.lineWidth = Math.max(1, this.px(0.006));
    ctx.strokeStyle = "rgba(255,255,255,0.45)";
    ctx.beginPath();
    const [cx, cy] = toCanvas(this.view, 0, 0);
    ctx.moveTo(cx, y0);
    ctx.lineTo(cx, y0 + this.px(f.width_m));
    ctx.moveTo(cx + this.px(0.25), cy);
    ctx.arc(cx, cy, this.px(0.25), 0, 2 * Math.PI);
    ctx.stroke();
    for (const [side, colour] of [[-1, "#ffd500"], [1, "#4d8dff"]] as const) {
      const gx = side < 0 ? -f.length_m / 2 - f.goal_depth_m : f.length_m / 2;
      const [gx0, gy0] = toCanvas(this.view, gx, f.goal_width_m / 2);
      ctx.lineWidth = Math.max(2, this.px(0.012));
      ctx.strokeStyle = colour;
      ctx.strokeRect(gx0, gy0, this.px(f.goal_depth_m), this.px(f.goal_width_m));
    }
  }

  private drawHeat(grid: Grid, alpha: number): void {
    const { nx, ny, lo, hi, values } = grid;
    if (this.cells.width !== nx || this.cells.height !== ny) {
      this.cells.width = nx;
      this.cells.height = ny;
    }
    const cctx = this.cells.getContext("2d");
    if (!cctx) return;
    const image = cctx.createImageData(nx, ny);
    const span = hi - lo || 1;
    for (let iy = 0; iy < ny; iy++) {
      for (let ix = 0; ix < nx; ix++) {
        const [r, g, b] = rampColour(((values[iy * nx + ix] ?? lo) - lo) / span);
        const o = ((ny - 1 - iy) * nx + ix) * 4; // +y up on the field, down on the canvas
        image.data[o] = r;
        image.data[o + 1] = g;
        image.data[o + 2] = b;
        image.data[o + 3] = 255;
      }
    }
    cctx.putImageData(image, 0, 0);
    const f = this.field;
    const [x0, y0] = toCanvas(this.view, -f.length_m / 2, f.width_m / 2);
    this.ctx.imageSmoothingEnabled = false; // one square per planner cell, as the planner sees it
    this.ctx.globalAlpha = alpha;
    this.ctx.drawImage(this.cells, x0, y0, this.px(f.length_m), this.px(f.width_m));
    this.ctx.globalAlpha = 1;
  }

  private contourRings(grid: Grid): [number, number][][][] {
    const cached = this.contourCache.get(grid);
    if (cached) return cached;
    const span = grid.hi - grid.lo;
    const levels: number[] = [];
    for (let i = 1; i < CONTOUR_LEVELS; i++) levels.push(grid.lo + (span * i) / CONTOUR_LEVELS);
    const polygons = span > 0 ? contours().size([grid.nx, grid.ny]).thresholds(levels)(grid.values) : [];
    const rings = polygons.map((p) => p.coordinates.flat() as [number, number][][]);
    if (this.contourCache.size > 64) this.contourCache.clear();
    this.contourCache.set(grid, rings);
    return rings;
  }

  private drawContours(grid: Grid, colour: string, width: number): void {
    const { ctx, field: f } = this;
    const cw = f.length_m / grid.nx;
    const ch = f.width_m / grid.ny;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width * (window.devicePixelRatio || 1);
    ctx.beginPath();
    for (const level of this.contourRings(grid)) {
      for (const ring of level) {
        ring.forEach(([gx, gy], i) => {
          // Contour coordinates run over cell edges: gx in [0, nx] from the home goal line.
          const [x, y] = toCanvas(this.view, -f.length_m / 2 + gx * cw, -f.width_m / 2 + gy * ch);
          if (i === 0) ctx.moveTo(x, y);
          else ctx.lineTo(x, y);
        });
        ctx.closePath();
      }
    }
    ctx.stroke();
  }

  private drawChosen([iy, ix]: [number, number], colour: string): void {
    const [x, y, w, h] = this.cellRect(iy, ix);
    const ctx = this.ctx;
    ctx.lineWidth = 3 * (window.devicePixelRatio || 1);
    ctx.strokeStyle = "#000";
    ctx.strokeRect(x, y, w, h);
    ctx.lineWidth = 2 * (window.devicePixelRatio || 1);
    ctx.strokeStyle = colour;
    ctx.strokeRect(x, y, w, h);
  }

  private drawProbe([iy, ix]: [number, number]): void {
    const [x, y, w, h] = this.cellRect(iy, ix);
    this.ctx.lineWidth = 2;
    this.ctx.setLineDash([4, 3]);
    this.ctx.strokeStyle = "#fff";
    this.ctx.strokeRect(x, y, w, h);
    this.ctx.setLineDash([]);
  }

  private drawPlay(frame: FrameBody, detail: boolean): void {
    const { ctx } = this;
    const ratio = window.devicePixelRatio || 1;
    const world = frame.world;
    const plan = frame.plan;
    const poses = new Map(world.home.map((r) => [r[0], r]));
    if (plan) {
      for (const [id, command, tx, ty] of plan.robots) {
        const robot = poses.get(id);
        if (!robot || command === "halt") continue;
        if (command === "kick") {
          const from = world.ball ?? [robot[1], robot[2]];
          this.arrow(from[0] / 1000, from[1] / 1000, tx / 1000, ty / 1000, "#ff4040", 2.5 * ratio, []);
        } else {
          this.arrow(robot[1] / 1000, robot[2] / 1000, tx / 1000, ty / 1000, "rgba(140,230,255,0.9)", 1.5 * ratio, [6 * ratio, 4 * ratio]);
        }
      }
    }
    // Ball trail, oldest faintest.
    this.trail.forEach(([bx, by], i) => {
      const [x, y] = toCanvas(this.view, bx / 1000, by / 1000);
      ctx.fillStyle = `rgba(255,150,40,${(0.5 * (i + 1)) / this.trail.length})`;
      ctx.beginPath();
      ctx.arc(x, y, Math.max(1.5, this.px(BALL_RADIUS_M) * 0.6), 0, 2 * Math.PI);
      ctx.fill();
    });
    for (const [ox, oy] of world.opponents) this.robot(ox / 1000, oy / 1000, null, "#2f6fe0", "#fff", "", false);
    for (const [id, x, y, theta, role] of world.home) {
      const kicker = plan?.kicker === id;
      this.robot(x / 1000, y / 1000, theta / 1000, "#f5cf00", "#111", String(id) + (role === "goalie" ? "G" : ""), kicker);
    }
    if (world.ball) {
      const [x, y] = toCanvas(this.view, world.ball[0] / 1000, world.ball[1] / 1000);
      ctx.fillStyle = "#ff7a00";
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1.5 * ratio;
      ctx.beginPath();
      ctx.arc(x, y, Math.max(4 * ratio, this.px(BALL_RADIUS_M)), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    }
    if (detail) this.banner(frame);
  }

  private robot(x_m: number, y_m: number, theta: number | null, fill: string, ink: string, label: string, kicker: boolean): void {
    const { ctx } = this;
    const ratio = window.devicePixelRatio || 1;
    const [x, y] = toCanvas(this.view, x_m, y_m);
    const r = Math.max(5 * ratio, this.px(ROBOT_RADIUS_M));
    if (kicker) {
      ctx.strokeStyle = "#ff4040";
      ctx.lineWidth = 4 * ratio;
      ctx.beginPath();
      ctx.arc(x, y, r + 4 * ratio, 0, 2 * Math.PI);
      ctx.stroke();
    }
    ctx.fillStyle = fill;
    ctx.strokeStyle = "#000";
    ctx.lineWidth = 1.5 * ratio;
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    if (theta !== null) {
      ctx.strokeStyle = "#d0207a";
      ctx.lineWidth = 3 * ratio;
      ctx.beginPath();
      ctx.moveTo(x, y);
      ctx.lineTo(x + Math.cos(theta) * r * 1.35, y - Math.sin(theta) * r * 1.35);
      ctx.stroke();
    }
    if (label) {
      ctx.fillStyle = ink;
      ctx.font = `bold ${Math.round(r * 0.95)}px system-ui, sans-serif`;
      ctx.textAlign = "center";
      ctx.textBaseline = "middle";
      ctx.fillText(label, x, y + 1);
    }
  }

  private arrow(x0: number, y0: number, x1: number, y1: number, colour: string, width: number, dash: number[]): void {
    const { ctx } = this;
    const [a, b] = toCanvas(this.view, x0, y0);
    const [c, d] = toCanvas(this.view, x1, y1);
    ctx.strokeStyle = colour;
    ctx.fillStyle = colour;
    ctx.lineWidth = width;
    ctx.setLineDash(dash);
    ctx.beginPath();
    ctx.moveTo(a, b);
    ctx.lineTo(c, d);
    ctx.stroke();
    ctx.setLineDash([]);
    const angle = Math.atan2(d - b, c - a);
    const head = 5 * width;
    ctx.beginPath();
    ctx.moveTo(c, d);
    ctx.lineTo(c - head * Math.cos(angle - 0.4), d - head * Math.sin(angle - 0.4));
    ctx.lineTo(c - head * Math.cos(angle + 0.4), d - head * Math.sin(angle + 0.4));
    ctx.closePath();
    ctx.fill();
  }

  private banner(frame: FrameBody): void {
    const { ctx } = this;
    const ratio = window.devicePixelRatio || 1;
    const mode = frame.plan?.mode ?? "—";
    const text = frame.state !== "running" ? `${frame.state.toUpperCase()}` : mode.toUpperCase();
    const colour = frame.state !== "running" ? "#ff4040" : mode === "attack" ? "#ff9d00" : "#35b0ff";
    ctx.font = `bold ${Math.round(15 * ratio)}px system-ui, sans-serif`;
    ctx.textAlign = "left";
    ctx.textBaseline = "top";
    const w = ctx.measureText(text).width + 14 * ratio;
    ctx.fillStyle = "rgba(0,0,0,0.6)";
    ctx.fillRect(6 * ratio, 4 * ratio, w, 22 * ratio);
    ctx.fillStyle = colour;
    ctx.fillText(text, 13 * ratio, 8 * ratio);
  }
}
