// The console's live stream (docs/console.md, "The live stream"): the hello message and the
// binary frames ("MF" | u8 version | u8 n_grids | u32 json_len | JSON | grids), decoded.

import type { FrameBody, ParamSpecOut } from "./wire.gen.js";

// The messages themselves are generated from server/console/schemas.py (web/src/wire.gen.ts).
export type { FrameBody, Hello, StreamError, Subscribe, Subscribed } from "./wire.gen.js";
export type ParamSpec = ParamSpecOut;

export interface Grid {
  key: string;
  ny: number;
  nx: number;
  lo: number;
  hi: number;
  /** Row-major [iy, ix], dequantised: lo + q * (hi - lo) / 255. */
  values: Float32Array;
}

const decoder = new TextDecoder();

export function decodeFrame(data: ArrayBuffer): { body: FrameBody; grids: Map<string, Grid> } {
  const view = new DataView(data);
  if (data.byteLength < 8 || view.getUint8(0) !== 0x4d || view.getUint8(1) !== 0x46) {
    throw new Error(`not a stream frame (${data.byteLength} bytes)`);
  }
  const version = view.getUint8(2);
  if (version !== 1) throw new Error(`stream frame version ${version}; this page reads version 1`);
  const nGrids = view.getUint8(3);
  const jsonLen = view.getUint32(4, true);
  let offset = 8;
  const body = JSON.parse(decoder.decode(new Uint8Array(data, offset, jsonLen))) as FrameBody;
  offset += jsonLen;
  const grids = new Map<string, Grid>();
  for (let g = 0; g < nGrids; g++) {
    const keyLen = view.getUint8(offset);
    const key = decoder.decode(new Uint8Array(data, offset + 1, keyLen));
    offset += 1 + keyLen;
    const ny = view.getUint16(offset, true);
    const nx = view.getUint16(offset + 2, true);
    const lo = view.getFloat32(offset + 4, true);
    const hi = view.getFloat32(offset + 8, true);
    offset += 12;
    const q = new Uint8Array(data, offset, ny * nx);
    offset += ny * nx;
    const values = new Float32Array(ny * nx);
    const step = (hi - lo) / 255;
    for (let i = 0; i < q.length; i++) values[i] = lo + (q[i] ?? 0) * step;
    grids.set(key, { key, ny, nx, lo, hi, values });
  }
  if (offset !== data.byteLength) throw new Error(`${data.byteLength - offset} bytes left after the grids`);
  return { body, grids };
}

/** A field key as the stream names it: <field>[/<robot>][:<element>]. */
export function fieldKey(kind: string, robot: number | null, element: string | null): string {
  let key = robot === null ? kind : `${kind}/${robot}`;
  if (element) key += `:${element}`;
  return key;
}

export function parseKey(key: string): { kind: string; robot: number | null; element: string | null } {
  const match = /^([a-z_]+)(?:\/(\d+))?(?::(.+))?$/.exec(key);
  if (!match) return { kind: key, robot: null, element: null };
  return { kind: match[1] ?? key, robot: match[2] === undefined ? null : Number(match[2]), element: match[3] ?? null };
}
