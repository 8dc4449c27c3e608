// Layout preview (no server needed): serves web/dist, injects a synthetic mission into the UI
// store through window.bisnav and checks every panel at 800x480 and 1280x800: controls inside the
// viewport, touch targets >= 44 px, no overlaps. Screenshots under test-output/e2e/preview-*.png.
// The real end-to-end flow against bisnavd is suite.test.mjs (run by run.sh).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { launchTouch, layoutProblems, repoRoot, shot } from './lib/browser.mjs';
import { serveDist } from './lib/static_server.mjs';

function synthetic() {
  // Runs in the page.
  const app = window.bisnav;
  app.ws.stop();
  document.getElementById('login').hidden = true;
  const d = (a) => app.store.dispatch(a);
  d({ type: 'connection', status: 'open' });
  d({ type: 'login', user: 'alice', role: 'operator' });
  d({ type: 'lease', holder: 'alice', mine: true });
  d({ type: 'maps', maps: [{ id: 'carpark', name: 'carpark', active: true }, { id: 'yard', name: 'yard', active: false }] });
  const pts = [];
  for (let i = 0; i <= 60; i++) {
    const s = i / 60;
    pts.push({ x: 20 * s, y: 6 * Math.sin(Math.PI * s), theta: Math.atan2(6 * Math.PI * Math.cos(Math.PI * s), 20) });
  }
  const hits = [];
  for (let x = -5; x < 26; x += 0.1) { hits.push({ x, y: -4 }); hits.push({ x, y: 10 }); }
  for (let y = -4; y < 10; y += 0.1) { hits.push({ x: -5, y }); hits.push({ x: 26, y }); }
  for (let x = 8; x < 12; x += 0.1) hits.push({ x, y: 1 });
  app.hits.add(hits);
  const path = { pathId: 'p-1', points: pts, speeds: pts.map(() => 0.8), cuspIndices: [], lengthM: 23.4, durationS: 31, cusps: 0 };
  d({ type: 'mission', mission: { state: 'validated', reason: '', goal: pts[60], pathId: 'p-1', allowed: null }, path });
  const modes = ['flat', 'flat', 'ttb', 'frozen', 'ttb', 'flat'];
  for (let k = 0; k < 120; k++) {
    const p = pts[Math.floor(k / 4)];
    const mode = modes[Math.floor(k / 20)];
    const dist = { rows: 26, cols: 17, vMin: -0.5, vMax: 1.5, phiMin: -0.4, phiMax: 0.4, values: [] };
    for (let r = 0; r < 26; r++) for (let c = 0; c < 17; c++) dist.values.push(Math.exp(-((r - 18) ** 2) / 20 - ((c - 6) ** 2) / 8));
    d({ type: 'telemetry', receivedAt: k, telemetry: {
      t: k * 0.1, pose: p, v: 0.7, steerFront: 0.2 * Math.sin(k / 10), steerRear: -0.2 * Math.sin(k / 10), cmdV: 0.6 + 0.2 * Math.sin(k / 7), cmdPhi: 0.2 * Math.sin(k / 10),
      mode, modeReason: mode === 'flat' ? 'tracking error small' : mode === 'ttb' ? 'pedestrian forced avoidance: error 1.3 m > 1.0 m' : 'delay 4.2 s: nominal frozen',
      plannedV: 0.8, plannedPhi: 0.18 * Math.sin(k / 10), nominal: pts[Math.min(60, Math.floor(k / 4) + 2)],
      scan: { origin: p, points: hits.filter((_, i) => i % 7 === 0).slice(0, 200) },
      pedestrians: [{ id: 'a', x: 10, y: 4, vx: -0.8, vy: 0.3 }, { id: 'b', x: 14, y: 2, vx: 0, vy: 1 }],
      distribution: dist,
      health: { laser: 'ok', vehicleLink: 'ok', localisation: 'warn', localisationScore: 0.62 },
      missionState: 'executing', driving: true, paused: false, eStop: false, stopReason: null, mapping: null } });
  }
}

const kViewports = [{ width: 800, height: 480 }, { width: 1280, height: 800 }];

test('layout preview: every panel fits, touch targets >= 44 px, no overlaps', async () => {
  const { server, url } = await serveDist(path.join(repoRoot, 'web', 'dist'));
  try {
    for (const vp of kViewports) {
      const { page, errors, close } = await launchTouch(url, vp);
      await page.goto('/');
      await page.getByTestId('login').waitFor({ state: 'visible' });
      await shot(page, 'preview-login');
      assert.deepEqual(await layoutProblems(page, ['login-submit']), []);
      await page.evaluate(synthetic);
      for (const panel of ['run', 'goal', 'map']) {
        await page.getByTestId(`tab-${panel}`).tap();
        await page.waitForTimeout(400);
        await shot(page, `preview-${panel}`);
        assert.deepEqual(await layoutProblems(page), [], `${panel} at ${vp.width}x${vp.height}`);
      }
      await page.evaluate(() => window.bisnav.store.dispatch({ type: 'mission', mission: { state: 'mapping', reason: '', goal: null, pathId: null, allowed: null }, path: null }));
      await page.waitForTimeout(300);
      await shot(page, 'preview-mapping');
      assert.deepEqual(await layoutProblems(page, ['joystick', 'stop']), [], `mapping at ${vp.width}x${vp.height}`);
      await page.getByTestId('start').evaluate((b) => { b.disabled = false; });
      await page.getByTestId('tab-goal').tap();
      await page.evaluate(() => { document.getElementById('confirm').hidden = false; });
      await shot(page, 'preview-confirm');
      assert.deepEqual(await layoutProblems(page, ['confirm-yes', 'confirm-no']), []);
      assert.deepEqual(errors, []);
      await close();
    }
  } finally {
    server.close();
  }
});
