// The field view's legend (every mark it draws, in the painter's own colours) and the colour bar
// of the active layer: its full name, its range and what its values mean; "no data" where the
// layer has none for this robot.

import { $, el } from "./api.js";
import { MARK } from "./field_state.js";
import { RAMP_LUT } from "./field_view.js";
import type { Layer } from "./field_view.js";

type Swatch = "dot" | "ring" | "line" | "dash" | "square" | "cross" | "band" | "veil";

const ENTRIES: [Swatch, string, string][] = [
  ["dot", MARK.home, "our robot (id; G the goalie; pink tick: heading)"],
  ["dot", MARK.opponent, "opponent (numbered)"],
  ["dot", MARK.ball, "ball (with its trail)"],
  ["dash", MARK.goto, "goto: where a robot is sent"],
  ["line", MARK.kick, "kick line: ball to kick target"],
  ["ring", MARK.kick, "the kicker"],
  ["square", MARK.chosen, "chosen cell of the active layer (others: in their colour)"],
  ["square", MARK.probe, "the probed cell (hover)"],
  ["cross", MARK.failed, "failed robot (grey, crossed)"],
  ["ring", MARK.unhealthy, "unhealthy robot (suspect, locked, kick ineffective)"],
  ["band", MARK.halted, "HALTED: no commands drawn, none sent"],
  ["band", MARK.paused, "PAUSED: last commands faded"],
  ["band", MARK.resetting, "RESETTING: waiting for vision (the old match's robots not drawn)"],
  ["veil", MARK.disconnected, "DISCONNECTED: dimmed, with the last frame's age"],
];

export function buildLegend(): void {
  $("legend").replaceChildren(
    ...ENTRIES.map(([kind, colour, text]) =>
      el("li", { "data-mark": kind }, el("span", { class: `mark mark-${kind}`, style: `--mark:${colour}` }), el("span", { text })),
    ),
  );
  const ramp = $("colour-bar-ramp") as HTMLCanvasElement;
  const ctx = ramp.getContext("2d");
  if (!ctx) return;
  const image = ctx.createImageData(256, 1);
  for (let i = 0; i < 256; i++) {
    image.data.set([RAMP_LUT[i * 3] ?? 0, RAMP_LUT[i * 3 + 1] ?? 0, RAMP_LUT[i * 3 + 2] ?? 0, 255], i * 4);
  }
  ctx.putImageData(image, 0, 0);
}

/** The colour bar for the active layer (hidden without one), and the no-data notice. */
export function showColourBar(layer: Layer | null, waiting: boolean): void {
  const bar = $("colour-bar");
  const noData = $("no-data");
  bar.hidden = layer === null;
  if (!layer) {
    noData.hidden = true;
    return;
  }
  const name = $("colour-bar-name");
  if (name.textContent !== layer.key) {
    name.textContent = layer.key;
    name.title = layer.key;
  }
  const grid = layer.grid;
  const empty = grid === null || !(grid.hi > grid.lo);
  $("colour-bar-lo").textContent = grid ? grid.lo.toFixed(1) : "–";
  $("colour-bar-hi").textContent = grid ? grid.hi.toFixed(1) : "–";
  noData.hidden = !empty || waiting;
  const text = grid === null ? `no data for this robot: ${layer.key} is not computed this tick` : `no data for this robot: ${layer.key} is flat (${grid.lo.toFixed(1)} everywhere)`;
  if (noData.textContent !== text) noData.textContent = text;
}
