// Controller: owns the store, the REST and WebSocket clients, and turns operator actions into API
// calls (docs/api.md). UI code (ui.ts) calls these methods and renders the store; nothing here
// touches the DOM except the confirm/login hooks passed in.
import { Store, roleMayDrive } from './state/store';
import type { Pose } from './state/types';
import { ApiError, RestClient, errorText } from './proto/api';
import { WsClient } from './proto/ws_client';
import {
  decodeDistribution, decodeFactsheet, decodeLaserMount, decodeLease, decodeMaps, decodeMe, decodeMission,
  decodePath, decodeRole, decodeScan, decodeTelemetry, isObj, str,
} from './proto/decode';
import { decodeMapGrid } from './proto/map_grid';
import { HitGrid } from './geom/hit_grid';
import { nearestIndex, plannedAt } from './geom/planned';
import type { TeleopCommand } from './widgets/deadman';

export const kTelemetryDecimation = 2; // 20 Hz ticks -> 10 Hz to the UI

export class App {
  readonly store = new Store();
  readonly rest = new RestClient();
  readonly hits = new HitGrid();
  private mount_: Pose = { x: 0, y: 0, theta: 0 };
  private session_: string | null = null;
  /** Active map whose grid is in the store (null = none loaded). */
  private gridMapId_: string | null = null;
  readonly ws: WsClient;
  onNeedLogin: () => void = () => {};

  constructor() {
    this.ws = new WsClient({
      url: () => `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/api/v1/ws`,
      onStatus: (status) => this.store.dispatch({ type: 'connection', status }),
      onOpen: () => {
        this.ws.send({ type: 'subscribe', topics: ['telemetry', 'scan', 'pedestrians', 'avoidance'], decimation: kTelemetryDecimation });
        void this.refresh();
      },
      onMessage: (m) => this.onMessage(m),
      onRetry: (n) => {
        // A restarted server may have forgotten our session: ask for a new login instead of
        // retrying an upgrade that can only fail with 401.
        if (n >= 2 && n % 2 === 0) void this.checkSession();
      },
    });
  }

  private toast(text: string, kind: 'info' | 'error' = 'info'): void {
    this.store.dispatch({ type: 'error', message: kind === 'error' ? text : null });
    this.store.dispatch({ type: 'event', event: { t: this.store.state.telemetry?.t ?? 0, kind, text } });
  }

  async boot(): Promise<void> {
    try {
      const me = decodeMe(await this.rest.get('/auth/me'));
      if (me) {
        this.rest.csrfToken = me.csrfToken;
        this.store.dispatch({ type: 'login', user: me.username, role: me.role });
        this.ws.start();
        return;
      }
    } catch {
      /* not logged in */
    }
    this.onNeedLogin();
  }

  private async checkSession(): Promise<void> {
    try {
      await this.rest.get('/auth/me');
    } catch (e) {
      if (e instanceof ApiError && e.status === 401 && this.store.state.user !== null) {
        this.ws.stop();
        this.rest.csrfToken = null;
        this.store.dispatch({ type: 'logout' });
        this.toast('Session ended (server restarted?): please log in again', 'error');
        this.onNeedLogin();
      }
    }
  }

  async login(username: string, password: string): Promise<string | null> {
    try {
      const me = decodeMe(await this.rest.post('/auth/login', { username, password }));
      if (!me) return 'unexpected answer from the server';
      this.rest.csrfToken = me.csrfToken;
      this.store.dispatch({ type: 'login', user: me.username, role: me.role });
      this.ws.restart();
      return null;
    } catch (e) {
      return errorText(e);
    }
  }

  async logout(): Promise<void> {
    try {
      await this.rest.post('/auth/logout', {});
    } catch {
      /* the session may be gone already */
    }
    this.ws.stop();
    this.rest.csrfToken = null;
    this.store.dispatch({ type: 'logout' });
    this.onNeedLogin();
  }

  /** Reloads factsheet, maps, mission and lease (after connect and after map changes). */
  async refresh(): Promise<void> {
    try {
      const fs = await this.rest.get('/factsheet');
      this.store.dispatch({ type: 'factsheet', factsheet: decodeFactsheet(fs) });
      this.mount_ = decodeLaserMount(fs);
    } catch (e) {
      this.toast(`factsheet: ${errorText(e)}`, 'error');
    }
    await this.refreshMaps();
    try {
      const cur = await this.rest.get('/missions/current');
      if (isObj(cur)) this.applyMission(cur.mission, cur.path);
    } catch {
      /* optional */
    }
    try {
      const l = decodeLease(await this.rest.get('/lease'), this.session_);
      this.store.dispatch({ type: 'lease', holder: l.holder, mine: l.mine });
    } catch {
      /* optional */
    }
  }

