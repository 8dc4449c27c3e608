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
// The interference of config/scenarios/e2e_carpark_crowd.yaml (pedestrians.scripted): a group
// waiting in an empty parking slot at x = 27.9 walks out when the car's footprint comes within 11 m of
// (27.9, 9.5), but not before simulated time kArmT, and stands for 30 s as a slanted wall across the
// south and middle of lane 1 (y 6.5 .. 10.6, the end nearer to the car on its right), leaving only the
// north side free: the avoidance swerves the rolling car out of the flat law's domain (heading > 15°)
// every run (docs/ui.md). The mapping drive passes there earlier (forward to R.x >= kMapFarX, then in
// reverse back to R.x <= kMapEndX), so the map is known far enough past the group, and the first
// mission drives forward into it after kArmT.
const kPedTrigger = { x: 27.9, y: 9.5, within: 11.0 };
const kArmT = 120; // s, the scenario's trigger.not_before
const kMapFarX = 33; // m, R.x where the mapping drive turns back (reverse)
const kMapEndX = 16; // m, R.x where it ends
const kMissionGoals = [{ x: 39, y: 9.5, theta: 0 }, { x: 38.5, y: 9.5, theta: 0 }, { x: 38, y: 9.5, theta: 0 }, { x: 37, y: 9.7, theta: 0 }];

const results = new Map();
let op; // { page, close, errors }
let admin;
let opApi;

