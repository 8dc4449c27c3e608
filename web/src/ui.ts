// DOM binding: wires the static shell (index.html) to the App controller and re-renders the parts
// that depend on the store. Canvas layers are drawn in one requestAnimationFrame loop.
import type { App } from './app';
import { roleMayDrive, viewOnlyReason, type AppState, type Panel } from './state/store';
import type { ControlMode, HealthLevel } from './state/types';
import { MapRenderer } from './render/map_renderer';
import { drawHeatmap, drawSeries, drawTimeline } from './render/plots';
import { MapView } from './widgets/map_view';
import { Joystick } from './widgets/joystick';
import { centreOn, fitBox, zoomAt } from './geom/view';
import { kDefaultFactsheet } from './geom/vehicle';

const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`missing #${id}`);
  return el as T;
};

export const kModeNames: Record<ControlMode, string> = {
  flat: 'Flat',
  ttb: 'Trajectory tracking',
  frozen: 'Frozen nominal',
  manual: 'Manual',
  stop: 'Stop',
  none: 'Idle',
};

const kMissionNames: Record<string, string> = {
  idle: 'Idle', mapping: 'Mapping', mapReady: 'Map ready', goalSet: 'Goal set', planning: 'Planning…',
  pathProposed: 'Path proposed', validated: 'Validated', executing: 'Executing', paused: 'Paused',
  replanning: 'Replanning…', arrived: 'Arrived', stopped: 'Stopped',
};

function fmt(n: number, d = 1): string {
  return Number.isFinite(n) ? n.toFixed(d) : '—';
}

