// Weight tuning: every planner parameter from the one schema as slider + number (grouped,
// searchable, default shown, changed ones highlighted), applied live through PUT /api/params;
// reset one or all; named presets; the change log. Read-only without the token.

import { Api, ApiError, el, feedback } from "./api.js";
import type { ParamSpec } from "./protocol.js";
import type { ParamLogEntry, ParamsLog, ParamsOut, Presets as PresetList } from "./wire.gen.js";

interface Row {
  spec: ParamSpec;
  root: HTMLElement;
  range: HTMLInputElement;
  number: HTMLInputElement;
  message: HTMLElement;
  editing: boolean;
  timer: number | undefined;
  /** Edits made on this row; an answer to an older one must not show over a newer one. */
  seq: number;
}

export class ParamsPanel {
  private rows = new Map<string, Row>();
  private rev = 0;
  private enabled = false;
  private polling = false;
  private pollAgain = false;
  /** Changes this page has in flight, and how many it has finished: a poll answered across
   * one may hold the value from before it. */
  private inflight = 0;
  private sent = 0;
  /** Changes go out one at a time, in the order made (two in flight may land in either order). */
  private queue: Promise<void> = Promise.resolve();
  private undo: Record<string, number> | null = null;

  constructor(
    private readonly api: Api,
    private readonly root: HTMLElement,
    private readonly logList: HTMLElement,
  ) {}

  build(specs: ParamSpec[]): void {
    this.root.replaceChildren();
    this.rows.clear();
    const groups = new Map<string, ParamSpec[]>();
    for (const spec of specs) groups.set(spec.group, [...(groups.get(spec.group) ?? []), spec]);
    for (const [group, members] of groups) {
      const details = el("details", { open: "", class: "param-group", "data-testid": `param-group-${group}` });
      details.append(el("summary", { text: `${group} (${members.length})` }));
      for (const spec of members) details.append(this.row(spec));
      this.root.append(details);
    }
    this.setEnabled(this.enabled);
  }

  private row(spec: ParamSpec): HTMLElement {
    const title = `${spec.help}\n[${spec.min} … ${spec.max}${spec.unit ? " " + spec.unit : ""}, step ${spec.step}; default ${spec.default}]`;
    const range = el("input", { type: "range", min: String(spec.min), max: String(spec.max), step: String(spec.step), "aria-label": spec.name });
    const number = el("input", { type: "number", min: String(spec.min), max: String(spec.max), step: String(spec.step), "aria-label": `${spec.name} value` });
    const reset = el("button", { class: "mini", title: `reset to the default, ${spec.default}`, text: "↺" });
    const message = el("div", { class: "param-message", "data-testid": `param-message-${spec.name}` });
    const root = el(
      "div",
      { class: "param", "data-testid": `param-${spec.name}`, "data-name": spec.name, title },
      el("label", { class: "param-name", text: spec.name }),
      range,
      number,
      el("span", { class: "unit", text: spec.unit || "" }),
      el("span", { class: "default", text: `def ${spec.default}` }),
      reset,
      message,
    );
    const row: Row = { spec, root, range, number, message, editing: false, timer: undefined, seq: 0 };
    this.rows.set(spec.name, row);
    this.show(row, spec.value);
    range.addEventListener("input", () => {
      row.editing = true;
      number.value = range.value;
      window.clearTimeout(row.timer);
      // Debounced: a drag sends a change every 120 ms, not one per pixel.
      row.timer = window.setTimeout(() => void this.apply(row, Number(range.value)), 120);
    });
    range.addEventListener("change", () => {
      window.clearTimeout(row.timer);
      void this.apply(row, Number(range.value));
    });
    number.addEventListener("focus", () => (row.editing = true));
    number.addEventListener("change", () => void this.apply(row, number.valueAsNumber));
    number.addEventListener("blur", () => (row.editing = false));
    reset.addEventListener("click", () => void this.apply(row, spec.default));
    return root;
  }

