// The 32 cube cases of tests/multi/cube-matrix.test.ts (5³ with 1, 2, 3, 4, 8 robots and 10³ with 2, 4,
// 8 robots, each at 1–4 stations) with the default multi-robot plan: makespan over the lower bound per
// case and their geometric mean, the figure a change to the scheduler must not make worse.
// CUBE_MATRIX_ONLY=side/robots/stations (e.g. 10/4/4) runs one case.
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { planMulti } from '../src/core/plan/multi/plan.ts';

export default async function (): Promise<void> {
  const only = process.env.CUBE_MATRIX_ONLY;
  const logs: number[] = [];
  const cpu0 = process.cpuUsage();
  console.log('side/robots/stations  status    makespan_s  ratio  searches  expansions  sequence  cpu_s');
  for (const side of [5, 10]) {
    const doc = shapeFromSpec(`cube:${side}`);
    for (const robots of side === 5 ? [1, 2, 3, 4, 8] : [2, 4, 8]) for (const stations of [1, 2, 3, 4]) {
      const name = `${side}/${robots}/${stations}`;
      if (only && only !== name) continue;
      const c0 = process.cpuUsage();
      const r = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, maxMs: 120_000 }).report;
      const dc = process.cpuUsage(c0);
      logs.push(Math.log(r.ratio_to_lower_bound));
      console.log(`${name.padEnd(20)}  ${r.status.padEnd(8)}  ${String(r.makespan_s).padStart(10)}  ${r.ratio_to_lower_bound.toFixed(3)}` +
        `${String(r.searches).padStart(10)}${String(r.expansions).padStart(12)}  ${r.sequence.padEnd(8)}  ${((dc.user + dc.system) / 1e6).toFixed(1)}`);
    }
  }
  const cpu = process.cpuUsage(cpu0);
  console.log(`geometric mean of makespan / bound over ${logs.length} cases: ${Math.exp(logs.reduce((a, b) => a + b, 0) / Math.max(1, logs.length)).toFixed(4)}; ${((cpu.user + cpu.system) / 1e6).toFixed(0)} s CPU`);
}
