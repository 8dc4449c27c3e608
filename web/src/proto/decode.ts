// Decoding of bisnavd API v1 messages (docs/api.md) into the UI model. Every decoder validates
// types and returns null (or a default) for malformed input instead of throwing, so one bad frame
// never breaks the UI. Unknown fields are ignored (forward compatible).
import type {
  ControlMode, Distribution, Factsheet, Health, HealthLevel, LaserScanView, MapInfo, PathProposal,
  Pedestrian, Point, Pose, Role, Telemetry,
} from '../state/types';
import { kDefaultFactsheet } from '../geom/vehicle';
import { plainReason, reasonHealth } from './reasons';

type Obj = Record<string, unknown>;

export function isObj(v: unknown): v is Obj {
  return typeof v === 'object' && v !== null && !Array.isArray(v);
}

export function num(v: unknown, fallback: number): number {
  return typeof v === 'number' && Number.isFinite(v) ? v : fallback;
}

export function numOrNull(v: unknown): number | null {
  return typeof v === 'number' && Number.isFinite(v) ? v : null;
}

export function str(v: unknown, fallback = ''): string {
  return typeof v === 'string' ? v : fallback;
}

export function decodePose(v: unknown): Pose | null {
  if (!isObj(v)) return null;
  const x = numOrNull(v.x);
  const y = numOrNull(v.y);
  if (x === null || y === null) return null;
  return { x, y, theta: num(v.theta, 0) };
}

export function decodeRole(v: unknown): Role | null {
  return v === 'viewer' || v === 'operator' || v === 'admin' ? v : null;
}

/** controlLaw.mode on the wire: idle|manual|flat|ttb|frozen|stop (anything else -> none). */
export function decodeMode(v: unknown): ControlMode {
  switch (v) {
    case 'flat': return 'flat';
    case 'ttb': return 'ttb';
    case 'frozen': return 'frozen';
    case 'manual': return 'manual';
    case 'stop': return 'stop';
    default: return 'none';
  }
}

export interface Me {
  username: string;
  role: Role;
  csrfToken: string | null;
}

export function decodeMe(v: unknown): Me | null {
  if (!isObj(v)) return null;
  const role = decodeRole(v.role);
  const username = str(v.username);
  if (!role || !username) return null;
  return { username, role, csrfToken: typeof v.csrfToken === 'string' ? v.csrfToken : null };
}

export interface LeaseInfo {
  holder: string | null;
  mine: boolean;
}

/**
 * Lease JSON -> holder and whether this session holds it. Broadcast lease frames carry no
 * per-session `mine`, so it is also derived from the session id prefix the hello frame gave us.
 */
export function decodeLease(v: unknown, mySession: string | null = null): LeaseInfo {
  if (!isObj(v) || v.held !== true) return { holder: null, mine: false };
  const bySession = mySession !== null && typeof v.session === 'string' && v.session === mySession;
  return { holder: str(v.user) || null, mine: v.mine === true || bySession };
}

export interface MissionInfo {
  state: string;
  reason: string;
  goal: Pose | null;
  pathId: string | null;
  allowed: string[] | null;
}

export function decodeMission(v: unknown): MissionInfo | null {
  if (!isObj(v) || typeof v.state !== 'string') return null;
  return {
    state: v.state,
    reason: str(v.reason),
    goal: decodePose(v.goal),
    pathId: typeof v.pathId === 'string' ? v.pathId : null,
    allowed: Array.isArray(v.allowed) ? v.allowed.filter((a): a is string => typeof a === 'string') : null,
  };
}

/** Cusp = sign change of the speed along the path (v of F in points[i][3]); zeros are skipped. */
export function findCusps(vs: number[]): number[] {
  const out: number[] = [];
  let lastSign = 0;
  for (let i = 0; i < vs.length; i++) {
    const s = Math.sign(vs[i]);
    if (s === 0) continue;
    if (lastSign !== 0 && s !== lastSign) out.push(i);
    lastSign = s;
  }
  return out;
}

