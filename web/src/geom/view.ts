// World <-> screen transform of the map view. World frame: metres, y up. Screen: CSS pixels, y down,
// origin at the canvas top-left. `scale` is pixels per metre; (cx, cy) is the world point shown at
// the canvas centre. Pure functions on immutable values.
import type { Point } from '../state/types';

export interface View {
  cx: number;
  cy: number;
  scale: number;
  width: number;
  height: number;
}

export const kMinScale = 2;    // px/m: about 400 m across a 800 px canvas
export const kMaxScale = 400;  // px/m: 2 m across

export function clampScale(s: number): number {
  return Math.min(kMaxScale, Math.max(kMinScale, s));
}

export function worldToScreen(v: View, p: Point): Point {
  return { x: (p.x - v.cx) * v.scale + v.width / 2, y: v.height / 2 - (p.y - v.cy) * v.scale };
}

export function screenToWorld(v: View, p: Point): Point {
  return { x: (p.x - v.width / 2) / v.scale + v.cx, y: (v.height / 2 - p.y) / v.scale + v.cy };
}

/** Moves the view so that the content follows a finger that moved by (dx, dy) screen pixels. */
export function pan(v: View, dx: number, dy: number): View {
  return { ...v, cx: v.cx - dx / v.scale, cy: v.cy + dy / v.scale };
}

/** Zooms by `factor` keeping the world point under screen point `at` fixed. */
export function zoomAt(v: View, at: Point, factor: number): View {
  const anchor = screenToWorld(v, at);
  const scale = clampScale(v.scale * factor);
  const moved = { ...v, scale };
  const after = screenToWorld(moved, at);
  return { ...moved, cx: v.cx + (anchor.x - after.x), cy: v.cy + (anchor.y - after.y) };
}

/**
 * Two-finger gesture: `start` is the view when both fingers touched at a0, b0; the fingers are now
 * at a1, b1. The world point under the start mid-point ends under the current mid-point and the
 * scale follows the finger distance (pinch-zoom plus two-finger pan).
 */
export function pinch(start: View, a0: Point, b0: Point, a1: Point, b1: Point): View {
  const d0 = Math.hypot(b0.x - a0.x, b0.y - a0.y);
  const d1 = Math.hypot(b1.x - a1.x, b1.y - a1.y);
  const factor = d0 > 1 ? d1 / d0 : 1;
  const m0 = { x: (a0.x + b0.x) / 2, y: (a0.y + b0.y) / 2 };
  const m1 = { x: (a1.x + b1.x) / 2, y: (a1.y + b1.y) / 2 };
  const anchor = screenToWorld(start, m0);
  const scale = clampScale(start.scale * factor);
  // Choose the centre so that anchor maps to m1 at the new scale.
  const cx = anchor.x - (m1.x - start.width / 2) / scale;
  const cy = anchor.y - (start.height / 2 - m1.y) / scale;
  return { ...start, scale, cx, cy };
}

/** View centred on `p`, keeping the scale. */
export function centreOn(v: View, p: Point): View {
  return { ...v, cx: p.x, cy: p.y };
}

/** View showing the world box [minX,maxX]x[minY,maxY] with a margin in pixels. */
export function fitBox(v: View, minX: number, minY: number, maxX: number, maxY: number, marginPx = 16): View {
  const w = Math.max(1e-3, maxX - minX);
  const h = Math.max(1e-3, maxY - minY);
  const sx = (v.width - 2 * marginPx) / w;
  const sy = (v.height - 2 * marginPx) / h;
  const scale = clampScale(Math.max(1e-6, Math.min(sx, sy)));
  return { ...v, scale, cx: (minX + maxX) / 2, cy: (minY + maxY) / 2 };
}

/**
 * Heading (world frame, rad) of a drag from screen point `from` to `to`: atan2 with the screen y
 * axis flipped. Returns null when the drag is shorter than `minPx` (a tap, not a drag).
 */
export function dragHeading(from: Point, to: Point, minPx = 12): number | null {
  const dx = to.x - from.x;
  const dy = to.y - from.y;
  if (Math.hypot(dx, dy) < minPx) return null;
  return Math.atan2(0 - dy, dx); // 0 - dy avoids -0 (atan2(-0, -x) = -pi)
}
