// Map canvas interaction: one finger pans (or, in goal mode, taps the goal and drags its heading),
// two fingers pinch-zoom and pan, the wheel zooms (desktop). Any manual pan/zoom turns follow-car
// off. Pointer Events cover touch, pen and mouse alike; nothing depends on hover.
import type { Point, Pose } from '../state/types';
import { dragHeading, pan, pinch, screenToWorld, zoomAt, type View } from '../geom/view';

export interface MapViewHooks {
  /** True when a tap should place the goal (goal panel open and the session may drive). */
  goalMode: () => boolean;
  /** Current car pose, for the default goal heading on a plain tap. */
  carPose: () => Pose | null;
  onGoalPreview: (g: Pose) => void;
  onGoalCommit: (g: Pose) => void;
  onUserMoved: () => void;
}

export class MapView {
  view: View = { cx: 0, cy: 0, scale: 20, width: 100, height: 100 };
  private pointers_ = new Map<number, Point>();
  private gestureStart_: { view: View; a: Point; b: Point } | null = null;
  private goalDown_: { screen: Point; world: Point } | null = null;
  private lastGoalHeading_: number | null = null;

  constructor(private readonly el_: HTMLCanvasElement, private readonly hooks_: MapViewHooks) {
    el_.addEventListener('pointerdown', (e) => this.down(e));
    el_.addEventListener('pointermove', (e) => this.move(e));
    el_.addEventListener('pointerup', (e) => this.up(e, false));
    el_.addEventListener('pointercancel', (e) => this.up(e, true));
    el_.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.view = zoomAt(this.view, this.local(e), Math.exp(-e.deltaY * 0.0015));
      this.hooks_.onUserMoved();
    }, { passive: false });
    el_.addEventListener('contextmenu', (e) => e.preventDefault());
  }

  resize(width: number, height: number): void {
    this.view = { ...this.view, width, height };
  }

  private local(e: { clientX: number; clientY: number }): Point {
    const r = this.el_.getBoundingClientRect();
    return { x: e.clientX - r.left, y: e.clientY - r.top };
  }

  private down(e: PointerEvent): void {
    e.preventDefault();
    try {
      this.el_.setPointerCapture(e.pointerId);
    } catch {
      /* synthetic events may not be capturable */
    }
    const p = this.local(e);
    this.pointers_.set(e.pointerId, p);
    if (this.pointers_.size === 2) {
      this.goalDown_ = null; // a second finger turns a goal tap into a pinch
      const [a, b] = [...this.pointers_.values()];
      this.gestureStart_ = { view: this.view, a, b };
    } else if (this.pointers_.size === 1 && this.hooks_.goalMode()) {
      const w = screenToWorld(this.view, p);
      this.goalDown_ = { screen: p, world: w };
      this.hooks_.onGoalPreview(this.goalPose(p));
    }
  }

  private goalPose(now: Point): Pose {
    const d = this.goalDown_;
    if (!d) return { x: 0, y: 0, theta: 0 };
    let theta = dragHeading(d.screen, now);
    if (theta === null) {
      const car = this.hooks_.carPose();
      theta = this.lastGoalHeading_ ?? (car ? Math.atan2(d.world.y - car.y, d.world.x - car.x) : 0);
    }
    return { x: d.world.x, y: d.world.y, theta };
  }

  private move(e: PointerEvent): void {
    const prev = this.pointers_.get(e.pointerId);
    if (!prev) return;
    const p = this.local(e);
    this.pointers_.set(e.pointerId, p);
    if (this.pointers_.size === 2 && this.gestureStart_) {
      const [a, b] = [...this.pointers_.values()];
      this.view = pinch(this.gestureStart_.view, this.gestureStart_.a, this.gestureStart_.b, a, b);
      this.hooks_.onUserMoved();
    } else if (this.pointers_.size === 1) {
      if (this.goalDown_) {
        this.hooks_.onGoalPreview(this.goalPose(p));
      } else {
        this.view = pan(this.view, p.x - prev.x, p.y - prev.y);
        this.hooks_.onUserMoved();
      }
    }
  }

  private up(e: PointerEvent, cancelled: boolean): void {
    if (!this.pointers_.has(e.pointerId)) return;
    const p = this.local(e);
    this.pointers_.delete(e.pointerId);
    if (this.goalDown_ && this.pointers_.size === 0 && !cancelled) {
      const g = this.goalPose(p);
      this.lastGoalHeading_ = dragHeading(this.goalDown_.screen, p) ?? this.lastGoalHeading_;
      this.hooks_.onGoalCommit(g);
    }
    if (this.pointers_.size < 2) this.gestureStart_ = null;
    if (this.pointers_.size === 0) this.goalDown_ = null;
  }
}