export function decodePath(v: unknown): PathProposal | null {
  if (!isObj(v) || !Array.isArray(v.points)) return null;
  const points: Pose[] = [];
  const speeds: number[] = [];
  for (const p of v.points) {
    if (Array.isArray(p) && p.length >= 2 && typeof p[0] === 'number' && typeof p[1] === 'number'
        && Number.isFinite(p[0]) && Number.isFinite(p[1])) {
      points.push({ x: p[0], y: p[1], theta: num(p[2], 0) });
      speeds.push(num(p[3], 0));
    } else if (isObj(p)) {
      const q = decodePose(p);
      if (q) {
        points.push(q);
        speeds.push(num(p.v, 0));
      }
    }
  }
  const cuspIndices = findCusps(speeds);
  let length = numOrNull(v.length);
  if (length === null) {
    length = 0;
    for (let i = 1; i < points.length; i++) length += Math.hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  }
  return {
    pathId: str(v.pathId, '?'),
    points,
    speeds,
    cuspIndices,
    lengthM: length,
    durationS: num(v.duration, 0),
    cusps: Math.round(num(v.cusps, cuspIndices.length)),
  };
}

function toPoint(v: unknown): Point | null {
  if (Array.isArray(v) && v.length >= 2 && typeof v[0] === 'number' && typeof v[1] === 'number') return { x: v[0], y: v[1] };
  return decodePose(v);
}

export function decodeFactsheet(v: unknown): Factsheet {
  const f = { ...kDefaultFactsheet };
  if (!isObj(v)) return f;
  const p = isObj(v.physicalParameters) ? v.physicalParameters : {};
  f.wheelbase = num(p.wheelbase, f.wheelbase);
  f.track = num(p.trackWidth, f.track);
  f.length = num(p.length, f.length);
  f.width = num(p.width, f.width);
  f.vMax = num(p.speedMax, f.vMax);
  f.phiMax = num(p.steeringAngleMax, f.phiMax);
  // Rear overhang from the footprint polygon (vehicle frame at R): the most negative x.
  const veh = isObj(v.vehicle) ? v.vehicle : {};
  if (Array.isArray(veh.footprint)) {
    const xs = veh.footprint.map(toPoint).filter((q): q is Point => q !== null).map((q) => q.x);
    if (xs.length >= 3) {
      const minX = Math.min(...xs);
      const maxX = Math.max(...xs);
      f.rearOverhang = -minX;
      f.length = maxX - minX;
    }
  }
  return f;
}

/** Mount of the laser on the vehicle (vehicle frame at R), from the factsheet. */
export function decodeLaserMount(v: unknown): Pose {
  if (isObj(v) && isObj(v.vehicle)) {
    const m = decodePose(v.vehicle.vehicleFromLaser);
    if (m) return m;
  }
  return { x: 0, y: 0, theta: 0 };
}

export function decodeMaps(v: unknown): MapInfo[] {
  if (!isObj(v) || !Array.isArray(v.maps)) return [];
  const active = typeof v.active === 'string' ? v.active : null;
  const out: MapInfo[] = [];
  for (const m of v.maps) {
    if (!isObj(m) || typeof m.id !== 'string') continue;
    out.push({ id: m.id, name: str(m.name, m.id), active: m.active === true || m.id === active });
  }
  return out;
}

export function decodePedestrians(v: unknown): Pedestrian[] {
  if (!Array.isArray(v)) return [];
  const out: Pedestrian[] = [];
  for (const p of v) {
    if (!isObj(p)) continue;
    const x = numOrNull(p.x);
    const y = numOrNull(p.y);
    if (x === null || y === null) continue;
    out.push({ id: String(p.id ?? out.length), x, y, vx: num(p.vx, 0), vy: num(p.vy, 0) });
  }
  return out;
}

