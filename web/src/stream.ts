// The live stream (WS /ws/live): connect, reconnect with back-off, decode each frame, and send the
// overlays' subscriptions; the page only hears of hellos, frames and the connection's state.

import { feedback } from "./api.js";
import { type FrameBody, type Grid, type Hello, type StreamError, type Subscribed, decodeFrame } from "./protocol.js";

export type ConnectionState = "live" | "down" | "connecting";

export interface StreamHandlers {
  hello(hello: Hello): void;
  frame(body: FrameBody, grids: Map<string, Grid>): void;
  connection(text: string, state: ConnectionState): void;
}

export class LiveStream {
  private socket: WebSocket | null = null;
  private retryMs = 250;
  private keys: string[] = [];

  constructor(private readonly on: StreamHandlers) {}

  connect(): void {
    const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws/live`;
    this.on.connection("connecting…", "connecting");
    const ws = new WebSocket(url);
    ws.binaryType = "arraybuffer";
    this.socket = ws;
    ws.onopen = () => {
      this.retryMs = 250;
    };
    ws.onmessage = (event: MessageEvent) => {
      if (typeof event.data === "string") this.onText(JSON.parse(event.data) as Hello | Subscribed | StreamError);
      else this.onFrame(event.data as ArrayBuffer);
    };
    ws.onclose = () => {
      this.socket = null;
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

  private onText(message: Hello | Subscribed | StreamError): void {
    if (message.type === "hello") {
      this.on.connection("live", "live");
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