export function bindUi(app: App): void {
  const store = app.store;
  const canvas = $<HTMLCanvasElement>('map');
  const renderer = new MapRenderer(canvas);
  let follow = true;
  let dirty = true;
  let fitted = false;
  const followBtn = $('follow');
  const setFollow = (on: boolean) => {
    follow = on;
    followBtn.setAttribute('aria-pressed', String(on));
    dirty = true;
  };

  const mapView = new MapView(canvas, {
    goalMode: () => store.state.panel === 'goal' && roleMayDrive(store.state) && goalEditable(store.state),
    carPose: () => store.state.telemetry?.pose ?? null,
    onGoalPreview: (g) => { app.setGoal(g); dirty = true; },
    onGoalCommit: (g) => { app.setGoal(g); dirty = true; },
    onUserMoved: () => { setFollow(false); dirty = true; },
  });

  const resize = () => {
    const r = canvas.getBoundingClientRect();
    mapView.resize(r.width, r.height);
    dirty = true;
  };
  new ResizeObserver(resize).observe(canvas);
  resize();

  // Map controls
  $('zoom-in').addEventListener('click', () => { mapView.view = zoomAt(mapView.view, { x: mapView.view.width / 2, y: mapView.view.height / 2 }, 1.5); dirty = true; });
  $('zoom-out').addEventListener('click', () => { mapView.view = zoomAt(mapView.view, { x: mapView.view.width / 2, y: mapView.view.height / 2 }, 1 / 1.5); dirty = true; });
  $('fit').addEventListener('click', () => { fitAll(); setFollow(false); });
  followBtn.addEventListener('click', () => setFollow(!follow));

  const fitAll = () => {
    const b = app.hits.bounds();
    const s = store.state;
    let box: [number, number, number, number] | null = b;
    const pts = [...(s.proposal?.points ?? []), ...(s.activePath?.points ?? []), ...s.trail];
    if (s.telemetry) pts.push(s.telemetry.pose);
    if (s.goal) pts.push(s.goal);
    for (const p of pts) {
      box = box ? [Math.min(box[0], p.x), Math.min(box[1], p.y), Math.max(box[2], p.x), Math.max(box[3], p.y)] : [p.x - 5, p.y - 5, p.x + 5, p.y + 5];
    }
    if (box) mapView.view = fitBox(mapView.view, box[0], box[1], box[2], box[3], 24);
    dirty = true;
  };

  // Tabs
  for (const b of document.querySelectorAll<HTMLButtonElement>('#tabs .tab')) {
    b.addEventListener('click', () => store.dispatch({ type: 'panel', panel: b.dataset.panel as Panel }));
  }

  // Joystick
  const joystick = new Joystick($('joystick'), document.querySelector<HTMLElement>('#joystick .knob')!, (c) => app.teleop(c),
    () => ({ vMax: store.state.factsheet?.vMax ?? kDefaultFactsheet.vMax, phiMax: store.state.factsheet?.phiMax ?? kDefaultFactsheet.phiMax }),
    (held, c) => { $('joyinfo').textContent = held ? `v ${fmt(c.v, 2)} m/s  \u03c6 ${fmt(c.phi, 2)} rad` : 'Hold to drive'; });

  // Buttons
  $('map-start').addEventListener('click', () => void app.startMapping());
  $('map-save').addEventListener('click', () => {
    const input = $<HTMLInputElement>('map-name');
    const name = input.value.trim() || `map-${new Date().toISOString().slice(0, 16).replace(/[^0-9]/g, '')}`;
    if (!/^[A-Za-z0-9_-]{1,64}$/.test(name)) {
      store.dispatch({ type: 'error', message: 'map name: letters, digits, _ and - only' });
      return;
    }
    joystick.releaseAll();
    void app.saveMap(name);
  });
  $('plan').addEventListener('click', () => void app.plan());
  $('goal-clear').addEventListener('click', () => app.setGoal(null));
  $('validate').addEventListener('click', () => void app.accept());
  $('research').addEventListener('click', () => void app.searchAgain());
  $('cancel').addEventListener('click', () => void app.cancel());
  $('start').addEventListener('click', () => { $('confirm').hidden = false; });
  $('confirm-no').addEventListener('click', () => { $('confirm').hidden = true; });
  $('confirm-yes').addEventListener('click', () => { $('confirm').hidden = true; void app.start(); });
  $('pause').addEventListener('click', () => void app.pauseOrResume());
  // STOP acts on the first contact (pointerdown), not on the synthesised click: no tap delay, and it
  // works while the other hand still holds the joystick (a multi-touch gesture yields no click).
  // The click (keyboard, mouse) is deduplicated against a pointerdown just before it.
  let lastStopAt = 0;
  const doStop = () => {
    const now = Date.now();
    if (now - lastStopAt < 600) return;
    lastStopAt = now;
    joystick.releaseAll();
    void app.stop();
  };
  $('stop').addEventListener('pointerdown', (e) => { e.preventDefault(); doStop(); });
  $('stop').addEventListener('click', doStop);
  $('logout').addEventListener('click', () => void app.logout());

  // Login
  app.onNeedLogin = () => { $('login').hidden = false; $('login-user').focus(); };
  $('login-form').addEventListener('submit', (e) => {
    e.preventDefault();
    const u = $<HTMLInputElement>('login-user').value.trim();
    const p = $<HTMLInputElement>('login-pass').value;
    $('login-error').textContent = '';
    void app.login(u, p).then((err) => {
      if (err) {
        $('login-error').textContent = err;
      } else {
        $<HTMLInputElement>('login-pass').value = '';
        $('login').hidden = true;
      }
    });
  });

  store.subscribe((s, prev) => {
    dirty = true;
    render(s, prev);
    const mayJoy = s.mission?.state === 'mapping' && roleMayDrive(s) && !(s.lease.holder !== null && !s.lease.mine) && s.connection === 'open';
    joystick.setEnabled(mayJoy);
    if (!fitted && s.telemetry) {
      fitted = true;
      mapView.view = centreOn(mapView.view, s.telemetry.pose);
    }
  });
  render(store.state, store.state);

  // Read-only hooks for the end-to-end tests: the current view and a way to frame a world box.
  (window as unknown as { bisnavUi: unknown }).bisnavUi = {
    view: () => mapView.view,
    frame: (minX: number, minY: number, maxX: number, maxY: number) => {
      setFollow(false);
      mapView.view = fitBox(mapView.view, minX, minY, maxX, maxY, 40);
      dirty = true;
    },
  };

  // Drawing loop
  let lastPlots = 0;
  const frame = (now: number) => {
    const s = store.state;
    if (follow && s.telemetry) {
      const p = s.telemetry.pose;
      if (Math.abs(p.x - mapView.view.cx) > 1e-3 || Math.abs(p.y - mapView.view.cy) > 1e-3) {
        mapView.view = centreOn(mapView.view, p);
        dirty = true;
      }
    }
    if (dirty) {
      renderer.draw(s, mapView.view, app.hits);
      dirty = false;
    }
    if (now - lastPlots > 200) {
      lastPlots = now;
      drawTimeline($<HTMLCanvasElement>('timeline'), s.modeHistory);
      if (s.panel === 'run') {
        drawSeries($<HTMLCanvasElement>('plot-v'), s.speedSeries, 'Speed V', 'm/s', 1);
        drawSeries($<HTMLCanvasElement>('plot-phi'), s.steerSeries, 'Steering \u03a6', 'rad', 0.4);
        drawHeatmap($<HTMLCanvasElement>('heat'), s.telemetry?.distribution ?? null);
      }
    }
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

function goalEditable(s: AppState): boolean {
  const st = s.mission?.state ?? 'idle';
  return ['mapReady', 'goalSet', 'pathProposed', 'validated', 'arrived', 'stopped'].includes(st);
}

function setEnabled(id: string, on: boolean): void {
  ($(id) as HTMLButtonElement).disabled = !on;
}

function healthDot(id: string, h: HealthLevel): void {
  $(id).className = `dot ${h}`;
}

function render(s: AppState, prev: AppState): void {
  const tel = s.telemetry;
  const mission = s.mission?.state ?? tel?.missionState ?? 'idle';
  const mode = tel?.mode ?? 'none';
  const modeEl = $('mode');
  modeEl.className = `mode mode-${mode}`;
  modeEl.dataset.mode = mode;
  $('mode-name').textContent = kModeNames[mode];
  $('mode-reason').textContent = tel?.modeReason ?? '';
  $('mode-reason').title = tel?.modeReason ?? '';
  const ms = $('mission-state');
  ms.textContent = kMissionNames[mission] ?? mission;
  ms.dataset.state = mission;
  const conn = $('conn');
  conn.className = `chip conn-${s.connection}`;
  conn.textContent = s.connection === 'open' ? 'Connected' : s.connection === 'connecting' ? 'Connecting…' : 'Disconnected';
  conn.dataset.status = s.connection;
  $('user').textContent = s.user ? `${s.user} (${s.role})` : '';
  $('logout').hidden = s.user === null;

  // View-only banner
  const vo = viewOnlyReason(s);
  const banner = $('viewonly');
  const leaseFree = s.lease.holder === null;
  if (vo && s.role !== null && !(roleMayDrive(s) && leaseFree && s.connection === 'open')) {
    banner.hidden = false;
    const canForce = s.role === 'admin' && s.lease.holder !== null && !s.lease.mine && s.connection === 'open';
    const key = `${vo}|${canForce}`;
    if (banner.dataset.text !== key) {
      banner.dataset.text = key;
      banner.textContent = '';
      const span = document.createElement('span');
      span.textContent = `View only \u2014 ${vo}`;
      banner.appendChild(span);
      if (canForce) {
        const b = document.createElement('button');
        b.className = 'btn';
        b.textContent = 'Take over';
        b.setAttribute('data-testid', 'take-over');
        b.addEventListener('click', () => banner.dispatchEvent(new CustomEvent('takeover')));
        banner.appendChild(b);
      }
    }
  } else {
    banner.hidden = true;
  }
  const drive = roleMayDrive(s) && s.connection === 'open' && (leaseFree || s.lease.mine);
  const busy = s.busy !== null;

  // Tabs and panels
  for (const b of document.querySelectorAll<HTMLButtonElement>('#tabs .tab')) b.setAttribute('aria-selected', String(b.dataset.panel === s.panel));
  for (const p of ['map', 'goal', 'run'] as Panel[]) $(`panel-${p}`).hidden = s.panel !== p;
  $('joywrap').hidden = !(mission === 'mapping' && s.panel === 'map');

  // Map panel
  setEnabled('map-start', drive && !busy && ['idle', 'mapReady'].includes(mission));
  setEnabled('map-save', drive && !busy && mission === 'mapping');
  ($('map-name') as HTMLInputElement).disabled = !drive;
  const mp = tel?.mapping;
  $('map-progress').innerHTML = mission === 'mapping' || mp
    ? `Landmarks <b>${mp ? mp.landmarks : '—'}</b> · area <b>${mp ? fmt(mp.areaM2, 0) : fmt(app_hitsArea(), 0)}</b> m² · loc <b>${tel?.health.localisationScore !== null && tel?.health.localisationScore !== undefined ? fmt(tel.health.localisationScore, 2) : '—'}</b>`
    : `Active map: <b>${s.maps.find((m) => m.active)?.name ?? 'none'}</b>${s.raster ? ` · landmarks mapped: <b>${s.landmarks.length}</b>` : ''}`;
  if (s.maps !== prev.maps || s.busy !== prev.busy || s.connection !== prev.connection || s.lease !== prev.lease || s.role !== prev.role) renderMapList(s, drive && !busy);

  // Goal panel
  const g = s.goal;
  $('goal-info').innerHTML = g ? `Goal <b>${fmt(g.x)}, ${fmt(g.y)}</b> m, heading <b>${fmt((g.theta * 180) / Math.PI, 0)}°</b>` : 'No goal yet';
  const p = s.proposal ?? (mission === 'executing' ? s.activePath : null);
  $('path-info').innerHTML = p
    ? `Path <b>${fmt(p.lengthM)}</b> m · <b>${fmt(p.durationS)}</b> s · <b>${p.cusps}</b> cusp${p.cusps === 1 ? '' : 's'}`
    : mission === 'planning' ? 'Planning…' : (s.mission?.reason && mission === 'goalSet' ? `No path: ${s.mission.reason}` : 'No path');
  setEnabled('plan', drive && !busy && g !== null && goalEditable(s));
  setEnabled('goal-clear', g !== null && !busy);
  setEnabled('validate', drive && !busy && mission === 'pathProposed');
  setEnabled('research', drive && !busy && ['pathProposed', 'validated', 'goalSet'].includes(mission));
  setEnabled('cancel', drive && !busy && ['goalSet', 'planning', 'pathProposed', 'validated', 'executing', 'paused', 'replanning', 'arrived', 'stopped'].includes(mission));
  setEnabled('start', drive && !busy && mission === 'validated');
  $('maphint').textContent = s.panel === 'goal' && drive && goalEditable(s) ? 'Tap the goal, drag for heading' : '';

  // Run panel: events
  if (s.events !== prev.events) {
    const ol = $('events');
    ol.innerHTML = '';
    for (const e of s.events.slice(-12).reverse()) {
      const li = document.createElement('li');
      li.className = `ev-${e.kind}`;
      li.textContent = e.text;
      ol.appendChild(li);
    }
  }

  // Actions
  const pause = $('pause') as HTMLButtonElement;
  pause.textContent = mission === 'paused' ? 'Resume' : 'Pause';
  pause.disabled = !(drive && ['executing', 'replanning', 'paused'].includes(mission));
  // STOP: always enabled once logged in (the server accepts it from any session).
  ($('stop') as HTMLButtonElement).disabled = s.role === null;

  // Status bar
  const h = tel?.health;
  healthDot('h-laser', s.connection === 'open' && h ? h.laser : 'unknown');
  healthDot('h-link', s.connection === 'open' && h ? h.vehicleLink : 'unknown');
  healthDot('h-loc', s.connection === 'open' && h ? h.localisation : 'unknown');
  $('h-loc-text').textContent = h && h.localisationScore !== null ? `Localisation ${fmt(h.localisationScore, 2)}` : 'Localisation';
  const why = s.connection !== 'open' && s.user ? 'Disconnected from bisnavd — reconnecting…' : (tel?.stopReason ? `Stopped: ${tel.stopReason}` : '');
  $('why').textContent = why;
  $('toast').textContent = s.lastError ?? (s.busy ? `${s.busy}…` : '');
}

let hitsAreaFn: () => number = () => NaN;
function app_hitsArea(): number {
  return hitsAreaFn();
}
export function setHitsArea(fn: () => number): void {
  hitsAreaFn = fn;
}

function renderMapList(s: AppState, enabled: boolean): void {
  const list = $('map-list');
  list.innerHTML = '';
  for (const m of s.maps) {
    const row = document.createElement('div');
    row.className = 'item';
    const name = document.createElement('span');
    name.textContent = m.active ? `${m.name} (active)` : m.name;
    row.appendChild(name);
    const b = document.createElement('button');
    b.className = 'btn';
    b.textContent = 'Activate';
    b.dataset.testid = `activate-${m.id}`;
    b.setAttribute('data-testid', `activate-${m.id}`);
    b.disabled = !enabled || m.active;
    b.addEventListener('click', () => list.dispatchEvent(new CustomEvent('activate', { detail: m.id })));
    row.appendChild(b);
    list.appendChild(row);
  }
}
