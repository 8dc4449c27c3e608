// End-to-end suite: the real UI (web/dist served by bisnavd) in Debian's Chromium at 800x480 with
// touch, against a real bisnavd in simulation (started by run.sh, which exports BISNAV_URL and the
// admin credentials). Steps run in order and share one operator browser; a step whose prerequisite
// failed is skipped with the name of that prerequisite. Screenshots: test-output/e2e/.
import { test, after, before } from 'node:test';
import assert from 'node:assert/strict';
import { ApiSession } from './lib/api.mjs';
import { launchTouch, layoutProblems, shot, touchDrag, touchHold, pinch } from './lib/browser.mjs';

const base = process.env.BISNAV_URL;
const adminUser = process.env.BISNAV_ADMIN_USER ?? 'admin';
const adminPass = process.env.BISNAV_ADMIN_PASS;
const goalA = { x: Number(process.env.BISNAV_E2E_GOAL_X ?? 30), y: Number(process.env.BISNAV_E2E_GOAL_Y ?? 9.5), theta: 0 };
const kOp = { username: 'e2e-operator', password: 'e2e-operator-pass-1', role: 'operator' };
const kViewer = { username: 'e2e-viewer', password: 'e2e-viewer-pass-1', role: 'viewer' };
const kMapName = `e2e-map-${process.pid}`;

const results = new Map();
let op; // { page, close, errors }
let admin;
let opApi;

function step(name, deps, fn, timeout = 120000) {
  test(name, { timeout }, async (t) => {
    for (const d of deps) {
      if (results.get(d) !== true) {
        results.set(name, false);
        t.skip(`needs "${d}"`);
        return;
      }
    }
    try {
      await fn(t);
      results.set(name, true);
    } catch (e) {
      results.set(name, false);
      if (op?.page) await shot(op.page, `FAILED-${name.replace(/[^a-z0-9]+/gi, '_')}`).catch(() => {});
      throw e;
    }
  });
}

const missionState = (page) => page.getByTestId('mission-state').getAttribute('data-state');
async function waitUiState(page, states, timeoutMs) {
  const want = Array.isArray(states) ? states : [states];
  await page.waitForFunction((w) => w.includes(document.querySelector('[data-testid="mission-state"]')?.dataset.state), want, { timeout: timeoutMs });
}
async function tap(page, id) {
  const loc = page.getByTestId(id);
  await loc.waitFor({ state: 'visible', timeout: 10000 });
  await page.waitForFunction((i) => !document.querySelector(`[data-testid="${i}"]`)?.disabled, id, { timeout: 10000 });
  await loc.tap();
}
/** Screen position (page CSS px) of a world point in the operator's map canvas. */
async function screenOf(page, p) {
  return page.evaluate(({ x, y }) => {
    const v = window.bisnavUi.view();
    const r = document.querySelector('[data-testid="map"]').getBoundingClientRect();
    return { x: r.left + (x - v.cx) * v.scale + v.width / 2, y: r.top + v.height / 2 - (y - v.cy) * v.scale };
  }, p);
}

before(async () => {
  assert.ok(base, 'BISNAV_URL is not set (run tests/e2e/run.sh)');
  admin = new ApiSession(base);
  await admin.login(adminUser, adminPass);
  for (const u of [kOp, kViewer]) {
    const r = await admin.call('POST', '/users', u);
    assert.ok(r.status === 201 || r.status === 409, `create ${u.username}: HTTP ${r.status} ${JSON.stringify(r.json)}`);
  }
  opApi = new ApiSession(base);
});

after(async () => {
  if (op) await op.close();
});

step('login', [], async () => {
  op = await launchTouch(base);
  const { page } = op;
  await page.goto('/');
  await page.getByTestId('login').waitFor({ state: 'visible' });
  await shot(page, 'login');
  await page.getByTestId('login-user').tap();
  await page.getByTestId('login-user').fill(kOp.username);
  await page.getByTestId('login-password').fill(kOp.password);
  await page.getByTestId('login-submit').tap();
  await page.getByTestId('login').waitFor({ state: 'hidden' });
  await page.waitForFunction(() => document.querySelector('[data-testid="connection"]')?.dataset.status === 'open', null, { timeout: 10000 });
  await page.waitForTimeout(500);
  await shot(page, 'logged-in');
  assert.match(await page.getByTestId('user').textContent(), /e2e-operator \(operator\)/);
  await opApi.login(kOp.username, kOp.password);
});

step('layout: main controls inside 800x480, >= 44 px, not overlapping', ['login'], async () => {
  const { page } = op;
  for (const panel of ['map', 'goal', 'run']) {
    await page.getByTestId(`tab-${panel}`).tap();
    await page.waitForTimeout(200);
    assert.deepEqual(await layoutProblems(page), [], `panel ${panel}`);
  }
  await page.getByTestId('tab-map').tap();
});

