// Single-robot planning of solid cubes (the paper's Fig. 15D sizes): planning time, motions, and the
// ratio of build time to the lower bound. `npm run bench plan`. Each size has a wall-clock budget; a
// size that runs out reports how far it got (voxels placed) instead of a time.
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { simulateSingle } from '../src/core/plan/simulate.ts';

const SIZES = [5, 10, 25, 50];
/** Budget per size (ms): the targets are 25³ in 10 s and 50³ in 2 min; give each 3× its target. */
const BUDGET_MS: Record<number, number> = { 5: 30_000, 10: 30_000, 25: 30_000, 50: 360_000 };

export default async function (): Promise<void> {
  const only = process.env.PLAN_BENCH_SIZES?.split(',').map(Number);
  console.log('side  voxels   status  placed   plan_s   motions     MB_log  build/lower_bound  expansions  path_mean');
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
      (r.status === 'ok' ? rep.ratio_to_lower_bound.toFixed(3) : '-').padStart(18), String(rep.expansions).padStart(11),
      rep.path_motions_mean.toFixed(1).padStart(10),
    ].join(' '));
  }
}
