// Moving about the field view: wheel zooms about the cursor, a drag pans, shift-drag measures a
// distance in metres, "flip" turns the view half a turn, "fit" shows the whole field again. The
// hovered field point goes to the probe.

import { $ } from "./api.js";
import type { FieldPainter } from "./field_view.js";
import { type Camera, WHOLE_FIELD, toCanvas, toField } from "./geometry.js";

const MAX_ZOOM = 8;

export class FieldNav {
  /** The measured segment in field metres, while or after a shift-drag. */
  measure: [[number, number], [number, number]] | null = null;
  private drag: { kind: "pan" | "measure"; x_px: number; y_px: number; camera: Camera } | null = null;

  constructor(
    private readonly painter: FieldPainter,
    private readonly onHover: (point_m: [number, number] | null) => void,
    private readonly onChange: () => void,
  ) {
    const canvas = painter.canvas;
    canvas.addEventListener("wheel", (e) => this.wheel(e), { passive: false });
    canvas.addEventListener("pointerdown", (e) => this.down(e));
    canvas.addEventListener("pointermove", (e) => this.move(e));
    canvas.addEventListener("pointerup", (e) => this.up(e));
    canvas.addEventListener("pointerleave", () => this.onHover(null));
    $("view-flip").addEventListener("click", () => this.flip());
    $("view-fit").addEventListener("click", () => this.fit());
  }

  flip(): void {
    const c = this.painter.camera;
    this.set({ ...c, flip: c.flip === 1 ? -1 : 1 });
  }

  fit(): void {
    this.measure = null;
    $("measure").textContent = "";
    this.set({ ...WHOLE_FIELD, flip: this.painter.camera.flip });
  }

  /** A canvas pixel (device pixels) of a pointer event. */
  private at(e: MouseEvent): [number, number] {
    const rect = this.painter.canvas.getBoundingClientRect();
    const ratio = window.devicePixelRatio || 1;
    return [(e.clientX - rect.left) * ratio, (e.clientY - rect.top) * ratio];
  }

  private fieldAt(e: MouseEvent): [number, number] {
    const [x, y] = this.at(e);
    return toField(this.painter.view, x, y);
  }

  private set(camera: Camera): void {
    this.painter.camera = camera;
    this.painter.resize();
    this.onChange();
  }

  private wheel(e: WheelEvent): void {
    e.preventDefault();
    const c = this.painter.camera;
    const zoom = Math.min(MAX_ZOOM, Math.max(1, c.zoom * Math.exp(-e.deltaY * 0.0015)));
    // Keep the field point under the cursor where it is.
    const [px, py] = this.at(e);
    const before = toField(this.painter.view, px, py);
    this.painter.camera = { ...c, zoom };
    this.painter.resize();
    const after = toField(this.painter.view, px, py);
    const centre: [number, number] = zoom === 1 ? [0, 0] : [c.centre_m[0] + before[0] - after[0], c.centre_m[1] + before[1] - after[1]];
    this.set({ ...c, zoom, centre_m: centre });
  }

  private down(e: PointerEvent): void {
    if (e.button !== 0) return;
    const [x, y] = this.at(e);
    this.drag = { kind: e.shiftKey ? "measure" : "pan", x_px: x, y_px: y, camera: this.painter.camera };
    if (e.shiftKey) {
      const p = this.fieldAt(e);
      this.measure = [p, p];
    }
    this.painter.canvas.setPointerCapture(e.pointerId);
  }

  private move(e: PointerEvent): void {
    const p = this.fieldAt(e);
    this.onHover(p);
    const drag = this.drag;
    if (!drag) return;
    if (drag.kind === "measure" && this.measure) {
      this.measure = [this.measure[0], p];
      const [[x0, y0], [x1, y1]] = this.measure;
      $("measure").textContent = `distance ${Math.hypot(x1 - x0, y1 - y0).toFixed(3)} m (Δx ${(x1 - x0).toFixed(3)}, Δy ${(y1 - y0).toFixed(3)})`;
      this.onChange();
      return;
    }
    const [x, y] = this.at(e);
    const scale = this.painter.view.scale_px_per_m;
    const flip = drag.camera.flip;
    const [cx, cy] = drag.camera.centre_m;
    this.set({ ...drag.camera, centre_m: [cx - (flip * (x - drag.x_px)) / scale, cy + (flip * (y - drag.y_px)) / scale] });
  }

  private up(e: PointerEvent): void {
    this.drag = null;
    if (this.painter.canvas.hasPointerCapture(e.pointerId)) this.painter.canvas.releasePointerCapture(e.pointerId);
  }

  /** The measured segment, drawn over the view. */
  draw(): void {
    if (!this.measure) return;
    const [[x0, y0], [x1, y1]] = this.measure;
    const ctx = this.painter.context;
    const ratio = window.devicePixelRatio || 1;
    this.painter.arrow(x0, y0, x1, y1, "#ffffff", 2 * ratio, [3 * ratio, 3 * ratio]);
    const [tx, ty] = toCanvas(this.painter.view, (x0 + x1) / 2, (y0 + y1) / 2);
    ctx.font = `bold ${Math.round(13 * ratio)}px system-ui, sans-serif`;
    ctx.textAlign = "center";
    ctx.textBaseline = "bottom";
    ctx.fillStyle = "#000";
    const text = `${Math.hypot(x1 - x0, y1 - y0).toFixed(3)} m`;
    ctx.fillRect(tx - ctx.measureText(text).width / 2 - 4, ty - 18 * ratio, ctx.measureText(text).width + 8, 16 * ratio);
    ctx.fillStyle = "#fff";
    ctx.fillText(text, tx, ty - 3 * ratio);
  }
}
