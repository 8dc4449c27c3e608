import { describe, expect, it } from 'vitest';
import { Store, canDrive, initialState, kMaxSeries, reduce, viewOnlyReason, type AppState } from '../src/state/store';
import type { PathProposal, Telemetry } from '../src/state/types';
import { DeadmanSender, type TimerApi } from '../src/widgets/deadman';
import { nextBackoff, kBackoffMaxMs, kBackoffStartMs } from '../src/proto/ws_client';
import { modeSegments, seriesRange } from '../src/render/plots';

function tel(over: Partial<Telemetry>): Telemetry {
  return {
    t: 0, pose: { x: 0, y: 0, theta: 0 }, v: 0, steerFront: 0, steerRear: 0, cmdV: 0, cmdPhi: 0, mode: 'none', modeReason: '',
    plannedV: null, plannedPhi: null, nominal: null, scan: null, pedestrians: [], distribution: null,
    health: { laser: 'ok', vehicleLink: 'ok', localisation: 'ok', localisationScore: 1 },
    missionState: 'idle', driving: false, paused: false, eStop: false, stopReason: null, mapping: null, ...over,
  };
}

const path: PathProposal = { pathId: 'p-1', points: [{ x: 0, y: 0, theta: 0 }, { x: 1, y: 0, theta: 0 }], speeds: [1, 1], cuspIndices: [], lengthM: 1, durationS: 1, cusps: 0 };
const op: AppState = reduce(reduce(initialState, { type: 'login', user: 'alice', role: 'operator' }), { type: 'connection', status: 'open' });

describe('roles and the control lease', () => {
  it('viewer never drives; operator drives only with the lease', () => {
    const viewer = reduce(op, { type: 'login', user: 'v', role: 'viewer' });
    expect(canDrive(viewer)).toBe(false);
    expect(viewOnlyReason(viewer)).toMatch(/viewer/);
    expect(canDrive(op)).toBe(false);
    const other = reduce(op, { type: 'lease', holder: 'bob', mine: false });
    expect(viewOnlyReason(other)).toBe('bob holds the control lease');
    const mine = reduce(op, { type: 'lease', holder: 'alice', mine: true });
    expect(canDrive(mine)).toBe(true);
    expect(viewOnlyReason(mine)).toBeNull();
    expect(canDrive(reduce(mine, { type: 'connection', status: 'closed' }))).toBe(false);
  });
  it('logout resets everything but the connection status', () => {
    const s = reduce(reduce(op, { type: 'goal', goal: { x: 1, y: 2, theta: 0 } }), { type: 'logout' });
    expect(s.user).toBeNull();
    expect(s.goal).toBeNull();
    expect(s.connection).toBe('open');
  });
});

describe('mission workflow in the store', () => {
  it('proposal while pathProposed/validated, active path once executing, cleared on mapReady', () => {
    let s = reduce(op, { type: 'mission', mission: { state: 'pathProposed', reason: '', goal: { x: 5, y: 5, theta: 1 }, pathId: 'p-1', allowed: null }, path });
    expect(s.proposal).toBe(path);
    expect(s.goal).toEqual({ x: 5, y: 5, theta: 1 });
    s = reduce(s, { type: 'mission', mission: { state: 'validated', reason: '', goal: null, pathId: 'p-1', allowed: null }, path: undefined });
    expect(s.proposal).toBe(path);
    s = reduce(s, { type: 'mission', mission: { state: 'executing', reason: '', goal: null, pathId: 'p-1', allowed: null }, path: undefined });
    expect(s.proposal).toBeNull();
    expect(s.activePath).toBe(path);
    expect(s.panel).toBe('run');
    s = reduce(s, { type: 'mission', mission: { state: 'mapReady', reason: '', goal: null, pathId: null, allowed: null }, path: null });
    expect(s.activePath).toBeNull();
  });
  it('telemetry updates the mission state, records mode switches with their reason, arrival and stops', () => {
    let s = reduce(op, { type: 'mission', mission: { state: 'validated', reason: '', goal: null, pathId: 'p-1', allowed: null }, path });
    s = reduce(s, { type: 'telemetry', telemetry: tel({ t: 1, missionState: 'executing', mode: 'flat', cmdV: 0.5, plannedV: 0.6 }), receivedAt: 1 });
    expect(s.mission?.state).toBe('executing');
    expect(s.activePath).toBe(path);
    s = reduce(s, { type: 'telemetry', telemetry: tel({ t: 2, missionState: 'executing', mode: 'ttb', modeReason: 'pedestrian ahead' }), receivedAt: 2 });
    s = reduce(s, { type: 'telemetry', telemetry: tel({ t: 3, missionState: 'executing', mode: 'frozen', modeReason: 'far from nominal' }), receivedAt: 3 });
    s = reduce(s, { type: 'telemetry', telemetry: tel({ t: 4, missionState: 'arrived', mode: 'flat', pose: { x: 1, y: 0, theta: 0 } }), receivedAt: 4 });
    expect(s.modeHistory.map((m) => m.mode)).toEqual(['flat', 'ttb', 'frozen']); // the band ends at arrival
    const texts = s.events.map((e) => `${e.kind}:${e.text}`);
    expect(texts).toContain('mode:Trajectory tracking: pedestrian ahead');
    expect(texts).toContain('mode:Frozen nominal: far from nominal');
    expect(texts).toContain('arrived:Arrived at the goal');
    expect(s.speedSeries[0]).toEqual({ t: 1, planned: 0.6, applied: 0.5 });
    s = reduce(s, { type: 'telemetry', telemetry: tel({ t: 5, missionState: 'stopped', stopReason: 'operator pressed STOP' }), receivedAt: 5 });
    expect(s.events[s.events.length - 1].text).toBe('Stopped: operator pressed STOP');
  });
  it('series and executed path are bounded', () => {
    let s = op;
    for (let i = 0; i < kMaxSeries + 50; i++) {
      s = reduce(s, { type: 'telemetry', telemetry: tel({ t: i, missionState: 'executing', mode: 'flat', driving: true, pose: { x: i * 0.1, y: 0, theta: 0 } }), receivedAt: i });
    }
    expect(s.speedSeries.length).toBe(kMaxSeries);
    expect(s.speedSeries[s.speedSeries.length - 1].t).toBe(kMaxSeries + 49);
    expect(s.trail.length).toBeGreaterThan(100);
  });
  it('the Store notifies subscribers only on change', () => {
    const st = new Store(op);
    let n = 0;
    st.subscribe(() => n++);
    st.dispatch({ type: 'accepted' }); // no proposal: no change
    st.dispatch({ type: 'panel', panel: 'goal' });
    expect(n).toBe(1);
    expect(st.state.panel).toBe('goal');
  });
});

