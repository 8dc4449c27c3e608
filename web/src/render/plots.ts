// Small canvas plots: planned vs applied time series (Figs. 17-18), multiplexer-mode timeline band
// (Figs. 16-18), and the fused avoidance distribution P(V, Phi) heatmap (Fig. 8). All take CSS
// pixel sizes and handle devicePixelRatio themselves.
import type { ControlMode, Distribution, ModeSample, SeriesSample } from '../state/types';

export const kModeColors: Record<ControlMode, string> = {
  flat: '#2e7d32',
  ttb: '#f9a825',
  frozen: '#c62828',
  manual: '#1565c0',
  stop: '#6a1b9a',
  none: '#546e7a',
};

function prepare(c: HTMLCanvasElement): { g: CanvasRenderingContext2D; w: number; h: number } | null {
  const dpr = window.devicePixelRatio || 1;
  const w = c.clientWidth;
  const h = c.clientHeight;
  if (w === 0 || h === 0) return null;
  if (c.width !== Math.round(w * dpr) || c.height !== Math.round(h * dpr)) {
    c.width = Math.round(w * dpr);
    c.height = Math.round(h * dpr);
  }
  const g = c.getContext('2d');
  if (!g) return null;
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  return { g, w, h };
}

/** Range [lo, hi] covering the finite values with a little margin; symmetric fallback. */
export function seriesRange(samples: SeriesSample[], fallback: number): [number, number] {
  let lo = Infinity;
  let hi = -Infinity;
  for (const s of samples) {
    for (const v of [s.applied, s.planned]) {
      if (v === null || !Number.isFinite(v)) continue;
      lo = Math.min(lo, v);
      hi = Math.max(hi, v);
    }
  }
  if (!Number.isFinite(lo)) return [-fallback, fallback];
  lo = Math.min(lo, 0);
  hi = Math.max(hi, 0);
  const pad = Math.max(0.05 * (hi - lo), 0.02);
  return [lo - pad, hi + pad];
}

export function drawSeries(c: HTMLCanvasElement, samples: SeriesSample[], label: string, unit: string, fallback: number): void {
  const p = prepare(c);
  if (!p) return;
  const { g, w, h } = p;
  g.fillStyle = '#11161b';
  g.fillRect(0, 0, w, h);
  g.fillStyle = '#b0bec5';
  g.font = '11px sans-serif';
  g.fillText(`${label} [${unit}]`, 4, 12);
  g.fillStyle = '#90caf9';
  g.fillText('planned', w - 96, 12);
  g.fillStyle = '#ffffff';
  g.fillText('applied', w - 46, 12);
  if (samples.length < 2) return;
  const [lo, hi] = seriesRange(samples, fallback);
  const t0 = samples[0].t;
  const t1 = samples[samples.length - 1].t;
  const span = Math.max(1e-3, t1 - t0);
  const X = (t: number) => ((t - t0) / span) * (w - 4) + 2;
  const Y = (v: number) => h - 2 - ((v - lo) / (hi - lo)) * (h - 18);
  g.strokeStyle = 'rgba(255,255,255,0.2)';
  g.beginPath();
  g.moveTo(0, Y(0));
  g.lineTo(w, Y(0));
  g.stroke();
  const line = (pick: (s: SeriesSample) => number | null, color: string, dash: number[]) => {
    g.strokeStyle = color;
    g.lineWidth = 1.5;
    g.setLineDash(dash);
    g.beginPath();
    let pen = false;
    for (const s of samples) {
      const v = pick(s);
      if (v === null || !Number.isFinite(v)) {
        pen = false;
        continue;
      }
      if (!pen) g.moveTo(X(s.t), Y(v));
      else g.lineTo(X(s.t), Y(v));
      pen = true;
    }
    g.stroke();
    g.setLineDash([]);
  };
  line((s) => s.planned, '#90caf9', [4, 3]);
  line((s) => s.applied, '#ffffff', []);
}

/** Run-length segments of the mode history: [{mode, t0, t1}]. */
export function modeSegments(hist: ModeSample[]): { mode: ControlMode; t0: number; t1: number }[] {
  const out: { mode: ControlMode; t0: number; t1: number }[] = [];
  for (const s of hist) {
    const last = out[out.length - 1];
    if (last && last.mode === s.mode) last.t1 = s.t;
    else {
      if (last) last.t1 = s.t;
      out.push({ mode: s.mode, t0: s.t, t1: s.t });
    }
  }
  return out;
}

export function drawTimeline(c: HTMLCanvasElement, hist: ModeSample[]): void {
  const p = prepare(c);
  if (!p) return;
  const { g, w, h } = p;
  g.fillStyle = '#11161b';
  g.fillRect(0, 0, w, h);
  const segs = modeSegments(hist);
  if (segs.length === 0) return;
  const t0 = segs[0].t0;
  const t1 = Math.max(t0 + 1e-3, segs[segs.length - 1].t1);
  // Three lanes as in the paper's figures: Frozen on top, TTB middle, Flat bottom.
  // Other modes (manual, stop, idle) leave the band empty, as in the figures.
  const lane: Partial<Record<ControlMode, number>> = { frozen: 0, ttb: 1, flat: 2 };
  const lh = h / 3;
  for (const s of segs) {
    const ln = lane[s.mode];
    if (ln === undefined) continue;
    const x0 = ((s.t0 - t0) / (t1 - t0)) * w;
    const x1 = Math.max(x0 + 1, ((s.t1 - t0) / (t1 - t0)) * w);
    g.fillStyle = kModeColors[s.mode];
    g.fillRect(x0, ln * lh + 1, x1 - x0, lh - 2);
  }
}

/** Colour of probability p in [0,1] (dark blue -> yellow). */
export function heatColor(p: number): string {
  const k = Math.max(0, Math.min(1, p));
  const r = Math.round(20 + 235 * k);
  const gg = Math.round(30 + 200 * Math.sqrt(k));
  const b = Math.round(90 * (1 - k) + 20);
  return `rgb(${r},${gg},${b})`;
}

export function drawHeatmap(c: HTMLCanvasElement, d: Distribution | null): void {
  const p = prepare(c);
  if (!p) return;
  const { g, w, h } = p;
  g.fillStyle = '#11161b';
  g.fillRect(0, 0, w, h);
  if (!d || d.rows === 0 || d.cols === 0) {
    g.fillStyle = '#78909c';
    g.font = '11px sans-serif';
    g.fillText('P(V,\u03a6): no data', 4, h / 2);
    return;
  }
  let max = 0;
  for (const v of d.values) if (Number.isFinite(v)) max = Math.max(max, v);
  const cw = w / d.cols;
  const ch = h / d.rows;
  for (let r = 0; r < d.rows; r++) {
    for (let col = 0; col < d.cols; col++) {
      const v = d.values[r * d.cols + col] ?? 0;
      g.fillStyle = heatColor(max > 0 ? v / max : 0);
      // row 0 = lowest speed at the bottom; phi increases to the LEFT so the picture matches the turn.
      g.fillRect(w - (col + 1) * cw, h - (r + 1) * ch, Math.ceil(cw), Math.ceil(ch));
    }
  }
}
