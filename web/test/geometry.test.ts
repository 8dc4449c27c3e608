import { describe, expect, it } from 'vitest';
import { centreOn, dragHeading, fitBox, kMaxScale, pan, pinch, screenToWorld, worldToScreen, zoomAt, type View } from '../src/geom/view';
import { footprint, joystickToCommand, kDefaultFactsheet, polylineLength, wrapAngle } from '../src/geom/vehicle';
import { nearestIndex, plannedAt } from '../src/geom/planned';
import { HitGrid } from '../src/geom/hit_grid';
import type { PathProposal } from '../src/state/types';

const v0: View = { cx: 10, cy: -5, scale: 20, width: 800, height: 400 };

describe('view transform', () => {
  it('maps the centre to the canvas centre and flips y', () => {
    expect(worldToScreen(v0, { x: 10, y: -5 })).toEqual({ x: 400, y: 200 });
    const p = worldToScreen(v0, { x: 11, y: -4 });
    expect(p.x).toBeCloseTo(420);
    expect(p.y).toBeCloseTo(180); // y up in the world is up on screen
  });
  it('screenToWorld inverts worldToScreen', () => {
    for (const w of [{ x: 0, y: 0 }, { x: -3.2, y: 7.5 }, { x: 100, y: -40 }]) {
      const back = screenToWorld(v0, worldToScreen(v0, w));
      expect(back.x).toBeCloseTo(w.x, 9);
      expect(back.y).toBeCloseTo(w.y, 9);
    }
  });
  it('pan moves the content with the finger', () => {
    const w = { x: 12, y: -3 };
    const before = worldToScreen(v0, w);
    const after = worldToScreen(pan(v0, 30, -10), w);
    expect(after.x - before.x).toBeCloseTo(30);
    expect(after.y - before.y).toBeCloseTo(-10);
  });
  it('zoomAt keeps the anchor point fixed and clamps the scale', () => {
    const at = { x: 123, y: 77 };
    const w = screenToWorld(v0, at);
    const z = zoomAt(v0, at, 2.5);
    expect(z.scale).toBeCloseTo(50);
    const q = worldToScreen(z, w);
    expect(q.x).toBeCloseTo(at.x, 6);
    expect(q.y).toBeCloseTo(at.y, 6);
    expect(zoomAt(v0, at, 1e6).scale).toBe(kMaxScale);
  });
  it('pinch: spreading fingers zooms by the distance ratio about the mid-point, moving pans', () => {
    const a0 = { x: 300, y: 200 }, b0 = { x: 500, y: 200 };
    const a1 = { x: 250, y: 220 }, b1 = { x: 650, y: 220 }; // distance 200 -> 400, mid (400,200)->(450,220)
    const anchor = screenToWorld(v0, { x: 400, y: 200 });
    const p = pinch(v0, a0, b0, a1, b1);
    expect(p.scale).toBeCloseTo(40);
    const q = worldToScreen(p, anchor);
    expect(q.x).toBeCloseTo(450, 6);
    expect(q.y).toBeCloseTo(220, 6);
  });
  it('fitBox shows the whole box', () => {
    const f = fitBox(v0, -10, -10, 30, 10, 0);
    expect(f.scale).toBeCloseTo(Math.min(800 / 40, 400 / 20));
    const lo = worldToScreen(f, { x: -10, y: -10 });
    const hi = worldToScreen(f, { x: 30, y: 10 });
    expect(lo.x).toBeGreaterThanOrEqual(-1e-6);
    expect(hi.x).toBeLessThanOrEqual(800 + 1e-6);
    expect(hi.y).toBeGreaterThanOrEqual(-1e-6);
    expect(lo.y).toBeLessThanOrEqual(400 + 1e-6);
    expect(centreOn(f, { x: 1, y: 2 })).toMatchObject({ cx: 1, cy: 2, scale: f.scale });
  });
  it('dragHeading: screen drag up = +pi/2 in the world, short drags are taps', () => {
    expect(dragHeading({ x: 0, y: 0 }, { x: 0, y: -50 })).toBeCloseTo(Math.PI / 2);
    expect(dragHeading({ x: 0, y: 0 }, { x: -50, y: 0 })).toBeCloseTo(Math.PI);
    expect(dragHeading({ x: 0, y: 0 }, { x: 5, y: 5 })).toBeNull();
  });
});

