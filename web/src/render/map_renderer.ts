// Canvas 2D renderer of the map view. Draws, back to front: obstacle raster, landmarks, planned
// path (proposal dashed, accepted solid) with cusps, executed path, goal, laser scan, pedestrians
// with velocity arrows, nominal point, car footprint with both steering angles. World frame in
// metres; the View gives the transform. Call draw() from requestAnimationFrame only.
import type { AppState } from '../state/store';
import type { MapRaster, PathProposal, Point, Pose } from '../state/types';
import { worldToScreen, type View } from '../geom/view';
import { footprint, kDefaultFactsheet } from '../geom/vehicle';
import type { HitGrid } from '../geom/hit_grid';

const kColors = {
  background: '#1d232a',
  free: [236, 239, 241],
  occupied: [38, 50, 56],
  unknown: [120, 134, 145],
  landmark: '#ffb300',
  proposal: '#42a5f5',
  active: '#1e88e5',
  cusp: '#e53935',
  trail: '#43a047',
  goal: '#8e24aa',
  scan: '#e53935',
  pedestrian: '#fb8c00',
  nominal: '#d81b60',
  car: '#263238',
  carFill: 'rgba(255,255,255,0.85)',
  wheel: '#000',
};

/** Builds an RGBA bitmap of the raster (row 0 = lowest y is drawn at the bottom). */
export function rasterToImageData(r: MapRaster): ImageData {
  const img = new ImageData(r.width, r.height);
  const d = img.data;
  for (let row = 0; row < r.height; row++) {
    const dstRow = r.height - 1 - row;
    for (let col = 0; col < r.width; col++) {
      const v = r.cells[row * r.width + col];
      let c = kColors.unknown;
      if (v >= 0) {
        const k = Math.min(100, v) / 100;
        c = [
          kColors.free[0] + (kColors.occupied[0] - kColors.free[0]) * k,
          kColors.free[1] + (kColors.occupied[1] - kColors.free[1]) * k,
          kColors.free[2] + (kColors.occupied[2] - kColors.free[2]) * k,
        ];
      }
      const o = (dstRow * r.width + col) * 4;
      d[o] = c[0];
      d[o + 1] = c[1];
      d[o + 2] = c[2];
      d[o + 3] = 255;
    }
  }
  return img;
}

export class MapRenderer {
  private rasterCanvas_: HTMLCanvasElement | null = null;
  private rasterSrc_: MapRaster | null = null;

  constructor(private readonly canvas_: HTMLCanvasElement) {}

  draw(s: AppState, v: View, hits: HitGrid | null = null): void {
    const dpr = window.devicePixelRatio || 1;
    const c = this.canvas_;
    const wantW = Math.round(v.width * dpr);
    const wantH = Math.round(v.height * dpr);
    if (c.width !== wantW || c.height !== wantH) {
      c.width = wantW;
      c.height = wantH;
    }
    const g = c.getContext('2d');
    if (!g) return;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.fillStyle = kColors.background;
    g.fillRect(0, 0, v.width, v.height);
    this.drawGridLines(g, v);
    if (s.raster) this.drawRaster(g, s.raster, v);
    if (hits) this.drawHits(g, hits, v);
    for (const lm of s.landmarks) this.drawLandmark(g, worldToScreen(v, lm));
    if (s.activePath) this.drawPath(g, s.activePath, v, false);
    if (s.proposal) this.drawPath(g, s.proposal, v, true);
    this.drawTrail(g, s.trail, v);
    if (s.goal) this.drawPoseArrow(g, s.goal, v, kColors.goal, 1.5);
    const tel = s.telemetry;
    if (tel) {
      if (tel.scan) {
        g.fillStyle = kColors.scan;
        for (const p of tel.scan.points) {
          const q = worldToScreen(v, p);
          g.fillRect(q.x - 1.5, q.y - 1.5, 3, 3);
        }
      }
      for (const ped of tel.pedestrians) {
        const q = worldToScreen(v, ped);
        g.fillStyle = kColors.pedestrian;
        g.beginPath();
        g.arc(q.x, q.y, Math.max(4, 0.25 * v.scale), 0, 2 * Math.PI);
        g.fill();
        // velocity arrow: 1 s ahead
        this.drawArrow(g, q, worldToScreen(v, { x: ped.x + ped.vx, y: ped.y + ped.vy }), kColors.pedestrian);
      }
      this.drawCar(g, s, tel.pose, tel.steerFront, tel.steerRear, v);
      if (tel.nominal) this.drawNominal(g, tel.nominal, v);
    }
  }

