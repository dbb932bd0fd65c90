import type { Vec3 } from '../../lattice/faces.ts';
import { boundsOf, type Bounds } from '../../lattice/grid.ts';
import { countingBound, lowerBound } from '../bounds.ts';
import { checkBuildability, growthProblems, reachProblems, type BuildProblem } from '../buildability.ts';
import { ArgKind, MotionLog, PLAN_FORMAT, PLAN_VERSION, type PlanHeader, type RobotStart, type Station } from '../planfile.ts';
import { SEQUENCES, sequenceOf, type Sequence, type SequenceName } from '../sequence.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import { manhattan, type BuildSpec } from '../spec.ts';
import { MOVE_TYPES } from '../../robot/primitives.ts';
import { bodyCells } from '../../robot/pose.ts';
import { FALLBACK_MAX_VOXELS, oneRobotFallback } from './fallback.ts';
import { chooseLayout } from './layout.ts';
import { scheduleMulti, type MultiResult, type MultiStatus, type Strategy } from './scheduler.ts';
import { mergeLogs, regionAt, splitBuild, stationCrews, type LogData, type Partition } from './split.ts';
import { ProgressMeter, type ProgressHook } from '../progress.ts';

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
   * naming the room there is; true lays out default pads instead, one per station (the report's `layout`
   * says so), and still throws for more stations than pads (4).
   */
  padsWhenSeedTooSmall?: boolean;
  /** Wall-clock budget for the whole plan, ms (default 60 000). */
  maxMs?: number;
  /** Node expansions per path search (default 200 000). */
  maxExpansions?: number;
  now?: () => number;
  /**
   * Split the build among its stations (split.ts): true or false forces it (a build that cannot be
   * split is planned whole, the report's `split` says why); by default only from SPLIT_MIN_VOXELS voxels
   * with two to four stations and SPLIT_MIN_ROBOTS_PER_STATION robots per station.
   */
  split?: boolean;
  /**
   * Progress (progress.ts): voxels placed over voxels × the schedules made. Expected up front: every
   * build order of the portfolio on builds up to PORTFOLIO_MAX_VOXELS, else the first order; a
   * schedule made again (another candidate count, a fallback order, fewer robots building) adds to the
   * total when it starts. A split build sums its regions. At most every PROGRESS_INTERVAL_MS while
   * placing. Never required.
   */
  onProgress?: ProgressHook;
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
  /** Whether the build was split among its stations: 'N regions' (and what happened), or 'no (why)'. */
  split: string;
  voxels: number;
  placed: number;
  robots: number;
  /**
   * Robots that build (the others stay at their starts, with no motions): fewer than `robots` when more
   * cannot work at the stations (stationCrews, split.ts) or when only fewer completed.
   */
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
  /**
   * Set when every schedule of a small build stopped stuck and a fallback completed it (finishMulti):
   * the portfolio again with placed voxels as ways back, one robot alone in the single-robot planner's
   * order (fallback.ts), or every robot in that order; which, and how the schedules had stopped.
   */
  fallback?: string;
  /**
   * A split build's regions: station, robots, voxels, placed, status, why it stopped ('' when complete),
   * build order, makespan (s) and planning time (ms) of each.
   */
  regions?: { station: string; robots: number; voxels: number; placed: number; status: MultiStatus; reason: string; sequence: SequenceName; makespan_s: number; planning_ms: number }[];
}

export interface MultiPlan {
  header: PlanHeader; log: MotionLog; report: MultiReport;
  /** The state reached: each robot's pose at the end of its plan and whether it still carries a voxel. */
  robots: MultiResult['robots'];
}

/**
 * Builds split among their stations by default (split.ts): two to SPLIT_MAX_STATIONS stations, at
 * least SPLIT_MIN_VOXELS voxels and SPLIT_MIN_ROBOTS_PER_STATION robots per station. Measured on cubes
 * (bench/multi.bench.ts, split against whole, makespan / bound and planning CPU). Four stations: 16
 * robots at 20³ 2.29× / 18 s (2.36× / 25 s with the pinwheel) against 2.60× / 39 s, at 25³ 2.37× / 45 s
 * against 2.50× / 99 s, and at 50³ only the split finishes in 10 minutes; but 16 robots at 10³ 3.77×
 * against 3.31×, 8 robots at 25³ 2.17× against 1.91×, 4 robots at 25³ 2.06× against 1.67×. Two
 * stations at 25³: 8 robots 2.11× / 33 s against 2.28× / 71 s, 16 robots 3.26× / 61 s against 3.68× /
 * 142 s. Three stations at 25³, with cuts balanced by the station's queue too (split.ts,
 * STATION_PER_VOXEL): 12 robots 2.31× / 41 s against 2.40× / 89 s (at 20³ 2.51× / 35 s against
 * 2.46× / 36 s), 16 robots 2.86× / 58 s against
 * 2.87× / 161 s (the strips before: 3.52×); 8 robots (not split by default) 2.10× against 2.09×. At
 * 50³ with 16 robots at two and three stations neither finished in 10 minutes on a loaded machine
 * (split, before the queue: 34 295 and 29 698 of 125 000 voxels). Above four stations (structure files
 * only) not measured. docs/multi-robot.md, "Splitting the build among stations".
 */
