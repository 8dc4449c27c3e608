// On-screen joystick for the mapping drive: speed on the vertical axis (up = forward), steering
// on the horizontal axis (right = turn right). The DeadmanSender repeats the command while one
// finger holds the stick and sends one zero command on release; an inactive stick ignores touches.
import { joystickToCommand } from '../geom/vehicle';
import { DeadmanSender, type TeleopCommand } from './deadman';

export class Joystick {
  private pointer_: number | null = null;
  private enabled_ = false;
  readonly sender: DeadmanSender;

  constructor(
    private readonly el_: HTMLElement,
    private readonly knob_: HTMLElement,
    send: (c: TeleopCommand) => boolean,
    private readonly limits_: () => { vMax: number; phiMax: number },
    private readonly onChange_: (held: boolean, c: TeleopCommand) => void,
  ) {
    this.sender = new DeadmanSender((c) => {
      const ok = send(c);
      this.onChange_(this.sender?.held ?? false, c);
      return ok;
    });
    el_.addEventListener('pointerdown', (e) => this.down(e));
    el_.addEventListener('pointermove', (e) => this.move(e));
    el_.addEventListener('pointerup', (e) => this.end(e));
    el_.addEventListener('pointercancel', (e) => this.end(e));
    el_.addEventListener('lostpointercapture', (e) => this.end(e));
    el_.addEventListener('contextmenu', (e) => e.preventDefault());
    window.addEventListener('blur', () => this.releaseAll());
    document.addEventListener('visibilitychange', () => {
      if (document.hidden) this.releaseAll();
    });
  }

  setEnabled(on: boolean): void {
    this.enabled_ = on;
    this.el_.classList.toggle('disabled', !on);
    if (!on) this.releaseAll();
  }

  releaseAll(): void {
    this.pointer_ = null;
    this.sender.release();
    this.el_.classList.remove('held');
    this.placeKnob(0, 0);
  }

  private deflection(e: PointerEvent): { jx: number; jy: number } {
    const r = this.el_.getBoundingClientRect();
    const rad = r.width / 2;
    let jx = (e.clientX - (r.left + rad)) / rad;
    let jy = -(e.clientY - (r.top + r.height / 2)) / rad;
    const m = Math.hypot(jx, jy);
    if (m > 1) {
      jx /= m;
      jy /= m;
    }
    return { jx, jy };
  }

  private command(e: PointerEvent): TeleopCommand {
    const { jx, jy } = this.deflection(e);
    this.placeKnob(jx, jy);
    const lim = this.limits_();
    return joystickToCommand(jx, jy, lim.vMax, lim.phiMax);
  }

  private placeKnob(jx: number, jy: number): void {
    // The knob is centred by CSS; move it by the deflection times the free radius.
    const r = this.el_.clientWidth / 2;
    const k = this.knob_.offsetWidth / 2;
    const free = Math.max(0, r - k);
    this.knob_.style.transform = `translate(calc(-50% + ${jx * free}px), calc(-50% + ${-jy * free}px))`;
  }

  private down(e: PointerEvent): void {
    e.preventDefault();
    if (!this.enabled_ || this.pointer_ !== null) return;
    this.pointer_ = e.pointerId;
    try {
      this.el_.setPointerCapture(e.pointerId);
    } catch {
      /* ignore */
    }
    this.el_.classList.add('held');
    this.sender.press(this.command(e));
  }

  private move(e: PointerEvent): void {
    if (e.pointerId !== this.pointer_) return;
    this.sender.move(this.command(e));
  }

  private end(e: PointerEvent): void {
    if (e.pointerId !== this.pointer_) return;
    this.releaseAll();
  }
}