/** Scan frame -> world end points. Ranges of 0 (no return) or beyond rangeMax are skipped. */
export function decodeScan(v: unknown, mount: Pose): LaserScanView | null {
  if (!isObj(v) || !Array.isArray(v.ranges)) return null;
  const pose = decodePose(v.pose);
  if (!pose) return null;
  const a0 = num(v.angleMin, 0);
  const da = num(v.angleIncrement, 0);
  const rmax = num(v.rangeMax, Infinity);
  mount = decodePose(v.vehicleFromLaser) ?? mount;
  const c = Math.cos(pose.theta);
  const s = Math.sin(pose.theta);
  const ox = pose.x + c * mount.x - s * mount.y;
  const oy = pose.y + s * mount.x + c * mount.y;
  const th = pose.theta + mount.theta;
  const points: Point[] = [];
  v.ranges.forEach((r, i) => {
    if (typeof r !== 'number' || !(r > 0) || r >= rmax) return;
    const a = th + a0 + i * da;
    points.push({ x: ox + r * Math.cos(a), y: oy + r * Math.sin(a) });
  });
  return { points, origin: { x: ox, y: oy } };
}

export function decodeDistribution(v: unknown): Distribution | null {
  if (!isObj(v)) return null;
  let values: number[] = [];
  let rows = Math.round(num(v.vCells ?? v.v_cells ?? v.rows, 0));
  let cols = Math.round(num(v.phiCells ?? v.phi_cells ?? v.cols, 0));
  const raw = v.values ?? v.p ?? v.data;
  if (Array.isArray(raw) && raw.length > 0 && Array.isArray(raw[0])) {
    rows = raw.length;
    cols = (raw[0] as unknown[]).length;
    for (const row of raw) for (let j = 0; j < cols; j++) values.push(num(Array.isArray(row) ? row[j] : 0, 0));
  } else if (Array.isArray(raw)) {
    values = raw.map((x) => num(x, 0));
  }
  if (rows <= 0 || cols <= 0 || values.length !== rows * cols) return null;
  return {
    values, rows, cols,
    vMin: num(v.vMin ?? v.v_min, 0), vMax: num(v.vMax ?? v.v_max, 0),
    phiMin: num(v.phiMin ?? v.phi_min, 0), phiMax: num(v.phiMax ?? v.phi_max, 0),
  };
}

/** Health of laser / vehicle link / localisation from VDA 5050 errors[] and the localisation score. */
export function decodeHealth(errors: unknown, loc: unknown): Health {
  let laser: HealthLevel = 'ok';
  let vehicleLink: HealthLevel = 'ok';
  let localisation: HealthLevel = 'ok';
  const worse = (a: HealthLevel, b: HealthLevel): HealthLevel => {
    const rank: Record<HealthLevel, number> = { unknown: 0, ok: 1, warn: 2, fault: 3 };
    return rank[b] > rank[a] ? b : a;
  };
  if (Array.isArray(errors)) {
    for (const e of errors) {
      if (!isObj(e)) continue;
      const t = str(e.errorType).toLowerCase();
      const lvl: HealthLevel = str(e.errorLevel).toUpperCase() === 'FATAL' ? 'fault' : 'warn';
      if (t.includes('laser') || t.includes('scan')) laser = worse(laser, lvl);
      else if (t.includes('vehicle') || t.includes('can') || t.includes('link') || t.includes('odom')) vehicleLink = worse(vehicleLink, lvl);
      else if (t.includes('local') || t.includes('pose')) localisation = worse(localisation, lvl);
    }
  }
  let score: number | null = null;
  if (isObj(loc)) {
    score = numOrNull(loc.score ?? loc.localizationScore);
    const init = loc.initialized ?? loc.positionInitialized;
    if (init === false) localisation = worse(localisation, 'warn');
    if (score !== null && score < 0.3) localisation = worse(localisation, 'warn');
  } else {
    localisation = 'unknown';
  }
  return { laser, vehicleLink, localisation, localisationScore: score };
}

