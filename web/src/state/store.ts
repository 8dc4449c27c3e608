// UI state store: one immutable AppState, changed only through reduce(state, action) (pure, unit
// tested) and observed through Store.subscribe. Not thread-related: runs on the browser main thread.
import type { MissionInfo } from '../proto/decode';
import type {
  ConnectionStatus, Distribution, LaserScanView, Factsheet, Landmark, MapInfo, MapRaster, ModeSample, PathProposal, Point, Pose,
  Role, SeriesSample, Telemetry, UiEvent,
} from './types';

export const kMaxTrail = 4000;       // executed-path points kept
export const kMaxSeries = 1200;      // plot samples kept (60 s at 20 Hz)
export const kMaxEvents = 50;
export const kTrailMinStepM = 0.05;  // do not store executed-path points closer than this

export type Panel = 'map' | 'goal' | 'run';

export interface Lease {
  /** User name of the lease holder, or null when nobody holds it. */
  holder: string | null;
  mine: boolean;
}

export interface AppState {
  connection: ConnectionStatus;
  lastMessageAt: number | null;
  user: string | null;
  role: Role | null;
  lease: Lease;
  telemetry: Telemetry | null;
  /** Latest mission from the workflow (REST answers, WS mission events, telemetry). */
  mission: MissionInfo | null;
  factsheet: Factsheet | null;
  maps: MapInfo[];
  raster: MapRaster | null;
  landmarks: Landmark[];
  goal: Pose | null;
  proposal: PathProposal | null;
  /** Path accepted for execution (the proposal once validated). */
  activePath: PathProposal | null;
  trail: Point[];
  modeHistory: ModeSample[];
  speedSeries: SeriesSample[];
  steerSeries: SeriesSample[];
  events: UiEvent[];
  panel: Panel;
  busy: string | null;
  lastError: string | null;
}

export const initialState: AppState = {
  connection: 'closed',
  lastMessageAt: null,
  user: null,
  role: null,
  lease: { holder: null, mine: false },
  telemetry: null,
  mission: null,
  factsheet: null,
  maps: [],
  raster: null,
  landmarks: [],
  goal: null,
  proposal: null,
  activePath: null,
  trail: [],
  modeHistory: [],
  speedSeries: [],
  steerSeries: [],
  events: [],
  panel: 'map',
  busy: null,
  lastError: null,
};

export type Action =
  | { type: 'connection'; status: ConnectionStatus }
  | { type: 'login'; user: string; role: Role }
  | { type: 'logout' }
  | { type: 'lease'; holder: string | null; mine: boolean }
  | { type: 'telemetry'; telemetry: Telemetry; receivedAt: number }
  | { type: 'scan'; scan: LaserScanView }
  | { type: 'distribution'; distribution: Distribution }
  | { type: 'mission'; mission: MissionInfo; path?: PathProposal | null }
  | { type: 'factsheet'; factsheet: Factsheet }
  | { type: 'maps'; maps: MapInfo[] }
  | { type: 'raster'; raster: MapRaster | null }
  | { type: 'landmarks'; landmarks: Landmark[] }
  | { type: 'goal'; goal: Pose | null }
  | { type: 'proposal'; proposal: PathProposal | null }
  | { type: 'accepted' }
  | { type: 'event'; event: UiEvent }
  | { type: 'panel'; panel: Panel }
  | { type: 'busy'; what: string | null }
  | { type: 'error'; message: string | null }
  | { type: 'clearTrail' };

/** Whether this session may send motion commands (role allows it and it holds the lease). */
export function canDrive(s: AppState): boolean {
  return (s.role === 'operator' || s.role === 'admin') && s.connection === 'open' && s.lease.mine;
}

/** Whether the role could drive at all (the lease may still be held by someone else). */
export function roleMayDrive(s: AppState): boolean {
  return s.role === 'operator' || s.role === 'admin';
}

/** Plain-words reason for view-only mode, or null when the session can drive. */
export function viewOnlyReason(s: AppState): string | null {
  if (s.role === null) return 'not logged in';
  if (s.role === 'viewer') return 'viewer account: watching only';
  if (s.connection !== 'open') return 'disconnected from the vehicle';
  if (!s.lease.mine) {
    return s.lease.holder ? `${s.lease.holder} holds the control lease` : 'control lease not held';
  }
  return null;
}

function pushCapped<T>(arr: T[], item: T, cap: number): T[] {
  const out = arr.length >= cap ? arr.slice(arr.length - cap + 1) : arr.slice();
  out.push(item);
  return out;
}

function modeLabel(m: string): string {
  switch (m) {
    case 'flat': return 'Flat';
    case 'ttb': return 'Trajectory tracking';
    case 'frozen': return 'Frozen nominal';
    case 'manual': return 'Manual';
    case 'stop': return 'Stop';
    default: return 'Idle';
  }
}

