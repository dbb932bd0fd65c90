import { lowerBound } from '../bounds.ts';
import type { MotionLog, PlanHeader, RobotStart } from '../planfile.ts';
import { sequenceOf, type SequenceName } from '../sequence.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import type { BuildSpec } from '../spec.ts';
import { MOVE_TYPES } from '../../robot/primitives.ts';
import { defaultLayout, MAX_DEFAULT_STATIONS, placeRobots } from './layout.ts';
import { scheduleMulti, type MultiResult, type MultiStatus, type Strategy } from './scheduler.ts';

/**
 * Candidate voxels per placement: a schedule starts with the first count and carries on from where it gets
 * stuck with the next (MultiInput.candidates); a schedule stuck with all of them is made again from nothing
 * starting with the next count ([8, 2, 4], then [2, 4, 8]).
 */
const CANDIDATES = [4, 8, 2];
/**
 * Largest build (voxels) the default plan schedules in every build order of its portfolio (the stepped
 * front, algorithm 2's ranks and, with stations on all four sides, the stepped pyramid), keeping the
 * best: over the 32 cubes of tests/multi/cube-matrix.test.ts the stepped front and the ranks gave
 * 2.056× the bound (geometric mean) together against 2.076× and 2.192× alone, 2.051× with the pyramid
 * (at 10³ 2.005× → 1.993×; it wins 10³ with 2 robots at 4 stations, 1.656× → 1.538×); 10³ plans in a
 * few seconds, so three times is cheap there.
 */
const PORTFOLIO_MAX_VOXELS = 5_000;
/**
 * Builds above PORTFOLIO_MAX_VOXELS with stations on four sides, up to this many robots and voxels, are
 * planned in the stepped pyramid first: the cases measured (25³ with 1, 2 and 4 robots: 1.659×, 1.653×
 * and 1.668× the bound against 1.80×, 1.81× and 1.848× on the stepped front; 4 robots no slower to
 * plan); with 8 robots at 10³ the pyramid was the longer schedule (2.15× against 1.98×), and 16 robots
 * or 50³ were not tried.
 */
const PYRAMID_MAX_ROBOTS = 4, PYRAMID_MAX_VOXELS = 25 ** 3;

/** Whether schedule a beats b: complete first, then the shorter makespan, then more voxels placed. */
function better(a: MultiResult, b: MultiResult): boolean {
  const ac = a.status === 'complete', bc = b.status === 'complete';
  if (ac !== bc) return ac;
  return ac ? a.makespanS < b.makespanS : a.placed > b.placed;
}

export interface MultiOptions {
  robots: number;
  /**
   * Number of default stations (1–4, on seed pads around the structure, see `defaultLayout`); when
   * absent, the spec's own seed and stations are used if it has stations, else 1 default station.
   */
  stations?: number;
  strategy?: Strategy;
  /**
   * Build order (sequence.ts): 'stepped' (ranks of a stepped front), 'pyramid' (a stepped pyramid with
   * two-high risers), 'rank' (algorithm 2's ranks, the paper's) or 'manhattan' (algorithm 1: one group
   * per layer, any voxel of it in any order). Default: on builds up to PORTFOLIO_MAX_VOXELS the stepped
   * front, the ranks and (stations on four sides) the pyramid, keeping the best schedule; above, the
   * pyramid (four sides, up to PYRAMID_MAX_ROBOTS robots and PYRAMID_MAX_VOXELS voxels; the stepped
   * front when it gets stuck) or the stepped front (the report's `sequence` says which).
   */
  sequence?: SequenceName;
  timing?: TimingTable;
  /**
   * When the structure's own seed has no room for every robot: false (default) throws a RangeError
   * naming the room there is; true lays out default pads instead (the report's `layout` says so).
   */
  padsWhenSeedTooSmall?: boolean;
  /** Wall-clock budget for the whole plan, ms (default 60 000). */
  maxMs?: number;
  /** Node expansions per path search (default 200 000). */
  maxExpansions?: number;
  now?: () => number;
}