const SPLIT_MIN_VOXELS = 20 ** 3, SPLIT_MIN_ROBOTS_PER_STATION = 4, SPLIT_MAX_STATIONS = 4;
/**
 * The build order of a region when none is asked for: the stepped front alone, with its ramp down to
 * the region's one pad (algorithm 2's ranks gave 2.62× a 25³ region's bound against 2.09×, and 3.36–3.44×
 * against 3.15–3.22× for 10³'s regions with 4 robots each; the portfolio would plan small regions twice).
 */
const REGION_SEQUENCE: SequenceName = 'stepped';

/** A build as the scheduler sees it: cells, layout and the columns its robots must keep out of. */
interface Build {
  target: readonly Vec3[]; seed: readonly Vec3[]; stations: readonly Station[]; robots: readonly RobotStart[];
  gravity: boolean; pitch_mm: number; keepOut?: (x: number, y: number) => boolean;
  /** Cells BLOCKED for the scheduler (MultiInput.obstacles): the robots that do not build, the seed left out (crewBuild). */
  obstacles?: readonly Vec3[];
}
/** How to schedule: the MultiOptions that reach the scheduler. */
export type Scheduling = Pick<MultiOptions, 'sequence' | 'strategy' | 'maxExpansions'> & {
  timing: TimingTable;
  /** MultiInput.wayBackOverPlaced: only when planMulti schedules a stuck small build again (finishMulti). */
  wayBackOverPlaced?: boolean;
};

/** The best schedule of a build over its build orders, and what making them all cost. */
interface Scheduled {
  res: MultiResult; sequence: SequenceName; stuck: number; searches: number; expansions: number;
  /** Robots that built in the schedule kept, and the counts tried (MultiReport.active_robots). */
  active: number; actives: number[];
}

/**
 * Schedules a build in the build orders MultiOptions.sequence describes, within the clock's `endMs`, and
 * keeps the best schedule.
 */
