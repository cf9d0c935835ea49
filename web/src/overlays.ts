// The overlay layers: which working fields (or single elements) are subscribed and drawn, each
// with a colour, a visibility toggle, a small live view of its own, and one of them chosen by the
// operator (never by adding a layer) as the heat map of the main view.

import { el } from "./api.js";
import { FieldPainter, type Layer } from "./field_view.js";
import type { FieldSpec } from "./geometry.js";
import { type Hello, fieldKey } from "./protocol.js";

const COLOURS = ["#ff3df2", "#00e5ff", "#ffb000", "#7cff4d", "#ff5b5b", "#b48cff", "#ffffff", "#00ff9d"];
export const MAX_LAYERS = 8;

interface Entry {
  layer: Layer;
  item: HTMLElement;
  painter: FieldPainter;
  added_ms: number;
}

/** How long a new layer may wait for its first grid before it is reported as empty. */
const FIRST_GRID_MS = 1500;

export class Overlays {
  readonly layers: Layer[] = [];
  active: string | null = null;
  private entries = new Map<string, Entry>();
  onChange: () => void = () => {};

  constructor(
    private readonly list: HTMLElement,
    private readonly field: FieldSpec,
  ) {}

  keys(): string[] {
    return this.layers.map((l) => l.key);
  }

  add(key: string): boolean {
    if (this.entries.has(key)) return true;
    if (this.layers.length >= MAX_LAYERS) return false;
    const used = new Set(this.layers.map((l) => l.colour));
    const colour = COLOURS.find((c) => !used.has(c)) ?? "#ffffff";
    const layer: Layer = { key, colour, visible: true, grid: null, chosen: null };
    const canvas = el("canvas", { class: "mini-field", "data-testid": `overlay-canvas-${key}` });
    const toggle = el("input", { type: "checkbox", "data-testid": `overlay-toggle-${key}`, title: "show this layer" });
    toggle.checked = true;
    const heat = el("input", { type: "radio", name: "overlay-active", "data-testid": `overlay-active-${key}`, title: "show this layer as the heat map" });
    const remove = el("button", { class: "mini", title: "remove this layer", "data-testid": `overlay-remove-${key}`, text: "×" });
    const value = el("span", { class: "layer-range", "data-testid": `overlay-range-${key}` });
    const item = el(
      "li",
      { class: "layer", "data-testid": `overlay-${key}`, "data-key": key },
      el("div", { class: "layer-head" }, toggle, el("span", { class: "swatch", style: `background:${colour}` }), el("span", { class: "layer-key", text: key, title: key }), remove),
      el("label", { class: "layer-heat" }, heat, " heat map ", value),
      canvas,
    );
    toggle.addEventListener("change", () => {
      layer.visible = toggle.checked;
      this.onChange();
    });
    heat.addEventListener("change", () => {
      if (heat.checked) this.setActive(key);
    });
    remove.addEventListener("click", (event) => {
      event.stopPropagation();
      this.remove(key);
    });
    this.list.append(item);
    const painter = new FieldPainter(canvas, this.field);
    this.layers.push(layer);
    this.entries.set(key, { layer, item, painter, added_ms: performance.now() });
    // A new layer draws its contours; the heat map stays the operator's choice (the first layer
    // becomes it only when there is none).
    if (this.active === null) this.setActive(key);
    else this.onChange();
    return true;
  }

  remove(key: string): void {
    const entry = this.entries.get(key);
    if (!entry) return;
    entry.item.remove();
    this.entries.delete(key);
    this.layers.splice(this.layers.indexOf(entry.layer), 1);
    if (this.active === key) this.active = this.layers[0]?.key ?? null;
    this.markActive();
    this.onChange();
  }

  setActive(key: string): void {
    this.active = key;
    this.markActive();
    this.onChange();
  }

  /** The next layer becomes the heat map (the "next overlay" shortcut). */
  next(): string | null {
    if (this.layers.length === 0) return null;
    const at = this.layers.findIndex((l) => l.key === this.active);
    const key = this.layers[(at + 1) % this.layers.length]?.key ?? null;
    if (key) this.setActive(key);
    return key;
  }

  /** True once a layer has waited long enough for its first grid to call it empty. */
  late(key: string): boolean {
    const entry = this.entries.get(key);
    return entry !== undefined && performance.now() - entry.added_ms > FIRST_GRID_MS;
  }

  activeLayer(): Layer | null {
    return this.layers.find((l) => l.key === this.active) ?? null;
  }

  private markActive(): void {
    for (const [key, entry] of this.entries) {
      entry.item.classList.toggle("active", key === this.active);
      const radio = entry.item.querySelector<HTMLInputElement>('input[type="radio"]');
      if (radio) radio.checked = key === this.active;
    }
  }

  /** The small views (each only when it is on screen) and each layer's range. */
  draw(): void {
    for (const entry of this.entries.values()) {
      const { layer, painter } = entry;
      const range = entry.item.querySelector<HTMLElement>(".layer-range");
      const grid = layer.grid;
      const late = performance.now() - entry.added_ms > FIRST_GRID_MS;
      const text = grid === null ? (late ? "no data for this robot" : "") : grid.hi > grid.lo ? `${grid.lo.toFixed(1)} … ${grid.hi.toFixed(1)}` : "no data for this robot";
      if (range && range.textContent !== text) range.textContent = text;
      if (painter.resize()) painter.drawLayer(layer);
    }
  }
}

/** The picker: a field kind, a robot for the per-robot fields, and optionally one element. */
export function buildPicker(
  hello: Hello,
  kind: HTMLSelectElement,
  robot: HTMLSelectElement,
  element: HTMLSelectElement,
): () => string {
  kind.replaceChildren(...hello.fields.kinds.map((k) => el("option", { value: k, text: k })));
  const perRobotKinds: readonly string[] = hello.fields.per_robot;
  const refresh = (): void => {
    const perRobot = perRobotKinds.includes(kind.value);
    robot.disabled = !perRobot;
    const current = element.value;
    const names = hello.fields.elements[kind.value] ?? [];
    element.replaceChildren(el("option", { value: "", text: "whole field" }), ...names.map((n) => el("option", { value: n, text: n })));
    if (names.includes(current)) element.value = current;
  };
  robot.replaceChildren(...hello.fields.robots.map((id) => el("option", { value: String(id), text: `robot ${id}` })));
  kind.addEventListener("change", refresh);
  refresh();
  return () => fieldKey(kind.value, perRobotKinds.includes(kind.value) ? Number(robot.value) : null, element.value || null);
}