// `todo`: a known, documented failure (docs/ui.md "Known gaps"): the step still runs and prints its
// result, but node:test reports a failure as TODO instead of failing the suite.
function step(name, deps, fn, timeout = 120000, todo = undefined) {
  test(name, { timeout, todo }, async (t) => {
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
  // The tablet size too (1280x800), then back to the car's screen.
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.waitForTimeout(300);
  for (const panel of ['map', 'goal', 'run']) {
    await page.getByTestId(`tab-${panel}`).tap();
    await page.waitForTimeout(200);
    assert.deepEqual(await layoutProblems(page), [], `panel ${panel} at 1280x800`);
  }
  await shot(page, 'tablet-layout');
  await page.setViewportSize({ width: 800, height: 480 });
  await page.waitForTimeout(300);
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

// Poses of the car during the mapping drive (from GET /state): goals are picked on this track,
// where the map is known to be free (bisnavd treats unmapped cells as obstacles).
const mappedPoses = [];

step('drive with the joystick by touch (dead-man)', ['start mapping'], async () => {
  const { page } = op;
  const s0 = await opApi.state();
  mappedPoses.push(s0.agvPosition);
  const jb = await page.getByTestId('joystick').boundingBox();
  const cx = jb.x + jb.width / 2;
  const cy = jb.y + jb.height / 2;
  const r = jb.width / 2;
  const finger = await touchHold(page, cx, cy);
  await finger.move(cx, cy - r * 0.6); // forward, straight
  const held = await opApi.waitState((s) => Math.hypot(s.agvPosition.x - s0.agvPosition.x, s.agvPosition.y - s0.agvPosition.y) > 0.5, 8000, 'the car to move 0.5 m while the finger holds the joystick');
  await shot(page, 'joystick-held');
  assert.ok(held.driving === true || Math.abs(held.velocity?.vx ?? 0) > 0.05, 'driving while held');
  // A gentle weave (left, right, left) so that the laser sweeps the lane: beams along the lane
  // axis have no return within range and leave the axis unmapped otherwise.
  // A weave (stopped early if the car already reached kMapFarX - 8 m), then straight on until R
  // passes kMapFarX, then straight back in reverse until R is behind kMapEndX: the drive ends at a
  // known place and the lane is mapped well past the scenario's pedestrians.
  const last = () => mappedPoses[mappedPoses.length - 1];
  const segments = [[0, 1500], [-0.3, 2000], [0.3, 4000], [-0.3, 2000]];
  for (const [jx, ms] of segments) {
    await finger.move(cx + jx * r, cy - r * 0.6);
    const t0 = Date.now();
    while (Date.now() - t0 < ms && last().x < kMapFarX - 8) {
      mappedPoses.push((await opApi.state()).agvPosition);
      await page.waitForTimeout(150);
    }
  }
  async function driveUntil(jy, done, what) {
    await finger.move(cx, cy - r * jy);
    const t0 = Date.now();
    while (!done(last())) {
      assert.ok(Date.now() - t0 < 40000, `${what} within 40 s (at ${JSON.stringify(last())})`);
      mappedPoses.push((await opApi.state()).agvPosition);
      await page.waitForTimeout(100);
    }
  }
  await driveUntil(0.6, (p) => p.x >= kMapFarX, `the car to reach x = ${kMapFarX}`);
  await driveUntil(0.05, (p) => true, 'slowing');
  await opApi.waitState((st) => Math.abs(st.velocity?.vx ?? 0) < 0.1, 8000, 'the car to slow down before reversing');
  await driveUntil(-0.5, (p) => p.x <= kMapEndX, `the car to reverse to x = ${kMapEndX}`);
  await shot(page, 'joystick-weave');
  await finger.lift();
  await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) < 0.05, 3000, 'the car to stop after the finger lifts');
  const s1 = await opApi.state();
  await page.waitForTimeout(800);
  const s2 = await opApi.state();
  assert.ok(Math.hypot(s2.agvPosition.x - s1.agvPosition.x, s2.agvPosition.y - s1.agvPosition.y) < 0.1, 'no motion after release');
  mappedPoses.push(s2.agvPosition);
  const driven = mappedPoses.reduce((acc, p, i) => (i ? acc + Math.hypot(p.x - mappedPoses[i - 1].x, p.y - mappedPoses[i - 1].y) : 0), 0);
  console.log(`# mapping drive: ${driven.toFixed(1)} m by joystick`);
  assert.ok(driven > 5, `drove ${driven} m`);
  await shot(page, 'joystick-released');
});

step('STOP while the joystick is still held stops the car (GET /api/v1/state)', ['drive with the joystick by touch (dead-man)'], async () => {
  const { page } = op;
  const jb = await page.getByTestId('joystick').boundingBox();
  const sb = await page.getByTestId('stop').boundingBox();
  const joy = { x: jb.x + jb.width / 2, y: jb.y + jb.height * 0.25, id: 1 };
  const stop = { x: sb.x + sb.width / 2, y: sb.y + sb.height / 2, id: 2 };
  const s = await page.context().newCDPSession(page);
  await s.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ ...joy, y: joy.y + 40 }] });
  await s.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [joy] });
  const moving = await opApi.waitState((st) => Math.abs(st.velocity?.vx ?? 0) > 0.3, 8000, 'moving by joystick');
  mappedPoses.push(moving.agvPosition);
  // Second finger on STOP while the first one keeps the joystick deflected.
  await s.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [joy, stop] });
  const t0 = Date.now();
  const st = await opApi.waitState((x) => Math.abs(x.velocity?.vx ?? 0) < 0.02, 4000, 'v = 0 after STOP with the joystick still held');
  console.log(`# STOP (joystick still held) -> v < 0.02 m/s seen through GET /state after ${Date.now() - t0} ms (100 ms polling)`);
  await shot(page, 'stop-while-joystick-held');
  await s.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
  await s.detach();
  mappedPoses.push(st.agvPosition);
  assert.equal(st.mission.state, 'mapping', 'STOP in mapping keeps the mapping state (docs/api.md)');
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
  await page.waitForTimeout(200);
  const info = await page.getByTestId('goal-info').textContent();
  const m = /Goal ([-\d.]+), ([-\d.]+) m, heading ([-\d]+)°/.exec(info);
  assert.ok(m, `goal shown: ${info}`);
  assert.ok(Math.hypot(Number(m[1]) - goal.x, Number(m[2]) - goal.y) < 0.5, `goal position ${info}`);
  const dh = ((Number(m[3]) - (goal.theta * 180) / Math.PI + 540) % 360) - 180;
  assert.ok(Math.abs(dh) < 5, `goal heading ${info}`);
}