  private drawGridLines(g: CanvasRenderingContext2D, v: View): void {
    // 1 m or 10 m grid depending on zoom, faint.
    const step = v.scale > 20 ? 1 : v.scale > 4 ? 10 : 50;
    const x0 = v.cx - v.width / 2 / v.scale;
    const y0 = v.cy - v.height / 2 / v.scale;
    g.strokeStyle = 'rgba(255,255,255,0.06)';
    g.lineWidth = 1;
    g.beginPath();
    for (let x = Math.floor(x0 / step) * step; x < x0 + v.width / v.scale; x += step) {
      const sx = worldToScreen(v, { x, y: 0 }).x;
      g.moveTo(sx, 0);
      g.lineTo(sx, v.height);
    }
    for (let y = Math.floor(y0 / step) * step; y < y0 + v.height / v.scale; y += step) {
      const sy = worldToScreen(v, { x: 0, y }).y;
      g.moveTo(0, sy);
      g.lineTo(v.width, sy);
    }
    g.stroke();
  }

  private drawRaster(g: CanvasRenderingContext2D, r: MapRaster, v: View): void {
    if (this.rasterSrc_ !== r) {
      const off = document.createElement('canvas');
      off.width = r.width;
      off.height = r.height;
      off.getContext('2d')?.putImageData(rasterToImageData(r), 0, 0);
      this.rasterCanvas_ = off;
      this.rasterSrc_ = r;
    }
    if (!this.rasterCanvas_) return;
    const tl = worldToScreen(v, { x: r.originX, y: r.originY + r.height * r.resolution });
    const w = r.width * r.resolution * v.scale;
    const h = r.height * r.resolution * v.scale;
    g.imageSmoothingEnabled = false;
    g.drawImage(this.rasterCanvas_, tl.x, tl.y, w, h);
  }

  private drawHits(g: CanvasRenderingContext2D, hits: HitGrid, v: View): void {
    const px = Math.max(1, hits.resolution * v.scale);
    g.fillStyle = 'rgba(176,190,197,0.9)';
    const x0 = v.cx - v.width / 2 / v.scale - hits.resolution;
    const x1 = v.cx + v.width / 2 / v.scale;
    const y0 = v.cy - v.height / 2 / v.scale - hits.resolution;
    const y1 = v.cy + v.height / 2 / v.scale;
    for (const c of hits.cells()) {
      if (c.x < x0 || c.x > x1 || c.y < y0 || c.y > y1) continue;
      const q = worldToScreen(v, { x: c.x, y: c.y + hits.resolution });
      g.fillRect(q.x, q.y, px, px);
    }
  }

  private drawLandmark(g: CanvasRenderingContext2D, q: Point): void {
    g.fillStyle = kColors.landmark;
    g.strokeStyle = '#000';
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(q.x, q.y - 6);
    g.lineTo(q.x + 5, q.y + 4);
    g.lineTo(q.x - 5, q.y + 4);
    g.closePath();
    g.fill();
    g.stroke();
  }

  private drawPath(g: CanvasRenderingContext2D, p: PathProposal, v: View, dashed: boolean): void {
    if (p.points.length < 2) return;
    g.save();
    g.strokeStyle = dashed ? kColors.proposal : kColors.active;
    g.lineWidth = 3;
    if (dashed) g.setLineDash([8, 6]);
    g.beginPath();
    p.points.forEach((pt, i) => {
      const q = worldToScreen(v, pt);
      if (i === 0) g.moveTo(q.x, q.y);
      else g.lineTo(q.x, q.y);
    });
    g.stroke();
    g.restore();
    g.fillStyle = kColors.cusp;
    for (const i of p.cuspIndices) {
      const pt = p.points[i];
      if (!pt) continue;
      const q = worldToScreen(v, pt);
      g.beginPath();
      g.arc(q.x, q.y, 5, 0, 2 * Math.PI);
      g.fill();
    }
  }