function scheduleOrders(whole: Build, o: Scheduling, endMs: number, now: () => number, meter: ProgressMeter): Scheduled {
  // Robots beyond what can work are left out of the scheduler's world altogether (crewOf).
  const crew = crewOf(whole);
  const b = crew ? crewBuild(whole, crew) : whole;
  const R = b.robots.length;
  // The build orders to schedule: the one asked for; by default, on builds small enough to plan several
  // times, the portfolio, keeping the shortest complete schedule; above that the pyramid where it was
  // measured to pay (PYRAMID_MAX_ROBOTS), with the stepped front only when it gets stuck; else the
  // stepped front.
  const N = b.target.length, small = N <= PORTFOLIO_MAX_VOXELS, allSides = b.stations.length >= 4;
  const orders: SequenceName[] = o.sequence ? [o.sequence]
    : small ? (allSides ? ['stepped', 'rank', 'pyramid'] : ['stepped', 'rank'])
      : allSides && R <= PYRAMID_MAX_ROBOTS && N <= PYRAMID_MAX_VOXELS ? ['pyramid', 'stepped'] : ['stepped'];
  // On small builds with stations on fewer sides, the stepped pyramid only when neither order completes:
  // pyramid:9 at one station completes in it (its two-high risers leave other ways up), in neither other.
  const lastOrders: SequenceName[] = small && !o.sequence && !allSides ? [...orders, 'pyramid'] : orders;
  // Small builds plan every order; larger ones stop at the first that completes.
  // The pyramid with stations on four sides runs in lanes (Sequence.lane: each station's jumps wait only for
  // its own); small builds also schedule it without them and keep the better (pyramid:8 with 4 robots at
  // 4 stations: 1.96× the bound without, 3.16× with; docs/multi-robot.md).
  const laneVariants = (seq: Sequence): boolean[] => (allSides && seq.lane ? (small ? [true, false] : [true]) : [false]);
  meter.expect(N, small ? orders.length + (allSides && orders.includes('pyramid') ? 1 : 0) : 1);
  let best: { res: MultiResult; sequence: SequenceName; stuck: number; active: number } | null = null, searches = 0, expansions = 0;
  /**
   * Schedules the build with the first `active` robots building (the others left out as crewBuild
   * does), in each build order in turn; the best of them.
   */
  const withActive = (active: number): MultiResult => {
    let mine: MultiResult | null = null;
    actives.push(active);
    const firsts = active < R ? [...Array(active).keys()] : null;
    const sub = firsts ? crewBuild(b, firsts) : b;
    orders: for (const sequence of lastOrders) {
      if (!orders.includes(sequence) && mine?.status === 'complete') break;
      const seq = sequenceOf(sequence, { target: b.target, seed: b.seed, pickup: b.stations[0].supply, pickups: b.stations.map((s) => s.supply), gravity: b.gravity });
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
      const variants = laneVariants(seq);
      for (const laned of variants) {
        let res!: MultiResult;
        for (let first = 0; first < CANDIDATES.length; first++) {
          meter.begin(variants.length > 1 && !laned ? `${sequence} without lanes` : sequence, N);
          const next = scheduleMulti({
            target: sub.target, seed: sub.seed, stations: sub.stations, robots: sub.robots, gravity: sub.gravity, groups, lanes: laned ? seq.lane : undefined, pitch_mm: sub.pitch_mm,
            timing: o.timing, strategy: o.strategy, candidates: [...CANDIDATES.slice(first), ...CANDIDATES.slice(0, first)],
            maxMs: endMs - now(), maxExpansions: o.maxExpansions, now, keepOut: sub.keepOut, obstacles: sub.obstacles, wayBackOverPlaced: o.wayBackOverPlaced,
            onPlaced: (n) => meter.placed(n), onSearched: (e) => meter.searched(e),
          });
          meter.end();
          if (firsts) restoreCrew(b, firsts, next);
          searches += next.searches; expansions += next.expansions;
          if (!res || better(next, res)) res = next;
          if (next.status === 'complete' || next.status === 'deadline') break;
        }
        if (!mine || better(res, mine)) mine = res;
        if (!best || better(res, best.res)) best = { res, sequence, stuck: seq.status === 'stuck' ? seq.stuck.length : 0, active };
        if (res.status === 'deadline' || (!small && res.status === 'complete')) break orders;
      }
    }
    return mine!;
  };
  // Small builds that no order completes with every robot are planned again with fewer robots building
  // (the others stay at their starts): where the front is small, robots that cannot help wall in
  // the few placements left (pyramid:8's last 4×4 voxels in the stepped front with 4 robots). Halving
  // down to one until a count completes, then halving the gap to the smallest count that did not, for
  // the most robots that complete (more share the walking; the shortest complete schedule is kept).
  const actives: number[] = [];
  let got = withActive(R);
  // Not when scheduling again with placed voxels as ways back (finishMulti): fewer robots were tried in the first pass.
  if (small && !o.wayBackOverPlaced && got.status !== 'complete' && got.status !== 'deadline') {
    let fail = R, ok = 0;
    for (let a = Math.ceil(R / 2); a < fail; a = Math.max(1, Math.ceil(a / 2))) {
      got = withActive(a);
      if (got.status === 'complete') ok = a;
      if (got.status === 'complete' || got.status === 'deadline') break;
      fail = a;
    }
    while (ok > 0 && fail - ok > 1 && got.status !== 'deadline') {
      const a = Math.floor((ok + fail) / 2);
      got = withActive(a);
      if (got.status === 'complete') ok = a; else fail = a;
    }
  }
  if (crew) restoreCrew(whole, crew, best!.res);
  return { ...best!, searches, expansions, actives };
}

/**
 * The robots that build (indices into b.robots, in order), or null when every robot does (no more
 * robots than the stations can serve together): at each station the robots nearest its supply (each robot counted at its nearest station, Manhattan from its
 * back foot; ties by index), as many as `stationCrews` says can work there (split.ts); a robot within a
 * cell of the target's bounding box always builds (it may stand where a voxel goes). The others stay
 * at their starts for the whole plan: with 1 024 robots on a 3³ cube they all used to walk in from a
 * pad 2 051 cells long and queue at its one station (more than 2 minutes of planning for 24 of 27
 * voxels, 381× the bound).
 */
function crewOf(b: Build): number[] | null {
  const caps = stationCrews(b.target, b.stations);
  // Robots pick at any station, and on small shapes a pad's robots can stand nearer another pad's
  // supply (a 3-wide plate's −y pad is nearer +x's supply): while the stations together can serve
  // every robot, all build.
  if (b.robots.length <= caps.reduce((a, c) => a + c, 0)) return null;
  const box = boundsOf(b.target)!;
  const inside = (c: Vec3) => nearBox(box, c, 1);
  const dist = (r: number, s: number) => manhattan(b.robots[r].start.back.cell, b.stations[s].supply);
  const at: number[][] = b.stations.map(() => []);
  const builds = new Uint8Array(b.robots.length);
  b.robots.forEach((r, i) => {
    if (inside(r.start.back.cell) || inside(r.start.front.cell)) { builds[i] = 1; return; }
    let s = 0;
    for (let t = 1; t < b.stations.length; t++) if (dist(i, t) < dist(i, s)) s = t;
    at[s].push(i);
  });
  at.forEach((rs, s) => { rs.sort((p, q) => dist(p, s) - dist(q, s) || p - q); for (const r of rs.slice(0, caps[s])) builds[r] = 1; });
  const crew = [...builds.keys()].filter((r) => builds[r]);
  return crew.length < b.robots.length ? crew : null;
}