/** Plain-words reason for a stop, from the mission reason, e-stop state and errors. */
export function stopReasonText(missionState: string, missionReason: string, safety: unknown, errors: unknown, lawMode = '', lawReason = ''): string | null {
  const parts: string[] = [];
  // The control loop holds the car (e.g. stale odometry) while the mission is still executing.
  if (lawMode === 'stop' && lawReason && missionState !== 'stopped' && missionState !== 'paused') parts.push(plainReason(lawReason));
  if (isObj(safety)) {
    const e = str(safety.eStop, 'NONE');
    if (e !== 'NONE' && e !== '') parts.push(`emergency stop (${e.toLowerCase()})`);
    if (safety.fieldViolation === true) parts.push('obstacle in the protective field');
  }
  if (missionState === 'stopped') parts.unshift(missionReason ? plainReason(missionReason) : 'stop requested');
  if (missionState === 'paused') parts.unshift('paused by the operator');
  if (Array.isArray(errors)) {
    for (const e of errors) {
      if (isObj(e) && str(e.errorLevel).toUpperCase() === 'FATAL') parts.push(str(e.errorDescription) || str(e.errorType));
    }
  }
  return parts.length > 0 ? parts.join('; ') : null;
}

function lawHealth(h: Health, lawMode: string, lawReason: string): Health {
  if (lawMode !== 'stop') return h;
  const which = reasonHealth(lawReason);
  return which ? { ...h, [which]: 'fault' } : h;
}

export interface TelemetryContext {
  mount: Pose;
  prev: Telemetry | null;
}

/** Telemetry frame -> Telemetry, or null if it lacks a pose. Scan/avoidance come in their own frames. */
export function decodeTelemetry(v: unknown, ctx: TelemetryContext): Telemetry | null {
  if (!isObj(v) || v.type !== 'telemetry') return null;
  const pose = decodePose(v.pose);
  if (!pose) return null;
  const vel = isObj(v.velocity) ? v.velocity : {};
  const steer = isObj(v.steering) ? v.steering : {};
  const law = isObj(v.controlLaw) ? v.controlLaw : {};
  const mission = decodeMission(v.mission);
  const missionState = mission?.state ?? ctx.prev?.missionState ?? 'idle';
  const safety = isObj(v.safety) ? v.safety : {};
  const cmd = isObj(v.command) ? v.command : {};
  // Planned (nominal) commands: `planned` or `reference` when the server sends them; else the app
  // derives them from the accepted path (see planned.ts).
  const planned = isObj(v.planned) ? v.planned : isObj(v.reference) ? v.reference : null;
  const lawMode = str(law.mode);
  return {
    t: num(v.t, ctx.prev ? ctx.prev.t : 0),
    pose,
    v: num(vel.v, 0),
    steerFront: num(steer.front, 0),
    steerRear: num(steer.rear, 0),
    cmdV: num(cmd.v, num(vel.v, 0)),
    cmdPhi: num(cmd.phi, num(steer.front, 0)),
    mode: decodeMode(law.mode),
    modeReason: plainReason(str(law.reason)),
    plannedV: planned ? numOrNull(planned.v) : null,
    plannedPhi: planned ? numOrNull(planned.phi) : null,
    nominal: decodePose(v.nominal),
    scan: ctx.prev?.scan ?? null,
    pedestrians: decodePedestrians(v.pedestrians),
    distribution: ctx.prev?.distribution ?? null,
    health: lawHealth(decodeHealth(v.errors, v.localization), lawMode, str(law.reason)),
    missionState,
    driving: Math.abs(num(vel.v, 0)) > 1e-3 || lawMode === 'manual',
    paused: missionState === 'paused',
    eStop: str(safety.eStop, 'NONE') !== 'NONE',
    stopReason: stopReasonText(missionState, mission?.reason ?? '', safety, v.errors, lawMode, str(law.reason)),
    mapping: null,
  };
}
