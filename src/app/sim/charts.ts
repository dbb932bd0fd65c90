import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { ReplayPlan } from './replay.ts';
import { utilisation } from './replay.ts';
import { RobotLayer } from '../viewer/robots.ts';
import { formatDuration } from '../../core/plan/progress.ts';

/** Per-robot utilisation (busy share of the makespan, %) as a uPlot bar chart. */
export class UtilisationChart {
  private plot: uPlot | null = null;
  constructor(private readonly host: HTMLElement) {}

  /** No plan: the chart is removed. */
  clear(): void {
    this.plot?.destroy();
    this.plot = null;
  }

  set(plan: ReplayPlan): void {
    const u = utilisation(plan);
    const xs = u.map((_, i) => i + 1), ys = u.map((r) => Math.round(r.share * 1000) / 10);
    this.plot?.destroy();
    const width = Math.max(240, this.host.clientWidth || 300);
    this.plot = new uPlot({
      width, height: 130, legend: { show: false }, cursor: { show: false },
      scales: { x: { time: false, range: [0.4, xs.length + 0.6] }, y: { range: [0, 100] } },
      axes: [
        { stroke: '#8a94a3', grid: { show: false }, values: (_u, vals) => vals.map((v) => (Number.isInteger(v) && u[v - 1] ? u[v - 1].id : '')), splits: () => xs },
        { stroke: '#8a94a3', grid: { stroke: '#323844' }, label: 'busy %', size: 44 },
      ],
      series: [{}, { stroke: '#4cc9f0', fill: '#4cc9f055', paths: uPlot.paths.bars!({ size: [0.6, 60] }), points: { show: false } }],
    }, [xs, ys], this.host);
  }
}

const TYPE_COLOURS: Record<string, string> = { pick: '#ff9f1c', place: '#5ad17a' };

/**
 * Gantt view: one row per robot, a bar per motion (picks orange, places green, moves in the robot's
 * colour), gaps are waits. A vertical line marks the current time; clicking seeks there. The bars are
 * drawn once per plan and size into an offscreen canvas, so a frame of playback or scrubbing copies
 * them and draws the line (a 10³ cube's 27 658 bars took ~85 ms a frame before).
 */
export class GanttChart {
  readonly canvas: HTMLCanvasElement;
  private plan: ReplayPlan | null = null;
  private makespan = 0;
  private bars = document.createElement('canvas');
  private barsFor: { plan: ReplayPlan | null; w: number; h: number } = { plan: null, w: 0, h: 0 };
  onSeek: (t: number) => void = () => {};

  constructor(host: HTMLElement) {
    this.canvas = document.createElement('canvas');
    this.canvas.className = 'gantt';
    host.append(this.canvas);
    this.canvas.addEventListener('click', (e) => {
      if (this.makespan > 0) this.onSeek(((e.offsetX - 40) / (this.canvas.clientWidth - 44)) * this.makespan);
    });
  }

  /** No plan: draws nothing (and seeks nowhere) until the next `set`. */
  clear(): void {
    this.plan = null;
    this.makespan = 0;
    this.draw(0);
  }

  set(plan: ReplayPlan): void {
    this.plan = plan;
    this.makespan = plan.motions.reduce((t, m) => Math.max(t, m.t1), 0);
  }

  private x(t: number, w: number): number { return 40 + (t / this.makespan) * (w - 44); }

  /** Draws the rows, bars and total into the offscreen canvas at this size. */
  private drawBars(plan: ReplayPlan, w: number, hgt: number): void {
    const c = this.bars;
    c.width = w; c.height = hgt;
    const g = c.getContext('2d')!;
    const rows = plan.robots.length, rowH = Math.min(24, (hgt - 14) / rows);
    const x = (t: number) => this.x(t, w);
    g.font = '11px system-ui';
    const idx = new Map(plan.robots.map((r, i) => [r.id, i]));
    plan.robots.forEach((r, i) => {
      g.fillStyle = '#8a94a3'; g.fillText(r.id, 4, 12 + i * rowH + rowH / 2);
      g.fillStyle = '#2a1d1d'; g.fillRect(x(0), 4 + i * rowH, x(this.makespan) - x(0), rowH - 3); // waits show through
    });
    for (const m of plan.motions) {
      const i = idx.get(m.robot);
      if (i === undefined) continue;
      g.fillStyle = TYPE_COLOURS[m.type] ?? RobotLayer.colour(i);
      g.fillRect(x(m.t0), 4 + i * rowH, Math.max(1, x(m.t1) - x(m.t0) - 0.5), rowH - 3);
    }
    g.fillStyle = '#8a94a3';
    const total = formatDuration(this.makespan);
    g.fillText(total, w - 4 - g.measureText(total).width, hgt - 2);
    this.barsFor = { plan, w, h: hgt };
  }

  draw(now: number): void {
    const c = this.canvas, plan = this.plan;
    const w = c.clientWidth || 300, hgt = c.clientHeight || 120;
    if (c.width !== w || c.height !== hgt) { c.width = w; c.height = hgt; }
    const g = c.getContext('2d')!;
    g.clearRect(0, 0, w, hgt);
    if (!plan || this.makespan <= 0) return;
    const cached = this.barsFor;
    if (cached.plan !== plan || cached.w !== w || cached.h !== hgt) this.drawBars(plan, w, hgt);
    g.drawImage(this.bars, 0, 0);
    const x = this.x(now, w);
    g.strokeStyle = '#ffffff'; g.beginPath(); g.moveTo(x, 0); g.lineTo(x, hgt - 10); g.stroke();
  }
}