/** Cells a crew build keeps of the seed beyond the bounding box of its target, supplies and builders' feet (room to turn at a pad's end). */
const CREW_SEED_MARGIN = 2;

/**
 * The build as the scheduler sees it with only `crew` building: those robots; the seed within
 * CREW_SEED_MARGIN cells of the bounding box of the target, the supplies and the builders' feet (a
 * pad for 1 024 robots is 2 051 cells long: every flood and field of the scheduler would cover it); the
 * other robots' body cells and the seed left out as obstacles, so no builder ever touches them.
 */
function crewBuild(b: Build, crew: readonly number[]): Build {
  const box = boundsOf([...b.target, ...b.stations.map((s) => s.supply), ...crew.flatMap((r) => [b.robots[r].start.back.cell, b.robots[r].start.front.cell])])!;
  const kept = (c: Vec3) => nearBox(box, c, CREW_SEED_MARGIN);
  const builds = new Set(crew);
  const obstacles = b.seed.filter((c) => !kept(c));
  b.robots.forEach((r, i) => { if (!builds.has(i)) obstacles.push(...bodyCells(r.start)); });
  return { ...b, seed: b.seed.filter(kept), robots: crew.map((r) => b.robots[r]), obstacles: [...(b.obstacles ?? []), ...obstacles] };
}

/** Whether cell c lies within `margin` cells of the box (inclusive). */
function nearBox(box: Bounds, c: Vec3, margin: number): boolean {
  for (let a = 0; a < 3; a++) if (c[a] < box.min[a] - margin || c[a] > box.max[a] + margin) return false;
  return true;
}

/**
 * A crew build's schedule as the whole build's, in place: robot indices of its motions mapped back,
 * the header's seed and robots the whole build's, every robot that did not build at its start.
 */
function restoreCrew(whole: Build, crew: readonly number[], res: MultiResult): void {
  for (let i = 0; i < res.log.length; i++) res.log.robot[i] = crew[res.log.robot[i]];
  res.header.seed = whole.seed.map((c) => [c[0], c[1], c[2]]);
  res.header.robots = whole.robots.map((r) => ({ id: r.id, start: r.start }));
  const end = new Map(res.robots.map((r) => [r.id, r]));
  res.robots = whole.robots.map((r) => end.get(r.id) ?? { id: r.id, pose: r.start, carrying: false, freeS: 0 });
}

/**
 * One region of a split build, as plain data (it crosses to a worker thread): the region's cells, seed,
 * station and robots (with the whole plan's ids), the partition that says which columns are its own
 * (`region`: its station's index in the whole layout), and how to schedule.
 */
export interface RegionJob {
  region: number; partition: Partition;
  /** The region's estimated work (split.ts, Region.work). */
  work: number;
  target: Vec3[]; seed: Vec3[]; stations: Station[]; robots: RobotStart[]; gravity: boolean; pitch_mm: number;
  /** How to schedule the region; always in one build order. */
  scheduling: Scheduling & { sequence: SequenceName };
}

/** What scheduling a region gave (plain data: `log` is a MotionLog's fields). */
export interface RegionResult {
  status: MultiStatus; reason: string; sequence: SequenceName; stuck: number; placed: number; makespanS: number;
  /** Robots that built (MultiReport.active_robots). */
  active: number;
  searches: number; expansions: number; planningMs: number; log: LogData; robots: MultiResult['robots'];
}

/**
 * Schedules one region of a split build within `maxMs` (ms of `now`'s clock), its robots kept inside
 * its columns (MultiInput.keepOut). Never throws for a region it cannot finish; the result says why.
 */
export function planRegion(job: RegionJob, maxMs: number, now: () => number = () => performance.now(), onProgress?: ProgressHook): RegionResult {
  // A region that starts after the shared deadline (regions one after another, the first ones having
  // spent it) would only lay out its build order and world to stop at once.
  if (!(maxMs > 0)) return unplannedRegion(job, 'deadline', 'planning time ran out before the region started');
  const t0 = now();
  const { partition, region } = job;
  const meter = new ProgressMeter(onProgress, job.target.length, now);
  const got = scheduleOrders({ ...job, keepOut: (x, y) => regionAt(partition, x, y) !== region }, job.scheduling, t0 + maxMs, now, meter);
  meter.finish();
  const r = got.res;
  return {
    status: r.status, reason: r.reason, sequence: got.sequence, stuck: got.stuck, placed: r.placed, makespanS: r.makespanS, active: got.active,
    searches: got.searches, expansions: got.expansions, planningMs: now() - t0, log: r.log, robots: r.robots,
  };
}