class FakeTimers implements TimerApi {
  fns = new Map<number, { fn: () => void; ms: number; next: number }>();
  now = 0;
  id = 0;
  setInterval(fn: () => void, ms: number) { this.fns.set(++this.id, { fn, ms, next: this.now + ms }); return this.id; }
  clearInterval(h: unknown) { this.fns.delete(h as number); }
  advance(ms: number) {
    const end = this.now + ms;
    for (;;) {
      let best: { fn: () => void; ms: number; next: number } | null = null;
      for (const t of this.fns.values()) if (t.next <= end && (!best || t.next < best.next)) best = t;
      if (!best) break;
      this.now = best.next;
      best.next += best.ms;
      best.fn();
    }
    this.now = end;
  }
}

describe('dead-man teleop sender', () => {
  it('repeats at >= 10 Hz while held, sends one zero on release, then nothing', () => {
    const timers = new FakeTimers();
    const sent: { t: number; v: number; phi: number }[] = [];
    const d = new DeadmanSender((c) => { sent.push({ t: timers.now, ...c }); return true; }, timers);
    d.press({ v: 0.5, phi: 0.1 });
    timers.advance(1000);
    const held = sent.filter((s) => s.v === 0.5);
    expect(held.length).toBeGreaterThanOrEqual(11); // immediate + >= 10 per second
    for (let i = 1; i < held.length; i++) expect(held[i].t - held[i - 1].t).toBeLessThan(200);
    d.move({ v: -0.3, phi: 0 });
    timers.advance(100);
    expect(sent[sent.length - 1].v).toBe(-0.3);
    d.release();
    expect(sent[sent.length - 1]).toMatchObject({ v: 0, phi: 0 });
    const n = sent.length;
    timers.advance(2000);
    expect(sent.length).toBe(n);
    d.move({ v: 1, phi: 0 }); // moves without a finger down are ignored
    expect(sent.length).toBe(n);
  });
  it('stops repeating when the transport refuses (disconnected) and needs a fresh press', () => {
    const timers = new FakeTimers();
    let ok = true;
    let count = 0;
    const d = new DeadmanSender(() => { count++; return ok; }, timers);
    d.press({ v: 1, phi: 0 });
    timers.advance(200);
    ok = false;
    timers.advance(100);
    expect(d.held).toBe(false);
    const n = count;
    ok = true;
    timers.advance(1000);
    expect(count).toBe(n);
  });
});

describe('reconnect back-off and plot helpers', () => {
  it('doubles from the start value up to the cap', () => {
    let b = nextBackoff(null);
    expect(b).toBe(kBackoffStartMs);
    for (let i = 0; i < 20; i++) b = nextBackoff(b);
    expect(b).toBe(kBackoffMaxMs);
  });
  it('mode segments and series range', () => {
    expect(modeSegments([{ t: 0, mode: 'flat' }, { t: 1, mode: 'flat' }, { t: 2, mode: 'ttb' }, { t: 3, mode: 'flat' }]))
      .toEqual([{ mode: 'flat', t0: 0, t1: 2 }, { mode: 'ttb', t0: 2, t1: 3 }, { mode: 'flat', t0: 3, t1: 3 }]);
    const [lo, hi] = seriesRange([{ t: 0, planned: 1, applied: 0.5 }, { t: 1, planned: null, applied: 1.2 }], 1);
    expect(lo).toBeLessThanOrEqual(0);
    expect(hi).toBeGreaterThanOrEqual(1.2);
    expect(seriesRange([], 0.4)).toEqual([-0.4, 0.4]);
  });
});