describe('vehicle geometry', () => {
  const f = kDefaultFactsheet;
  it('footprint at the origin: body from -rearOverhang to length-rearOverhang, F at the wheelbase', () => {
    const fp = footprint({ x: 0, y: 0, theta: 0 }, 0, 0, f);
    const xs = fp.body.map((p) => p.x);
    expect(Math.min(...xs)).toBeCloseTo(-f.rearOverhang);
    expect(Math.max(...xs)).toBeCloseTo(f.length - f.rearOverhang);
    expect(fp.front).toEqual({ x: f.wheelbase, y: 0 });
    // straight wheels are parallel to x
    for (const w of fp.wheels) expect(w[0].y).toBeCloseTo(w[1].y);
  });
  it('rotates with theta and draws front and rear steering separately', () => {
    const fp = footprint({ x: 1, y: 2, theta: Math.PI / 2 }, 0.3, -0.3, f);
    expect(fp.front.x).toBeCloseTo(1);
    expect(fp.front.y).toBeCloseTo(2 + f.wheelbase);
    const ang = (w: { x: number; y: number }[]) => Math.atan2(w[1].y - w[0].y, w[1].x - w[0].x);
    expect(ang(fp.wheels[0])).toBeCloseTo(Math.PI / 2 + 0.3);
    expect(ang(fp.wheels[2])).toBeCloseTo(Math.PI / 2 - 0.3);
  });
  it('joystick: up = forward, right = negative steering, dead zone, clamped to the disc', () => {
    expect(joystickToCommand(0, 1, 1.5, 0.4)).toEqual({ v: 1.5, phi: -0 });
    const r = joystickToCommand(1, 0, 1.5, 0.4);
    expect(r.v).toBeCloseTo(0);
    expect(r.phi).toBeCloseTo(-0.4);
    expect(joystickToCommand(0.05, 0.02, 1, 1)).toEqual({ v: 0, phi: 0 });
    const c = joystickToCommand(3, 4, 1, 1);
    expect(c.v).toBeCloseTo(0.8);
    expect(c.phi).toBeCloseTo(-0.6);
  });
  it('wrapAngle and polylineLength', () => {
    expect(wrapAngle(3 * Math.PI)).toBeCloseTo(Math.PI);
    expect(wrapAngle(-Math.PI / 2 - 2 * Math.PI)).toBeCloseTo(-Math.PI / 2);
    expect(polylineLength([{ x: 0, y: 0 }, { x: 3, y: 4 }, { x: 3, y: 5 }])).toBeCloseTo(6);
  });
});

describe('planned commands from the path', () => {
  // Circle of radius r about the origin, R moving counter-clockwise: dtheta/ds = 1/r.
  const L = 1.2;
  const r = 5;
  const pts = Array.from({ length: 100 }, (_, i) => {
    const a = (i / 100) * Math.PI;
    return { x: r * Math.cos(a), y: r * Math.sin(a), theta: a + Math.PI / 2 };
  });
  const path: PathProposal = { pathId: 'p', points: pts, speeds: pts.map(() => 0.8), cuspIndices: [], lengthM: 0, durationS: 0, cusps: 0 };
  it('finds the nearest point and the steering of the symmetric car: sin(phi) = kappa L / 2', () => {
    const i = nearestIndex(path, { x: 0, y: 5.1, theta: 0 });
    expect(i).toBe(50);
    const p = plannedAt(path, i, L)!;
    expect(p.v).toBe(0.8);
    expect(p.phi).toBeCloseTo(Math.asin(L / (2 * r)), 3);
  });
  it('reverse motion flips the sign of the steering for the same heading change', () => {
    const rev = { ...path, speeds: path.speeds.map(() => -0.5) };
    expect(plannedAt(rev, 50, L)!.phi).toBeCloseTo(-Math.asin(L / (2 * r)), 3);
    expect(plannedAt(rev, -1, L)).toBeNull();
  });
});

describe('hit grid', () => {
  it('deduplicates cells, is bounded, and measures the seen area', () => {
    const g = new HitGrid(0.1, 3);
    g.add([{ x: 0.01, y: 0.01 }, { x: 0.02, y: 0.05 }, { x: 1, y: 1 }]);
    expect(g.size).toBe(2);
    g.add([{ x: 2, y: 2 }, { x: 3, y: 3 }]);
    expect(g.size).toBe(3);
    expect(g.bounds()).not.toBeNull();
    const h = new HitGrid();
    h.addRays({ x: 0.25, y: 0.25 }, [{ x: 4.75, y: 0.25 }], 0.5);
    expect(h.seenAreaM2).toBeCloseTo(10 * 0.25);
  });
});