  private drawTrail(g: CanvasRenderingContext2D, trail: Point[], v: View): void {
    if (trail.length < 2) return;
    g.strokeStyle = kColors.trail;
    g.lineWidth = 2;
    g.beginPath();
    trail.forEach((pt, i) => {
      const q = worldToScreen(v, pt);
      if (i === 0) g.moveTo(q.x, q.y);
      else g.lineTo(q.x, q.y);
    });
    g.stroke();
  }

  private drawArrow(g: CanvasRenderingContext2D, a: Point, b: Point, color: string): void {
    const len = Math.hypot(b.x - a.x, b.y - a.y);
    if (len < 2) return;
    const ang = Math.atan2(b.y - a.y, b.x - a.x);
    g.strokeStyle = color;
    g.fillStyle = color;
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(a.x, a.y);
    g.lineTo(b.x, b.y);
    g.stroke();
    const h = Math.min(10, len * 0.5);
    g.beginPath();
    g.moveTo(b.x, b.y);
    g.lineTo(b.x - h * Math.cos(ang - 0.4), b.y - h * Math.sin(ang - 0.4));
    g.lineTo(b.x - h * Math.cos(ang + 0.4), b.y - h * Math.sin(ang + 0.4));
    g.closePath();
    g.fill();
  }

  private drawPoseArrow(g: CanvasRenderingContext2D, p: Pose, v: View, color: string, lenM: number): void {
    const a = worldToScreen(v, p);
    const L = Math.max(24, lenM * v.scale);
    const b = { x: a.x + L * Math.cos(p.theta), y: a.y - L * Math.sin(p.theta) };
    g.fillStyle = color;
    g.beginPath();
    g.arc(a.x, a.y, 7, 0, 2 * Math.PI);
    g.fill();
    this.drawArrow(g, a, b, color);
  }

  private drawNominal(g: CanvasRenderingContext2D, p: Pose, v: View): void {
    const q = worldToScreen(v, p);
    g.strokeStyle = kColors.nominal;
    g.lineWidth = 2;
    g.beginPath();
    g.moveTo(q.x - 7, q.y - 7);
    g.lineTo(q.x + 7, q.y + 7);
    g.moveTo(q.x + 7, q.y - 7);
    g.lineTo(q.x - 7, q.y + 7);
    g.stroke();
    g.beginPath();
    g.arc(q.x, q.y, 9, 0, 2 * Math.PI);
    g.stroke();
  }

  private drawCar(g: CanvasRenderingContext2D, s: AppState, pose: Pose, front: number, rear: number, v: View): void {
    const fs = s.factsheet ?? kDefaultFactsheet;
    const fp = footprint(pose, front, rear, fs);
    const body = fp.body.map((p) => worldToScreen(v, p));
    g.fillStyle = kColors.carFill;
    g.strokeStyle = kColors.car;
    g.lineWidth = 2;
    g.beginPath();
    body.forEach((q, i) => (i === 0 ? g.moveTo(q.x, q.y) : g.lineTo(q.x, q.y)));
    g.closePath();
    g.fill();
    g.stroke();
    g.strokeStyle = kColors.wheel;
    g.lineWidth = Math.max(3, 0.12 * v.scale);
    g.lineCap = 'round';
    for (const w of fp.wheels) {
      const a = worldToScreen(v, w[0]);
      const b = worldToScreen(v, w[1]);
      g.beginPath();
      g.moveTo(a.x, a.y);
      g.lineTo(b.x, b.y);
      g.stroke();
    }
    g.lineCap = 'butt';
    // heading marker R -> F
    const r = worldToScreen(v, fp.rear);
    const f = worldToScreen(v, fp.front);
    this.drawArrow(g, r, f, '#1565c0');
  }
}
