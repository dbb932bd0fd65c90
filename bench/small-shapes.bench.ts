// Small shapes × robots × stations with the default multi-robot plan (issue 5, docs/multi-robot.md
// "Known limits"): which cases stop short, where and why. Every plan is checked by the verifier (a plan
// that stopped early may break rule 6 only).
// SMALL_BENCH_SHAPES (default: the 18 below), SMALL_BENCH_ROBOTS (default 2,3,4,8), SMALL_BENCH_STATIONS
// (default 1,2,3,4), SMALL_BENCH_SEQUENCE (one build order instead of the default portfolio),
// SMALL_BENCH_MAX_S (per plan, default 30), SMALL_BENCH_OUT (a file to write one JSON line per case to,
// for comparing two runs).
import { writeFileSync } from 'node:fs';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { planMulti } from '../src/core/plan/multi/plan.ts';
import { planDocOf, type MotionLog, type PlanHeader } from '../src/core/plan/planfile.ts';
import type { SequenceName } from '../src/core/plan/sequence.ts';
import { formatProblem, verifyPlan } from '../src/core/plan/verify.ts';

export const SHAPES = ['pyramid:5', 'pyramid:6', 'pyramid:7', 'pyramid:8', 'pyramid:9', 'enclosure:3x3x3', 'enclosure:4x4x3',
  'enclosure:5x5x3', 'enclosure:6x6x3', 'stairs:4', 'branch', 'plate:3x3', 'plate:5x5', 'beam:8', 'cube:3', 'cube:4', 'cube:5', 'cube:6'];
const list = (v: string | undefined, d: number[]) => (v ? v.split(',').map(Number) : d);

/**
 * The verifier's problems with a plan, one line each, leaving out rule 6 (the end state) for a plan that
 * stopped short (`complete` false): such a plan is still a valid build up to where it stopped.
 */
export function planFaults(header: PlanHeader, log: MotionLog, complete: boolean): string[] {
  return verifyPlan(planDocOf(header, log)).problems.filter((q) => complete || q.rule !== 6).map(formatProblem);
}

export default async function (): Promise<void> {
  const shapes = process.env.SMALL_BENCH_SHAPES?.split(',') ?? SHAPES;
  const robotCounts = list(process.env.SMALL_BENCH_ROBOTS, [2, 3, 4, 8]);
  const stationCounts = list(process.env.SMALL_BENCH_STATIONS, [1, 2, 3, 4]);
  const sequence = process.env.SMALL_BENCH_SEQUENCE as SequenceName | undefined;
  const maxMs = 1000 * Number(process.env.SMALL_BENCH_MAX_S ?? 30);
  const rows: Record<string, unknown>[] = [];
  const failing = new Map<string, number[]>();
  const ratios: number[] = [];
  let broken = 0;
  const cpu0 = process.cpuUsage();
  const t0 = performance.now();
  for (const shape of shapes) {
    const doc = shapeFromSpec(shape);
    failing.set(shape, robotCounts.map(() => 0));
    for (const [i, robots] of robotCounts.entries()) for (const stations of stationCounts) {
      const c0 = process.cpuUsage();
      const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, sequence, maxMs });
      const dc = process.cpuUsage(c0), cpuMs = Math.round((dc.user + dc.system) / 1000);
      const r = p.report;
      const wrong = planFaults(p.header, p.log, r.status === 'complete').length;
      broken += wrong > 0 ? 1 : 0;
      if (r.status === 'complete') ratios.push(r.ratio_to_lower_bound);
      else failing.get(shape)![i]++;
      rows.push({ shape, robots, active: r.active_robots, stations, status: r.status, placed: r.placed, voxels: r.voxels, sequence: r.sequence,
        makespan_s: r.makespan_s, ratio: +r.ratio_to_lower_bound.toFixed(4), cpu_ms: cpuMs, problems_not_rule6: wrong, reason: r.reason });
      if (r.status !== 'complete' || wrong > 0) {
        console.log(`${shape} ${robots} robots ${stations} st: ${r.status} ${r.placed}/${r.voxels} (${r.active_robots} building)${wrong ? ` (${wrong} problems beyond rule 6)` : ''}: ${r.reason}`);
      }
    }
  }
  const cpu = process.cpuUsage(cpu0);
  console.log(`\nFailing cases of ${stationCounts.length} station counts, ${sequence ?? 'default portfolio'}:\n`);
  console.log(`| shape | ${robotCounts.map((n) => `${n} robots`).join(' | ')} | all |`);
  console.log(`| --- | ${robotCounts.map(() => '---').join(' | ')} | --- |`);
  let total = 0;
  for (const [shape, f] of failing) {
    const sum = f.reduce((a, b) => a + b, 0);
    total += sum;
    if (sum > 0) console.log(`| ${shape} | ${f.join(' | ')} | ${sum} |`);
  }
  console.log(`\n${total} of ${rows.length} cases stop short; ${broken} plans break a rule other than 6.`);
  const gm = Math.exp(ratios.reduce((a, x) => a + Math.log(x), 0) / Math.max(1, ratios.length));
  console.log(`Makespan / lower bound over the ${ratios.length} complete cases: geometric mean ${gm.toFixed(4)}.`);
  console.log(`${((performance.now() - t0) / 1000).toFixed(0)} s wall, ${((cpu.user + cpu.system) / 1e6).toFixed(0)} s CPU.`);
  if (process.env.SMALL_BENCH_OUT) writeFileSync(process.env.SMALL_BENCH_OUT, rows.map((x) => JSON.stringify(x)).join('\n') + '\n');
}
