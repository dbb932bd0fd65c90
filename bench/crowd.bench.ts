// Multi-robot builds with many more robots than can work (issue 5, docs/multi-robot.md "Many robots"):
// planning time and makespan when most robots stay at their starts. Targets (2-core machine): cube:3
// with 1 024 robots and cube:5 with 64 in a few seconds, cube:10 with 256 well under a minute.
// CROWD_BENCH_CASES (default 3/1024/1,5/64/1,10/256/1,10/256/4: side/robots/stations), CROWD_BENCH_MAX_S
// (per run, default 120). Plans the way `latticework plan` does; every plan is checked by the verifier;
// cpu_s is the CPU time of every thread.
import { loadavg } from 'node:os';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { planMultiOnWorkers } from '../src/cli/plan-workers.ts';
import { planDocOf } from '../src/core/plan/planfile.ts';
import { verifyPlan } from '../src/core/plan/verify.ts';

export default async function (): Promise<void> {
  const cases = (process.env.CROWD_BENCH_CASES ?? '3/1024/1,5/64/1,10/256/1,10/256/4').split(',').map((c) => c.split('/').map(Number));
  const maxMs = 1000 * Number(process.env.CROWD_BENCH_MAX_S ?? 120);
  console.log('side  robots stations  building  status    placed/voxels  planning_s  cpu_s  makespan_h  ratio  searches  expansions  movers  verified  load');
  for (const [side, robots, stations] of cases) {
    const doc = shapeFromSpec(`cube:${side}`, { maxVoxels: 1_000_000 });
    const t0 = performance.now(), c0 = process.cpuUsage();
    const { report: r, header, log } = await planMultiOnWorkers({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, maxMs, padsWhenSeedTooSmall: true });
    const s = (performance.now() - t0) / 1000, c = process.cpuUsage(c0), cpu = (c.user + c.system) / 1e6;
    const plan = planDocOf(header, log);
    const problems = verifyPlan(plan).problems;
    // 'partial': a plan that stopped early breaks only rule 6 (cells never filled).
    const verified = problems.length === 0 ? 'yes' : problems.every((p) => p.rule === 6) ? 'partial' : 'NO';
    const movers = new Set(plan.motions.map((m) => m.robot)).size;
    console.log(`${`${side}³`.padEnd(6)}${String(robots).padStart(6)}${String(r.stations).padStart(9)}${String(r.active_robots).padStart(10)}  ${r.status.padEnd(9)}` +
      `${`${r.placed}/${r.voxels}`.padStart(14)}${s.toFixed(1).padStart(12)}${cpu.toFixed(1).padStart(7)}${(r.makespan_s / 3600).toFixed(2).padStart(12)}` +
      `${r.ratio_to_lower_bound.toFixed(2).padStart(7)}${String(r.searches).padStart(10)}${String(r.expansions).padStart(12)}${String(movers).padStart(8)}${verified.padStart(10)}  ${loadavg()[0].toFixed(1)}`);
    if (r.status !== 'complete') console.log(`      stopped: ${r.reason}`);
  }
}
