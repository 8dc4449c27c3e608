// Browser helpers for the bisnav e2e suite: Debian's /usr/bin/chromium driven by playwright-core
// (never a downloaded browser), headless, with the flags this machine needs, a fresh profile
// directory per browser, touch-enabled contexts, CDP touch gestures and screenshots.
import { createRequire } from 'node:module';
import { mkdtempSync, mkdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
export const repoRoot = path.resolve(here, '..', '..', '..');
const require = createRequire(path.join(repoRoot, 'web', 'package.json'));
const { chromium } = require('playwright-core');

export const outDir = process.env.BISNAV_E2E_OUT ?? path.join(repoRoot, 'test-output', 'e2e');
export const chromiumPath = process.env.BISNAV_CHROMIUM ?? '/usr/bin/chromium';

/**
 * One headless Chromium with its own fresh profile directory (--user-data-dir, via Playwright's
 * persistent context) and one touch-enabled page. Each actor (operator, viewer) gets its own.
 */
export async function launchTouch(baseURL, viewport = { width: 800, height: 480 }) {
  const profile = mkdtempSync(path.join(tmpdir(), 'bisnav-chromium-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: chromiumPath,
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
    viewport, hasTouch: true, isMobile: false, deviceScaleFactor: 1, baseURL,
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  const close = async () => {
    await context.close().catch(() => {});
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, page, errors, close };
}

let shotIndex = 0;
export async function shot(page, name) {
  mkdirSync(outDir, { recursive: true });
  const vp = page.viewportSize();
  const file = path.join(outDir, `${String(++shotIndex).padStart(2, '0')}-${name}-${vp.width}x${vp.height}.png`);
  await page.screenshot({ path: file });
  return file;
}

async function cdp(page) {
  if (!page.__cdp) page.__cdp = await page.context().newCDPSession(page);
  return page.__cdp;
}

/**
 * Touch-drag with one finger from (x0,y0) to (x1,y1) in `steps` moves; holdMs at the end before
 * lifting. The default hold makes the finger stop before it lifts: a fast lift starts a fling,
 * and Chromium swallows the next tap to stop the fling (seen in this suite).
 */
export async function touchDrag(page, x0, y0, x1, y1, { steps = 8, stepMs = 16, holdMs = 150 } = {}) {
  const s = await cdp(page);
  await s.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x: x0, y: y0, id: 1 }] });
  for (let i = 1; i <= steps; i++) {
    const x = x0 + ((x1 - x0) * i) / steps;
    const y = y0 + ((y1 - y0) * i) / steps;
    await s.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x, y, id: 1 }] });
    await page.waitForTimeout(stepMs);
  }
  if (holdMs > 0) await page.waitForTimeout(holdMs);
  await s.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
}

/** Finger down at (x,y) and kept there; returns a function that lifts it. */
export async function touchHold(page, x, y) {
  const s = await cdp(page);
  await s.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x, y, id: 7 }] });
  return {
    move: (nx, ny) => s.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x: nx, y: ny, id: 7 }] }),
    lift: () => s.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] }),
  };
}

/** Two-finger pinch centred on (cx, cy) from distance d0 to d1. */
export async function pinch(page, cx, cy, d0, d1, steps = 8) {
  const s = await cdp(page);
  const pts = (d) => [{ x: cx - d / 2, y: cy, id: 1 }, { x: cx + d / 2, y: cy, id: 2 }];
  await s.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: pts(d0) });
  for (let i = 1; i <= steps; i++) {
    await s.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: pts(d0 + ((d1 - d0) * i) / steps) });
    await page.waitForTimeout(16);
  }
  await page.waitForTimeout(150);
  await s.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
}

/** Tap the centre of an element by touch (Playwright's touchscreen). */
export async function tapTestId(page, id) {
  const loc = page.getByTestId(id);
  await loc.waitFor({ state: 'visible' });
  await loc.tap();
}

export const kMainControls = ['stop', 'pause', 'tab-map', 'tab-goal', 'tab-run', 'zoom-in', 'zoom-out', 'fit', 'follow', 'mode-indicator', 'connection', 'logout'];

/**
 * Geometry check of the visible interactive controls: every one inside the viewport, at least
 * 44x44 CSS px (buttons/inputs), and no two overlapping. Returns a list of problems (empty = ok).
 */
export async function layoutProblems(page, mustHave = kMainControls) {
  return page.evaluate((must) => {
    const problems = [];
    const vw = window.innerWidth;
    const vh = window.innerHeight;
    const visible = (el) => {
      if (el.closest('[hidden]')) return false;
      const cs = getComputedStyle(el);
      if (cs.display === 'none' || cs.visibility === 'hidden') return false;
      const r = el.getBoundingClientRect();
      return r.width > 0 && r.height > 0;
    };
    for (const id of must) {
      const el = document.querySelector(`[data-testid="${id}"]`);
      if (!el || !visible(el)) problems.push(`${id}: missing or hidden`);
    }
    const overlay = [...document.querySelectorAll('.overlay')].some((o) => !o.hidden);
    const sel = overlay ? '.overlay:not([hidden]) button, .overlay:not([hidden]) input'
      : 'button, input, .joystick, [data-testid="mode-indicator"], [data-testid="connection"]';
    const els = [...document.querySelectorAll(sel)].filter(visible);
    const boxes = els.map((el) => ({ id: el.dataset.testid || el.id || el.textContent.trim().slice(0, 20), r: el.getBoundingClientRect(), touch: el.matches('button, input, .joystick') }));
    for (const b of boxes) {
      const { r } = b;
      if (r.left < -0.5 || r.top < -0.5 || r.right > vw + 0.5 || r.bottom > vh + 0.5) problems.push(`${b.id}: outside the viewport (${Math.round(r.left)},${Math.round(r.top)},${Math.round(r.right)},${Math.round(r.bottom)})`);
      if (b.touch && (r.width < 43.5 || r.height < 43.5)) problems.push(`${b.id}: touch target ${Math.round(r.width)}x${Math.round(r.height)} < 44x44`);
    }
    for (let i = 0; i < boxes.length; i++) {
      for (let j = i + 1; j < boxes.length; j++) {
        const a = boxes[i].r, c = boxes[j].r;
        const ox = Math.min(a.right, c.right) - Math.max(a.left, c.left);
        const oy = Math.min(a.bottom, c.bottom) - Math.max(a.top, c.top);
        if (ox > 0.5 && oy > 0.5) problems.push(`${boxes[i].id} overlaps ${boxes[j].id}`);
      }
    }
    return problems;
  }, mustHave);
}
