// The hover probe: the value under the cursor in every overlay (from the stream's quantised
// grids), and the active field's exact value by element, of the tick the page shows: the live one
// (GET /api/fields, refreshed twice a second) or, in replay, the replayed one (``detailUrl``).

import { type Api, el } from "./api.js";
import type { FieldSpec } from "./geometry.js";
import type { Overlays } from "./overlays.js";
import { parseKey } from "./protocol.js";
import type { FieldDetail } from "./wire.gen.js";

const FRESH_MS = 500;

function baseKey(key: string): string {
  return key.split(":")[0] ?? key;
}

function fmt(value: number | undefined): string {
  return value === undefined ? "–" : value.toFixed(2);
}

export class Probe {
  /** The hovered cell [iy, ix], or null off the field. */
  cell: [number, number] | null = null;
  private detail: (FieldDetail & { fetched_ms: number; url: string }) | null = null;
  /** Where the exact values of a field key are read; replay points it at the replayed tick. */
  detailUrl: (key: string) => string = (key) => `/api/fields?key=${encodeURIComponent(key)}`;
  private pending = false;
  private field: FieldSpec | null = null;
  private overlays: Overlays | null = null;

  constructor(
    private readonly api: Api,
    private readonly box: HTMLElement,
  ) {}

  attach(field: FieldSpec, overlays: Overlays): void {
    this.field = field;
    this.overlays = overlays;
  }

  /** Move to ``cell``; true when it is a different cell (the view must redraw). */
  moveTo(cell: [number, number] | null): boolean {
    if (cell?.[0] === this.cell?.[0] && cell?.[1] === this.cell?.[1]) return false;
    this.cell = cell;
    this.show();
    return true;
  }

  /** The overlays changed: the exact values are for another field now. */
  forget(): void {
    this.detail = null;
  }

  private async fetchDetail(url: string): Promise<void> {
    if (this.pending) return;
    this.pending = true;
    try {
      const out = await this.api.get<FieldDetail>(url);
      this.detail = { ...out, fetched_ms: performance.now(), url };
    } catch {
      this.detail = null;
    } finally {
      this.pending = false;
      this.show();
    }
  }

  show(): void {
    const { cell, field: f, overlays } = this;
    if (!cell || !f || !overlays) {
      this.box.replaceChildren(el("span", { class: "hint", text: "hover the field: the value at a cell and what each element adds" }));
      return;
    }
    const [iy, ix] = cell;
    const cx = -f.length_m / 2 + (ix + 0.5) * (f.length_m / f.nx);
    const cy = -f.width_m / 2 + (iy + 0.5) * (f.width_m / f.ny);
    const rows: HTMLElement[] = [
      el("div", { "data-testid": "probe-cell", "data-iy": String(iy), "data-ix": String(ix), text: `cell [${iy}, ${ix}] at (${cx.toFixed(3)}, ${cy.toFixed(3)}) m` }),
    ];
    for (const layer of overlays.layers) {
      if (!layer.grid) continue;
      const value = layer.grid.values[iy * layer.grid.nx + ix];
      const half = (layer.grid.hi - layer.grid.lo) / 510;
      rows.push(
        el("div", { class: layer.key === overlays.active ? "probe-row active" : "probe-row", "data-testid": `probe-value-${layer.key}`, "data-value": String(value) },
          el("span", { class: "swatch", style: `background:${layer.colour}` }),
          el("span", { text: layer.key }),
          el("b", { text: `${fmt(value)} ±${half.toFixed(2)}` })),
      );
    }
    const active = overlays.active;
    if (active) {
      const base = baseKey(active);
      const url = this.detailUrl(base);
      const detail = this.detail;
      const fresh = detail && detail.url === url && performance.now() - detail.fetched_ms < FRESH_MS;
      if (!fresh) void this.fetchDetail(url);
      if (detail && detail.url === url) {
        const parsed = parseKey(active);
        rows.push(el("div", { class: "probe-head", "data-testid": "probe-tick", "data-seq": String(detail.seq), text: `${base} by element (tick ${detail.seq}):` }));
        for (const [name, grid] of Object.entries(detail.elements)) {
          const mark = parsed.element === name ? " ◀" : "";
          rows.push(el("div", { class: "probe-row", "data-testid": `probe-element-${name}`, "data-value": String(grid[iy]?.[ix]) }, el("span", { text: name + mark }), el("b", { text: fmt(grid[iy]?.[ix]) })));
        }
        rows.push(el("div", { class: "probe-row total", "data-testid": "probe-total", "data-value": String(detail.total[iy]?.[ix]) }, el("span", { text: "total" }), el("b", { text: fmt(detail.total[iy]?.[ix]) })));
      }
    }
    this.box.replaceChildren(...rows);
  }
}