/** Candidate goals on the mapping track at the given fractions of its length (poses of R). */
function trackGoals(fractions) {
  return fractions.map((f) => {
    const p = mappedPoses[Math.min(mappedPoses.length - 1, Math.max(0, Math.round(f * (mappedPoses.length - 1))))];
    return { x: p.x, y: p.y, theta: p.theta };
  });
}

/**
 * Places each candidate goal by touch and taps Plan until one gives a proposed path; a refused
 * goal (e.g. INVALID_GOAL on an unmapped cell) must show its reason in the goal panel.
 */
async function planOneOf(page, goals, label) {
  const tried = [];
  for (const g of goals) {
    await placeGoal(page, g);
    await tap(page, 'plan');
    await page.waitForFunction(() => {
      const st = document.querySelector('[data-testid="mission-state"]')?.dataset.state;
      const msg = document.querySelector('[data-testid="message"]')?.textContent ?? '';
      return st === 'pathProposed' || /^plan: /.test(msg);
    }, null, { timeout: 60000 });
    if ((await missionState(page)) === 'pathProposed') return g;
    const why = await page.getByTestId('path-info').textContent();
    tried.push(`(${g.x.toFixed(1)}, ${g.y.toFixed(1)}): ${(await page.getByTestId('message').textContent()).trim()} / panel: ${why.trim()}`);
    await shot(page, `${label}-refused-${tried.length}`);
  }
  throw new Error(`no candidate goal could be planned:\n  ${tried.join('\n  ')}`);
}

step('tap a goal and drag its heading', ['save the map'], async () => {
  await placeGoal(op.page, { ...trackGoals([0.3])[0], theta: Math.PI / 2 }); // heading set by the drag, not the track
  await shot(op.page, 'goal-set');
  await op.page.getByTestId('goal-clear').tap();
});

let firstPathId = null;
step('plan', ['tap a goal and drag its heading'], async () => {
  const { page } = op;
  // Forward through the place where the scenario's group crosses, to a goal ~11 m past it. The
  // group must still be waiting in its slot: the mapping drive has to be over before kArmT.
  const t = await page.evaluate(() => window.bisnav.store.state.telemetry?.t ?? null);
  console.log(`# mission planned at t = ${t?.toFixed(1)} s (the scenario's pedestrians may start at t = ${kArmT} s)`);
  assert.ok(t !== null && t < kArmT - 5, `the mapping drive was over before the scenario's pedestrians are armed (t = ${t}, armed at ${kArmT} s)`);
  await planOneOf(page, kMissionGoals, 'plan');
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
  // The state may still read "pathProposed" from the first plan: wait for a proposal with a new id.
  const t0 = Date.now();
  let cur;
  for (;;) {
    cur = await opApi.call('GET', '/missions/current');
    if (cur.json.mission?.state === 'pathProposed' && cur.json.path?.pathId && cur.json.path.pathId !== firstPathId) break;
    assert.ok(Date.now() - t0 < 60000, `a new path id after search again within 60 s (${JSON.stringify({ state: cur.json.mission?.state, pathId: cur.json.path?.pathId })})`);
    await page.waitForTimeout(100);
  }
  await waitUiState(page, 'pathProposed', 10000);
  await page.waitForFunction((id) => window.bisnav.store.state.proposal?.pathId === id, cur.json.path.pathId, { timeout: 10000 });
  await shot(page, 'searched-again');
});

step('validate', ['search again'], async () => {
  const { page } = op;
  await tap(page, 'validate');
  await waitUiState(page, 'validated', 10000);
  await shot(page, 'validated');
});

