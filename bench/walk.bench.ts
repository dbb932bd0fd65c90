// Where the makespan goes (docs/multi-robot.md): moves per voxel, out from its pick and back to the
// next, by layer and by ring (ring 0 the outer wall) of a solid cube, the robots' idle share, and the
// makespan over both lower bounds. Issue 5's lab: one robot at 4 stations in each build order (no
// interference), then the default plan with 4 robots. `npm run bench walk`; WALK_BENCH_SIDE (default 10).
import { loadavg } from 'node:os';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { planMulti, type MultiPlan } from '../src/core/plan/multi/plan.ts';
import type { SequenceName } from '../src/core/plan/sequence.ts';

/** Walk (moves) per voxel by layer and by ring, and the idle share of the robots' time. */
function walks(p: MultiPlan, side: number): { byZ: string; byRing: string; mean: number; idle: number } {
  const log = p.log, rings = Math.ceil(side / 2);
  const z = new Float64Array(side), zn = new Float64Array(side), ring = new Float64Array(rings), rn = new Float64Array(rings);
  const byRobot: number[][] = [];
  for (let i = 0; i < log.length; i++) (byRobot[log.robot[i]] ??= []).push(i);
  let idle = 0, busy = 0;
  for (const list of byRobot) {
    list.sort((a, b) => log.t0[a] - log.t0[b]);
    let moves = 0, cell: number[] | null = null, t = 0;
    const close = (): void => {
      if (!cell) return;
      const k = Math.min(cell[0], cell[1], side - 1 - cell[0], side - 1 - cell[1]);
      z[cell[2]] += moves; zn[cell[2]]++; ring[k] += moves; rn[k]++;
    };
    for (const i of list) {
      idle += Math.max(0, log.t0[i] - t); busy += log.dur[i]; t = log.t1(i);
      const type = log.types[log.type[i]];
      if (type === 'place') cell = log.cellAt(log.arg[i]);
      else if (type === 'pick') { close(); moves = 0; cell = null; } else moves++;
    }
    close();
  }
  const row = (a: Float64Array, n: Float64Array) => Array.from(a, (v, i) => (v / Math.max(1, n[i])).toFixed(1).padStart(5)).join('');
  const total = z.reduce((s, v) => s + v, 0), count = zn.reduce((s, v) => s + v, 0);
  return { byZ: row(z, zn), byRing: row(ring, rn), mean: total / count, idle: idle / (idle + busy) };
}

export default async function (): Promise<void> {
  const side = Number(process.env.WALK_BENCH_SIDE ?? 10);
  const doc = shapeFromSpec(`cube:${side}`);
  console.log(`load average ${loadavg().map((l) => l.toFixed(2)).join(' ')}; cube ${side}³, 4 stations`);
  const cases: [number, SequenceName | undefined][] = [[1, 'stepped'], [1, 'rank'], [1, 'pyramid'], [4, undefined]];
  for (const [robots, sequence] of cases) {
    const c0 = process.cpuUsage().user;
    const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations: 4, sequence, maxMs: 600_000 });
    const r = p.report, w = walks(p, side), cpu = (process.cpuUsage().user - c0) / 1e6;
    console.log(`\n${robots} robot${robots > 1 ? 's' : ''}, ${r.sequence}${sequence ? '' : ' (default)'}: ${r.status}, ${r.ratio_to_lower_bound.toFixed(3)}× the bound, ` +
      `${r.ratio_to_column_bound.toFixed(3)}× the column bound, ${w.mean.toFixed(2)} moves a voxel, idle ${(100 * w.idle).toFixed(1)} %, ${cpu.toFixed(1)} s CPU`);
    console.log(`  by z    ${w.byZ}`);
    console.log(`  by ring ${w.byRing}`);
  }
}
