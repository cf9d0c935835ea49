// Replay's messages (docs/recordings.md): the recordings list, the replay stream's status, the
// events, what-if answers; and what the replay panel needs from the page that hosts it.

import type { Api } from "../api.js";
import type { FrameBody, LoopEvent } from "../protocol.js";

export interface RecordingEntry {
  name: string;
  start_ns: number | null;
  end_ns: number | null;
  duration_s: number;
  size_bytes: number;
  finished: boolean;
  status: "finished" | "recovered" | "unfinished" | "damaged";
  reason: string | null;
  started_utc: string | null;
  version: string | null;
  current: boolean;
  score: { for: number; against: number };
  events: number;
}

export interface ReplayStatus {
  type: "replay";
  t_ns: number;
  start_ns: number;
  end_ns: number;
  playing: boolean;
  speed: number;
  skip_stopped: boolean;
  ended: boolean;
}

export type { LoopEvent };

export interface PlanJson {
  mode: string;
  kicker: number | null;
  robots: { id: number; role: string; command: string; target: { x: number; y: number } }[];
}

export interface WhatIfFrame {
  t_ns: number;
  seq: number;
  recorded: PlanJson;
  replanned: PlanJson;
  changed: boolean;
  changed_robots: number[];
}

export interface WhatIfAnswer {
  frames: WhatIfFrame[];
  frames_planned: number;
  frames_changed: number;
  changed_fraction: number;
  per_robot: Record<string, { planned: number; changed: number; changed_fraction: number }>;
  truncated: boolean;
}

/** What the page gives the replay panel: its API client, the stream to switch, the field. */
export interface ReplayHost {
  api: Api;
  /** Feed the page's one renderer from ``path`` (``/ws/replay?name=...``), or null: live. */
  streamFrom(path: string | null): void;
  /** Send a message on the stream the page is reading (replay ops). */
  send(message: object): void;
  /** The field canvas and field metres -> its backing pixels, once the field is known. */
  fieldCanvas(): HTMLCanvasElement | null;
  toCanvasPx(x_m: number, y_m: number): [number, number] | null;
  /** Whether the page is connected to a live match (false in review mode). */
  live(): boolean;
  feedback(text: string, ok: boolean): void;
}

export interface FrameListener {
  onFrame(frame: FrameBody): void;
  onStatus(status: ReplayStatus): void;
  onHello(message: Record<string, unknown>): void;
}
