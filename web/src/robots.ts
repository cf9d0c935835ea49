// The robots panel: one row per home robot (id, role, command, target, speed, health, and what the
// last radio frame carried for it) and the opponents, numbered as on the field.

import { $, el } from "./api.js";
import { robotHealth } from "./field_state.js";
import type { FrameBody } from "./protocol.js";

interface Seen {
  t_ns: number;
  x_mm: number;
  y_mm: number;
  speed_mps: number;
}

/** Speeds from successive frames, smoothed a little (vision is noisy at the millimetre). */
class Speeds {
  private last = new Map<string, Seen>();

  update(key: string, t_ns: number, x_mm: number, y_mm: number): number {
    const prev = this.last.get(key);
    let speed = prev?.speed_mps ?? 0;
    if (prev && t_ns > prev.t_ns) {
      const instant = Math.hypot(x_mm - prev.x_mm, y_mm - prev.y_mm) / ((t_ns - prev.t_ns) / 1e6);
      speed = 0.7 * speed + 0.3 * instant;
    }
    if (!prev || t_ns !== prev.t_ns) this.last.set(key, { t_ns, x_mm, y_mm, speed_mps: speed });
    return speed;
  }
}

const m = (mm: number): string => (mm / 1000).toFixed(2);

export class RobotsPanel {
  private readonly speeds = new Speeds();
  private readonly home = $("robots");
  private readonly others = $("opponents-list");

  /** Every frame: speeds need each position (cheap); the table itself is redrawn by show(). */
  track(frame: FrameBody): void {
    for (const [id, x, y] of frame.world.home) this.speeds.update(`h${id}`, frame.t_ns, x, y);
    frame.world.opponents.forEach(([x, y], i) => this.speeds.update(`o${i}`, frame.t_ns, x, y));
  }

  show(frame: FrameBody): void {
    const plan = new Map((frame.plan?.robots ?? []).map((r) => [r[0], r]));
    const health = robotHealth(frame);
    const rows = frame.world.home.map(([id, x, y, , role]) => {
      const cmd = plan.get(id);
      const status = health.get(id) ?? "ok";
      const speed = this.speeds.update(`h${id}`, frame.t_ns, x, y);
      // What went on the air this tick: the plan's command, or HALT_ALL while the loop holds.
      const radio = !frame.sent ? "HALT_ALL" : cmd ? `${cmd[1]} ${m(cmd[2])}, ${m(cmd[3])}` : "not in frame";
      return el(
        "tr",
        { "data-testid": `robot-row-${id}`, "data-health": status, class: status === "ok" ? "" : `health-${status.replace(/\s+/g, "-")}` },
        el("td", { text: String(id) }),
        el("td", { "data-testid": `robot-role-${id}`, text: role }),
        el("td", { "data-testid": `robot-command-${id}`, text: cmd ? cmd[1] : "–" }),
        el("td", { text: cmd && cmd[1] !== "halt" ? `${m(cmd[2])}, ${m(cmd[3])}` : "–" }),
        el("td", { text: speed.toFixed(2) }),
        el("td", { "data-testid": `robot-health-${id}`, text: status }),
        el("td", { "data-testid": `robot-radio-${id}`, text: radio }),
      );
    });
    this.home.replaceChildren(...rows);
    this.others.replaceChildren(
      ...frame.world.opponents.map(([x, y], i) =>
        el("tr", { "data-testid": `opponent-row-${i + 1}` }, el("td", { text: String(i + 1) }), el("td", { text: `${m(x)}, ${m(y)}` }), el("td", { text: this.speeds.update(`o${i}`, frame.t_ns, x, y).toFixed(2) })),
      ),
    );
  }
}