step('pan and pinch-zoom the map, follow-car toggle', ['login'], async () => {
  const { page } = op;
  const v0 = await page.evaluate(() => window.bisnavUi.view());
  const box = await page.getByTestId('map').boundingBox();
  await pinch(page, box.x + box.width / 2, box.y + box.height / 2, 80, 200);
  const v1 = await page.evaluate(() => window.bisnavUi.view());
  assert.ok(v1.scale > v0.scale * 1.8, `pinch zoomed ${v0.scale} -> ${v1.scale}`);
  assert.equal(await page.getByTestId('follow').getAttribute('aria-pressed'), 'false');
  await touchDrag(page, box.x + 200, box.y + 200, box.x + 260, box.y + 180);
  const v2 = await page.evaluate(() => window.bisnavUi.view());
  assert.ok(Math.abs(v2.cx - v1.cx) > 1e-3, 'pan moved the view');
  await page.getByTestId('follow').tap();
  assert.equal(await page.getByTestId('follow').getAttribute('aria-pressed'), 'true');
  await page.getByTestId('zoom-out').tap();
});

step('start mapping', ['login'], async () => {
  const { page } = op;
  await page.getByTestId('tab-map').tap();
  await tap(page, 'mapping-start');
  await waitUiState(page, 'mapping', 10000);
  const st = await opApi.state();
  assert.equal(st.mission.state, 'mapping');
  await page.getByTestId('joystick').waitFor({ state: 'visible' });
  await shot(page, 'mapping-started');
});

step('drive with the joystick by touch (dead-man)', ['start mapping'], async () => {
  const { page } = op;
  const s0 = await opApi.state();
  const jb = await page.getByTestId('joystick').boundingBox();
  const cx = jb.x + jb.width / 2;
  const cy = jb.y + jb.height / 2;
  const finger = await touchHold(page, cx, cy);
  await finger.move(cx, cy - jb.height * 0.3); // forward, straight
  const held = await opApi.waitState((s) => Math.hypot(s.agvPosition.x - s0.agvPosition.x, s.agvPosition.y - s0.agvPosition.y) > 0.5, 8000, 'the car to move 0.5 m while the finger holds the joystick');
  await shot(page, 'joystick-held');
  assert.ok(held.driving === true || Math.abs(held.velocity?.vx ?? 0) > 0.05, 'driving while held');
  await page.waitForTimeout(1500);
  await finger.lift();
  await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) < 0.05, 3000, 'the car to stop after the finger lifts');
  const s1 = await opApi.state();
  await page.waitForTimeout(800);
  const s2 = await opApi.state();
  assert.ok(Math.hypot(s2.agvPosition.x - s1.agvPosition.x, s2.agvPosition.y - s1.agvPosition.y) < 0.1, 'no motion after release');
  await shot(page, 'joystick-released');
});

step('save the map', ['start mapping'], async () => {
  const { page } = op;
  await page.getByTestId('map-name').tap();
  await page.getByTestId('map-name').fill(kMapName);
  await tap(page, 'mapping-save');
  await waitUiState(page, ['mapReady', 'idle'], 20000);
  const maps = await opApi.call('GET', '/maps');
  assert.equal(maps.status, 200);
  assert.ok(maps.json.maps.some((m) => m.id === kMapName), `map ${kMapName} listed: ${JSON.stringify(maps.json)}`);
  await page.waitForFunction((n) => document.querySelector('[data-testid="map-list"]')?.textContent.includes(n), kMapName, { timeout: 5000 });
  if ((await missionState(page)) !== 'mapReady') await tap(page, `activate-${kMapName}`);
  await waitUiState(page, 'mapReady', 10000);
  await shot(page, 'map-saved');
});

async function placeGoal(page, goal) {
  await page.getByTestId('tab-goal').tap();
  const st = await opApi.state();
  const car = st.agvPosition;
  await page.evaluate(({ a, b }) => window.bisnavUi.frame(Math.min(a.x, b.x) - 4, Math.min(a.y, b.y) - 4, Math.max(a.x, b.x) + 4, Math.max(a.y, b.y) + 4), { a: car, b: goal });
  await page.waitForTimeout(200);
  const p = await screenOf(page, goal);
  const len = 60;
  await touchDrag(page, p.x, p.y, p.x + len * Math.cos(goal.theta), p.y - len * Math.sin(goal.theta));
  const info = await page.getByTestId('goal-info').textContent();
  const m = /Goal ([-\d.]+), ([-\d.]+) m, heading ([-\d]+)°/.exec(info);
  assert.ok(m, `goal shown: ${info}`);
  assert.ok(Math.hypot(Number(m[1]) - goal.x, Number(m[2]) - goal.y) < 0.5, `goal position ${info}`);
  const dh = ((Number(m[3]) - (goal.theta * 180) / Math.PI + 540) % 360) - 180;
  assert.ok(Math.abs(dh) < 5, `goal heading ${info}`);
}

