// The tuning panel's held-out verdict: the defaults and each re-scored trial on the held-out
// seeds (mean and 95 % interval), the paired difference from the defaults with its interval,
// and whether it is beyond the noise. Pure: a status in, the elements to show out.

import { el } from "./api.js";
import type { TuneInterval, TuneStatus, TuneVsDefaults } from "./wire.gen.js";

export function number(value: number | null | undefined): string {
  return value === null || value === undefined ? "-" : value.toFixed(3);
}

function interval(low: number | null | undefined, high: number | null | undefined): string {
  return low === null || low === undefined || high === null || high === undefined
    ? "-"
    : `[${number(low)}, ${number(high)}]`;
}

function held(ci: TuneInterval | null | undefined): string {
  return ci ? interval(ci.ci_low, ci.ci_high) : "-";
}

/** Where the paired interval lies: above zero, below zero (the defaults win), or across it. */
function verdict(vs: TuneVsDefaults | null | undefined): string {
  if (!vs) return "-";
  if (vs.beats) return "beyond the noise";
  return vs.ci_high !== null && vs.ci_high !== undefined && vs.ci_high < 0 ? "worse beyond the noise" : "within the noise";
}

function verdictWords(vs: TuneVsDefaults): string {
  const word = verdict(vs);
  if (word === "beyond the noise") return "beats the defaults beyond the noise";
  if (word === "worse beyond the noise") return "worse than the defaults beyond the noise";
  return "within the noise";
}

function row(testid: string, cells: string[]): HTMLTableRowElement {
  return el("tr", { "data-testid": testid }, ...cells.map((c) => el("td", { text: c })));
}

const HEADER = ["", "training", "held-out", "95% interval", "vs defaults", "interval", "verdict"];

/** What the panel shows of the held-out re-score: nothing during the search, a line while it
 * runs, then the table and the one-line verdict. */
export function verdictElements(status: TuneStatus): HTMLElement[] {
  const seeds = status.holdout_seeds.length;
  if (status.state === "running" && status.phase === "holdout") {
    return [
      el("div", {
        "data-testid": "tune-verdict-line",
        text: `re-scoring the best ${status.top ?? "?"} and the defaults on ${seeds} held-out seeds…`,
      }),
    ];
  }
  const defaults = status.defaults;
  if (!defaults || status.holdout.length === 0) return [];
  const rows = [
    row("tune-holdout-defaults", [
      "defaults",
      number(defaults.objective),
      number(defaults.holdout_objective),
      held(defaults.holdout_ci),
      "",
      "",
      "",
    ]),
    ...status.holdout.map((e) =>
      row(`tune-holdout-${e.trial}`, [
        `trial ${e.trial}`,
        number(e.train_objective),
        e.objective === null ? (e.error ?? "failed") : number(e.objective),
        held(e.holdout_ci),
        number(e.vs_defaults?.diff),
        interval(e.vs_defaults?.ci_low, e.vs_defaults?.ci_high),
        verdict(e.vs_defaults),
      ]),
    ),
  ];
  const head = el("tr", {}, ...HEADER.map((h) => el("th", { text: h })));
  const table = el("table", { class: "tune-table", "data-testid": "tune-holdout" }, el("thead", {}, head), el("tbody", {}, ...rows));
  const b = status.best;
  const sessions = b?.vs_defaults.sessions ?? 0;
  const line = b
    ? `best: trial ${b.trial}, held-out ${number(b.objective)} against the defaults' ` +
      `${number(defaults.holdout_objective)}: ${number(b.vs_defaults.diff)} ` +
      `${interval(b.vs_defaults.ci_low, b.vs_defaults.ci_high)} (paired, ${sessions} sessions, ` +
      `objective ${status.objective ?? "?"}): ${verdictWords(b.vs_defaults)}`
    : "no re-scored trial finished: no best weights";
  const caption = `held-out: ${seeds} seeds, the defaults and each re-scored trial on the same sessions`;
  return [
    el("div", { class: "tune-caption", text: caption }),
    table,
    el("div", { "data-testid": "tune-verdict", "data-beats": String(Boolean(b?.vs_defaults.beats)), text: line }),
  ];
}
