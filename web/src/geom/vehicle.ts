// Bi-steerable car footprint for drawing. Input pose is the rear-axle mid-point R (x, y, theta);
// the front axle F is at R + wheelbase along the heading. Steering angles are relative to the body
// (front = phi, rear = the rear wheel angle, e.g. -phi for the symmetric CyCab law). World frame.
import type { Factsheet, Point, Pose } from '../state/types';

/** CyCab-like defaults used until the factsheet arrives (paper §5; rough published figures). */
export const kDefaultFactsheet: Factsheet = {
  wheelbase: 1.2,
  track: 0.9,
  length: 1.9,
  width: 1.2,
  rearOverhang: 0.35,
  wheelRadius: 0.2,
  vMax: 1.0,
  phiMax: 0.38,
};

export interface Footprint {
  body: Point[];        // 4 corners, counter-clockwise
  wheels: Point[][];    // 4 wheels as segments [a, b]: front-left, front-right, rear-left, rear-right
  front: Point;         // F
  rear: Point;          // R
}

function rot(p: Point, c: number, s: number): Point {
  return { x: p.x * c - p.y * s, y: p.x * s + p.y * c };
}

export function footprint(pose: Pose, steerFront: number, steerRear: number, f: Factsheet): Footprint {
  const c = Math.cos(pose.theta);
  const s = Math.sin(pose.theta);
  const toWorld = (p: Point): Point => {
    const r = rot(p, c, s);
    return { x: r.x + pose.x, y: r.y + pose.y };
  };
  const x0 = -f.rearOverhang;
  const x1 = f.length - f.rearOverhang;
  const hw = f.width / 2;
  const body = [{ x: x0, y: -hw }, { x: x1, y: -hw }, { x: x1, y: hw }, { x: x0, y: hw }].map(toWorld);
  const ht = f.track / 2;
  const r = f.wheelRadius;
  const wheel = (cx: number, cy: number, angle: number): Point[] => {
    const d = rot({ x: r, y: 0 }, Math.cos(angle), Math.sin(angle));
    return [toWorld({ x: cx - d.x, y: cy - d.y }), toWorld({ x: cx + d.x, y: cy + d.y })];
  };
  const wheels = [
    wheel(f.wheelbase, ht, steerFront),
    wheel(f.wheelbase, -ht, steerFront),
    wheel(0, ht, steerRear),
    wheel(0, -ht, steerRear),
  ];
  return { body, wheels, front: toWorld({ x: f.wheelbase, y: 0 }), rear: { x: pose.x, y: pose.y } };
}

/** Path length of a polyline (m). */
export function polylineLength(pts: Point[]): number {
  let l = 0;
  for (let i = 1; i < pts.length; i++) l += Math.hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
  return l;
}

/** Wraps an angle to (-pi, pi]. */
export function wrapAngle(a: number): number {
  const w = Math.atan2(Math.sin(a), Math.cos(a));
  return w === -Math.PI ? Math.PI : w;
}

/** Joystick deflection (unit disc, y up) -> (v, phi) command. Dead zone radius `dz` in [0,1). */
export function joystickToCommand(jx: number, jy: number, vMax: number, phiMax: number, dz = 0.08): { v: number; phi: number } {
  const r = Math.hypot(jx, jy);
  if (r < dz) return { v: 0, phi: 0 };
  const k = r > 1 ? 1 / r : 1;
  const x = jx * k;
  const y = jy * k;
  // Right deflection turns right = negative phi (phi > 0 turns left).
  return { v: y * vMax, phi: -x * phiMax };
}