/** A region's result when it was not planned (`status` and `reason` say why): nothing placed, its robots at their starts. */
export function unplannedRegion(job: RegionJob, status: MultiStatus, reason: string): RegionResult {
  return {
    status, reason, sequence: job.scheduling.sequence, stuck: 0, placed: 0, makespanS: 0, active: 0, searches: 0, expansions: 0, planningMs: 0,
    log: new MotionLog({ ox: 0, oy: 0, oz: 0, nx: 1, ny: 1, nz: 1 }, 1), robots: job.robots.map((r) => ({ id: r.id, pose: r.start, carrying: false, freeS: 0 })),
  };
}

/** A multi-robot plan made ready: the layout, the clock and budget, and the regions when it is split. */
export interface MultiSetup {
  spec: BuildSpec; opts: MultiOptions; layout: string; seed: Vec3[]; stations: Station[]; robots: RobotStart[];
  now: () => number; startMs: number; endMs: number; scheduling: Scheduling;
  /** The regions to plan (one job each), or null when the build is planned whole. */
  jobs: RegionJob[] | null;
  /** Why the build is or is not split (MultiReport.split). */
  split: string;
  /** MultiOptions.onProgress's meter, told of the regions when split (`planRegion`'s reports go to its `part`). */
  meter: ProgressMeter;
}

/**
 * The first half of `planMulti`: validates the options, lays out the build and decides whether to split
 * it among its stations (MultiOptions.split; the jobs go to `planRegion`, here or on worker threads,
 * then to `finishMulti`). Throws as `planMulti` does.
 */
export function prepareMulti(spec: BuildSpec, opts: MultiOptions): MultiSetup {
  const R = opts.robots;
  if (!Number.isInteger(R) || R < 1) throw new RangeError(`robots must be a whole number ≥ 1, got ${R}`);
  const { seed, stations, robots, layout } = chooseLayout(spec, R, opts.stations, opts.padsWhenSeedTooSmall ?? false);
  // The static rules first: a cell no order can reach (e.g. an unconnected area with nothing below) has
  // no build group, and the scheduler must not see it.
  const unbuildable = (problems: BuildProblem[]) => Object.assign(new RangeError(`unbuildable: ${problems.map((p) => `${p.rule}: ${p.message}`).join('; ')}`), { problems });
  const built = checkBuildability({ target: spec.target, seed, stations, gravity: spec.gravity });
  if (!built.ok) throw unbuildable(built.problems);
  const now = opts.now ?? (() => performance.now());
  const startMs = now(), endMs = startMs + (opts.maxMs ?? 60_000);
  // Then the growth rule from where the robots start: cells no robot can place from there (a piece of
  // the design that nothing joins to a robot's pad, a floor nobody can climb from), before any search
  // spends the budget on them; within the budget (cut short, the schedule stops at once for the time).
  const far = growthProblems({ target: spec.target, seed, stations, gravity: spec.gravity }, robots.map((r) => r.start), () => now() > endMs);
  if (far?.length) throw unbuildable(far);
  const scheduling: Scheduling = { sequence: opts.sequence, strategy: opts.strategy, maxExpansions: opts.maxExpansions, timing: opts.timing ?? {} };
  const S = stations.length;
  const wanted = opts.split ?? (S >= 2 && S <= SPLIT_MAX_STATIONS && spec.target.length >= SPLIT_MIN_VOXELS && R >= SPLIT_MIN_ROBOTS_PER_STATION * S);
  let jobs: RegionJob[] | null = null;
  let split = `no (by default only with 2 to ${SPLIT_MAX_STATIONS} stations, ${SPLIT_MIN_VOXELS} voxels and ${SPLIT_MIN_ROBOTS_PER_STATION} robots per station or more)`;
  if (opts.split === false) split = 'no (not asked for)';
  if (wanted) {
    const got = splitBuild({ target: spec.target, seed, stations, robots, gravity: spec.gravity });
    if (typeof got === 'string') split = `no (${got})`;
    else {
      jobs = got.regions.map((g) => ({
        region: g.station, partition: got.partition, work: g.work, target: g.target.map((v) => spec.target[v]), seed: g.seed,
        stations: [stations[g.station]], robots: g.robots.map((r) => robots[r]), gravity: spec.gravity, pitch_mm: spec.pitch_mm,
        scheduling: { ...scheduling, sequence: opts.sequence ?? REGION_SEQUENCE },
      }));
      split = `${jobs.length} regions`;
    }
  }
  const meter = new ProgressMeter(opts.onProgress, spec.target.length, now);
  if (jobs) meter.split(jobs.map((j) => j.target.length));
  return { spec, opts, layout, seed, stations, robots, now, startMs, endMs, scheduling, jobs, split, meter };
}

