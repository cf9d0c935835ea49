// Replay's messages (generated from server/console/schemas.py: the recordings, the replay stream's
// status, events, what-if answers), and what the replay panel needs from the page that hosts it.

import type { Api } from "../api.js";
import type { FrameBody } from "../protocol.js";
import type { Event, RecordingOut, ReplayHello, ReplayStatus, WhatIfFrame, WhatIfOut } from "../wire.gen.js";

export type { ReplayHello, ReplayStatus, WhatIfFrame };
export type LoopEvent = Event;
export type RecordingEntry = RecordingOut;
export type WhatIfAnswer = WhatIfOut;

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
  onHello(hello: ReplayHello): void;
}