const modesSeen = new Set();
const switchReasons = new Set();
step('start with confirmation', ['validate'], async () => {
  const { page } = op;
  await tap(page, 'start');
  await page.getByTestId('confirm').waitFor({ state: 'visible' });
  await shot(page, 'start-confirm');
  assert.deepEqual(await layoutProblems(page, ['confirm-yes', 'confirm-no']), []);
  assert.equal((await opApi.state()).mission.state, 'validated', 'nothing starts before the confirmation');
  // The scenario's group only reacts to the car after kArmT (so that the mapping drive did not set it
  // off): a condition on the server's clock (telemetry t), not a fixed sleep.
  await page.waitForFunction((a) => (window.bisnav.store.state.telemetry?.t ?? 0) >= a, kArmT + 1, { timeout: 120000, polling: 250 });
  await tap(page, 'confirm-yes');
  await waitUiState(page, ['executing', 'replanning', 'arrived'], 10000);
  // Every mode the indicator shows (data-mode) with the reason text next to it, as the UI renders
  // them, and when (page clock) a pedestrian the UI received first left the slot for the lane.
  await page.evaluate((z) => {
    window.__modes = [];
    window.__pedInLaneAt = null;
    const el = document.querySelector('[data-testid="mode-indicator"]');
    let last = null; // the observer also fires when the same value is set again: keep changes only
    const rec = () => {
      if (el.dataset.mode === last) return;
      last = el.dataset.mode;
      const tel = window.bisnav.store.state.telemetry;
      window.__modes.push({ mode: last, reason: document.getElementById('mode-reason')?.textContent ?? '', at: performance.now(),
        t: tel?.t ?? null, pose: tel?.pose ?? null });
    };
    rec();
    new MutationObserver(rec).observe(el, { attributes: true, attributeFilter: ['data-mode'] });
    const poll = setInterval(() => {
      const peds = window.bisnav.store.state.telemetry?.pedestrians ?? [];
      if (peds.some((p) => Math.abs(p.x - z.x) < 0.8 && p.y > 6.5 && p.y < 12.6)) {
        window.__pedInLaneAt = performance.now();
        clearInterval(poll);
      }
    }, 50);
  }, kPedTrigger);
  await shot(page, 'executing');
});

/**
 * Polls until done(state), or fails early with the server's view when the control loop has held the car
 * in "stop" for stuckS seconds, or the car has stood still for stillS seconds, while the mission executes.
 */
async function watchExecution(page, done, timeoutMs, what, stuckS = 20, stillS = 45) {
  const t0 = Date.now();
  let stopSince = null;
  let stillSince = null;
  // The car's trail (every 5 s: pose, speed, law, mission state), printed with a timeout so that a run
  // that did not arrive can be read afterwards (where it stood, in which law, after which replan).
  const trail = [];
  let lastTrail = -Infinity;
  for (;;) {
    const st = await opApi.state();
    if (await done(st)) return st;
    const law = st.controlLaw ?? {};
    if (Date.now() - lastTrail >= 5000) {
      lastTrail = Date.now();
      const p = st.agvPosition ?? {};
      trail.push(`${((Date.now() - t0) / 1000).toFixed(0)}s (${p.x?.toFixed(2)}, ${p.y?.toFixed(2)}, ${(((p.theta ?? 0) * 180) / Math.PI).toFixed(0)}°) v ${(st.velocity?.vx ?? 0).toFixed(2)} ${law.mode ?? '?'}${law.reason ? ` (${law.reason})` : ''} ${st.mission.state}`);
    }
    // Standing still in any law while the mission executes (e.g. stuck short of the arrival tolerance).
    if (Math.abs(st.velocity?.vx ?? 0) < 0.02 && ['executing', 'replanning'].includes(st.mission.state)) {
      stillSince ??= Date.now();
      if (Date.now() - stillSince > stillS * 1000) {
        throw new Error(`${what}: the car has stood still for ${stillS} s while the mission is ${st.mission.state} (controlLaw ${JSON.stringify(law)}, pose ${JSON.stringify(st.agvPosition)}, goal ${JSON.stringify(st.mission.goal)})`);
      }
    } else {
      stillSince = null;
    }
    if (law.mode === 'stop' && ['executing', 'replanning'].includes(st.mission.state)) {
      stopSince ??= Date.now();
      if (Date.now() - stopSince > stuckS * 1000) {
        throw new Error(`${what}: the car has been held in controlLaw "stop" (${law.reason}) for ${stuckS} s while the mission is ${st.mission.state}`);
      }
    } else {
      stopSince = null;
    }
    if (Date.now() - t0 > timeoutMs) {
      throw new Error(`${what}: timeout; mission ${st.mission.state}, controlLaw ${JSON.stringify(law)}, goal ${JSON.stringify(st.mission.goal)}; trail: ${trail.join(' | ')}`);
    }
    await page.waitForTimeout(250);
  }
}

