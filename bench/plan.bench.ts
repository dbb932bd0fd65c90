// Single-robot planning of solid cubes (the paper's Fig. 15D sizes): planning time, motions, and the
// ratio of build time to the lower bound (bounds.ts as it stands). `npm run bench plan`;
// PLAN_BENCH_SIZES=25,50 picks sizes. Each size has a wall-clock budget; a size that runs out reports how
// far it got (voxels placed) instead of a time. The machine is shared, so every row carries the 1-minute
// load average at its end and the process's peak RSS so far.
import { loadavg } from 'node:os';
import { resourceUsage } from 'node:process';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { simulateSingle } from '../src/core/plan/simulate.ts';

const SIZES = [5, 10, 25, 50];
/** Budget per size (ms): the targets are 25³ in 10 s and 50³ in 2 min; give each 3× its target. */
const BUDGET_MS: Record<number, number> = { 5: 30_000, 10: 30_000, 25: 30_000, 50: 360_000 };

export default async function (): Promise<void> {
  const only = process.env.PLAN_BENCH_SIZES?.split(',').map(Number);
  console.log('side  voxels   status  placed   plan_s   motions     MB_log  build/lower_bound  motions/voxel  load1  peak_RSS_MB');
  for (const n of only ?? SIZES) {
    const doc = shapeFromSpec(`cube:${n}`);
    const t0 = performance.now();
    const r = simulateSingle({ pitch_mm: doc.pitch_mm, gravity: true, target: doc.voxels, seed: doc.seed!, stations: doc.stations! },
      { maxMs: BUDGET_MS[n] ?? 60_000 });
    const s = (performance.now() - t0) / 1000;
    const rep = r.report;
    const mb = (r.log.length * 19) / 2 ** 20;
    console.log([
      String(n).padStart(4), String(rep.voxels).padStart(7), r.status.padStart(7), String(rep.placed).padStart(7),
      s.toFixed(2).padStart(8), String(r.log.length).padStart(9), mb.toFixed(1).padStart(10),
      (r.status === 'ok' ? rep.ratio_to_lower_bound.toFixed(3) : '-').padStart(18), (r.log.length / Math.max(1, rep.placed)).toFixed(1).padStart(14),
      loadavg()[0].toFixed(1).padStart(6), (resourceUsage().maxRSS / 1024).toFixed(0).padStart(12),
    ].join(' '));
  }
}
