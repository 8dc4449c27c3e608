// WebSocket transport with automatic reconnection (exponential back-off, capped) and a visible
// status. Messages are JSON text frames; `onMessage` receives the parsed value. send() returns false
// when the socket is not open (callers such as the dead-man sender stop on false).
import type { ConnectionStatus } from '../state/types';

export const kBackoffStartMs = 500;
export const kBackoffMaxMs = 5000;
/** No message for this long on an open socket -> treat the link as dead and reconnect. */
export const kSilenceTimeoutMs = 4000;

export function nextBackoff(prevMs: number | null): number {
  if (prevMs === null) return kBackoffStartMs;
  return Math.min(kBackoffMaxMs, prevMs * 2);
}

export interface WsClientOptions {
  url: () => string;
  onStatus: (s: ConnectionStatus) => void;
  onMessage: (msg: unknown) => void;
  onOpen?: () => void;
  /** Called before each retry with the number of consecutive failed attempts (1, 2, ...). */
  onRetry?: (failures: number) => void;
}

export class WsClient {
  private ws_: WebSocket | null = null;
  private backoff_: number | null = null;
  private retryTimer_: number | null = null;
  private watchdog_: number | null = null;
  private lastRx_ = 0;
  private stopped_ = true;
  private failures_ = 0;

  constructor(private readonly opt_: WsClientOptions) {}

  start(): void {
    this.stopped_ = false;
    this.connect();
  }

  stop(): void {
    this.stopped_ = true;
    if (this.retryTimer_ !== null) window.clearTimeout(this.retryTimer_);
    if (this.watchdog_ !== null) window.clearInterval(this.watchdog_);
    this.retryTimer_ = null;
    this.watchdog_ = null;
    const ws = this.ws_;
    this.ws_ = null;
    if (ws) ws.close();
    this.opt_.onStatus('closed');
  }

  /** Reconnect now (e.g. after login changed the session cookie). */
  restart(): void {
    this.stop();
    this.start();
  }

  get open(): boolean {
    return this.ws_ !== null && this.ws_.readyState === WebSocket.OPEN;
  }

  send(msg: unknown): boolean {
    if (!this.open || !this.ws_) return false;
    try {
      this.ws_.send(JSON.stringify(msg));
      return true;
    } catch {
      return false;
    }
  }

  private connect(): void {
    if (this.stopped_) return;
    this.opt_.onStatus('connecting');
    let ws: WebSocket;
    try {
      ws = new WebSocket(this.opt_.url());
    } catch {
      this.scheduleRetry();
      return;
    }
    this.ws_ = ws;
    ws.onopen = () => {
      if (this.ws_ !== ws) return;
      this.backoff_ = null;
      this.failures_ = 0;
      this.lastRx_ = Date.now();
      this.opt_.onStatus('open');
      this.opt_.onOpen?.();
      if (this.watchdog_ !== null) window.clearInterval(this.watchdog_);
      this.watchdog_ = window.setInterval(() => {
        if (this.ws_ === ws && Date.now() - this.lastRx_ > kSilenceTimeoutMs) ws.close();
      }, 1000);
    };
    ws.onmessage = (ev) => {
      if (this.ws_ !== ws) return;
      this.lastRx_ = Date.now();
      if (typeof ev.data !== 'string') return;
      let parsed: unknown;
      try {
        parsed = JSON.parse(ev.data);
      } catch {
        return;
      }
      this.opt_.onMessage(parsed);
    };
    ws.onclose = () => {
      if (this.ws_ !== ws) return;
      this.ws_ = null;
      if (this.watchdog_ !== null) window.clearInterval(this.watchdog_);
      this.watchdog_ = null;
      this.opt_.onStatus(this.stopped_ ? 'closed' : 'connecting');
      this.scheduleRetry();
    };
    ws.onerror = () => {
      /* onclose follows */
    };
  }

  private scheduleRetry(): void {
    if (this.stopped_) return;
    this.backoff_ = nextBackoff(this.backoff_);
    this.failures_++;
    this.opt_.onRetry?.(this.failures_);
    if (this.stopped_) return;
    if (this.retryTimer_ !== null) window.clearTimeout(this.retryTimer_);
    this.opt_.onStatus('closed');
    this.retryTimer_ = window.setTimeout(() => {
      this.retryTimer_ = null;
      this.connect();
    }, this.backoff_);
  }
}
