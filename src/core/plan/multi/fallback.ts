import type { Vec3 } from '../../lattice/faces.ts';
import { ArgKind, planDocOf, type PlanHeader, type RobotStart, type Station } from '../planfile.ts';
import { simulateSingle, type TimingTable } from '../simulate.ts';
import { formatProblem, verifyPlan } from '../verify.ts';
import type { ProgressMeter } from '../progress.ts';
import type { SequenceName } from '../sequence.ts';
import type { MultiResult } from './scheduler.ts';

/**
 * Largest build (voxels) planMulti's fallbacks are tried on (finishMulti): the single-robot planner's
 * backtracking stops there too (simulate.ts, BACKTRACK_MAX_VOXELS), and one robot alone on a larger
 * build would take many times what its robots together could.
 */
export const FALLBACK_MAX_VOXELS = 400;

/**
 * Most robots whose starts the fallback builds from, in turn: one per station of the default layouts
 * (layout.ts puts the first robots on different pads); more robots on the same pads start nearly alike.
 */
const FALLBACK_MAX_STARTS = 4;

/** A build as the fallback sees it (plan.ts's Build without the scheduler's extras). */
export interface FallbackBuild {
  target: readonly Vec3[]; seed: readonly Vec3[]; stations: readonly Station[]; robots: readonly RobotStart[];
  gravity: boolean; pitch_mm: number;
}

/** What the fallback gave: a complete schedule (one robot building, the others at their starts), or why not. */
export type Fallback =
  | { res: MultiResult; builder: number; sequence: string }
  | { res: null; why: string };

/**
 * One robot builds the whole design with the single-robot planner (simulateSingle: its orders,
 * lookahead and bounded backtracking, from that robot's start) while every other robot stays at its
 * start: for when every schedule of the multi-robot scheduler stopped stuck (its greedy choice per
 * placement seals gaps that the single planner's backtracking gets round; docs/multi-robot.md, "When
 * every schedule deadlocks"). The single planner knows nothing of the other robots, so the plan is
 * checked by the verifier with them standing where they start (a walk or sweep through one of them
 * breaks contract rule 3 or 5) and, when it fails, made again from the next robot's start. Within
 * `endMs` of `now`'s clock, in the build order asked for (the single planner's default when none);
 * null with a one-line reason when no robot's plan completes and passes.
 */
export function oneRobotFallback(b: FallbackBuild, o: { timing: TimingTable; sequence?: SequenceName }, endMs: number, now: () => number, meter: ProgressMeter): Fallback {
  const spec = { pitch_mm: b.pitch_mm, gravity: b.gravity, target: b.target.map((c): Vec3 => [c[0], c[1], c[2]]), seed: b.seed.map((c): Vec3 => [c[0], c[1], c[2]]), stations: b.stations.slice() };
  const whys: string[] = [];
  // The robots' starts in turn (the first FALLBACK_MAX_STARTS), each with all the time left: an even
  // share left the backtracking too little on the fuzz's designs (bench/stuck-fuzz.bench.ts: 27 of 40
  // complete at 4 robots × 4 stations against 25), and the first start is the one that usually builds.
  const starts = Math.min(b.robots.length, FALLBACK_MAX_STARTS);
  for (let r = 0; r < starts; r++) {
    const start = b.robots[r].start;
    const left = endMs - now();
    if (!(left > 0)) { whys.push('no time left'); break; }
    meter.expect(b.target.length);
    meter.begin(`one robot (${b.robots[r].id}), single-robot planner`, b.target.length);
    const sim = simulateSingle(spec, { start, timing: o.timing, sequence: o.sequence, maxMs: left, now });
    meter.placed(sim.report.placed);
    meter.end();
    if (sim.status !== 'ok') {
      whys.push(`${b.robots[r].id}: ${sim.status} at ${sim.report.placed} of ${b.target.length}`);
      // Out of time, or no plan from anywhere: the next start would fare no better.
      if (sim.status === 'limit' || (sim.status === 'unbuildable' && b.robots.length === 1)) break;
      continue;
    }
    const log = sim.log;
    let end = start;
    for (let i = 0; i < log.length; i++) {
      log.robot[i] = r;
      if (log.kind[i] === ArgKind.Pose) end = log.unpackPose(log.arg[i]);
    }
    const header: PlanHeader = { ...sim.header, robots: b.robots.map((q) => ({ id: q.id, start: q.start })) };
    const verdict = verifyPlan(planDocOf(header, log), { maxProblems: 1 });
    if (!verdict.ok) { whys.push(`${b.robots[r].id}: its plan runs into a robot left at its start (${formatProblem(verdict.problems[0])})`); continue; }
    const makespanS = sim.report.makespan_s;
    const res: MultiResult = {
      status: 'complete', reason: '', header, log, placed: sim.report.placed, advancedAt: [], makespanS,
      searches: sim.report.paths, expansions: sim.report.expansions, planningMs: sim.report.planning_ms,
      robots: b.robots.map((q, k) => ({ id: q.id, pose: k === r ? end : q.start, carrying: false, freeS: k === r ? makespanS : 0 })),
    };
    return { res, builder: r, sequence: sim.report.sequence };
  }
  return { res: null, why: whys.join('; ') };
}