/** Summary of a multi-robot plan; times in seconds unless named. */
export interface MultiReport {
  status: MultiStatus;
  reason: string;
  strategy: Strategy;
  /** The build order the groups come from (MultiOptions.sequence). */
  sequence: SequenceName;
  /** Where the robots start: 'structure seed', or 'default pads' (and why). */
  layout: string;
  voxels: number;
  placed: number;
  robots: number;
  /** Robots that build (the others stay at their starts): fewer than `robots` when only that completed. */
  active_robots: number;
  stations: number;
  makespan_s: number;
  build_time_min: number;
  total_motions: number;
  lower_bound_s: number;
  /** makespan_s / lower_bound_s (Infinity when the bound is 0). */
  ratio_to_lower_bound: number;
  /** The column bound (bounds.ts, Bound.column_s; never below lower_bound_s) and makespan_s over it. */
  lower_bound_column_s: number;
  ratio_to_column_bound: number;
  searches: number;
  expansions: number;
  planning_ms: number;
}

export interface MultiPlan {
  header: PlanHeader; log: MotionLog; report: MultiReport;
  /** The state reached: each robot's pose at the end of its plan and whether it still carries a voxel. */
  robots: MultiResult['robots'];
}

/**
 * Plans a build with several robots: layout (the spec's seed and stations, or default pads), build
 * groups from the ranks of a build order (sequence.ts; MultiOptions.sequence), then the space-time
 * scheduler (carrying on with other candidate counts when a schedule gets stuck, else again from
 * nothing; and in a second build order by default; on small builds that none completes, in the stepped pyramid last and then with fewer robots building, `report.active_robots`; searches, expansions and planning time count every schedule made). Never throws for a structure it cannot finish: the report's status and reason say
 * where it stopped, and the plan up to there is valid. Throws RangeError for malformed input (no robots, more than 4 default stations) and for
 * a seed without room for every robot unless `padsWhenSeedTooSmall`.
 */
