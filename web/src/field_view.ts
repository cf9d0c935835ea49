// The field view: the field to scale, the active working field as a heat map (viridis, one square
// per planner cell) with d3-contour lines of every layer and their chosen cells, the robots with
// their commands and health, the ball with its trail, and the match's state (halted, paused,
// resetting, disconnected) drawn over it as the legend (legend.ts) says. Canvas 2D.

import { contours } from "d3-contour";
import viridis from "d3-scale-chromatic/viridis";
import { type Camera, type FieldSpec, type View, WHOLE_FIELD, fitView, toCanvas } from "./geometry.js";
import type { FrameBody, Grid } from "./protocol.js";
import { MARK, type FieldState, robotHealth } from "./field_state.js";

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
const TRAIL_COLOUR = "rgb(255,150,40)";
const CONTOUR_LEVELS = 10;
const OTHER_LEVELS = 5;
/** Contour paths by grid (and level count), shared by the main view and the small ones. */
const CONTOURS = new WeakMap<Grid, Map<number, Path2D>>();
/** How often the main view's heat map and contours follow new grids (the play is every frame). */
const LAYERS_HZ = 10;
/** The top of the heat scale stops at viridis' green, short of the yellow of our robots. */
export const RAMP_TOP = 0.82;

/** The heat scale as 256 RGB triples (viridis from 0 to RAMP_TOP), built once. */
export const RAMP_LUT: Uint8ClampedArray = (() => {
  const lut = new Uint8ClampedArray(256 * 3);
  for (let i = 0; i < 256; i++) {
    const match = /rgb\((\d+), ?(\d+), ?(\d+)\)|#(..)(..)(..)/.exec(viridis((i / 255) * RAMP_TOP));
    const parts = match?.[1] ? [match[1], match[2], match[3]].map(Number) : [4, 5, 6].map((k) => parseInt(match?.[k] ?? "0", 16));
    lut.set(parts, i * 3);
  }
  return lut;
})();

export function rampColour(t: number): [number, number, number] {
  const i = Math.round(Math.min(Math.max(t, 0), 1) * 255) * 3;
  return [RAMP_LUT[i] ?? 0, RAMP_LUT[i + 1] ?? 0, RAMP_LUT[i + 2] ?? 0];
}

export class FieldPainter {
  readonly canvas: HTMLCanvasElement;
  private ctx: CanvasRenderingContext2D;
  private readonly cells = document.createElement("canvas");
  private image: ImageData | null = null;
  private readonly backdrop: HTMLCanvasElement;
  private readonly gridIds = new WeakMap<Grid, number>();
  private nextGridId = 0;
  private cachedKey = "";
  private cachedGrids = "";
  private cachedMs = 0;
  view: View = { scale_px_per_m: 1, origin_x_px: 0, origin_y_px: 0, flip: 1 };
  camera: Camera = WHOLE_FIELD;
  field: FieldSpec;
  trail: [number, number][] = [];

  /** ``layered``: the pitch and the layers, which change at most LAYERS_HZ times a second, are
   * painted into an offscreen backdrop and copied into ``canvas`` under the play each frame (one
   * opaque blit is cheaper than the compositor blending a second full-size canvas with alpha on
   * a machine without a GPU). Without it the painter draws everything into ``canvas``. */
  constructor(canvas: HTMLCanvasElement, field: FieldSpec, layered = false) {
    this.canvas = canvas;
    this.backdrop = layered ? document.createElement("canvas") : canvas;
    const ctx = canvas.getContext("2d", { alpha: false });
    if (!ctx) throw new Error("this browser has no 2D canvas");
    this.ctx = ctx;
    this.field = field;
    // The box's size from a ResizeObserver: reading clientWidth every frame would force a
    // layout of the whole page whenever any text on it changed.
    new ResizeObserver((entries) => {
      const box = entries[entries.length - 1]?.contentRect;
      if (box) this.box = [box.width, box.height];
    }).observe(canvas);
    this.box = [canvas.clientWidth, canvas.clientHeight];
  }

  private box: [number, number];

  get ratio(): number {
    return window.devicePixelRatio || 1;
  }