  /** Reloads the map list; fetches the active map's obstacle grid and landmarks when the active
   *  map changed (or always with `forceGrid`, e.g. after saving over the active id). */
  async refreshMaps(forceGrid = false): Promise<void> {
    try {
      const maps = decodeMaps(await this.rest.get('/maps'));
      this.store.dispatch({ type: 'maps', maps });
      await this.loadActiveGrid(maps.find((m) => m.active)?.id ?? null, forceGrid);
    } catch (e) {
      this.toast(`maps: ${errorText(e)}`, 'error');
    }
  }

  private async loadActiveGrid(id: string | null, force: boolean): Promise<void> {
    if (id === this.gridMapId_ && !force) return;
    this.gridMapId_ = id;
    if (id === null) {
      this.store.dispatch({ type: 'raster', raster: null });
      this.store.dispatch({ type: 'landmarks', landmarks: [] });
      return;
    }
    try {
      const g = decodeMapGrid(await this.rest.get(`/maps/${encodeURIComponent(id)}/grid`));
      if (this.gridMapId_ !== id) return;  // a newer activation won the race
      if (!g) throw new Error('malformed grid');
      this.store.dispatch({ type: 'raster', raster: g.raster });
      this.store.dispatch({ type: 'landmarks', landmarks: g.landmarks });
    } catch (e) {
      if (this.gridMapId_ === id) this.gridMapId_ = null;  // retry on the next refresh
      this.toast(`map grid: ${errorText(e)}`, 'error');
    }
  }

  private applyMission(m: unknown, p: unknown): void {
    const mission = decodeMission(m);
    if (!mission) return;
    const path = p === undefined ? undefined : decodePath(p);
    this.store.dispatch({ type: 'mission', mission, path });
  }

  private onMessage(m: unknown): void {
    if (!isObj(m)) return;
    const s = this.store.state;
    switch (m.type) {
      case 'hello': {
        const role = decodeRole(m.role);
        if (role && typeof m.username === 'string') this.store.dispatch({ type: 'login', user: m.username, role });
        this.session_ = typeof m.session === 'string' ? m.session : null;
        const l = decodeLease(m.lease, this.session_);
        this.store.dispatch({ type: 'lease', holder: l.holder, mine: l.mine });
        if (m.mission !== undefined) this.applyMission(m.mission, undefined);
        break;
      }
      case 'telemetry': {
        const tel = decodeTelemetry(m, { mount: this.mount_, prev: s.telemetry });
        if (!tel) return;
        if (tel.plannedV === null && s.activePath && tel.nominal && (tel.missionState === 'executing' || tel.missionState === 'paused' || tel.missionState === 'replanning')) {
          const p = plannedAt(s.activePath, nearestIndex(s.activePath, tel.nominal), s.factsheet?.wheelbase ?? 1.2);
          if (p) {
            tel.plannedV = p.v;
            tel.plannedPhi = p.phi;
          }
        }
        this.store.dispatch({ type: 'telemetry', telemetry: tel, receivedAt: Date.now() });
        break;
      }
      case 'scan': {
        const scan = decodeScan(m, this.mount_);
        if (!scan) return;
        this.hits.add(scan.points);
        if (s.mission?.state === 'mapping') this.hits.addRays(scan.origin, scan.points);
        this.store.dispatch({ type: 'scan', scan });
        break;
      }
      case 'avoidance': {
        const d = decodeDistribution(m.distribution);
        if (d) this.store.dispatch({ type: 'distribution', distribution: d });
        break;
      }
      case 'mission':
        this.applyMission(m.mission, m.path);
        if (isObj(m.mission) && m.mission.state === 'replanning') {
          this.store.dispatch({ type: 'event', event: { t: s.telemetry?.t ?? 0, kind: 'replan', text: `Replanning${str(m.mission.reason) ? ': ' + str(m.mission.reason) : ''}` } });
        }
        break;
      case 'lease': {
        const l = decodeLease(m.lease, this.session_);
        this.store.dispatch({ type: 'lease', holder: l.holder, mine: l.mine });
        break;
      }
      case 'error':
        if (isObj(m.error)) this.toast(str(m.error.message, 'error'), 'error');
        break;
      default:
        break;
    }
  }

