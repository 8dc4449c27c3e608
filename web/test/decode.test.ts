import { describe, expect, it } from 'vitest';
import {
  decodeDistribution, decodeFactsheet, decodeHealth, decodeLease, decodeMaps, decodeMe, decodeMission, decodeMode,
  decodePath, decodeScan, decodeTelemetry, findCusps, stopReasonText,
} from '../src/proto/decode';
import { kDefaultFactsheet } from '../src/geom/vehicle';

// Frames shaped as in docs/api.md.
const telemetryFrame = {
  type: 'telemetry', seq: 7, t: 12.5,
  pose: { x: 1, y: 2, theta: 0.1 },
  velocity: { v: 0.8, omega: 0.05 },
  steering: { front: 0.12, rear: -0.12 },
  command: { v: 0.7, phi: 0.1 },
  controlLaw: { mode: 'ttb', since: 12.35, reason: 'tracking error 1.2 m > 1.0 m' },
  nominal: { x: 1.5, y: 2.1, theta: 0.1 },
  mission: { state: 'executing', pathId: 'p-7', goal: { x: 9, y: 9, theta: 0 } },
  localization: { score: 0.93, initialized: true },
  safety: { eStop: 'NONE', fieldViolation: false },
  sectors: [1, 2, 3, 4, 5, 6, 7, 8],
  pedestrians: [{ id: 'a', x: 3, y: 4, vx: 0.5, vy: -0.1 }, { id: 'bad', x: 'nope' }],
  diagnostics: { tickMs: 0.4, missedTicks: 0, drops: 0 },
  errors: [],
};

describe('telemetry', () => {
  it('decodes the documented frame', () => {
    const t = decodeTelemetry(telemetryFrame, { mount: { x: 0, y: 0, theta: 0 }, prev: null })!;
    expect(t.pose).toEqual({ x: 1, y: 2, theta: 0.1 });
    expect(t.mode).toBe('ttb');
    expect(t.modeReason).toContain('tracking error');
    expect(t.v).toBe(0.8);
    expect(t.cmdV).toBe(0.7);
    expect(t.cmdPhi).toBe(0.1);
    expect(t.steerFront).toBe(0.12);
    expect(t.steerRear).toBe(-0.12);
    expect(t.nominal).toEqual({ x: 1.5, y: 2.1, theta: 0.1 });
    expect(t.missionState).toBe('executing');
    expect(t.pedestrians).toHaveLength(1);
    expect(t.health).toEqual({ laser: 'ok', vehicleLink: 'ok', localisation: 'ok', localisationScore: 0.93 });
    expect(t.stopReason).toBeNull();
    expect(t.plannedV).toBeNull();
  });
  it('rejects frames without a pose or of another type, tolerates missing optional parts', () => {
    const ctx = { mount: { x: 0, y: 0, theta: 0 }, prev: null };
    expect(decodeTelemetry({ type: 'telemetry' }, ctx)).toBeNull();
    expect(decodeTelemetry({ ...telemetryFrame, type: 'scan' }, ctx)).toBeNull();
    expect(decodeTelemetry('garbage', ctx)).toBeNull();
    const t = decodeTelemetry({ type: 'telemetry', pose: { x: 0, y: 0 } }, ctx)!;
    expect(t.mode).toBe('none');
    expect(t.missionState).toBe('idle');
    expect(t.nominal).toBeNull();
    expect(t.health.localisation).toBe('unknown');
  });
  it('keeps the last scan and mission state from the previous frame', () => {
    const ctx = { mount: { x: 0, y: 0, theta: 0 }, prev: null };
    const a = decodeTelemetry(telemetryFrame, ctx)!;
    a.scan = { points: [{ x: 1, y: 1 }], origin: { x: 0, y: 0 } };
    const { mission: _m, ...noMission } = telemetryFrame;
    const b = decodeTelemetry(noMission, { ...ctx, prev: a })!;
    expect(b.scan).toBe(a.scan);
    expect(b.missionState).toBe('executing');
  });
  it('maps controlLaw modes onto the three multiplexer modes', () => {
    expect(decodeMode('flat')).toBe('flat');
    expect(decodeMode('frozen')).toBe('frozen');
    expect(decodeMode('manual')).toBe('manual');
    expect(decodeMode('stop')).toBe('stop');
    for (const m of ['idle', 'bogus', undefined, 3]) expect(decodeMode(m)).toBe('none');
  });
});