/**
 * The build scheduled with its robots (its crew, crewOf) in the order of a complete schedule's
 * placements, one voxel a group: the placements stay in that order, the walks and picks overlap (the
 * one-robot fallback's order, fallback.ts). The schedule and how many robots built.
 */
function inOrderOf(whole: Build, done: MultiResult, o: Scheduling, endMs: number, now: () => number, meter: ProgressMeter): { res: MultiResult; active: number } {
  const crew = crewOf(whole);
  const b = crew ? crewBuild(whole, crew) : whole;
  const at = new Map(whole.target.map((c, v) => [c.join(','), v]));
  const groups = new Int32Array(whole.target.length).fill(-1);
  const L = done.log;
  for (let i = 0, k = 0; i < L.length; i++) if (L.kind[i] === ArgKind.Cell) groups[at.get(L.cellAt(L.arg[i]).join(','))!] = k++;
  meter.expect(b.target.length);
  meter.begin('one robot\'s order, every robot', b.target.length);
  const res = scheduleMulti({
    target: b.target, seed: b.seed, stations: b.stations, robots: b.robots, gravity: b.gravity, groups, pitch_mm: b.pitch_mm,
    timing: o.timing, strategy: o.strategy, candidates: [1], maxMs: endMs - now(), maxExpansions: o.maxExpansions, now, obstacles: b.obstacles, wayBackOverPlaced: true,
    onPlaced: (n) => meter.placed(n), onSearched: (e) => meter.searched(e),
  });
  meter.end();
  if (crew) restoreCrew(whole, crew, res);
  return { res, active: b.robots.length };
}

/**
 * The second half of `planMulti`: the whole build scheduled (no regions), or the regions' results merged
 * into one plan; when a region did not complete and time is left, the whole build is scheduled too
 * within the rest of the budget and the better plan kept (the report's `split` says which). Adds the
 * lower bound of the whole build and the report.
 */
