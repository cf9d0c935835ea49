// The tuning panel: start a weight search on the console (POST /api/tune, token), watch its
// trials fill a table as they finish (GET /api/tune), stop it, and see which preset it saved.
// Self-contained: mountTune(container, api) builds everything inside `container`.

import { Api, ApiError, el } from "./api.js";
import type { TuneIn, TuneStatus } from "./wire.gen.js";

const POLL_MS = 1000;

function number(value: number | null | undefined): string {
  return value === null || value === undefined ? "-" : value.toFixed(3);
}

function field(label: string, input: HTMLInputElement): HTMLLabelElement {
  return el("label", { class: "tune-field" }, label, input);
}

/** Mount the panel into `container`; returns a function that stops its polling. */
export function mountTune(container: HTMLElement, api: Api): () => void {
  const params = el("input", { "data-testid": "tune-params", placeholder: "default set", size: "40" });
  const budget = el("input", { "data-testid": "tune-budget", type: "number", min: "1", value: "20" });
  const sessions = el("input", { "data-testid": "tune-sessions", type: "number", min: "1", value: "2" });
  const minutes = el("input", { "data-testid": "tune-minutes", type: "number", step: "any", value: "1" });
  const start = el("button", { "data-testid": "tune-start", type: "button", text: "start tune" });
  const stop = el("button", { "data-testid": "tune-stop", type: "button", text: "stop" });
  const state = el("span", { "data-testid": "tune-state", text: "idle" });
  const best = el("div", { "data-testid": "tune-best" });
  const head = el("tr");
  const body = el("tbody", { "data-testid": "tune-trials" });
  const table = el("table", { class: "tune-table" }, el("thead", {}, head), body);
  container.replaceChildren(
    el(
      "div",
      { class: "tune-form" },
      field("parameters ", params),
      field("trials ", budget),
      field("sessions per trial ", sessions),
      field("minutes ", minutes),
      start,
      stop,
      state,
    ),
    best,
    table,
  );
  start.disabled = stop.disabled = !api.token;

  let names: string[] = [];
  let shown = 0;

  function render(status: TuneStatus): void {
    state.textContent = `${status.state}${status.budget ? ` ${status.done}/${status.budget}` : ""}`;
    state.dataset["state"] = status.state;
    if (status.error) state.textContent += `: ${status.error}`;
    const first = status.trials[0];
    if (first && names.length === 0) {
      names = Object.keys(first.params);
      head.replaceChildren(...["trial", "state", "objective", ...names].map((n) => el("th", { text: n })));
    }
    if (status.trials.length < shown) {
      body.replaceChildren(); // a new run
      shown = 0;
    }
    for (const row of status.trials.slice(shown)) {
      const cells = [String(row.trial), row.state, number(row.objective), ...names.map((n) => number(row.params[n]))];
      const tr = el("tr", { "data-testid": `tune-trial-${row.trial}` }, ...cells.map((c) => el("td", { text: c })));
      if (row.error) tr.title = row.error;
      body.append(tr);
    }
    shown = status.trials.length;
    const b = status.best;
    best.textContent = b
      ? `best: trial ${b.trial}, held-out ${number(b.objective)}, ${number(b.vs_defaults.diff)} ± ` +
        `${number(b.vs_defaults.se)} vs defaults (${b.vs_defaults.beats ? "beyond the noise" : "within the noise"})` +
        (status.preset ? `; saved as preset ${status.preset}` : "")
      : "";
  }

  async function poll(): Promise<void> {
    try {
      render(await api.get<TuneStatus>("/api/tune"));
    } catch (error) {
      state.textContent = `no status: ${(error as Error).message}`;
    }
  }

  start.addEventListener("click", async () => {
    const body: TuneIn = {
      budget: Number(budget.value),
      sessions_per_trial: Number(sessions.value),
      minutes: Number(minutes.value),
    };
    if (params.value.trim()) body.params = params.value.trim();
    try {
      names = [];
      head.replaceChildren();
      render(await api.send<TuneStatus>("POST", "/api/tune", body));
    } catch (error) {
      state.textContent = error instanceof ApiError ? error.message : String(error);
      state.dataset["state"] = "error";
    }
  });
  stop.addEventListener("click", async () => {
    try {
      render(await api.send<TuneStatus>("POST", "/api/tune/stop"));
    } catch (error) {
      state.textContent = (error as Error).message;
    }
  });

  void poll();
  const timer = window.setInterval(() => void poll(), POLL_MS);
  return () => window.clearInterval(timer);
}