  /** Match the canvas to its box (and the screen's pixel ratio); false when it is not shown. */
  resize(): boolean {
    const width = Math.round(this.box[0] * this.ratio);
    const height = Math.round(this.box[1] * this.ratio);
    if (width < 2 || height < 2) return false;
    for (const canvas of [this.canvas, this.backdrop]) {
      if (canvas.width !== width || canvas.height !== height) {
        canvas.width = width;
        canvas.height = height;
      }
    }
    this.view = fitView(this.field, width, height, Math.round(14 * this.ratio), this.camera);
    return true;
  }

  pushBall(ball: [number, number] | null): void {
    if (ball === null) return;
    const last = this.trail[this.trail.length - 1];
    if (last && last[0] === ball[0] && last[1] === ball[1]) return;
    this.trail.push(ball);
    if (this.trail.length > TRAIL) this.trail.shift();
  }

  /** The main view (layered): the pitch and the layers into the backdrop, at most LAYERS_HZ
   * times a second (at once when the view or the layers change), then the backdrop, the play
   * and the probe's cell into the canvas. */
  draw(frame: FrameBody | null, layers: Layer[], active: string | null, probe: [number, number] | null, state: FieldState): void {
    const now = performance.now();
    const key = this.layersKey(layers, active);
    if (key !== this.cachedKey || (this.grids(layers) !== this.cachedGrids && now - this.cachedMs >= 1000 / LAYERS_HZ)) {
      this.drawLayers(layers, active);
      this.cachedKey = key;
      this.cachedGrids = this.grids(layers);
      this.cachedMs = now;
    }
    this.ctx.setTransform(1, 0, 0, 1, 0, 0);
    if (this.backdrop !== this.canvas) this.ctx.drawImage(this.backdrop, 0, 0);
    if (probe) this.drawProbe(probe);
    if (frame) this.drawPlay(frame, state);
  }

  /** Forget the cached pitch and layers (the next draw rebuilds them). */
  invalidate(): void {
    this.cachedKey = "";
  }

  private layersKey(layers: Layer[], active: string | null): string {
    const v = this.view;
    const shown = layers.map((l) => `${l.key}${l.visible ? "+" : "-"}${l.colour}`).join(",");
    return `${this.canvas.width}x${this.canvas.height}|${v.scale_px_per_m}|${v.origin_x_px}|${v.origin_y_px}|${v.flip}|${active}|${shown}`;
  }

  /** A token that changes whenever any layer's grid or chosen cell is replaced. */
  private grids(layers: Layer[]): string {
    return layers.map((l) => (l.grid ? this.gridId(l.grid) : 0)).join(",");
  }

  private gridId(grid: Grid): number {
    let id = this.gridIds.get(grid);
    if (id === undefined) {
      id = ++this.nextGridId;
      this.gridIds.set(grid, id);
    }
    return id;
  }

  private drawLayers(layers: Layer[], active: string | null): void {
    const main = this.ctx;
    const ctx = this.backdrop.getContext("2d", { alpha: false });
    if (!ctx) return;
    this.ctx = ctx; // the helpers below draw into the backdrop
    try {
      this.clear();
      const activeLayer = layers.find((l) => l.key === active && l.visible && l.grid) ?? null;
      if (activeLayer?.grid) this.drawHeat(activeLayer.grid, 0.85);
      for (const layer of layers) {
        if (!layer.visible || !layer.grid) continue;
        const isActive = layer === activeLayer;
        // The heat map's own lines at every level; the other layers' at fewer, lighter to draw.
        this.drawContours(layer.grid, isActive ? "rgba(255,255,255,0.55)" : layer.colour, isActive ? 1 : 1.6, isActive ? CONTOUR_LEVELS : OTHER_LEVELS);
        if (layer.chosen) this.drawChosen(layer.chosen, isActive ? MARK.chosen : layer.colour);
      }
      this.drawLines();
    } finally {
      this.ctx = main;
    }
  }

  /** A small view of one layer: its heat map and chosen cell, nothing else (it is for glancing;
   * the contours are on the main view). */
  drawLayer(layer: Layer): void {
    this.clear();
    if (layer.grid) {
      this.drawHeat(layer.grid, 0.9);
      if (layer.chosen) this.drawChosen(layer.chosen, MARK.chosen);
    }
    this.drawLines();
  }

  private clear(): void {
    const { ctx } = this;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#11161c";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    this.drawPitch();
  }

  private px(m: number): number {
    return m * this.view.scale_px_per_m;
  }