describe('health and stop reasons', () => {
  it('classifies VDA 5050 errors by type and level', () => {
    const h = decodeHealth([
      { errorType: 'staleLaser', errorLevel: 'WARNING' },
      { errorType: 'vehicleLinkLost', errorLevel: 'FATAL' },
    ], { score: 0.1, initialized: true });
    expect(h.laser).toBe('warn');
    expect(h.vehicleLink).toBe('fault');
    expect(h.localisation).toBe('warn'); // low score
  });
  it('explains a stop in plain words', () => {
    expect(stopReasonText('stopped', 'operator pressed STOP', {}, [])).toBe('operator pressed STOP');
    expect(stopReasonText('stopped', '', { eStop: 'REMOTE' }, [])).toBe('stop requested; emergency stop (remote)');
    expect(stopReasonText('executing', '', { eStop: 'NONE', fieldViolation: true }, [])).toBe('obstacle in the protective field');
    expect(stopReasonText('executing', '', { eStop: 'NONE' }, [{ errorType: 'staleLaser', errorLevel: 'FATAL', errorDescription: 'no laser scan for 0.5 s' }]))
      .toBe('no laser scan for 0.5 s');
    expect(stopReasonText('executing', '', {}, [])).toBeNull();
  });
});

describe('REST shapes', () => {
  it('Me, Lease, Mission, maps', () => {
    expect(decodeMe({ username: 'alice', role: 'operator', auth: 'cookie', csrfToken: 'ab' })).toEqual({ username: 'alice', role: 'operator', csrfToken: 'ab' });
    expect(decodeMe({ username: 'x', role: 'root' })).toBeNull();
    expect(decodeLease({ held: false })).toEqual({ holder: null, mine: false });
    expect(decodeLease({ held: true, user: 'bob', mine: false })).toEqual({ holder: 'bob', mine: false });
    const m = decodeMission({ state: 'pathProposed', reason: '', goal: null, pathId: 'p-2', allowed: ['accept', 1, 'cancel'] })!;
    expect(m.allowed).toEqual(['accept', 'cancel']);
    expect(decodeMission({ reason: 'x' })).toBeNull();
    const maps = decodeMaps({ maps: [{ id: 'a', name: 'A' }, { id: 'b' }, { name: 'no id' }], active: 'b' });
    expect(maps).toEqual([{ id: 'a', name: 'A', active: false }, { id: 'b', name: 'b', active: true }]);
  });
  it('Path: points [x,y,theta,v], cusps from sign changes of v', () => {
    const p = decodePath({ pathId: 'p-2', length: 23.4, duration: 31, cusps: 1, points: [[0, 0, 0, 0.5], [1, 0, 0, 0.5], [2, 0, 0, 0], [1.5, 0, 0, -0.4], [1, 0, 0, -0.4], ['x', 1]] })!;
    expect(p.points).toHaveLength(5);
    expect(p.speeds).toEqual([0.5, 0.5, 0, -0.4, -0.4]);
    expect(p.cuspIndices).toEqual([3]);
    expect(p.lengthM).toBe(23.4);
    expect(p.durationS).toBe(31);
    expect(p.cusps).toBe(1);
    expect(findCusps([1, -1, -1, 1, 0, 1])).toEqual([1, 3]);
    const noLen = decodePath({ points: [[0, 0], [3, 4]] })!;
    expect(noLen.lengthM).toBeCloseTo(5);
    expect(decodePath({})).toBeNull();
  });
  it('Factsheet: physical parameters and the footprint give the drawing geometry', () => {
    const f = decodeFactsheet({
      physicalParameters: { speedMax: 1.5, steeringAngleMax: 0.4, wheelbase: 1.2, trackWidth: 0.9, length: 1.9, width: 1.2 },
      vehicle: { footprint: [[-0.4, -0.6], [1.6, -0.6], [1.6, 0.6], [-0.4, 0.6]] },
    });
    expect(f.vMax).toBe(1.5);
    expect(f.phiMax).toBe(0.4);
    expect(f.rearOverhang).toBeCloseTo(0.4);
    expect(f.length).toBeCloseTo(2.0);
    expect(decodeFactsheet(null)).toEqual(kDefaultFactsheet);
  });
});