  private show(row: Row, value: number): void {
    row.spec.value = value;
    row.range.value = String(value);
    row.number.value = String(value);
    row.root.classList.toggle("changed", value !== row.spec.default);
  }

  private async apply(row: Row, value: number): Promise<void> {
    const name = row.spec.name;
    if (!Number.isFinite(value)) {
      this.refuse(row, `${name}: enter a number`);
      return;
    }
    const seq = ++row.seq;
    try {
      const out = await this.change<ParamsOut>("PUT", "/api/params", { [name]: value });
      this.clearRefusals(); // an older refusal no longer describes what the server holds
      // This row shows what the server took; the others only if the operator is not typing in
      // one (forcing them would wipe a value typed meanwhile, and its change would never fire).
      this.update(out.params);
      const mine = out.params.find((p) => p.name === name);
      // Not over a newer edit of this row, nor over a value being typed in its box since.
      const typing = document.activeElement === row.number && row.number.value !== String(value);
      if (mine && seq === row.seq && !typing) this.show(row, mine.value);
      else if (mine) row.spec.value = mine.value;
      feedback(`${name} = ${value} (applies on the next tick)`, true);
      void this.poll();
    } catch (error) {
      if (seq === row.seq) this.refuse(row, error instanceof ApiError ? error.message : String(error));
    } finally {
      // Still editing while the operator's cursor is in the number box.
      if (seq === row.seq) row.editing = document.activeElement === row.number;
    }
  }

  /** Every change this page sends (an edit, a reset, an undo) goes through here, so that a poll
   * answered across it does not show the values from before it. */
  private async change<T>(method: string, path: string, body?: unknown): Promise<T> {
    this.inflight++;
    const turn = this.queue.then(() => this.api.send<T>(method, path, body));
    this.queue = turn.then(
      () => undefined,
      () => undefined,
    );
    try {
      return await turn;
    } finally {
      this.inflight--;
      this.sent++;
    }
  }

  private clearRefusals(): void {
    for (const other of this.rows.values()) {
      other.message.textContent = "";
      other.root.classList.remove("refused");
    }
  }

  private refuse(row: Row, message: string): void {
    row.message.textContent = `refused: ${message}`;
    row.root.classList.add("refused");
    this.show(row, row.spec.value); // back to the value the server holds
    feedback(`refused: ${message}`, false);
  }

  /** Show the server's values (skipping a control the operator is using, unless forced). */
  update(params: ParamSpec[], force = false): void {
    for (const spec of params) {
      const row = this.rows.get(spec.name);
      if (row && (force || !row.editing)) this.show(row, spec.value);
    }
  }

  filter(text: string): void {
    const needle = text.trim().toLowerCase();
    for (const row of this.rows.values()) {
      const hit = !needle || row.spec.name.includes(needle) || row.spec.help.toLowerCase().includes(needle) || row.spec.group.includes(needle);
      row.root.hidden = !hit;
    }
    for (const group of this.root.querySelectorAll<HTMLDetailsElement>("details")) {
      const any = [...group.querySelectorAll<HTMLElement>(".param")].some((r) => !r.hidden);
      group.hidden = !any;
      if (needle && any) group.open = true;
    }
  }

  setEnabled(on: boolean): void {
    this.enabled = on;
    for (const row of this.rows.values()) {
      for (const input of row.root.querySelectorAll<HTMLInputElement | HTMLButtonElement>("input, button")) input.disabled = !on;
    }
  }

  async resetAll(): Promise<void> {
    // What "Undo reset" puts back: the values that differed from their defaults.
    const before: Record<string, number> = {};
    for (const row of this.rows.values()) if (row.spec.value !== row.spec.default) before[row.spec.name] = row.spec.value;
    try {
      const out = await this.change<ParamsOut>("POST", "/api/params/reset");
      this.clearRefusals();
      this.update(out.params, true);
      this.undo = Object.keys(before).length ? before : null;
      const undo = document.getElementById("params-undo");
      if (undo) undo.hidden = this.undo === null;
      feedback(this.undo ? `every parameter back to its default (${Object.keys(before).length} changed; Undo reset puts them back)` : "every parameter back to its default", true);
      void this.poll();
    } catch (error) {
      feedback(`reset refused: ${String(error instanceof Error ? error.message : error)}`, false);
    }
  }