step('tap a goal and drag its heading', ['save the map'], async () => {
  await placeGoal(op.page, goalA);
  await shot(op.page, 'goal-set');
});

let firstPathId = null;
step('plan', ['tap a goal and drag its heading'], async () => {
  const { page } = op;
  await tap(page, 'plan');
  await waitUiState(page, 'pathProposed', 60000);
  const info = await page.getByTestId('path-info').textContent();
  assert.match(info, /Path [\d.]+ m · [\d.]+ s · \d+ cusps?/);
  const cur = await opApi.call('GET', '/missions/current');
  firstPathId = cur.json.path?.pathId ?? null;
  assert.ok(firstPathId, 'a path is proposed');
  await shot(page, 'path-proposed');
});

step('search again', ['plan'], async () => {
  const { page } = op;
  await tap(page, 'search-again');
  await waitUiState(page, 'pathProposed', 60000);
  await page.waitForFunction(() => window.bisnav.store.state.proposal !== null, null, { timeout: 5000 });
  const cur = await opApi.call('GET', '/missions/current');
  assert.notEqual(cur.json.path?.pathId, firstPathId, 'a new path id after search again');
  await shot(page, 'searched-again');
});

step('validate', ['search again'], async () => {
  const { page } = op;
  await tap(page, 'validate');
  await waitUiState(page, 'validated', 10000);
  await shot(page, 'validated');
});

const modesSeen = new Set();
step('start with confirmation', ['validate'], async () => {
  const { page } = op;
  await tap(page, 'start');
  await page.getByTestId('confirm').waitFor({ state: 'visible' });
  await shot(page, 'start-confirm');
  assert.deepEqual(await layoutProblems(page, ['confirm-yes', 'confirm-no']), []);
  assert.equal((await opApi.state()).mission.state, 'validated', 'nothing starts before the confirmation');
  await tap(page, 'confirm-yes');
  await waitUiState(page, ['executing', 'replanning', 'arrived'], 10000);
  await page.evaluate(() => {
    window.__modes = [];
    const el = document.querySelector('[data-testid="mode-indicator"]');
    const rec = () => window.__modes.push(el.dataset.mode);
    rec();
    new MutationObserver(rec).observe(el, { attributes: true, attributeFilter: ['data-mode'] });
  });
  await shot(page, 'executing');
});

step('mode indicator changes when pedestrians interfere', ['start with confirmation'], async () => {
  const { page } = op;
  await page.waitForFunction(() => (window.__modes ?? []).some((m) => m === 'ttb' || m === 'frozen') || document.querySelector('[data-testid="mission-state"]')?.dataset.state === 'arrived', null, { timeout: 180000 });
  for (const m of await page.evaluate(() => window.__modes)) modesSeen.add(m);
  await shot(page, 'mode-change');
  assert.ok(modesSeen.has('ttb') || modesSeen.has('frozen'), `modes seen during execution: ${[...modesSeen].join(', ')}`);
}, 200000);

step('arrive', ['start with confirmation'], async () => {
  const { page } = op;
  await waitUiState(page, 'arrived', 240000);
  const st = await opApi.state();
  assert.equal(st.mission.state, 'arrived');
  await page.getByTestId('tab-run').tap();
  await page.waitForTimeout(500);
  await shot(page, 'arrived');
  assert.match(await page.getByTestId('events').textContent(), /Arrived/);
}, 260000);

step('STOP during execution stops the car (checked through GET /api/v1/state)', ['save the map'], async () => {
  const { page } = op;
  let st = await opApi.state();
  if (!['executing', 'replanning'].includes(st.mission.state)) {
    // Previous mission arrived (or never started): drive back towards the start and stop half-way.
    if (['pathProposed', 'validated', 'executing', 'paused', 'replanning', 'stopped', 'arrived', 'goalSet', 'planning'].includes(st.mission.state) && st.mission.state !== 'arrived' && st.mission.state !== 'stopped') {
      await opApi.call('POST', '/missions/current/cancel', {});
    }
    const back = { x: st.agvPosition.x - 15, y: st.agvPosition.y, theta: Math.PI };
    await placeGoal(page, back);
    await tap(page, 'plan');
    await waitUiState(page, 'pathProposed', 60000);
    await tap(page, 'validate');
    await waitUiState(page, 'validated', 10000);
    await tap(page, 'start');
    await tap(page, 'confirm-yes');
  }
  st = await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) > 0.2, 30000, 'the car to be moving');
  assert.ok(['executing', 'replanning'].includes(st.mission.state), `executing before STOP (${st.mission.state})`);
  await page.getByTestId('stop').tap();
  const t0 = Date.now();
  const stopped = await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) < 0.02 && s.mission.state === 'stopped', 5000, 'stopped with v = 0');
  console.log(`# STOP tap -> v < 0.02 m/s and state "stopped" seen through GET /state after ${Date.now() - t0} ms (100 ms polling)`);
  assert.equal(stopped.driving, false);
  await waitUiState(page, 'stopped', 5000);
  assert.notEqual((await page.getByTestId('why-stopped').textContent()).trim(), '', 'why it stopped is shown');
  await shot(page, 'stopped');
}, 200000);

