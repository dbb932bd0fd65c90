// How loose the lower bound is (docs/planning.md, "Exact optima"): the exact optimum of small gravity
// builds with one robot (A* over trips, tests/plan/exact.ts, with the column bound's trips as heuristic),
// at one station and at four (the default layouts), over the bound and the column bound, and the
// planners' makespans over it: `plan` (algorithm 1), `plan --sequence stepped|pyramid` (the single-robot
// simulator) and the multi-robot scheduler with one robot (its own choice of order). Every plan is
// checked by the verifier; a search that runs out of budget prints the floor it proved (≥).
// EXACT_BENCH_CASES (comma list of WxDxH or preset shapes, default below), EXACT_BENCH_STATIONS
// (default 1,4), EXACT_BENCH_MAX_S (CPU seconds per search, default 120).
import { loadavg } from 'node:os';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { lowerBound } from '../src/core/plan/bounds.ts';
import { defaultLayout } from '../src/core/plan/multi/layout.ts';
import { planMulti } from '../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell, type PlanDoc } from '../src/core/plan/planfile.ts';
import type { SequenceName } from '../src/core/plan/sequence.ts';
import { simulateSingle } from '../src/core/plan/simulate.ts';
import { verifyPlan } from '../src/core/plan/verify.ts';
import { optimalSingle } from '../tests/plan/exact.ts';

const CASES = ['1x1x2', '1x1x3', '2x2x1', '3x3x1', '4x4x1', '2x2x2', '2x2x3', '2x2x4', '2x3x2', '2x3x3', '3x3x2', '3x3x3', 'pyramid:3', 'pyramid:4'];

/** Cells of a box WxDxH at the origin, or a preset shape's. */
function cellsOf(name: string): Cell[] {
  const m = /^(\d+)x(\d+)x(\d+)$/.exec(name);
  if (!m) return shapeFromSpec(name).voxels;
  const out: Cell[] = [];
  for (let z = 0; z < +m[3]; z++) for (let y = 0; y < +m[2]; y++) for (let x = 0; x < +m[1]; x++) out.push([x, y, z]);
  return out;
}

/** The makespan of a plan that verifies and places everything, else why not (one word). */
function checked(doc: PlanDoc, complete: boolean): number | string {
  if (!complete) return 'stuck';
  return verifyPlan(doc).problems.length === 0 ? doc.stats.makespan_s : 'INVALID';
}

/** Process CPU time (ms): the budget, so that a loaded machine does not shrink the search. */
const cpuMs = (): number => { const u = process.cpuUsage(); return (u.user + u.system) / 1000; };

export default async function (): Promise<void> {
  const cases = process.env.EXACT_BENCH_CASES?.split(',') ?? CASES;
  const stationCounts = (process.env.EXACT_BENCH_STATIONS ?? '1,4').split(',').map(Number);
  const maxMs = 1000 * Number(process.env.EXACT_BENCH_MAX_S ?? 120);
  console.log(`one robot, gravity on, default layouts, 10 s a motion; load ${loadavg().map((l) => l.toFixed(1)).join(' ')}`);
  console.log('| build | voxels | stations | optimum (s) | ÷ bound | ÷ column bound | `plan` ÷ opt | stepped ÷ opt | pyramid ÷ opt | scheduler ÷ opt | states | CPU (s) |');
  console.log('| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |');
  for (const name of cases) for (const stations of stationCounts) {
    const target = cellsOf(name), lay = defaultLayout(target, stations, 1);
    const spec = { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations };
    // Every plan starts where the scheduler starts its one robot (it takes no start pose; the others do):
    // a seed pose that picks from S1 without moving (`plan` picks another such pose, a move away).
    const multi = planMulti(spec, { robots: 1, maxMs: 60_000 });
    const mdoc = planDocOf(multi.header, multi.log), start = mdoc.robots[0].start;
    const b = lowerBound({ target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true, robots: 1, starts: [start], moveS: 10, pickS: 10, placeS: 10 });
    const c0 = process.cpuUsage();
    const r = optimalSingle({ target, seed: lay.seed, stations: lay.stations, gravity: true, start, heuristic: 'bound', maxMs, now: cpuMs, maxStates: 20_000_000 });
    const dc = process.cpuUsage(c0), cpu = ((dc.user + dc.system) / 1e6).toFixed(1);
    if (r.plan && verifyPlan(r.plan).problems.length > 0) throw new Error(`exact: the optimal plan of ${name} at ${stations} stations does not verify`);
    const opt = r.status === 'optimal' ? 10 * r.motions : NaN, floor = 10 * r.floor;
    const shown = r.status === 'optimal' ? `${opt}` : r.status === 'limit' ? `≥ ${floor}` : 'impossible';
    const ref = r.status === 'optimal' ? opt : floor;
    const ratio = (v: number | string): string => (typeof v === 'string' ? v : r.status === 'optimal' ? (v / ref).toFixed(3) : `≤ ${(v / ref).toFixed(3)}`);
    const single = (sequence?: SequenceName): number | string => {
      const p = simulateSingle(spec, { sequence, start, maxMs: 60_000 });
      return checked(planDocOf(p.header, p.log), p.status === 'ok');
    };
    const sched = checked(mdoc, multi.report.status === 'complete');
    const over = (x: number): string => (r.status === 'impossible' ? '–' : (r.status === 'optimal' ? '' : '≥ ') + (ref / x).toFixed(3));
    console.log(`| ${name} | ${target.length} | ${stations} | ${shown} | ${over(b.bound_s)} | ${over(b.column_s)} | ${ratio(single())} | ${ratio(single('stepped'))} | ${ratio(single('pyramid'))} | ${ratio(sched)} | ${r.states} | ${cpu} |`);
  }
}
