// Decoding of GET /api/v1/maps/{id}/grid (docs/api.md `MapGrid`) into the renderer's raster and
// landmark list. Like decode.ts: validates and returns null for malformed input, never throws.
import type { Landmark, MapRaster } from '../state/types';

export interface MapGridView {
  raster: MapRaster;
  landmarks: Landmark[];
}

/** Standard base64 (RFC 4648, padded or not) to bytes; null when the text is not base64. */
export function base64ToBytes(text: string): Uint8Array | null {
  const clean = text.replace(/\s+/g, '');
  if (!/^[A-Za-z0-9+/]*={0,2}$/.test(clean) || clean.length % 4 === 1) return null;
  let bin: string;
  try {
    bin = atob(clean);
  } catch {
    return null;
  }
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function num(v: unknown): number | null {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

/** MapGrid JSON -> raster (cells as Int8Array: 0 free, 100 occupied, 255 becomes -1 = unknown). */
export function decodeMapGrid(v: unknown): MapGridView | null {
  if (typeof v !== 'object' || v === null) return null;
  const o = v as Record<string, unknown>;
  const width = num(o.width), height = num(o.height), resolution = num(o.resolution);
  if (typeof o.id !== 'string' || width === null || height === null || resolution === null) return null;
  if (!Number.isInteger(width) || !Number.isInteger(height) || width < 0 || height < 0 || resolution <= 0) return null;
  if (o.encoding !== 'base64-u8' || typeof o.cells !== 'string') return null;
  if (!Array.isArray(o.origin) || o.origin.length < 2) return null;
  const ox = num(o.origin[0]), oy = num(o.origin[1]);
  if (ox === null || oy === null) return null;
  const bytes = base64ToBytes(o.cells);
  if (!bytes || bytes.length !== width * height) return null;
  const cells = new Int8Array(bytes.buffer, bytes.byteOffset, bytes.length);  // 255 reads as -1
  const landmarks: Landmark[] = [];
  if (Array.isArray(o.landmarks)) {
    o.landmarks.forEach((p, i) => {
      if (!Array.isArray(p)) return;
      const x = num(p[0]), y = num(p[1]);
      if (x !== null && y !== null) landmarks.push({ id: `${o.id}:${i}`, x, y });
    });
  }
  return { raster: { id: o.id, width, height, resolution, originX: ox, originY: oy, cells }, landmarks };
}