/** Pixels of the timeline band (canvas) drawn in the TTB / frozen / flat colours (docs/ui.md). */
async function timelinePixels(page) {
  return page.evaluate(() => {
    const c = document.querySelector('[data-testid="timeline"]');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const want = { ttb: [0xf9, 0xa8, 0x25], frozen: [0xc6, 0x28, 0x28], flat: [0x2e, 0x7d, 0x32] };
    const n = { ttb: 0, frozen: 0, flat: 0 };
    for (let i = 0; i < d.length; i += 4) {
      for (const [k, [r, g, b]] of Object.entries(want)) {
        if (Math.abs(d[i] - r) < 6 && Math.abs(d[i + 1] - g) < 6 && Math.abs(d[i + 2] - b) < 6) n[k]++;
      }
    }
    return n;
  });
}

step('mode indicator changes when pedestrians interfere', ['start with confirmation'], async () => {
  const { page } = op;
  // The scenario's group stands as a slanted wall across the lane with a gap on the north side only
  // (config/scenarios/e2e_carpark_crowd.yaml): the avoidance swerves the rolling car to the left, its
  // heading leaves the flat law's validity domain and the selector hands over to the TTB (later frozen
  // nominal when the wall holds it). Required, every run: the indicator shows the flat law first, then,
  // AFTER the group entered the lane, TTB or frozen nominal with the reason in words, and the timeline
  // band has the TTB / frozen segment next to the flat one.
  const events = [];
  let pedAt = null;
  const isSwitch = (e) => e.mode === 'ttb' || e.mode === 'frozen';
  const interfered = () => pedAt !== null && events.some((e) => isSwitch(e) && e.at >= pedAt);
  await watchExecution(page, async (st) => {
    const got = await page.evaluate(() => ({ ev: window.__modes.splice(0), ped: window.__pedInLaneAt }));
    events.push(...got.ev);
    pedAt = got.ped;
    return interfered() || st.mission.state === 'arrived';
  }, 150000, 'mode change');
  for (const e of events) modesSeen.add(e.mode);
  const after = events.filter((e) => pedAt !== null && e.at >= pedAt);
  for (const e of after) if (isSwitch(e)) switchReasons.add(`${e.mode}: ${e.reason}`);
  await page.waitForTimeout(300); // one more telemetry frame on the band before the screenshot
  await shot(page, 'mode-change');
  const where = (e) => (e.pose ? ` at t = ${e.t?.toFixed(1)} s, (${e.pose.x.toFixed(2)}, ${e.pose.y.toFixed(2)}, ${((e.pose.theta * 180) / Math.PI).toFixed(0)}°)` : '');
  const fmt = (l) => l.map((e) => `${e.mode}${e.reason ? ` (${e.reason})` : ''}${where(e)}`).join(' -> ');
  console.log(`# modes shown: ${fmt(events)}; the group entered the lane: ${pedAt !== null}; after that: ${fmt(after) || 'none'}`);
  // The indicator's first law during execution is the flat law (a fresh trajectory starts in its domain).
  const laws = events.filter((e) => ['flat', 'ttb', 'frozen'].includes(e.mode));
  assert.equal(laws[0]?.mode, 'flat', `the indicator showed the flat law first (${fmt(events)})`);
  assert.ok(pedAt !== null, 'the scenario\'s pedestrians walked into the lane (seen in the UI\'s telemetry)');
  const firstSwitch = events.findIndex((e) => isSwitch(e) && e.at >= pedAt);
  assert.ok(firstSwitch > 0, `the indicator switched to TTB / frozen nominal after the pedestrians entered the lane (modes: ${fmt(events)})`);
  assert.ok(events.slice(0, firstSwitch).some((e) => e.mode === 'flat'), `flat was shown before the switch (${fmt(events)})`);
  // The reason of the switch is shown next to the mode, in words.
  assert.ok([...switchReasons].some((r) => /:\s*\S/.test(r)), `a reason is shown with the switch (${[...switchReasons].join(' | ')})`);
  // The timeline band (canvas) has a TTB / frozen segment next to the flat one.
  const px = await timelinePixels(page);
  console.log(`# timeline band pixels: ${JSON.stringify(px)}`);
  assert.ok(px.ttb + px.frozen > 0, `the timeline band shows a TTB / frozen segment (pixels ${JSON.stringify(px)})`);
  assert.ok(px.flat > 0, `the timeline band shows the flat segment (pixels ${JSON.stringify(px)})`);
}, 170000);

