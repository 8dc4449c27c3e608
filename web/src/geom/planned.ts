// Planned (nominal) speed and steering at the nominal point, derived from the accepted path when the
// telemetry does not carry them. Path points are poses of R with the signed speed of F.
// Steering from the body-heading curvature along R for the symmetric bi-steerable car (rear = -front):
// R turns about the ICR at distance L / (2 sin phi), so dtheta/ds_R = 2 sin(phi) / L
// [DERIVED, technical-notes.md §(a) symmetric car]; for other couplings it is an approximation.
import type { PathProposal, Pose } from '../state/types';
import { wrapAngle } from './vehicle';

/** Index of the path point nearest to p, searching the whole path (paths are ≤ 2000 points). */
export function nearestIndex(path: PathProposal, p: Pose): number {
  let best = -1;
  let bestD = Infinity;
  path.points.forEach((q, i) => {
    const d = (q.x - p.x) ** 2 + (q.y - p.y) ** 2;
    if (d < bestD) {
      bestD = d;
      best = i;
    }
  });
  return best;
}

export function plannedAt(path: PathProposal, i: number, wheelbase: number): { v: number; phi: number } | null {
  const n = path.points.length;
  if (i < 0 || i >= n) return null;
  const v = path.speeds[i] ?? 0;
  if (n < 3) return { v, phi: 0 };
  const a = path.points[Math.max(0, i - 1)];
  const b = path.points[Math.min(n - 1, i + 1)];
  const ds = Math.hypot(b.x - a.x, b.y - a.y);
  if (ds < 1e-6) return { v, phi: 0 };
  const sign = v < 0 ? -1 : 1;
  const kappa = wrapAngle(b.theta - a.theta) / (sign * ds);
  const s = Math.max(-1, Math.min(1, (kappa * wheelbase) / 2));
  return { v, phi: Math.asin(s) };
}
