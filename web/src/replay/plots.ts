// Plots tied to the replay cursor: ball speed, possession, per-stage latency and the radio's
// rate over a window around the cursor (from the recording's series), and a CSV of a range.

import type { Api } from "../api.js";

interface Series {
  columns: string[];
  rows: (number | string | null)[][];
}

const WINDOW_NS = 10_000_000_000;
const PLOTS: { label: string; columns: string[]; colours: string[] }[] = [
  { label: "ball speed (m/s)", columns: ["ball_speed_mps"], colours: ["#ef6c00"] },
  { label: "possession (home 1, away -1)", columns: ["possession"], colours: ["#2e7d32"] },
  { label: "latency (us): vision, plan, total", columns: ["vision_us", "plan_us", "total_us"], colours: ["#6a1b9a", "#1565c0", "#424242"] },
  { label: "radio (frames/s)", columns: ["radio_frames_per_s"], colours: ["#00838f"] },
];

function value(column: string, cell: number | string | null): number | null {
  if (column === "possession") return cell === "home" ? 1 : cell === "away" ? -1 : 0;
  return typeof cell === "number" ? cell : null;
}

export class Plots {
  private readonly canvases: HTMLCanvasElement[] = [];
  private series: Series | null = null;
  private window: [number, number] = [0, 0];
  private pending = false;
  name = "";
  start_ns = 0;
  end_ns = 0;

  constructor(
    container: HTMLElement,
    private readonly api: Api,
  ) {
    for (const plot of PLOTS) {
      const canvas = document.createElement("canvas");
      canvas.className = "replay-plot";
      canvas.height = 60;
      canvas.title = plot.label;
      canvas.dataset["testid"] = `replay-plot-${plot.columns[0]}`;
      const label = document.createElement("div");
      label.className = "replay-plot-label";
      label.textContent = plot.label;
      container.append(label, canvas);
      this.canvases.push(canvas);
    }
  }

  /** The CSV of [from, to] of the open recording (the server writes every tick). */
  csvUrl(from_ns: number, to_ns: number): string {
    const q = new URLSearchParams({ from_ns: String(from_ns), to_ns: String(to_ns) });
    return `/api/recordings/${encodeURIComponent(this.name)}/series.csv?${q.toString()}`;
  }

  async follow(cursor_ns: number): Promise<void> {
    if (!this.name) return;
    const [lo, hi] = this.window;
    if (!(cursor_ns - WINDOW_NS / 4 < lo || cursor_ns + WINDOW_NS / 4 > hi) && this.series) {
      this.draw(cursor_ns);
      return;
    }
    if (this.pending) return;
    this.pending = true;
    const from = Math.max(this.start_ns, cursor_ns - WINDOW_NS / 2);
    const to = Math.min(this.end_ns, from + WINDOW_NS);
    try {
      const q = new URLSearchParams({ from_ns: String(from), to_ns: String(to) });
      this.series = await this.api.get<Series>(`/api/recordings/${encodeURIComponent(this.name)}/series?${q.toString()}`);
      this.window = [from, to];
    } catch {
      this.series = null;
    } finally {
      this.pending = false;
    }
    this.draw(cursor_ns);
  }

  private draw(cursor_ns: number): void {
    const series = this.series;
    if (!series) return;
    const [lo, hi] = this.window;
    const t = series.columns.indexOf("t_ns");
    PLOTS.forEach((plot, i) => {
      const canvas = this.canvases[i];
      const ctx = canvas?.getContext("2d");
      if (!canvas || !ctx) return;
      canvas.width = Math.max(canvas.clientWidth, 100);
      ctx.clearRect(0, 0, canvas.width, canvas.height);
      const x = (tn: number): number => ((tn - lo) / Math.max(hi - lo, 1)) * canvas.width;
      plot.columns.forEach((column, k) => {
        const c = series.columns.indexOf(column);
        const points = series.rows.map((r) => [Number(r[t]), value(column, r[c] ?? null)] as const).filter((p) => p[1] !== null) as [number, number][];
        if (!points.length) return;
        const ys = points.map((p) => p[1]);
        const min = Math.min(...ys, column === "possession" ? -1 : 0);
        const max = Math.max(...ys, min + 1e-9);
        const y = (v: number): number => canvas.height - 4 - ((v - min) / (max - min)) * (canvas.height - 8);
        ctx.strokeStyle = plot.colours[k] ?? "#000";
        ctx.beginPath();
        points.forEach(([tn, v], j) => (j ? ctx.lineTo(x(tn), y(v)) : ctx.moveTo(x(tn), y(v))));
        ctx.stroke();
      });
      ctx.fillStyle = "#000";
      ctx.fillRect(Math.round(x(cursor_ns)), 0, 1, canvas.height);
    });
  }
}
