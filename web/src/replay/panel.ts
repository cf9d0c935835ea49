// The replay panel: the recordings list, and for the open one the timeline with its events,
// play/pause, speed, frame steps, jumps between events, bookmarks, what-if with its A/B overlay
// and the plots. It drives the page's one renderer through the host (the replay stream sends
// the live frame format), so it mounts into any container: a card today, a dock panel later.

import { el } from "../api.js";
import type { FrameBody } from "../protocol.js";
import { AbOverlay } from "./abview.js";
import { Plots } from "./plots.js";
import { Timeline } from "./timeline.js";
import type { FrameListener, LoopEvent, RecordingEntry, ReplayHello, ReplayHost, ReplayStatus, WhatIfAnswer } from "./types.js";

const SPEEDS = [1 / 16, 1 / 8, 1 / 4, 1 / 2, 1, 2, 4, 8, 16];
const LIVE = "live";
const NS = 1e9;

function speedLabel(speed: number): string {
  const a = Math.abs(speed);
  const text = a < 1 ? `1/${Math.round(1 / a)}` : String(a);
  return `${speed < 0 ? "−" : ""}${text}×`;
}

function clock(t_ns: number, start_ns: number): string {
  const s = Math.max(0, (t_ns - start_ns) / NS);
  const m = Math.floor(s / 60);
  return `${m}:${(s - m * 60).toFixed(2).padStart(5, "0")}`;
}

export class ReplayPanel implements FrameListener {
  name: string | null = null;
  status: ReplayStatus | null = null;
  cursor_ns = 0;
  events: LoopEvent[] = [];
  private readonly list: HTMLElement;
  private readonly player: HTMLElement;
  private readonly timeline: Timeline;
  private readonly overlay: AbOverlay;
  private readonly plots: Plots;
  private readonly time: HTMLElement;
  private readonly play: HTMLButtonElement;
  private readonly speed: HTMLSelectElement;
  private readonly kind: HTMLSelectElement;
  private readonly whatifParam: HTMLSelectElement;
  private readonly whatifValue: HTMLInputElement;
  private readonly whatifResult: HTMLElement;
  private readonly csv: HTMLAnchorElement;
  private readonly title: HTMLElement;
  private pendingSeek: number | null = null;
  private urlTimer = 0;