export function finishMulti(setup: MultiSetup, results: readonly RegionResult[] | null): MultiPlan {
  const { spec, opts, seed, stations, robots, now, startMs, endMs, scheduling, meter } = setup;
  const whole: Build = { target: spec.target, seed, stations, robots, gravity: spec.gravity, pitch_mm: spec.pitch_mm };
  let got: Scheduled, split = setup.split, regions: MultiReport['regions'];
  if (setup.jobs && results) {
    meter.merge();
    got = mergeRegions(whole, setup.jobs, results);
    regions = setup.jobs.map((j, k) => ({
      station: j.stations[0].id, robots: j.robots.length, voxels: j.target.length, placed: results[k].placed,
      status: results[k].status, reason: results[k].reason, sequence: results[k].sequence, makespan_s: results[k].makespanS, planning_ms: results[k].planningMs,
    }));
    const stuck = results.findIndex((r) => r.status !== 'complete'), failed = results.findIndex((r) => r.status === 'failed');
    // A region whose worker thread failed is not planned again, whole or alone: what ended the thread
    // (memory, a bug) would likely end this one too, and the plan keeps the other regions' work.
    if (failed >= 0) split = `${setup.jobs.length} regions; region ${setup.jobs[failed].stations[0].id} failed (${results[failed].reason})`;
    else if (stuck >= 0 && endMs - now() > 0 && got.res.status !== 'deadline') {
      const j = setup.jobs[stuck];
      const alone = scheduleOrders(whole, scheduling, endMs, now, meter);
      alone.searches += got.searches; alone.expansions += got.expansions;
      const fell = better(alone.res, got.res);
      split = `${setup.jobs.length} regions; region ${j.stations[0].id} ${results[stuck].status}, ${fell ? 'planned whole instead' : 'planning it whole did no better'}`;
      if (fell) got = alone; else { got.searches = alone.searches; got.expansions = alone.expansions; }
    }
  } else got = scheduleOrders(whole, scheduling, endMs, now, meter);
  // Every schedule stopped stuck on a small build (builds the scheduler completes keep their plans):
  // the portfolio again, its access checks letting a placement's own voxel be the way back
  // (MultiInput.wayBackOverPlaced; every robot building), within half the time left; else one robot
  // alone in the single-robot planner's order, the others at their starts (fallback.ts), and then
  // every robot in that order, keeping the shorter.
  let fallback: string | undefined, orderName: string = got.sequence, alone = '';
  if ((got.res.status === 'deadlock' || got.res.status === 'limit') && !setup.jobs && spec.target.length <= FALLBACK_MAX_VOXELS && endMs - now() > 0) {
    const stopped = `the schedules stopped with ${got.res.status} (${got.res.reason})`;
    const count = (more: { searches: number; expansions: number }) => { got.searches += more.searches; got.expansions += more.expansions; };
    const again = scheduleOrders(whole, { ...scheduling, wayBackOverPlaced: true }, now() + (endMs - now()) / 2, now, meter);
    count(again);
    if (again.res.status === 'complete') {
      got = { ...again, searches: got.searches, expansions: got.expansions, actives: got.actives };
      fallback = `scheduled again letting each placement's voxel be the placer's way back: ${stopped}`;
      orderName = `${again.sequence} (placed voxels as ways back)`;
    } else {
      const fb = oneRobotFallback(whole, scheduling, endMs, now, meter);
      if (fb.res) {
        count(fb.res);
        const base = { ...got, sequence: SEQUENCES.find((n) => fb.sequence.startsWith(n)) ?? got.sequence, stuck: 0 };
        got = { ...base, res: fb.res, active: 1 };
        fallback = `${robots[fb.builder].id} built alone in the single-robot planner's order (${fb.sequence}): ${stopped}`;
        orderName = `${fb.sequence}, one robot`;
        const all = robots.length > 1 && endMs - now() > 0 ? inOrderOf(whole, fb.res, scheduling, endMs, now, meter) : null;
        if (all) {
          count(all.res);
          if (all.res.status === 'complete' && all.res.makespanS < fb.res.makespanS) {
            got = { ...got, res: all.res, active: all.active };
            fallback = `every robot in the order ${robots[fb.builder].id} completed alone in the single-robot planner (${fb.sequence}), voxel by voxel: ${stopped}`;
            orderName = `${fb.sequence}, ${all.active} robots in one robot's order`;
          }
        }
      } else alone = `; scheduled again letting placed voxels be ways back: ${again.res.status} at ${again.res.placed} of ${spec.target.length}; one robot alone in the single-robot planner: ${fb.why}`;
    }
  }
  const { res, sequence, stuck, searches, expansions, active, actives } = got;
  const timing = scheduling.timing;
  const R = robots.length;
  const moveS = Math.min(...MOVE_TYPES.map((t) => timing[t] ?? DEFAULT_MOTION_S));
  const pickS = timing.pick ?? DEFAULT_MOTION_S, placeS = timing.place ?? DEFAULT_MOTION_S;
  // Out of time, the pose searches of the bound would overshoot the budget (a flood over every pose):
  // the counting bound instead, said in the reason.
  const counted = res.status === 'deadline' ? countingBound(spec.target.length, R, stations.length, pickS, placeS) : -1;
  if (counted < 0) meter.phase('bound');
  const bound = counted >= 0 ? { bound_s: counted, column_s: counted } : lowerBound({
    target: spec.target, seed, supplies: stations.map((s) => s.supply), gravity: spec.gravity, robots: R, starts: robots.map((r) => r.start),
    moveS, pickS, placeS, onExpanded: (n) => meter.expanded(n),
  });
  let reason = stuck > 0 && res.status !== 'complete'
    ? `${res.reason}; ${stuck} target cells have no rank (unsupported or disconnected)` : res.reason;
  if (counted >= 0) reason += '; lower bound by counting picks and places only (no time left for its pose searches)';
  // The reach rule (buildability.ts), from the bound's searches: cells no plan can place, as one robot's plan says
  // (the growth rule ran before the schedule).
  else if (res.status !== 'complete' && 'unplaceable' in bound) for (const p of reachProblems(spec.target, bound.unplaceable)) reason += `; unbuildable: ${p.message}`;
  if (res.status !== 'complete' && actives.length > 1) reason += `; tried with ${actives.join(', ')} robots building in turn`;
  reason += alone;
  const report: MultiReport = {
    status: res.status, reason, strategy: opts.strategy ?? 'sipp', sequence, layout: setup.layout, split,
    voxels: spec.target.length, placed: res.placed, robots: R, active_robots: active, stations: stations.length,
    makespan_s: res.makespanS, build_time_min: res.makespanS / 60, total_motions: res.log.length,
    lower_bound_s: bound.bound_s,
    ratio_to_lower_bound: bound.bound_s > 0 ? res.makespanS / bound.bound_s : Infinity,
    lower_bound_column_s: bound.column_s, ratio_to_column_bound: bound.column_s > 0 ? res.makespanS / bound.column_s : Infinity,
    searches, expansions, planning_ms: now() - startMs,
    ...(regions ? { regions } : {}), ...(fallback ? { fallback } : {}),
  };
  res.header.stats = {
    ...res.header.stats, lower_bound_s: bound.bound_s, ratio_to_lower_bound: report.ratio_to_lower_bound, status: res.status, sequence: orderName,
    ...(res.status === 'complete' ? {} : { reason }), ...(setup.jobs ? { split } : {}),
  };
  meter.finish();
  return { header: res.header, log: res.log, report, robots: res.robots };
}