  async undoReset(): Promise<void> {
    const values = this.undo;
    if (!values) return;
    try {
      const out = await this.change<ParamsOut>("PUT", "/api/params", values);
      this.undo = null;
      const undo = document.getElementById("params-undo");
      if (undo) undo.hidden = true;
      this.update(out.params, true);
      feedback(`reset undone: ${Object.keys(values).length} values back`, true);
      void this.poll();
    } catch (error) {
      feedback(`undo refused: ${String(error instanceof Error ? error.message : error)}`, false);
    }
  }

  /** New change-log entries (and the values, when something changed anywhere). */
  async poll(): Promise<void> {
    // One poll at a time; one asked for meanwhile runs after it (dropping it could leave the
    // panel on an answer from before the latest change).
    if (this.polling) {
      this.pollAgain = true;
      return;
    }
    this.polling = true;
    this.pollAgain = false;
    const sent = this.sent;
    try {
      const log = await this.api.get<ParamsLog>(`/api/params/log?since=${this.rev}`);
      if (log.entries.length > 0 || log.rev < this.rev) {
        for (const entry of log.entries) this.logList.prepend(this.logItem(entry));
        while (this.logList.children.length > 100) this.logList.lastElementChild?.remove();
        this.rev = log.rev;
        const params = await this.api.get<ParamsOut>("/api/params");
        // A change sent meanwhile is newer than this answer: its own reply shows it.
        if (sent === this.sent && this.inflight === 0) this.update(params.params);
      }
    } catch {
      // the connection line reports an unreachable console
    } finally {
      this.polling = false;
    }
    if (this.pollAgain) await this.poll();
  }

  private logItem(entry: ParamLogEntry): HTMLElement {
    const when = new Date(Date.now() - entry.age_s * 1000).toLocaleTimeString();
    const names = Object.entries(entry.changes);
    const text = names.length
      ? names.map(([name, [old, value]]) => `${name} ${old} → ${value}`).join(", ")
      : "no change";
    return el("li", { "data-testid": "change-log-entry" }, el("time", { text: when }), el("b", { text: entry.by }), el("span", { text }));
  }
}

export class Presets {
  constructor(
    private readonly api: Api,
    private readonly select: HTMLSelectElement,
    private readonly onLoaded: (params: ParamSpec[]) => void,
  ) {}

  async refresh(): Promise<void> {
    const out = await this.api.get<PresetList>("/api/presets");
    const current = this.select.value;
    this.select.replaceChildren(...out.presets.map((name) => el("option", { value: name, text: name })));
    if (out.presets.includes(current)) this.select.value = current;
  }

  async save(name: string): Promise<void> {
    if (!name) {
      feedback("preset not saved: give it a name first", false);
      document.getElementById("preset-name")?.focus();
      return;
    }
    try {
      await this.api.send("PUT", `/api/presets/${encodeURIComponent(name)}`);
      await this.refresh();
      this.select.value = name;
      feedback(`preset ${name} saved`, true);
    } catch (error) {
      feedback(`preset not saved: ${error instanceof Error ? error.message : String(error)}`, false);
    }
  }

  async load(name: string): Promise<void> {
    if (!name) {
      feedback("choose a preset to load", false);
      return;
    }
    try {
      const out = await this.api.send<ParamsOut>("POST", `/api/presets/${encodeURIComponent(name)}/load`);
      this.onLoaded(out.params);
      feedback(`preset ${name} loaded`, true);
    } catch (error) {
      feedback(`preset not loaded: ${error instanceof Error ? error.message : String(error)}`, false);
    }
  }
}