  constructor(
    readonly container: HTMLElement,
    private readonly host: ReplayHost,
  ) {
    container.classList.add("replay-panel");
    container.dataset["testid"] = "replay-panel";
    this.list = el("table", { class: "replay-list", "data-testid": "replay-list" });
    this.title = el("div", { class: "replay-title", "data-testid": "replay-title" });
    this.time = el("span", { class: "replay-time", "data-testid": "replay-time", text: "–" });
    this.play = el("button", { "data-testid": "replay-play", title: "play or pause (space, K)", text: "Play" }) as HTMLButtonElement;
    this.speed = el("select", { "data-testid": "replay-speed", title: "speed (J, L)" }) as HTMLSelectElement;
    for (const s of SPEEDS) this.speed.append(el("option", { value: String(s), text: speedLabel(s) }));
    this.speed.value = "1";
    this.kind = el("select", { "data-testid": "replay-event-kind", title: "event kind to jump between" }) as HTMLSelectElement;
    this.whatifParam = el("select", { "data-testid": "whatif-param", title: "the weight to change" }) as HTMLSelectElement;
    this.whatifValue = el("input", { "data-testid": "whatif-value", type: "number", step: "any", title: "its value in the what-if" }) as HTMLInputElement;
    this.whatifResult = el("span", { "data-testid": "whatif-result", class: "whatif-result" });
    this.csv = el("a", { "data-testid": "replay-csv", text: "CSV of ±10 s", download: "" }) as HTMLAnchorElement;
    const button = (testid: string, text: string, title: string, action: () => void): HTMLElement => {
      const b = el("button", { "data-testid": testid, title, text });
      b.addEventListener("click", action);
      return b;
    };
    const skip = el("input", { "data-testid": "replay-skip-stopped", type: "checkbox", checked: "" }) as HTMLInputElement;
    skip.addEventListener("change", () => this.host.send({ op: "skip_stopped", on: skip.checked }));
    const bookmarkLabel = el("input", { "data-testid": "replay-bookmark-label", placeholder: "bookmark label" }) as HTMLInputElement;
    const timelineBox = el("div", { class: "replay-timeline-box" });
    const plotsBox = el("div", { class: "replay-plots", "data-testid": "replay-plots" });
    this.player = el(
      "div",
      { class: "replay-player", hidden: "" },
      el("div", { class: "buttons" }, this.title, this.time),
      timelineBox,
      el(
        "div",
        { class: "buttons" },
        button("replay-step-back", "◀|", "one frame back (←)", () => this.step(-1)),
        this.play,
        button("replay-step-forward", "|▶", "one frame forward (→)", () => this.step(1)),
        this.speed,
        this.kind,
        button("replay-prev-event", "◀ event", "previous event of this kind", () => this.jump(-1)),
        button("replay-next-event", "event ▶", "next event of this kind", () => this.jump(1)),
        el("label", { title: "while playing, skip where the match clock stood still" }, skip, " skip stopped clock"),
      ),
      el("div", { class: "buttons" }, bookmarkLabel, button("replay-bookmark", "Bookmark", "a bookmark here (token)", () => void this.bookmark(bookmarkLabel.value))),
      el(
        "div",
        { class: "buttons" },
        this.whatifParam,
        this.whatifValue,
        button("whatif-run", "What-if here", "re-plan this moment with the weight changed (A: recorded, B: re-planned)", () => void this.whatIf(false)),
        button("whatif-range", "over the match", "how often each robot's decision changes over the whole recording", () => void this.whatIf(true)),
        button("whatif-clear", "clear A/B", "hide the A/B overlay", () => this.overlay.show(null)),
      ),
      this.whatifResult,
      plotsBox,
      el("div", { class: "buttons" }, this.csv, button("replay-close", "Back to live", "leave the replay (I)", () => this.close())),
    );
    container.append(
      el("div", { class: "buttons" }, button("replay-refresh", "Refresh", "list the recordings again", () => void this.refresh()), button("replay-instant", "Instant replay (I)", "the last 30 s of the live match", () => this.instant())),
      this.list,
      this.player,
    );
    this.timeline = new Timeline(timelineBox);
    this.timeline.onSeek = (t) => this.seek(t);
    this.overlay = new AbOverlay(host);
    this.plots = new Plots(plotsBox, host.api);
    this.play.addEventListener("click", () => this.togglePlay());
    this.speed.addEventListener("change", () => this.host.send({ op: "speed", speed: Number(this.speed.value) }));
    this.whatifParam.addEventListener("change", () => this.fillWhatIfValue());
    document.addEventListener("keydown", (e) => this.onKey(e));
  }

  // --- the list -----------------------------------------------------------------------------

  async refresh(): Promise<void> {
    let entries: RecordingEntry[] = [];
    try {
      entries = (await this.host.api.get<{ recordings: RecordingEntry[] }>("/api/recordings")).recordings;
    } catch (error) {
      this.host.feedback(`recordings: ${String(error)}`, false);
    }
    const head = el("tr", {}, ...["name", "date", "duration", "score", "size", "state", ""].map((h) => el("th", { text: h })));
    const rows = entries.map((r) => {
      const playable = (r.status === "finished" || r.status === "recovered") && !r.reason;
      const open = el("button", { "data-testid": `replay-open-${r.name}`, text: "Open", title: r.reason ?? "replay it" });
      if (!playable) open.setAttribute("disabled", "");
      open.addEventListener("click", () => this.open(r.name, null));
      const state = r.current ? "recording now" : r.status;
      return el(
        "tr",
        { "data-testid": `replay-row-${r.name}`, "data-status": r.status },
        el("td", { text: r.name }),
        el("td", { text: r.started_utc ? new Date(r.started_utc).toLocaleString() : "–" }),
        el("td", { text: `${r.duration_s.toFixed(1)} s` }),
        el("td", { text: `${r.score.for}–${r.score.against}` }),
        el("td", { text: `${(r.size_bytes / 1e6).toFixed(2)} MB` }),
        el("td", { text: r.reason ? `${state}: ${r.reason}` : state, title: r.reason ?? "" }),
        el("td", {}, open),
      );
    });
    this.list.replaceChildren(head, ...rows);
  }

  // --- opening and closing ----------------------------------------------------------------

  open(name: string, t_ns: number | null): void {
    this.name = name;
    this.pendingSeek = t_ns;
    this.overlay.show(null);
    this.player.hidden = false;
    this.title.textContent = name === LIVE ? "instant replay: the last 30 s" : name;
    this.container.dataset["open"] = name;
    this.host.streamFrom(`/ws/replay?name=${encodeURIComponent(name)}`);
    if (name !== LIVE) void this.loadEvents(name);
  }