/**
 * The regions' schedules as one: motions merged (split.ts), the status of the first region that failed
 * (its worker thread), else of the first that did not complete (with its station in the reason), voxels, searches and expansions summed; the build order
 * is the regions' (all are scheduled in the same one).
 */
function mergeRegions(whole: Build, jobs: readonly RegionJob[], results: readonly RegionResult[]): Scheduled {
  const robotIndex = new Map(whole.robots.map((r, i) => [r.id, i]));
  const stationIndex = new Map(whole.stations.map((s, i) => [s.id, i]));
  const robotOf = jobs.map((j) => j.robots.map((r) => robotIndex.get(r.id)!));
  const stationOf = jobs.map((j) => stationIndex.get(j.stations[0].id)!);
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const { log: { box: b } } of results) {
    const o = [b.ox, b.oy, b.oz], n = [b.nx, b.ny, b.nz];
    for (let a = 0; a < 3; a++) { lo[a] = Math.min(lo[a], o[a]); hi[a] = Math.max(hi[a], o[a] + n[a]); }
  }
  const box = { ox: lo[0], oy: lo[1], oz: lo[2], nx: hi[0] - lo[0], ny: hi[1] - lo[1], nz: hi[2] - lo[2] };
  const log = mergeLogs(results.map((r) => r.log), robotOf, stationOf, box);
  let makespanS = 0;
  for (let i = 0; i < log.length; i++) makespanS = Math.max(makespanS, log.t1(i));
  const failed = results.findIndex((r) => r.status === 'failed');
  const k = failed >= 0 ? failed : results.findIndex((r) => r.status !== 'complete');
  const status = k < 0 ? 'complete' : results[k].status;
  const reason = k < 0 ? '' : `region of station ${jobs[k].stations[0].id}: ${results[k].reason}`;
  const endOf = new Map(results.flatMap((r) => r.robots.map((q) => [q.id, q])));
  const header: PlanHeader = {
    format: PLAN_FORMAT, version: PLAN_VERSION, pitch_mm: whole.pitch_mm, gravity: whole.gravity,
    seed: whole.seed.map((c) => [c[0], c[1], c[2]]), target: whole.target.map((c) => [c[0], c[1], c[2]]),
    stations: whole.stations.map((s) => ({ id: s.id, supply: [s.supply[0], s.supply[1], s.supply[2]] })),
    robots: whole.robots.map((r) => ({ id: r.id, start: r.start })),
    stats: { makespan_s: makespanS, motions: log.length },
  };
  const sum = (f: (r: RegionResult) => number) => results.reduce((a, r) => a + f(r), 0);
  const res: MultiResult = {
    status, reason, header, log, placed: sum((r) => r.placed), advancedAt: [], makespanS,
    searches: sum((r) => r.searches), expansions: sum((r) => r.expansions), planningMs: sum((r) => r.planningMs),
    robots: whole.robots.map((r) => endOf.get(r.id)!),
  };
  return { res, sequence: jobs[0].scheduling.sequence, stuck: sum((r) => r.stuck), searches: res.searches, expansions: res.expansions, active: sum((r) => r.active), actives: [whole.robots.length] };
}

/**
 * Plans a build with several robots: layout (the spec's seed and stations, or default pads), build
 * groups from the ranks of a build order (sequence.ts; MultiOptions.sequence), then the space-time
 * scheduler (carrying on with other candidate counts when a schedule gets stuck, else again from
 * nothing; and in a second build order by default; on small builds that none completes, in the stepped
 * pyramid last and then with fewer robots building, `report.active_robots`; robots beyond what the
 * stations can serve stay at their starts throughout, crewOf; searches, expansions and
 * planning time count every schedule made). Large builds with enough robots per station are split among the stations (split.ts) and
 * the regions planned one after another here; `src/cli/plan-workers.ts` plans them on worker threads
 * with the same result. Never throws for a structure it cannot finish: the report's status and reason
 * say where it stopped, and the plan up to there is valid. Throws RangeError for malformed input (no
 * robots, more than 4 default stations, or pads for more than 4 stations), for a build the static buildability rules or the growth rule from the robots' starts
 * refuse ("unbuildable: …", buildability.ts; the error's `problems` name the cells) and for a seed without room for every robot unless `padsWhenSeedTooSmall`.
 */
export function planMulti(spec: BuildSpec, opts: MultiOptions): MultiPlan {
  const setup = prepareMulti(spec, opts);
  return finishMulti(setup, setup.jobs && setup.jobs.map((j, k) => planRegion(j, setup.endMs - setup.now(), setup.now, (p) => setup.meter.part(k, p))));
}
