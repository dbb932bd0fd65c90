// Multi-robot scheduling: planning time and makespan over the lower bound for solid cubes on default
// station pads. Targets (2-core machine): 25³ with 4 robots planned in under 30 s, 50³ with 16 robots in
// under 10 minutes, makespan within 1.3× the lower bound at 10³ with 4 robots.
// MULTI_BENCH_SIZES (default 10,25,50), MULTI_BENCH_ROBOTS (default 4,16), MULTI_BENCH_STATIONS (default 4),
// MULTI_BENCH_MAX_S (per run, default 600), MULTI_BENCH_SPLIT (yes / no: force splitting the build among the
// stations on or off; default planMulti's choice). Plans of 10³ and smaller are also checked by the
// verifier. Plans the way `latticework plan` does (a split build's regions on worker threads); cpu_s is
// the CPU time of every thread.
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { planMultiOnWorkers } from '../src/cli/plan-workers.ts';
import { planDocOf } from '../src/core/plan/planfile.ts';
import { verifyPlan } from '../src/core/plan/verify.ts';

const list = (v: string | undefined, d: number[]) => (v ? v.split(',').map(Number) : d);

export default async function (): Promise<void> {
  const sizes = list(process.env.MULTI_BENCH_SIZES, [10, 25, 50]);
  const robotCounts = list(process.env.MULTI_BENCH_ROBOTS, [4, 16]);
  const stationCounts = list(process.env.MULTI_BENCH_STATIONS, [4]);
  const maxMs = 1000 * Number(process.env.MULTI_BENCH_MAX_S ?? 600);
  const split = process.env.MULTI_BENCH_SPLIT === undefined ? undefined : process.env.MULTI_BENCH_SPLIT === 'yes';
  console.log('size  robots stations  status     placed/voxels  planning_s  cpu_s  makespan_h  bound_h  ratio  column_ratio  searches  expansions  verified  sequence  split');
  for (const size of sizes) {
    const doc = shapeFromSpec(`cube:${size}`, { maxVoxels: 1_000_000 });
    for (const robots of robotCounts) for (const stations of stationCounts) {
      const t0 = performance.now(), c0 = process.cpuUsage();
      const { report: r, header, log } = await planMultiOnWorkers({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, maxMs, split });
      const s = (performance.now() - t0) / 1000, c = process.cpuUsage(c0), cpu = (c.user + c.system) / 1e6;
      // 'partial': a plan that stopped early breaks only rule 6 (cells never filled).
      const problems = size <= 10 ? verifyPlan(planDocOf(header, log)).problems : null;
      const verified = !problems ? '-' : problems.length === 0 ? 'yes' : problems.every((p) => p.rule === 6) ? 'partial' : 'NO';
      console.log(`${`${size}³`.padEnd(6)}${String(robots).padStart(6)}${String(r.stations).padStart(9)}  ${r.status.padEnd(9)} ${`${r.placed}/${r.voxels}`.padStart(14)}` +
        `${s.toFixed(1).padStart(12)}${cpu.toFixed(1).padStart(7)}${(r.makespan_s / 3600).toFixed(1).padStart(12)}${(r.lower_bound_s / 3600).toFixed(1).padStart(9)}` +
        `${r.ratio_to_lower_bound.toFixed(2).padStart(7)}${r.ratio_to_column_bound.toFixed(2).padStart(14)}${String(r.searches).padStart(10)}${String(r.expansions).padStart(12)}${verified.padStart(10)}  ${r.sequence}  ${r.split}`);
      for (const g of r.regions ?? []) console.log(`      region ${g.station}: ${g.robots} robots, ${g.status} ${g.placed}/${g.voxels}, ${(g.planning_ms / 1000).toFixed(1)} s, ${g.sequence}, makespan ${(g.makespan_s / 3600).toFixed(1)} h${g.reason ? ` (${g.reason})` : ''}`);
      if (r.status !== 'complete') console.log(`      stopped: ${r.reason}`);
    }
  }
}