  instant(): void {
    if (!this.host.live()) {
      this.host.feedback("instant replay needs a live match", false);
      return;
    }
    this.open(LIVE, null);
  }

  close(): void {
    this.name = null;
    this.status = null;
    this.player.hidden = true;
    this.overlay.show(null);
    delete this.container.dataset["open"];
    this.host.streamFrom(null);
    this.writeUrl(true);
  }

  private async loadEvents(name: string): Promise<void> {
    try {
      const out = await this.host.api.get<{ events: LoopEvent[] }>(`/api/recordings/${encodeURIComponent(name)}/events`);
      this.events = out.events;
    } catch (error) {
      this.events = [];
      this.host.feedback(`events: ${String(error)}`, false);
    }
    const kinds = [...new Set(this.events.map((e) => e.kind))].sort();
    const chosen = this.kind.value;
    this.kind.replaceChildren(el("option", { value: "", text: "any event" }), ...kinds.map((k) => el("option", { value: k, text: k })));
    if (kinds.includes(chosen)) this.kind.value = chosen;
    if (this.status) this.timeline.set(this.status.start_ns, this.status.end_ns, this.events);
  }

  // --- the stream's messages (called by the page) -------------------------------------------

  onHello(hello: ReplayHello): void {
    this.onStatus(hello.replay);
    const params = hello.params;
    const chosen = this.whatifParam.value;
    this.whatifParam.replaceChildren(...params.map((p) => el("option", { value: p.name, text: p.name, "data-value": String(p.value) })));
    if (params.some((p) => p.name === chosen)) this.whatifParam.value = chosen;
    this.fillWhatIfValue();
    this.plots.name = this.name === LIVE ? "" : (this.name ?? "");
    if (this.pendingSeek !== null) {
      this.seek(this.pendingSeek);
      this.pendingSeek = null;
    } else if (this.name === LIVE) {
      this.host.send({ op: "play" });
    }
  }

  onStatus(status: ReplayStatus): void {
    this.status = status;
    this.timeline.set(status.start_ns, status.end_ns, this.events);
    this.plots.start_ns = status.start_ns;
    this.plots.end_ns = status.end_ns;
    this.play.textContent = status.playing ? "Pause" : "Play";
    this.play.dataset["playing"] = String(status.playing);
    this.speed.value = String(Math.abs(status.speed));
    this.container.dataset["speed"] = String(status.speed);
    // Where the server's cursor is: once the frame shown (data-t) is there, a step has landed.
    this.container.dataset["cursor"] = String(status.t_ns);
  }

  onFrame(frame: FrameBody): void {
    if (this.name === null) return;
    this.cursor_ns = frame.t_ns;
    this.container.dataset["seq"] = String(frame.seq);
    this.container.dataset["t"] = String(frame.t_ns);
    if (this.name === LIVE && frame.events) this.events.push(...frame.events);
    this.timeline.setCursor(frame.t_ns);
    if (this.status) this.time.textContent = `${clock(frame.t_ns, this.status.start_ns)} / ${clock(this.status.end_ns, this.status.start_ns)}`;
    this.csv.href = this.plots.csvUrl(Math.max(this.status?.start_ns ?? 0, frame.t_ns - 10 * NS), frame.t_ns + 10 * NS);
    this.overlay.draw();
    void this.plots.follow(frame.t_ns);
    this.writeUrl(false);
  }

  /** Where the probe reads a field's exact values while a replay is open (the tick under the
   * cursor), or null: the live tick's. */
  fieldsUrl(key: string): string | null {
    if (this.name === null) return null;
    return `/api/recordings/${encodeURIComponent(this.name)}/fields?key=${encodeURIComponent(key)}&t_ns=${this.cursor_ns}`;
  }

  // --- controls -----------------------------------------------------------------------------

  seek(t_ns: number): void {
    this.overlay.show(null);
    this.host.send({ op: "seek", t_ns: Math.round(t_ns) });
  }

  step(frames: number): void {
    this.overlay.show(null);
    this.host.send({ op: "step", frames });
  }

  togglePlay(): void {
    this.host.send({ op: this.status?.playing ? "pause" : "play" });
  }

  /** J, K, L as video editors have them: J backwards, K pause, L forwards (again: faster). */
  shuttle(direction: -1 | 0 | 1): void {
    if (direction === 0) {
      this.host.send({ op: "pause" });
      return;
    }
    const now = this.status?.speed ?? 1;
    const playing = this.status?.playing ?? false;
    const speed = playing && Math.sign(now) === direction ? Math.min(Math.abs(now) * 2, 16) * direction : direction;
    this.host.send({ op: "speed", speed });
    this.host.send({ op: "play" });
  }