export function planMulti(spec: BuildSpec, opts: MultiOptions): MultiPlan {
  const R = opts.robots;
  if (!Number.isInteger(R) || R < 1) throw new RangeError(`robots must be a whole number ≥ 1, got ${R}`);
  let seed = spec.seed, stations = spec.stations;
  let robots: RobotStart[];
  let layout = 'structure seed';
  if (opts.stations !== undefined || spec.stations.length === 0) {
    const lay = defaultLayout(spec.target, opts.stations ?? 1, R);
    seed = lay.seed; stations = lay.stations; robots = lay.robots;
    layout = 'default pads';
  } else {
    const placed = placeRobots(seed, spec.target, stations, R, spec.gravity);
    if (typeof placed === 'string' && !opts.padsWhenSeedTooSmall) {
      throw new RangeError(`${placed}; use default station pads (--stations N) for room for every robot`);
    }
    if (typeof placed === 'string') {
      // The structure's own seed is too small (the default three-voxel rows hold one robot each):
      // lay out as many default pads as it has stations, each with room for its robots.
      const lay = defaultLayout(spec.target, Math.min(MAX_DEFAULT_STATIONS, stations.length), R);
      seed = lay.seed; stations = lay.stations; robots = lay.robots;
      layout = `default pads (${placed})`;
    } else robots = placed;
  }
  const timing = opts.timing ?? {};
  const now = opts.now ?? (() => performance.now());
  const startMs = now(), endMs = startMs + (opts.maxMs ?? 60_000);
  // The build orders to schedule: the one asked for; by default, on builds small enough to plan several
  // times, the portfolio, keeping the shortest complete schedule; above that the pyramid where it was
  // measured to pay (PYRAMID_MAX_ROBOTS), with the stepped front only when it gets stuck; else the
  // stepped front.
  const N = spec.target.length, small = N <= PORTFOLIO_MAX_VOXELS, allSides = stations.length >= 4;
  const orders: SequenceName[] = opts.sequence ? [opts.sequence]
    : small ? (allSides ? ['stepped', 'rank', 'pyramid'] : ['stepped', 'rank'])
      : allSides && R <= PYRAMID_MAX_ROBOTS && N <= PYRAMID_MAX_VOXELS ? ['pyramid', 'stepped'] : ['stepped'];
  // On small builds with stations on fewer sides, the stepped pyramid only when neither order completes:
  // pyramid:9 at one station completes in it (its two-high risers leave other ways up), in neither other.
  const lastOrders: SequenceName[] = small && !opts.sequence && !allSides ? [...orders, 'pyramid'] : orders;
  let best: { res: MultiResult; sequence: SequenceName; stuck: number; active: number } | null = null, searches = 0, expansions = 0;
  // Small builds that no order completes with every robot are planned again with fewer robots building
  // (the others stay parked at their starts): where the front is small, robots that cannot help wall in
  // the few placements left (pyramid:8's last 4×4 voxels with 4 or 8 robots). Halving, down to one.
  const actives = [R];
  if (small) for (let a = Math.ceil(R / 2); a < actives[actives.length - 1]; a = Math.max(1, Math.ceil(a / 2))) actives.push(a);
  for (const active of actives) {
    if (best && (best.res.status === 'complete' || best.res.status === 'deadline')) break;
    for (const sequence of lastOrders) {
      if (!orders.includes(sequence) && best?.res.status === 'complete') break;
      const seq = sequenceOf(sequence, { target: spec.target, seed, pickup: stations[0].supply, pickups: stations.map((s) => s.supply), gravity: spec.gravity });
      // Algorithm 1 has no ranks: its layers are the groups. A stuck cell (layer −1) is in no group either
      // way; the scheduler then stops with the reason below.
      const groups = seq.rank ?? seq.layer;
      // Which voxels a robot may take is decided greedily, one placement at a time, and the access rules
      // cannot foresee every combination of the robots' positions. When a schedule gets stuck it first
      // carries on from the state reached with another number of candidate voxels per placement (which
      // changes the order the rest goes in): that keeps what was planned, minutes of it at 50³. A state
      // where no count helps (on small shapes nearly always: a gap sealed long before, see
      // docs/multi-robot.md) is left for a schedule made again from nothing with another count first,
      // within the same time budget. The first that completes counts; else the one that placed most.
      let res!: MultiResult;
      for (let first = 0; first < CANDIDATES.length; first++) {
        const next = scheduleMulti({
          target: spec.target, seed, stations, robots, gravity: spec.gravity, groups, pitch_mm: spec.pitch_mm,
          timing, strategy: opts.strategy, candidates: [...CANDIDATES.slice(first), ...CANDIDATES.slice(0, first)], active,
          maxMs: endMs - now(), maxExpansions: opts.maxExpansions, now,
        });
        searches += next.searches; expansions += next.expansions;
        if (!res || better(next, res)) res = next;
        if (next.status === 'complete' || next.status === 'deadline') break;
      }
      if (!best || better(res, best.res)) best = { res, sequence, stuck: seq.status === 'stuck' ? seq.stuck.length : 0, active };
      if (res.status === 'deadline' || (!small && res.status === 'complete')) break;
    }
  }
  const { res, sequence, stuck, active } = best!;
  const moveS = Math.min(...MOVE_TYPES.map((t) => timing[t] ?? DEFAULT_MOTION_S));
  const bound = lowerBound({
    target: spec.target, seed, supplies: stations.map((s) => s.supply), gravity: spec.gravity, robots: R, starts: robots.map((r) => r.start),
    moveS, pickS: timing.pick ?? DEFAULT_MOTION_S, placeS: timing.place ?? DEFAULT_MOTION_S,
  });
  let reason = stuck > 0 && res.status !== 'complete'
    ? `${res.reason}; ${stuck} target cells have no rank (unsupported or disconnected)` : res.reason;
  if (res.status !== 'complete' && actives.length > 1) reason += `; tried with ${actives.join(', ')} robots building in turn`;
  const report: MultiReport = {
    status: res.status, reason, strategy: opts.strategy ?? 'sipp', sequence, layout,
    voxels: spec.target.length, placed: res.placed, robots: R, active_robots: active, stations: stations.length,
    makespan_s: res.makespanS, build_time_min: res.makespanS / 60, total_motions: res.log.length,
    lower_bound_s: bound.bound_s,
    ratio_to_lower_bound: bound.bound_s > 0 ? res.makespanS / bound.bound_s : Infinity,
    lower_bound_column_s: bound.column_s, ratio_to_column_bound: bound.column_s > 0 ? res.makespanS / bound.column_s : Infinity,
    searches, expansions, planning_ms: now() - startMs,
  };
  res.header.stats = { ...res.header.stats, lower_bound_s: bound.bound_s, ratio_to_lower_bound: report.ratio_to_lower_bound, status: res.status, sequence };
  return { header: res.header, log: res.log, report, robots: res.robots };
}
