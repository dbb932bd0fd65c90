import { lowerBound } from '../bounds.ts';
import type { MotionLog, PlanHeader, RobotStart } from '../planfile.ts';
import { sequenceOf, type SequenceName } from '../sequence.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import type { BuildSpec } from '../spec.ts';
import { MOVE_TYPES } from '../../robot/primitives.ts';
import { defaultLayout, MAX_DEFAULT_STATIONS, placeRobots } from './layout.ts';
import { scheduleMulti, type MultiResult, type MultiStatus, type Strategy } from './scheduler.ts';

/** Candidate voxels per placement tried by successive schedules of one plan (see planMulti). */
const CANDIDATES = [4, 8, 2];

export interface MultiOptions {
  robots: number;
  /**
   * Number of default stations (1–4, on seed pads around the structure, see `defaultLayout`); when
   * absent, the spec's own seed and stations are used if it has stations, else 1 default station.
   */
  stations?: number;
  strategy?: Strategy;
  /**
   * Build order (sequence.ts): 'stepped' (default: ranks of a stepped front), 'rank' (algorithm 2's
   * ranks, the paper's) or 'manhattan' (algorithm 1: one group per layer, any voxel of it in any order).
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
  stations: number;
  makespan_s: number;
  build_time_min: number;
  total_motions: number;
  lower_bound_s: number;
  /** makespan_s / lower_bound_s (Infinity when the bound is 0). */
  ratio_to_lower_bound: number;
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
 * groups from the ranks of a build order (sequence.ts: the stepped front by default), then the space-time scheduler (again with other
 * candidate counts when a schedule gets stuck; searches, expansions and planning time count every
 * schedule made). Never throws for a structure it cannot finish: the report's status and reason say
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
  const sequence = opts.sequence ?? 'stepped';
  const seq = sequenceOf(sequence, { target: spec.target, seed, pickup: stations[0].supply, gravity: spec.gravity });
  // Algorithm 1 has no ranks: its layers are the groups. A stuck cell (layer −1) is in no group either
  // way; the scheduler then stops with the reason below.
  const groups = seq.rank ?? seq.layer;
  const timing = opts.timing ?? {};
  // Which voxels a robot may take is decided greedily, one placement at a time, and the access rules
  // cannot foresee every combination of the robots' positions: when a schedule gets stuck, schedule
  // again with a different number of candidate voxels per placement (which changes the order the
  // voxels go in), within the same time budget. The first that completes wins; else the last one's state.
  const now = opts.now ?? (() => performance.now());
  const startMs = now(), endMs = startMs + (opts.maxMs ?? 60_000);
  let res!: MultiResult, searches = 0, expansions = 0;
  for (const candidates of CANDIDATES) {
    res = scheduleMulti({
      target: spec.target, seed, stations, robots, gravity: spec.gravity, groups, pitch_mm: spec.pitch_mm,
      timing, strategy: opts.strategy, candidates, maxMs: endMs - now(), maxExpansions: opts.maxExpansions, now,
    });
    searches += res.searches; expansions += res.expansions;
    if (res.status === 'complete' || res.status === 'deadline') break;
  }
  const moveS = Math.min(...MOVE_TYPES.map((t) => timing[t] ?? DEFAULT_MOTION_S));
  const bound = lowerBound({
    target: spec.target, seed, supplies: stations.map((s) => s.supply), gravity: spec.gravity, robots: R, starts: robots.map((r) => r.start),
    moveS, pickS: timing.pick ?? DEFAULT_MOTION_S, placeS: timing.place ?? DEFAULT_MOTION_S,
  });
  const reason = seq.status === 'stuck' && res.status !== 'complete'
    ? `${res.reason}; ${seq.stuck.length} target cells have no rank (unsupported or disconnected)` : res.reason;
  const report: MultiReport = {
    status: res.status, reason, strategy: opts.strategy ?? 'sipp', sequence, layout,
    voxels: spec.target.length, placed: res.placed, robots: R, stations: stations.length,
    makespan_s: res.makespanS, build_time_min: res.makespanS / 60, total_motions: res.log.length,
    lower_bound_s: bound.bound_s,
    ratio_to_lower_bound: bound.bound_s > 0 ? res.makespanS / bound.bound_s : Infinity,
    searches, expansions, planning_ms: now() - startMs,
  };
  res.header.stats = { ...res.header.stats, lower_bound_s: bound.bound_s, ratio_to_lower_bound: report.ratio_to_lower_bound, status: res.status };
  return { header: res.header, log: res.log, report, robots: res.robots };
}