  /** A field rectangle (metres, any two corners) as a canvas rectangle [x, y, w, h]. */
  private rect(x0_m: number, y0_m: number, x1_m: number, y1_m: number): [number, number, number, number] {
    const [ax, ay] = toCanvas(this.view, x0_m, y0_m);
    const [bx, by] = toCanvas(this.view, x1_m, y1_m);
    return [Math.min(ax, bx), Math.min(ay, by), Math.abs(bx - ax), Math.abs(by - ay)];
  }

  private cellRect(iy: number, ix: number): [number, number, number, number] {
    const f = this.field;
    const cw = f.length_m / f.nx;
    const ch = f.width_m / f.ny;
    const x = -f.length_m / 2 + ix * cw;
    const y = -f.width_m / 2 + iy * ch;
    return this.rect(x, y, x + cw, y + ch);
  }

  private goalRect(side: -1 | 1): [number, number, number, number] {
    const f = this.field;
    const x = side < 0 ? -f.length_m / 2 - f.goal_depth_m : f.length_m / 2;
    return this.rect(x, -f.goal_width_m / 2, x + f.goal_depth_m, f.goal_width_m / 2);
  }

  private drawPitch(): void {
    const { ctx, field: f } = this;
    ctx.fillStyle = "#1f6b35";
    ctx.fillRect(...this.rect(-f.length_m / 2, -f.width_m / 2, f.length_m / 2, f.width_m / 2));
    for (const [side, colour] of [[-1, "#e6c200"], [1, "#2f6fe0"]] as const) {
      ctx.fillStyle = colour;
      ctx.globalAlpha = 0.35;
      ctx.fillRect(...this.goalRect(side));
      ctx.globalAlpha = 1;
    }
  }