  jump(direction: -1 | 1): void {
    const kind = this.kind.value;
    const candidates = this.events.filter((e) => !kind || e.kind === kind);
    const here = this.cursor_ns;
    const target = direction > 0 ? candidates.find((e) => e.t_ns > here + 1) : [...candidates].reverse().find((e) => e.t_ns < here - 1);
    if (!target) {
      this.host.feedback(`no ${direction > 0 ? "later" : "earlier"} ${kind || "event"}`, false);
      return;
    }
    this.seek(target.t_ns);
  }

  async bookmark(label: string): Promise<void> {
    if (!this.name || this.name === LIVE) return;
    try {
      await this.host.api.send("POST", `/api/recordings/${encodeURIComponent(this.name)}/bookmarks`, { t_ns: this.cursor_ns, label });
      this.host.feedback(`bookmark at ${clock(this.cursor_ns, this.status?.start_ns ?? 0)}`, true);
      await this.loadEvents(this.name);
    } catch (error) {
      this.host.feedback(`bookmark: ${String(error)}`, false);
    }
  }

  private fillWhatIfValue(): void {
    const option = this.whatifParam.selectedOptions[0];
    if (option) this.whatifValue.value = option.dataset["value"] ?? "";
  }

  async whatIf(range: boolean): Promise<void> {
    if (!this.name || this.name === LIVE) return;
    const params = { [this.whatifParam.value]: Number(this.whatifValue.value) };
    const body = range ? { params } : { t_ns: this.cursor_ns, params };
    this.whatifResult.textContent = "re-planning…";
    try {
      const out = await this.host.api.send<WhatIfAnswer>("POST", `/api/recordings/${encodeURIComponent(this.name)}/whatif`, body);
      if (range) {
        const robots = Object.entries(out.per_robot).map(([id, r]) => `${id}: ${(100 * r.changed_fraction).toFixed(1)}%`);
        this.whatifResult.textContent = `${(100 * out.changed_fraction).toFixed(1)}% of ${out.frames_planned} plans change (${robots.join(", ")})`;
      } else {
        const frame = out.frames[0] ?? null;
        this.overlay.show(frame);
        this.whatifResult.textContent = frame ? (frame.changed ? `robots ${frame.changed_robots.join(", ")} change` : "no robot changes") : "nothing planned here";
      }
      this.whatifResult.dataset["fraction"] = String(out.changed_fraction);
    } catch (error) {
      this.whatifResult.textContent = `what-if: ${String(error)}`;
    }
  }

  // --- keyboard and the URL ---------------------------------------------------------------

  private onKey(e: KeyboardEvent): void {
    const target = e.target as HTMLElement | null;
    if (target && (target.tagName === "INPUT" || target.tagName === "SELECT" || target.tagName === "TEXTAREA")) return;
    const key = e.key.toLowerCase();
    if (key === "i") {
      if (this.name === LIVE) this.close();
      else if (this.name === null) this.instant();
      e.preventDefault();
      return;
    }
    if (this.name === null) return;
    if (key === " ") this.togglePlay();
    else if (key === "arrowleft") this.step(e.shiftKey ? -10 : -1);
    else if (key === "arrowright") this.step(e.shiftKey ? 10 : 1);
    else if (key === "j") this.shuttle(-1);
    else if (key === "k") this.shuttle(0);
    else if (key === "l") this.shuttle(1);
    else return;
    e.preventDefault();
  }

  private writeUrl(now: boolean): void {
    window.clearTimeout(this.urlTimer);
    const write = (): void => {
      const url = new URL(location.href);
      if (this.name && this.name !== LIVE) {
        url.searchParams.set("rec", this.name);
        url.searchParams.set("t", String(this.cursor_ns));
      } else {
        url.searchParams.delete("rec");
        url.searchParams.delete("t");
      }
      history.replaceState(null, "", url.toString());
    };
    if (now) write();
    else this.urlTimer = window.setTimeout(write, 200);
  }

  /** Open what the URL names (``?rec=NAME&t=T``): a link opens the same moment. */
  openFromUrl(): boolean {
    const params = new URLSearchParams(location.search);
    const name = params.get("rec");
    if (!name) return false;
    const t = params.get("t");
    this.open(name, t === null ? null : Number(t));
    return true;
  }
}

export function mountReplay(container: HTMLElement, host: ReplayHost): ReplayPanel {
  const panel = new ReplayPanel(container, host);
  void panel.refresh();
  return panel;
}