  // ---- operator actions -------------------------------------------------------------------
  private async run(what: string, fn: () => Promise<void>): Promise<boolean> {
    this.store.dispatch({ type: 'error', message: null });
    this.store.dispatch({ type: 'busy', what });
    try {
      await fn();
      this.store.dispatch({ type: 'error', message: null });
      return true;
    } catch (e) {
      this.toast(`${what}: ${errorText(e)}`, 'error');
      return false;
    } finally {
      this.store.dispatch({ type: 'busy', what: null });
    }
  }

  teleop(c: TeleopCommand): boolean {
    const s = this.store.state;
    if (!roleMayDrive(s)) return false;
    if (s.lease.holder !== null && !s.lease.mine) return false; // a free lease is taken by the first command
    return this.ws.send({ type: 'teleop', v: c.v, phi: c.phi });
  }

  async takeControl(force = false): Promise<void> {
    await this.run('take control', async () => {
      const l = decodeLease(await this.rest.post('/lease', { force }), this.session_);
      this.store.dispatch({ type: 'lease', holder: l.holder, mine: l.mine });
    });
  }

  async startMapping(): Promise<void> {
    await this.run('start mapping', async () => {
      this.hits.clear();
      this.store.dispatch({ type: 'clearTrail' });
      const m = await this.rest.post('/mapping/start', {});
      this.applyMission(m, undefined);
      await this.ensureLease();
    });
  }

  async saveMap(name: string): Promise<void> {
    await this.run('save map', async () => {
      const r = await this.rest.post('/mapping/stop', { mapId: name, save: true });
      if (isObj(r)) this.applyMission(r.mission, undefined);
      await this.refreshMaps(true);
      this.toast(`Map "${name}" saved`);
    });
  }

  async activateMap(id: string): Promise<void> {
    await this.run('activate map', async () => {
      await this.rest.post(`/maps/${encodeURIComponent(id)}/activate`, {});
      await this.refreshMaps();
      const cur = await this.rest.get('/missions/current');
      if (isObj(cur)) this.applyMission(cur.mission, cur.path);
    });
  }

  setGoal(g: Pose | null): void {
    this.store.dispatch({ type: 'goal', goal: g });
  }

  async plan(): Promise<void> {
    const g = this.store.state.goal;
    if (!g) return;
    await this.run('plan', async () => {
      const r = await this.rest.post('/missions', { goal: { x: g.x, y: g.y, theta: g.theta } });
      if (isObj(r)) this.applyMission(r.mission, r.path);
    });
  }

  async searchAgain(): Promise<void> {
    await this.run('search again', async () => {
      const r = await this.rest.post('/missions/current/search-again', {});
      if (isObj(r)) this.applyMission(r.mission, r.path);
    });
  }

  async accept(): Promise<void> {
    await this.run('validate', async () => {
      const r = await this.rest.post('/missions/current/accept', {});
      if (isObj(r)) this.applyMission(r.mission, r.path);
    });
  }

  async cancel(): Promise<void> {
    await this.run('cancel', async () => {
      const r = await this.rest.post('/missions/current/cancel', {});
      if (isObj(r)) this.applyMission(r.mission, null);
    });
  }

  async start(): Promise<void> {
    await this.run('start', async () => {
      this.store.dispatch({ type: 'clearTrail' });
      const r = await this.rest.post('/missions/current/start', {});
      if (isObj(r)) this.applyMission(r.mission, r.path);
    });
  }

  private async instant(actionType: string): Promise<void> {
    await this.rest.post('/instantActions', { actions: [{ actionType }] });
  }

  async pauseOrResume(): Promise<void> {
    const st = this.store.state.mission?.state;
    const action = st === 'paused' ? 'resume' : 'pause';
    await this.run(action, () => this.instant(action));
  }

  /** STOP: sent on the WebSocket at once and through REST as well (either one stops the car). */
  async stop(): Promise<void> {
    this.ws.send({ type: 'stop' });
    await this.run('stop', () => this.instant('stop'));
  }

  private async ensureLease(): Promise<void> {
    if (this.store.state.lease.mine) return;
    try {
      const l = decodeLease(await this.rest.get('/lease'), this.session_);
      this.store.dispatch({ type: 'lease', holder: l.holder, mine: l.mine });
    } catch {
      /* optional */
    }
  }
}
