// The overlay layers: which working fields (or single elements) are subscribed and drawn, each
// with a colour, a visibility toggle and a small live view of its own.

import { el } from "./api.js";
import { FieldPainter, type Layer } from "./field_view.js";
import type { FieldSpec } from "./geometry.js";
import { type FrameBody, type Hello, fieldKey } from "./protocol.js";

const COLOURS = ["#ff3df2", "#00e5ff", "#ffb000", "#7cff4d", "#ff5b5b", "#b48cff", "#ffffff", "#00ff9d"];
export const MAX_LAYERS = 8;

interface Entry {
  layer: Layer;
  item: HTMLElement;
  painter: FieldPainter;
}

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
    if (this.entries.has(key)) {
      this.setActive(key);
      return true;
    }
    if (this.layers.length >= MAX_LAYERS) return false;
    const used = new Set(this.layers.map((l) => l.colour));
    const colour = COLOURS.find((c) => !used.has(c)) ?? "#ffffff";
    const layer: Layer = { key, colour, visible: true, grid: null, chosen: null };
    const canvas = el("canvas", { class: "mini-field", "data-testid": `overlay-canvas-${key}` });
    const toggle = el("input", { type: "checkbox", "data-testid": `overlay-toggle-${key}`, title: "show this layer" });
    toggle.checked = true;
    const remove = el("button", { class: "mini", title: "remove this layer", "data-testid": `overlay-remove-${key}`, text: "×" });
    const value = el("span", { class: "layer-range", "data-testid": `overlay-range-${key}` });
    const item = el(
      "li",
      { class: "layer", "data-testid": `overlay-${key}`, "data-key": key },
      el("div", { class: "layer-head" }, toggle, el("span", { class: "swatch", style: `background:${colour}` }), el("span", { class: "layer-key", text: key }), value, remove),
      canvas,
    );
    toggle.addEventListener("change", () => {
      layer.visible = toggle.checked;
      this.onChange();
    });
    remove.addEventListener("click", (event) => {
      event.stopPropagation();
      this.remove(key);
    });
    item.addEventListener("click", (event) => {
      if (event.target !== toggle) this.setActive(key);
    });
    this.list.append(item);
    const painter = new FieldPainter(canvas, this.field);
    this.layers.push(layer);
    this.entries.set(key, { layer, item, painter });
    this.setActive(key);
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

  private markActive(): void {
    for (const [key, entry] of this.entries) entry.item.classList.toggle("active", key === this.active);
  }

  draw(frame: FrameBody | null): void {
    for (const entry of this.entries.values()) {
      const { layer, painter } = entry;
      painter.resize();
      painter.draw(frame, [layer], layer.key, null, false);
      const range = entry.item.querySelector<HTMLElement>(".layer-range");
      if (range && layer.grid) range.textContent = `${layer.grid.lo.toFixed(1)} … ${layer.grid.hi.toFixed(1)}`;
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
