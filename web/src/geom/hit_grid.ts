// Obstacle cells seen by the laser in this browser session (a display layer: the cells that laser
// returns fell into, at `resolution` metres). Used while the server offers no raster of the
// obstacle map, and to show the map growing during the mapping drive. Bounded in size.
import type { Point } from '../state/types';

export class HitGrid {
  private cells_ = new Map<number, Point>();
  private seen_ = new Set<number>();
  private seenRes_ = 0.5;

  constructor(readonly resolution = 0.1, readonly maxCells = 60000) {}

  static key(ix: number, iy: number): number {
    // 2^21 cells per axis each side: enough for ±100 km at 0.1 m.
    return (ix + 1048576) * 2097152 + (iy + 1048576);
  }

  add(points: Point[]): void {
    for (const p of points) {
      const ix = Math.floor(p.x / this.resolution);
      const iy = Math.floor(p.y / this.resolution);
      const k = HitGrid.key(ix, iy);
      if (this.cells_.has(k)) continue;
      if (this.cells_.size >= this.maxCells) {
        const first = this.cells_.keys().next();
        if (!first.done) this.cells_.delete(first.value);
      }
      this.cells_.set(k, { x: ix * this.resolution, y: iy * this.resolution });
    }
  }

  /**
   * Marks the coarse cells (`seenResolution` m) that the beams from `origin` to each end point
   * crossed: the area the laser has seen, shown as mapping progress.
   */
  addRays(origin: Point, ends: Point[], seenResolution = 0.5): void {
    if (this.seenRes_ !== seenResolution) {
      this.seen_.clear();
      this.seenRes_ = seenResolution;
    }
    for (const e of ends) {
      const len = Math.hypot(e.x - origin.x, e.y - origin.y);
      const n = Math.max(1, Math.ceil(len / (seenResolution * 0.5)));
      for (let i = 0; i <= n; i++) {
        const x = origin.x + ((e.x - origin.x) * i) / n;
        const y = origin.y + ((e.y - origin.y) * i) / n;
        if (this.seen_.size >= this.maxCells) return;
        this.seen_.add(HitGrid.key(Math.floor(x / seenResolution), Math.floor(y / seenResolution)));
      }
    }
  }

  /** Area seen by the laser so far, m² (coarse cells crossed by beams). */
  get seenAreaM2(): number {
    return this.seen_.size * this.seenRes_ * this.seenRes_;
  }

  clear(): void {
    this.cells_.clear();
    this.seen_.clear();
  }

  get size(): number {
    return this.cells_.size;
  }

  /** Lower-left corners of the occupied cells. */
  cells(): IterableIterator<Point> {
    return this.cells_.values();
  }

  /** Bounding box [minX, minY, maxX, maxY] or null when empty. */
  bounds(): [number, number, number, number] | null {
    if (this.cells_.size === 0) return null;
    let a = Infinity, b = Infinity, c = -Infinity, d = -Infinity;
    for (const p of this.cells_.values()) {
      a = Math.min(a, p.x); b = Math.min(b, p.y);
      c = Math.max(c, p.x + this.resolution); d = Math.max(d, p.y + this.resolution);
    }
    return [a, b, c, d];
  }
}