  /** Walls, goal mouths, centre line and circle: drawn over the heat map so they stay visible. */
  private drawLines(): void {
    const { ctx, field: f } = this;
    ctx.lineWidth = Math.max(2, this.px(0.012));
    ctx.strokeStyle = "rgba(255,255,255,0.9)";
    ctx.strokeRect(...this.rect(-f.length_m / 2, -f.width_m / 2, f.length_m / 2, f.width_m / 2));
    ctx.lineWidth = Math.max(1, this.px(0.006));
    ctx.strokeStyle = "rgba(255,255,255,0.45)";
    ctx.beginPath();
    const [cx, cy] = toCanvas(this.view, 0, 0);
    const [, top] = toCanvas(this.view, 0, f.width_m / 2);
    const [, bottom] = toCanvas(this.view, 0, -f.width_m / 2);
    ctx.moveTo(cx, top);
    ctx.lineTo(cx, bottom);
    ctx.moveTo(cx + this.px(0.25), cy);
    ctx.arc(cx, cy, this.px(0.25), 0, 2 * Math.PI);
    ctx.stroke();
    for (const [side, colour] of [[-1, "#ffd500"], [1, "#4d8dff"]] as const) {
      ctx.lineWidth = Math.max(2, this.px(0.012));
      ctx.strokeStyle = colour;
      ctx.strokeRect(...this.goalRect(side));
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
    // One image per grid size, reused: a new one per heat map would be garbage 10 times a second.
    if (this.image?.width !== nx || this.image.height !== ny) this.image = cctx.createImageData(nx, ny);
    const image = this.image;
    const scale = 255 / (hi - lo || 1);
    const data = image.data;
    for (let iy = 0; iy < ny; iy++) {
      for (let ix = 0; ix < nx; ix++) {
        const q = Math.min(255, Math.max(0, Math.round(((values[iy * nx + ix] ?? lo) - lo) * scale))) * 3;
        const o = ((ny - 1 - iy) * nx + ix) * 4; // +y up on the field, down on the canvas
        data[o] = RAMP_LUT[q] ?? 0;
        data[o + 1] = RAMP_LUT[q + 1] ?? 0;
        data[o + 2] = RAMP_LUT[q + 2] ?? 0;
        data[o + 3] = 255;
      }
    }
    cctx.putImageData(image, 0, 0);
    const f = this.field;
    const [x, y, w, h] = this.rect(-f.length_m / 2, -f.width_m / 2, f.length_m / 2, f.width_m / 2);
    const ctx = this.ctx;
    ctx.imageSmoothingEnabled = false; // one square per planner cell, as the planner sees it
    ctx.globalAlpha = alpha;
    ctx.save();
    if (this.view.flip < 0) {
      ctx.translate(x + w / 2, y + h / 2);
      ctx.rotate(Math.PI);
      ctx.translate(-(x + w / 2), -(y + h / 2));
    }
    ctx.drawImage(this.cells, x, y, w, h);
    ctx.restore();
    ctx.globalAlpha = 1;
  }

  /** A grid's contour lines in grid coordinates (cell edges: x in [0, nx] from the home goal
   * line), as one path per level count, built once per grid for every view that draws it. */
  private contourPath(grid: Grid, levels: number): Path2D {
    let byLevels = CONTOURS.get(grid);
    if (!byLevels) {
      byLevels = new Map();
      CONTOURS.set(grid, byLevels);
    }
    const cached = byLevels.get(levels);
    if (cached) return cached;
    const span = grid.hi - grid.lo;
    const thresholds: number[] = [];
    for (let i = 1; i < levels; i++) thresholds.push(grid.lo + (span * i) / levels);
    const path = new Path2D();
    const polygons = span > 0 ? contours().size([grid.nx, grid.ny]).thresholds(thresholds)(grid.values) : [];
    for (const polygon of polygons) {
      for (const ring of polygon.coordinates.flat() as [number, number][][]) {
        ring.forEach(([gx, gy], i) => (i === 0 ? path.moveTo(gx, gy) : path.lineTo(gx, gy)));
        path.closePath();
      }
    }
    byLevels.set(levels, path);
    return path;
  }

  private drawContours(grid: Grid, colour: string, width: number, levels: number): void {
    const { ctx, field: f } = this;
    const v = this.view;
    const cw_px = (f.length_m / grid.nx) * v.scale_px_per_m;
    const ch_px = (f.width_m / grid.ny) * v.scale_px_per_m;
    // Grid coordinates straight onto the canvas: one transform, not a conversion per point.
    ctx.save();
    ctx.setTransform(v.flip * cw_px, 0, 0, -v.flip * ch_px, v.origin_x_px - (v.flip * f.length_m * v.scale_px_per_m) / 2, v.origin_y_px + (v.flip * f.width_m * v.scale_px_per_m) / 2);
    ctx.strokeStyle = colour;
    ctx.lineWidth = (width * this.ratio) / Math.sqrt(cw_px * ch_px); // in cells, under the transform
    ctx.stroke(this.contourPath(grid, levels));
    ctx.restore();
  }

  private drawChosen([iy, ix]: [number, number], colour: string): void {
    const [x, y, w, h] = this.cellRect(iy, ix);
    const ctx = this.ctx;
    ctx.lineWidth = 3 * this.ratio;
    ctx.strokeStyle = "#000";
    ctx.strokeRect(x, y, w, h);
    ctx.lineWidth = 2 * this.ratio;
    ctx.strokeStyle = colour;
    ctx.strokeRect(x, y, w, h);
  }

  private drawProbe([iy, ix]: [number, number]): void {
    const [x, y, w, h] = this.cellRect(iy, ix);
    this.ctx.lineWidth = 2;
    this.ctx.setLineDash([4, 3]);
    this.ctx.strokeStyle = MARK.probe;
    this.ctx.strokeRect(x, y, w, h);
    this.ctx.setLineDash([]);
  }

  private drawPlay(frame: FrameBody, state: FieldState): void {
    const { ctx } = this;
    const ratio = this.ratio;
    const world = frame.world;
    const plan = frame.plan;
    // Resetting, the last positions seen are of the match before the reset: none is drawn.
    if (state.kind === "resetting") return;
    const poses = new Map(world.home.map((r) => [r[0], r]));
    // Halted: nothing is sent, so no command is drawn. Paused: the last commands, faded.
    if (plan && state.kind !== "halted" && state.kind !== "disconnected") {
      ctx.globalAlpha = state.kind === "running" ? 1 : 0.35;
      for (const [id, command, tx, ty] of plan.robots) {
        const robot = poses.get(id);
        if (!robot || command === "halt") continue;
        if (command === "kick") {
          const from = world.ball ?? [robot[1], robot[2]];
          this.arrow(from[0] / 1000, from[1] / 1000, tx / 1000, ty / 1000, MARK.kick, 2.5 * ratio, []);
        } else {
          this.arrow(robot[1] / 1000, robot[2] / 1000, tx / 1000, ty / 1000, MARK.goto, 1.5 * ratio, [6 * ratio, 4 * ratio]);
        }
      }
      ctx.globalAlpha = 1;
    }
    // One colour and globalAlpha: a new rgba() string per dot would be parsed every frame.
    ctx.fillStyle = TRAIL_COLOUR;
    const dot = Math.max(1.5, this.px(BALL_RADIUS_M) * 0.6);
    this.trail.forEach(([bx, by], i) => {
      const [x, y] = toCanvas(this.view, bx / 1000, by / 1000);
      ctx.globalAlpha = (0.5 * (i + 1)) / this.trail.length;
      ctx.beginPath();
      ctx.arc(x, y, dot, 0, 2 * Math.PI);
      ctx.fill();
    });
    ctx.globalAlpha = 1;
    // Every robot's label in one font, set once a frame (a font is parsed each time it is set).
    ctx.font = `bold ${Math.round(this.robotRadius() * 0.95)}px system-ui, sans-serif`;
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    world.opponents.forEach(([ox, oy], i) => this.robot(ox / 1000, oy / 1000, null, MARK.opponent, "#fff", String(i + 1), false));
    const health = robotHealth(frame);
    for (const [id, x, y, theta, role] of world.home) {
      const kicker = plan?.kicker === id && state.kind === "running";
      const status = health.get(id) ?? "ok";
      const fill = status === "failed" ? MARK.failedFill : MARK.home;
      this.robot(x / 1000, y / 1000, theta / 1000, fill, "#111", String(id) + (role === "goalie" ? "G" : ""), kicker);
      if (status === "failed") this.cross(x / 1000, y / 1000);
      else if (status !== "ok") this.ring(x / 1000, y / 1000, MARK.unhealthy);
    }
    if (world.ball) {
      const [x, y] = toCanvas(this.view, world.ball[0] / 1000, world.ball[1] / 1000);
      ctx.fillStyle = MARK.ball;
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1.5 * ratio;
      ctx.beginPath();
      ctx.arc(x, y, Math.max(4 * ratio, this.px(BALL_RADIUS_M)), 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    }
  }

  private robotRadius(): number {
    return Math.max(5 * this.ratio, this.px(ROBOT_RADIUS_M));
  }

  private robot(x_m: number, y_m: number, theta: number | null, fill: string, ink: string, label: string, kicker: boolean): void {
    const { ctx } = this;
    const ratio = this.ratio;
    const [x, y] = toCanvas(this.view, x_m, y_m);
    const r = this.robotRadius();
    if (kicker) this.ring(x_m, y_m, MARK.kick);
    ctx.fillStyle = fill;
    ctx.strokeStyle = "#000";
    ctx.lineWidth = 1.5 * ratio;
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    if (theta !== null) {
      const flip = this.view.flip;
      ctx.strokeStyle = MARK.heading;
      ctx.lineWidth = 3 * ratio;
      ctx.beginPath();
      ctx.moveTo(x, y);
      ctx.lineTo(x + flip * Math.cos(theta) * r * 1.35, y - flip * Math.sin(theta) * r * 1.35);
      ctx.stroke();
    }
    if (label) {
      ctx.fillStyle = ink;
      ctx.fillText(label, x, y + 1); // in the font drawPlay set
    }
  }

  private ring(x_m: number, y_m: number, colour: string): void {
    const { ctx } = this;
    const [x, y] = toCanvas(this.view, x_m, y_m);
    ctx.strokeStyle = colour;
    ctx.lineWidth = 4 * this.ratio;
    ctx.beginPath();
    ctx.arc(x, y, this.robotRadius() + 4 * this.ratio, 0, 2 * Math.PI);
    ctx.stroke();
  }

  private cross(x_m: number, y_m: number): void {
    const { ctx } = this;
    const [x, y] = toCanvas(this.view, x_m, y_m);
    const r = this.robotRadius() * 1.25;
    ctx.strokeStyle = MARK.failed;
    ctx.lineWidth = 4 * this.ratio;
    ctx.beginPath();
    ctx.moveTo(x - r, y - r);
    ctx.lineTo(x + r, y + r);
    ctx.moveTo(x + r, y - r);
    ctx.lineTo(x - r, y + r);
    ctx.stroke();
  }

  arrow(x0: number, y0: number, x1: number, y1: number, colour: string, width: number, dash: number[]): void {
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

  get context(): CanvasRenderingContext2D {
    // (the main canvas's own context: the backdrop's is only borrowed inside drawLayers)
    return this.ctx;
  }
}
