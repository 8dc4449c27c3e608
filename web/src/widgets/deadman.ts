// Dead-man teleop sender: while a finger holds the joystick, the latest (v, phi) is sent every
// `periodMs` (default 50 ms = 20 Hz, well inside the server's 200 ms dead-man); on release, on
// pointer cancel, on a lost connection or when the page is hidden, one zero command is sent and the
// repetition stops. The timer functions are injected so unit tests run on a fake clock.

export interface TeleopCommand {
  v: number;
  phi: number;
}

export interface TimerApi {
  setInterval(fn: () => void, ms: number): unknown;
  clearInterval(handle: unknown): void;
}

export const kTeleopPeriodMs = 50;

export class DeadmanSender {
  private held_ = false;
  private cmd_: TeleopCommand = { v: 0, phi: 0 };
  private handle_: unknown = null;

  constructor(
    private readonly send_: (c: TeleopCommand) => boolean,
    private readonly timers_: TimerApi = {
      setInterval: (fn, ms) => globalThis.setInterval(fn, ms),
      clearInterval: (h) => globalThis.clearInterval(h as number),
    },
    private readonly periodMs_ = kTeleopPeriodMs,
  ) {}

  get held(): boolean {
    return this.held_;
  }

  get command(): TeleopCommand {
    return this.cmd_;
  }

  /** Finger down: start sending immediately and then every period. */
  press(c: TeleopCommand): void {
    this.cmd_ = c;
    if (!this.held_) {
      this.held_ = true;
      this.handle_ = this.timers_.setInterval(() => this.tick(), this.periodMs_);
    }
    this.tick();
  }

  /** Finger moved: the next repetition carries the new command (sent now too, for latency). */
  move(c: TeleopCommand): void {
    if (!this.held_) return;
    this.cmd_ = c;
    this.tick();
  }

  /** Finger up / cancel / connection lost: one zero command, then silence. */
  release(): void {
    if (!this.held_) return;
    this.held_ = false;
    if (this.handle_ !== null) this.timers_.clearInterval(this.handle_);
    this.handle_ = null;
    this.cmd_ = { v: 0, phi: 0 };
    this.send_(this.cmd_);
  }

  private tick(): void {
    if (!this.held_) return;
    // If the transport refuses (disconnected), stop: the server's dead-man stops the car anyway,
    // and we must not resume on reconnect without a fresh touch.
    if (!this.send_(this.cmd_)) this.release();
  }
}