describe('scan and avoidance', () => {
  it('scan ranges -> world points; 0 = no return is skipped; the laser mount is applied', () => {
    const s = decodeScan({ type: 'scan', pose: { x: 1, y: 1, theta: Math.PI / 2 }, angleMin: -Math.PI / 2, angleIncrement: Math.PI / 2, rangeMax: 30, ranges: [2, 0, 3, 40] },
      { x: 0.5, y: 0, theta: 0 })!;
    expect(s.origin.x).toBeCloseTo(1);
    expect(s.origin.y).toBeCloseTo(1.5);
    expect(s.points).toHaveLength(2);
    expect(s.points[0].x).toBeCloseTo(3); // beam to the vehicle's right = world +x
    expect(s.points[0].y).toBeCloseTo(1.5);
    expect(s.points[1].x).toBeCloseTo(-2);
    expect(decodeScan({ ranges: [1] }, { x: 0, y: 0, theta: 0 })).toBeNull();
  });
  it('distribution: flat row-major with cell counts, or nested rows', () => {
    const d = decodeDistribution({ vCells: 2, phiCells: 3, vMin: 0, vMax: 1, phiMin: -0.4, phiMax: 0.4, values: [0, 0.5, 1, 0.2, 0.1, 0] })!;
    expect(d.rows).toBe(2);
    expect(d.cols).toBe(3);
    expect(d.values[2]).toBe(1);
    const n = decodeDistribution({ values: [[1, 2], [3, 4], [5, 6]] })!;
    expect(n.rows).toBe(3);
    expect(n.values).toEqual([1, 2, 3, 4, 5, 6]);
    expect(decodeDistribution({ vCells: 2, phiCells: 2, values: [1, 2, 3] })).toBeNull();
  });
});

describe('lease ownership from broadcast frames', () => {
  it('a broadcast lease (no mine) is mine when its session matches the hello session', () => {
    const frame = { held: true, user: 'alice', session: 's-1a2b3c', since: 3, mine: false };
    expect(decodeLease(frame, 's-1a2b3c')).toEqual({ holder: 'alice', mine: true });
    expect(decodeLease(frame, 's-ffffff')).toEqual({ holder: 'alice', mine: false });
    expect(decodeLease(frame, null)).toEqual({ holder: 'alice', mine: false });
  });
  it('scan frames carry their own laser mount', () => {
    const s = decodeScan({ pose: { x: 0, y: 0, theta: 0 }, vehicleFromLaser: { x: 1, y: 0, theta: 0 }, angleMin: 0, angleIncrement: 0, rangeMax: 10, ranges: [2] }, { x: 0, y: 0, theta: 0 })!;
    expect(s.origin.x).toBeCloseTo(1);
    expect(s.points[0].x).toBeCloseTo(3);
  });
});

describe('reason codes in plain words', () => {
  it('a control-loop stop during execution is explained and marks the health item', () => {
    const t = decodeTelemetry({ ...telemetryFrame, controlLaw: { mode: 'stop', since: 1, reason: 'stale_odometry' } }, { mount: { x: 0, y: 0, theta: 0 }, prev: null })!;
    expect(t.mode).toBe('stop');
    expect(t.modeReason).toBe('odometry is out of date (vehicle link)');
    expect(t.stopReason).toBe('odometry is out of date (vehicle link)');
    expect(t.health.vehicleLink).toBe('fault');
  });
  it('switch reasons and unknown codes', () => {
    const t = decodeTelemetry({ ...telemetryFrame, controlLaw: { mode: 'frozen', reason: 'too_far_behind' } }, { mount: { x: 0, y: 0, theta: 0 }, prev: null })!;
    expect(t.modeReason).toMatch(/frozen/);
    expect(t.stopReason).toBeNull();
    expect(stopReasonText('stopped', 'some_new_code', {}, [])).toBe('some new code');
    expect(stopReasonText('stopped', 'Operator pressed STOP on the touchscreen', {}, [])).toBe('Operator pressed STOP on the touchscreen');
  });
});