function reduceTelemetry(s: AppState, tel: Telemetry, receivedAt: number): AppState {
  const prev = s.telemetry;
  let trail = s.trail;
  const last = trail.length > 0 ? trail[trail.length - 1] : null;
  const executing = tel.missionState === 'executing' || tel.missionState === 'mapping' || tel.driving;
  if (executing && (!last || Math.hypot(tel.pose.x - last.x, tel.pose.y - last.y) >= kTrailMinStepM)) {
    trail = pushCapped(trail, { x: tel.pose.x, y: tel.pose.y }, kMaxTrail);
  }
  let modeHistory = s.modeHistory;
  let events = s.events;
  const lastMode = modeHistory.length > 0 ? modeHistory[modeHistory.length - 1].mode : null;
  if (tel.missionState === 'executing' || tel.missionState === 'replanning' || tel.missionState === 'paused') {
    modeHistory = pushCapped(modeHistory, { t: tel.t, mode: tel.mode }, kMaxSeries);
    if (lastMode !== null && lastMode !== tel.mode) {
      const why = tel.modeReason ? `: ${tel.modeReason}` : '';
      events = pushCapped(events, { t: tel.t, kind: 'mode', text: `${modeLabel(tel.mode)}${why}` }, kMaxEvents);
    }
  }
  let speedSeries = s.speedSeries;
  let steerSeries = s.steerSeries;
  if (tel.driving || tel.plannedV !== null || tel.missionState === 'executing') {
    speedSeries = pushCapped(speedSeries, { t: tel.t, planned: tel.plannedV, applied: tel.cmdV }, kMaxSeries);
    steerSeries = pushCapped(steerSeries, { t: tel.t, planned: tel.plannedPhi, applied: tel.cmdPhi }, kMaxSeries);
  }
  if (prev && prev.missionState !== tel.missionState) {
    if (tel.missionState === 'arrived') {
      events = pushCapped(events, { t: tel.t, kind: 'arrived', text: 'Arrived at the goal' }, kMaxEvents);
    } else if (tel.missionState === 'stopped') {
      events = pushCapped(events, { t: tel.t, kind: 'stopped', text: `Stopped: ${tel.stopReason ?? 'stop requested'}` }, kMaxEvents);
    } else if (tel.missionState === 'replanning') {
      events = pushCapped(events, { t: tel.t, kind: 'replan', text: 'Replanning' }, kMaxEvents);
    }
  }
  // A new mission execution starts with a clean timeline and plots.
  if (prev && prev.missionState !== 'executing' && tel.missionState === 'executing' && prev.missionState !== 'replanning') {
    modeHistory = [{ t: tel.t, mode: tel.mode }];
    speedSeries = [];
    steerSeries = [];
    trail = [{ x: tel.pose.x, y: tel.pose.y }];
  }
  const next = { ...s, telemetry: tel, lastMessageAt: receivedAt, trail, modeHistory, speedSeries, steerSeries, events };
  if (!s.mission || s.mission.state !== tel.missionState) {
    return reduceMission(next, { state: tel.missionState, reason: s.mission?.reason ?? '', goal: null, pathId: null, allowed: null }, undefined);
  }
  return next;
}

const kProposalStates = new Set(['pathProposed', 'validated']);
const kActiveStates = new Set(['executing', 'paused', 'replanning', 'arrived', 'stopped']);

/** Workflow update: places the path as proposal (dashed) or active (solid) by mission state. */
export function reduceMission(s: AppState, m: MissionInfo, path: PathProposal | null | undefined): AppState {
  let { proposal, activePath, goal, panel } = s;
  if (path !== undefined) {
    if (path && kProposalStates.has(m.state)) {
      proposal = path;
    } else if (path && kActiveStates.has(m.state)) {
      activePath = path;
      proposal = null;
    }
  }
  if (kActiveStates.has(m.state) && proposal && (m.state === 'executing' || m.state === 'paused')) {
    activePath = proposal;
    proposal = null;
  }
  if (m.state === 'idle' || m.state === 'mapping' || m.state === 'mapReady') {
    proposal = null;
    activePath = null;
  }
  if (m.state === 'goalSet' && path === null) proposal = null;
  if (m.goal) goal = m.goal;
  if (s.mission && s.mission.state !== 'executing' && m.state === 'executing') panel = 'run';
  return { ...s, mission: m, proposal, activePath, goal, panel };
}

export function reduce(s: AppState, a: Action): AppState {
  switch (a.type) {
    case 'connection':
      return { ...s, connection: a.status };
    case 'login':
      return { ...s, user: a.user, role: a.role, lastError: null };
    case 'logout':
      return { ...initialState, connection: s.connection };
    case 'lease':
      return { ...s, lease: { holder: a.holder, mine: a.mine } };
    case 'telemetry':
      return reduceTelemetry(s, a.telemetry, a.receivedAt);
    case 'scan':
      return s.telemetry ? { ...s, telemetry: { ...s.telemetry, scan: a.scan } } : s;
    case 'distribution':
      return s.telemetry ? { ...s, telemetry: { ...s.telemetry, distribution: a.distribution } } : s;
    case 'mission':
      return reduceMission(s, a.mission, a.path);
    case 'factsheet':
      return { ...s, factsheet: a.factsheet };
    case 'maps':
      return { ...s, maps: a.maps };
    case 'raster':
      return { ...s, raster: a.raster };
    case 'landmarks':
      return { ...s, landmarks: a.landmarks };
    case 'goal':
      return { ...s, goal: a.goal, proposal: a.goal === null ? null : s.proposal };
    case 'proposal':
      return { ...s, proposal: a.proposal };
    case 'accepted':
      return s.proposal ? { ...s, activePath: s.proposal, proposal: null, panel: 'run' } : s;
    case 'event':
      return { ...s, events: pushCapped(s.events, a.event, kMaxEvents) };
    case 'panel':
      return { ...s, panel: a.panel };
    case 'busy':
      return { ...s, busy: a.what };
    case 'error':
      return { ...s, lastError: a.message };
    case 'clearTrail':
      return { ...s, trail: [] };
  }
}

export type Listener = (s: AppState, prev: AppState) => void;

export class Store {
  private state_: AppState;
  private listeners_ = new Set<Listener>();

  constructor(init: AppState = initialState) {
    this.state_ = init;
  }

  get state(): AppState {
    return this.state_;
  }

  dispatch(a: Action): void {
    const prev = this.state_;
    const next = reduce(prev, a);
    if (next === prev) return;
    this.state_ = next;
    for (const l of this.listeners_) l(next, prev);
  }

  subscribe(l: Listener): () => void {
    this.listeners_.add(l);
    return () => this.listeners_.delete(l);
  }
}
