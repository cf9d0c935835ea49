// Field metres <-> canvas pixels for the dashboard's field view (docs/conventions.md: origin at
// the field centre, +x towards the opponent goal, +y to the left). The canvas has +y down, so y
// flips; the goals' depth is kept inside the drawing.

import type { FieldInfo } from "./wire.gen.js";

export type FieldSpec = FieldInfo;

export interface View {
  scale_px_per_m: number;
  origin_x_px: number;
  origin_y_px: number;
  /** 1: home goal on the left; -1: the view turned half a turn (home goal on the right). */
  flip: 1 | -1;
}

/** How the operator has moved the view: zoom about a field point, and the flip. */
export interface Camera {
  zoom: number;
  centre_m: [number, number];
  flip: 1 | -1;
}

export const WHOLE_FIELD: Camera = { zoom: 1, centre_m: [0, 0], flip: 1 };

/** The largest view of the field (goals included) that fits a canvas, with a margin, then the
 * camera's zoom about its centre point and its flip. */
export function fitView(field: FieldSpec, width_px: number, height_px: number, margin_px = 12, camera: Camera = WHOLE_FIELD): View {
  const span_x_m = field.length_m + 2 * field.goal_depth_m;
  const fit = Math.min((width_px - 2 * margin_px) / span_x_m, (height_px - 2 * margin_px) / field.width_m);
  const scale = Math.max(fit, 1e-6) * camera.zoom;
  const [cx, cy] = camera.centre_m;
  return {
    scale_px_per_m: scale,
    origin_x_px: width_px / 2 - camera.flip * cx * scale,
    origin_y_px: height_px / 2 + camera.flip * cy * scale,
    flip: camera.flip,
  };
}

export function toCanvas(view: View, x_m: number, y_m: number): [number, number] {
  return [view.origin_x_px + view.flip * x_m * view.scale_px_per_m, view.origin_y_px - view.flip * y_m * view.scale_px_per_m];
}

export function toField(view: View, x_px: number, y_px: number): [number, number] {
  return [(view.flip * (x_px - view.origin_x_px)) / view.scale_px_per_m, (view.flip * (view.origin_y_px - y_px)) / view.scale_px_per_m];
}

/** The grid cell [iy, ix] holding a field point, clamped to the grid (as server/field.py). */
export function cellOf(field: FieldSpec, x_m: number, y_m: number): [number, number] {
  const ix = Math.floor(((x_m + field.length_m / 2) / field.length_m) * field.nx);
  const iy = Math.floor(((y_m + field.width_m / 2) / field.width_m) * field.ny);
  return [Math.min(Math.max(iy, 0), field.ny - 1), Math.min(Math.max(ix, 0), field.nx - 1)];
}