step('arrive', ['start with confirmation'], async () => {
  const { page } = op;
  await watchExecution(page, (st) => st.mission.state === 'arrived', 240000, 'arrival');
  await waitUiState(page, 'arrived', 5000);
  await page.getByTestId('tab-run').tap();
  await page.waitForTimeout(500);
  await shot(page, 'arrived');
  assert.match(await page.getByTestId('events').textContent(), /Arrived/);
}, 260000);

step('STOP during execution stops the car (checked through GET /api/v1/state)', ['save the map'], async () => {
  const { page } = op;
  let st = await opApi.state();
  if (['executing', 'replanning'].includes(st.mission.state) && Math.abs(st.velocity?.vx ?? 0) < 0.05) {
    // A mission that did not arrive and holds the car still (see "arrive"): cancel it, start anew.
    const c = await opApi.call('POST', '/missions/current/cancel', {});
    assert.equal(c.status, 200, `cancel the unfinished mission: HTTP ${c.status}`);
    st = await opApi.waitState((x) => !['executing', 'replanning'].includes(x.mission.state), 5000, 'the mission to be cancelled');
  }
  if (!['executing', 'replanning'].includes(st.mission.state)) {
    // Previous mission arrived (or never started): drive back towards the start and stop half-way.
    if (['pathProposed', 'validated', 'paused', 'goalSet', 'planning'].includes(st.mission.state)) {
      await opApi.call('POST', '/missions/current/cancel', {});
    }
    await planOneOf(page, trackGoals([0.9, 0.8, 1.0, 0.7]), 'stop-plan');
    await tap(page, 'validate');
    await waitUiState(page, 'validated', 10000);
    await tap(page, 'start');
    await tap(page, 'confirm-yes');
  }
  st = await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) > 0.2, 30000, 'the car to be moving');
  assert.ok(['executing', 'replanning'].includes(st.mission.state), `executing before STOP (${st.mission.state})`);
  await page.getByTestId('stop').tap();
  const t0 = Date.now();
  const stopped = await opApi.waitState((s) => Math.abs(s.velocity?.vx ?? 0) < 0.02 && s.driving === false && s.mission.state === 'stopped', 5000, 'stopped with v = 0');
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