step('a viewer in a second browser cannot drive', ['login'], async () => {
  const viewer = await launchTouch(base);
  try {
    const { page } = viewer;
    await page.goto('/');
    await page.getByTestId('login-user').fill(kViewer.username);
    await page.getByTestId('login-password').fill(kViewer.password);
    await page.getByTestId('login-submit').tap();
    await page.getByTestId('login').waitFor({ state: 'hidden' });
    await page.getByTestId('view-only').waitFor({ state: 'visible', timeout: 10000 });
    assert.match(await page.getByTestId('view-only').textContent(), /View only/);
    for (const id of ['mapping-start', 'mapping-save', 'plan', 'validate', 'search-again', 'start', 'pause']) {
      assert.equal(await page.getByTestId(id).isDisabled(), true, `${id} disabled for a viewer`);
    }
    assert.equal(await page.getByTestId('stop').isVisible(), true, 'STOP stays on screen');
    await shot(page, 'viewer');
    // The joystick sends nothing for a viewer, and the server refuses the viewer's motion commands.
    assert.equal(await page.evaluate(() => window.bisnav.teleop({ v: 0.5, phi: 0 })), false);
    const vApi = new ApiSession(base);
    await vApi.login(kViewer.username, kViewer.password);
    const r = await vApi.call('POST', '/mapping/start', {});
    assert.equal(r.status, 403, `viewer POST /mapping/start: ${r.status}`);
    const m = await vApi.call('POST', '/missions', { goal: goalA });
    assert.equal(m.status, 403, `viewer POST /missions: ${m.status}`);
    assert.deepEqual(viewer.errors, []);
  } finally {
    await viewer.close();
  }
});

step('no uncaught page errors in the operator browser', ['login'], async () => {
  assert.deepEqual(op.errors, []);
});

step('reconnects by itself after a server restart, and says so meanwhile', ['login'], async () => {
  const pidfile = process.env.BISNAV_E2E_PIDFILE;
  const start = process.env.BISNAV_E2E_START;
  assert.ok(pidfile && start, 'run.sh provides BISNAV_E2E_PIDFILE and BISNAV_E2E_START');
  const { readFileSync } = await import('node:fs');
  const { execFileSync } = await import('node:child_process');
  const { page } = op;
  const pid = Number(readFileSync(pidfile, 'utf8').trim());
  process.kill(pid, 'SIGTERM');
  await page.waitForFunction(() => document.querySelector('[data-testid="connection"]')?.dataset.status !== 'open', null, { timeout: 15000 });
  await page.waitForFunction(() => /Disconnected/.test(document.querySelector('[data-testid="why-stopped"]')?.textContent ?? ''), null, { timeout: 5000 });
  await shot(page, 'disconnected');
  for (let i = 0; i < 100; i++) {
    try { process.kill(pid, 0); } catch { break; }
    await new Promise((r) => setTimeout(r, 100));
  }
  execFileSync(start, { stdio: 'inherit' });
  // Either the session survived the restart and the socket reconnects, or the UI asks for a new
  // login (sessions kept in memory only); both are handled without reloading the page.
  await page.waitForFunction(() => document.querySelector('[data-testid="connection"]')?.dataset.status === 'open'
    || !document.querySelector('[data-testid="login"]')?.hidden, null, { timeout: 30000 });
  if (await page.getByTestId('login').isVisible()) {
    console.log('# after the restart the server had forgotten the session: the UI asked to log in again');
    await shot(page, 'relogin');
    await page.getByTestId('login-user').fill(kOp.username);
    await page.getByTestId('login-password').fill(kOp.password);
    await page.getByTestId('login-submit').tap();
    await page.waitForFunction(() => document.querySelector('[data-testid="connection"]')?.dataset.status === 'open', null, { timeout: 20000 });
  }
  await page.waitForTimeout(500);
  await shot(page, 'reconnected');
  assert.match(await page.getByTestId('user').textContent(), /e2e-operator/);
}, 60000);
