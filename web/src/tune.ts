// The tuning panel: start a weight search on the console (POST /api/tune, token), watch its
// trials fill a table as they finish (GET /api/tune), stop it, and see its held-out verdict
// against the defaults (tune_verdict.ts) and which preset it saved.
// Self-contained: mountTune(container, api) builds everything inside `container`.

import { Api, ApiError, el } from "./api.js";
import { number, verdictElements } from "./tune_verdict.js";
import type { TuneIn, TuneStatus } from "./wire.gen.js";

const POLL_MS = 1000;
// TuneIn's choices; tsc checks each against the generated union.
const OBJECTIVES: NonNullable<TuneIn["objective"]>[] = ["goal-diff", "result", "goals-for", "goals-against"];
const PROFILES: NonNullable<TuneIn["profile"]>[] = ["modern", "rr98"];

function field(label: string, input: HTMLInputElement | HTMLSelectElement): HTMLLabelElement {
  return el("label", { class: "tune-field" }, label, input);
}

function choice(testid: string, options: string[]): HTMLSelectElement {
  return el("select", { "data-testid": testid }, ...options.map((o) => el("option", { value: o, text: o })));
}

/** Mount the panel into `container`; returns a function that stops its polling. */
export function mountTune(container: HTMLElement, api: Api): () => void {
  const params = el("input", { "data-testid": "tune-params", placeholder: "default set", size: "40" });
  const budget = el("input", { "data-testid": "tune-budget", type: "number", min: "1", value: "20" });
  const sessions = el("input", { "data-testid": "tune-sessions", type: "number", min: "1", value: "2" });
  const minutes = el("input", { "data-testid": "tune-minutes", type: "number", step: "any", value: "1" });
  const objective = choice("tune-objective", OBJECTIVES);
  const profile = choice("tune-profile", PROFILES);
  const holdout = el("input", { "data-testid": "tune-holdout-seeds", type: "number", min: "2", value: "4" });
  const top = el("input", { "data-testid": "tune-top", type: "number", min: "1", value: "3" });
  const start = el("button", { "data-testid": "tune-start", type: "button", text: "start tune" });
  const stop = el("button", { "data-testid": "tune-stop", type: "button", text: "stop" });
  const state = el("span", { "data-testid": "tune-state", text: "idle" });
  // A refused start stays on screen until the next start (the polls rewrite the state).
  const refused = el("div", { "data-testid": "tune-refused", class: "tune-refused" });
  const best = el("div", { "data-testid": "tune-best" });
  const verdict = el("div", { class: "tune-verdict" });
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
      field("objective ", objective),
      field("robots ", profile),
      field("held-out seeds ", holdout),
      field("re-score best ", top),
      start,
      stop,
      state,
    ),
    refused,
    best,
    table,
    verdict,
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
      ? `best weights: trial ${b.trial}, ` +
        Object.entries(b.params)
          .map(([k, v]) => `${k}=${v}`)
          .join(", ") +
        (status.preset ? `; saved as preset ${status.preset}` : "")
      : "";
    verdict.replaceChildren(...verdictElements(status));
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
      objective: objective.value as TuneIn["objective"],
      profile: profile.value as TuneIn["profile"],
      holdout: Number(holdout.value),
      top: Number(top.value),
    };
    if (params.value.trim()) body.params = params.value.trim();
    refused.textContent = "";
    try {
      const answer = await api.send<TuneStatus>("POST", "/api/tune", body);
      names = [];
      head.replaceChildren();
      render(answer);
    } catch (error) {
      refused.textContent = `not started: ${error instanceof ApiError ? error.message : String(error)}`;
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
