// The stream (WS /ws/live, or a replay's WS /ws/replay in the same frames): connect, reconnect the
// live one with back-off, decode each frame, and send the overlays' subscriptions and replay's ops;
// the page only hears of hellos, frames, replay statuses and the connection's state.

import { feedback } from "./api.js";
import { type FrameBody, type Grid, type Hello, type StreamError, type Subscribed, decodeFrame } from "./protocol.js";
import type { ReplayStatus } from "./wire.gen.js";

export type ConnectionState = "live" | "down" | "connecting";

export interface StreamHandlers {
  hello(hello: Hello): void;
  frame(body: FrameBody, grids: Map<string, Grid>): void;
  connection(text: string, state: ConnectionState): void;
  /** A replay stream's status (``/ws/replay``: the cursor, playing, speed). */
  replay?(status: ReplayStatus): void;
}

export const LIVE_PATH = "/ws/live";

export class LiveStream {
  private socket: WebSocket | null = null;
  private retryMs = 250;
  private keys: string[] = [];
  /** What the page is reading: the live match, or a replay (which sends the same frames). */
  path: string | null = LIVE_PATH;

  constructor(private readonly on: StreamHandlers) {}

  /** Read another stream (``/ws/replay?name=...``), the live one again, or none (null). */
  switchTo(path: string | null): void {
    const old = this.socket;
    this.path = path;
    this.socket = null;
    if (old) {
      old.onclose = null;
      old.close();
    }
    if (path !== null) this.connect();
    else this.on.connection("no live match (review mode)", "down");
  }

  /** A message on the stream being read (replay's ops). */
  send(message: object): void {
    if (this.socket?.readyState === WebSocket.OPEN) this.socket.send(JSON.stringify(message));
  }

  connect(): void {
    const path = this.path;
    if (path === null) return;
    const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}${path}`;
    this.on.connection("connecting…", "connecting");
    const ws = new WebSocket(url);
    ws.binaryType = "arraybuffer";
    this.socket = ws;
    ws.onopen = () => {
      this.retryMs = 250;
    };
    ws.onmessage = (event: MessageEvent) => {
      if (ws !== this.socket) return; // a stream the page has left
      if (typeof event.data === "string") this.onText(JSON.parse(event.data) as Hello | Subscribed | StreamError | ReplayStatus);
      else this.onFrame(event.data as ArrayBuffer);
    };
    ws.onclose = () => {
      this.socket = null;
      if (path !== LIVE_PATH) {
        this.on.connection("replay closed", "down"); // a recording does not come back by waiting
        return;
      }
      const wait = this.retryMs;
      this.retryMs = Math.min(this.retryMs * 2, 3000);
      this.on.connection(`disconnected: reconnecting in ${(wait / 1000).toFixed(1)} s`, "down");
      window.setTimeout(() => this.connect(), wait);
    };
  }

  /** Replace the subscriptions (kept, and sent again after a reconnect's hello). */
  subscribe(keys: string[]): void {
    this.keys = keys;
    if (this.socket?.readyState === WebSocket.OPEN) {
      this.socket.send(JSON.stringify({ type: "subscribe", fields: keys }));
    }
  }

  private onText(message: Hello | Subscribed | StreamError | ReplayStatus): void {
    if (message.type === "replay") {
      this.on.replay?.(message);
    } else if (message.type === "hello") {
      this.on.connection(this.path === LIVE_PATH ? "live" : "replay", "live");
      this.on.hello(message);
      this.subscribe(this.keys);
    } else if (message.type === "subscribed") {
      for (const [key, why] of Object.entries(message.rejected)) feedback(`overlay ${key} refused: ${why}`, false);
    } else if (message.type === "error") {
      feedback(`stream: ${message.message}`, false);
    }
  }

  private onFrame(data: ArrayBuffer): void {
    let decoded;
    try {
      decoded = decodeFrame(data);
    } catch (error) {
      feedback(`a bad stream frame: ${String(error)}`, false);
      return;
    }
    this.on.frame(decoded.body, decoded.grids);
  }
}
