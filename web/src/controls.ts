// Match control: start, pause, reset, speed, coordination, opposition, failure injection, and
// HALT (button and keyboard: Escape, or H outside a text box), each reporting to the feedback line.

import { Api, el, feedback } from "./api.js";
import type { ControlOut, SimState } from "./wire.gen.js";

/** What the controls show: a control answer, or the same read off a stream frame. */
type ControlView = Pick<ControlOut, "state" | "coordination"> & { sim: Pick<SimState, "speed" | "opponents" | "failed"> | null };

function $(id: string): HTMLElement {
  const node = document.getElementById(id);
  if (!node) throw new Error(`the page has no #${id}`);
  return node;
}

export class MatchControls {
  private enabled = false;

  constructor(private readonly api: Api) {
    $("halt").addEventListener("click", () => void this.halt());
    document.addEventListener("keydown", (event) => {
      const typing = event.target instanceof HTMLInputElement || event.target instanceof HTMLSelectElement;
      if (event.key === "Escape" || (!typing && (event.key === "h" || event.key === "H"))) {
        // Escape keeps its default too: it also closes an open dialog (the help sheet).
        if (event.key !== "Escape") event.preventDefault();
        void this.halt();
      }
    });
    $("start").addEventListener("click", () => void this.start());
    $("pause").addEventListener("click", () => void this.pause());
    $("reset").addEventListener("click", () => {
      const seed = ($("seed") as HTMLInputElement).value.trim();
      void this.post("reset", "match reset", seed === "" ? undefined : { seed: Number(seed) });
    });
    $("speed").addEventListener("change", () => {
      const speed = Number(($("speed") as HTMLSelectElement).value);
      void this.settings({ speed }, `speed ×${speed}`);
    });
    $("coordination").addEventListener("change", () => {
      const on = ($("coordination") as HTMLInputElement).checked;
      void this.settings({ coordination: on }, on ? "coordination on (MAPS)" : "coordination off (control arm)");
    });
    $("opponents").addEventListener("change", () => {
      const preset = ($("opponents") as HTMLSelectElement).value;
      void this.settings({ opponents: preset }, `opposition: ${preset}`);
    });
    $("fail").addEventListener("click", () => void this.failure(true));
    $("repair").addEventListener("click", () => void this.failure(false));
  }

  setOpponents(presets: string[]): void {
    const select = $("opponents") as HTMLSelectElement;
    select.replaceChildren(...presets.map((p) => el("option", { value: p, text: p })));
  }

  setRobots(ids: number[]): void {
    const select = $("failure-robot") as HTMLSelectElement;
    if (select.options.length === ids.length) return;
    select.replaceChildren(...ids.map((id) => el("option", { value: String(id), text: `robot ${id}` })));
  }

  setEnabled(on: boolean): void {
    this.enabled = on;
    for (const node of document.querySelectorAll<HTMLInputElement | HTMLButtonElement | HTMLSelectElement>(".needs-token")) {
      node.disabled = !on;
      node.title = on ? node.title.replace(/ \(needs the token\)$/, "") : `${node.title.replace(/ \(needs the token\)$/, "")} (needs the token)`;
    }
  }

  /** The server's control state into the widgets (without firing their change handlers). */
  show(out: ControlView): void {
    ($("coordination") as HTMLInputElement).checked = out.coordination;
    if (out.sim) {
      const speed = $("speed") as HTMLSelectElement;
      if (document.activeElement !== speed) speed.value = String(out.sim.speed);
      const opponents = $("opponents") as HTMLSelectElement;
      if (document.activeElement !== opponents) opponents.value = out.sim.opponents;
    }
  }

  async start(): Promise<void> {
    await this.post("start", "started");
  }

  async pause(): Promise<void> {
    await this.post("pause", "paused");
  }

  async halt(): Promise<void> {
    const button = $("halt");
    button.classList.add("pressed");
    window.setTimeout(() => button.classList.remove("pressed"), 400);
    if (!this.enabled) {
      feedback("HALT needs the token: open the link the console printed", false);
      return;
    }
    // A HALT must get through: retry a few times before reporting failure.
    for (let attempt = 1; attempt <= 4; attempt++) {
      try {
        const out = await this.api.send<ControlOut>("POST", "/api/match/halt");
        feedback(`HALT: every robot stopped (state ${out.state}); Start resumes`, true);
        return;
      } catch (error) {
        if (attempt === 4) feedback(`HALT FAILED: ${error instanceof Error ? error.message : String(error)}`, false);
        else await new Promise((r) => setTimeout(r, 150));
      }
    }
  }

  private async post(action: string, done: string, body?: unknown): Promise<void> {
    try {
      const out = await this.api.send<ControlOut>("POST", `/api/match/${action}`, body);
      this.show(out);
      feedback(`${done} (state ${out.state})`, true);
    } catch (error) {
      feedback(`${action} refused: ${error instanceof Error ? error.message : String(error)}`, false);
    }
  }

  private async settings(body: Record<string, unknown>, done: string): Promise<void> {
    try {
      const out = await this.api.send<ControlOut>("PUT", "/api/match/settings", body);
      this.show(out);
      feedback(done, true);
    } catch (error) {
      feedback(`setting refused: ${error instanceof Error ? error.message : String(error)}`, false);
    }
  }

  private async failure(failed: boolean): Promise<void> {
    const id = ($("failure-robot") as HTMLSelectElement).value;
    try {
      await this.api.send("POST", `/api/match/robots/${id}/failure`, { failed });
      feedback(failed ? `robot ${id} failed (stops obeying)` : `robot ${id} repaired`, true);
    } catch (error) {
      feedback(`failure refused: ${error instanceof Error ? error.message : String(error)}`, false);
    }
  }
}
