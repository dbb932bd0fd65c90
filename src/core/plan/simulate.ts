/**
 * Single-robot build simulation: for every voxel of the build sequence the robot walks to a station,
 * picks a part, walks to a pose from which the voxel can be placed, and places it. Paths are A* over
 * poses on the structure as it stands at that moment. The result is a plan (contracts/plan.md) with
 * packed, timed motions and a report with the columns of the paper's Table II.
 *
 * Adaptation of the sequences: the order from sequence.ts is a priority list. When its next voxel
 * cannot be placed yet (no pose to place it from exists, or the robot cannot reach one), the voxel is
 * deferred and the next one tried; deferred voxels are retried first after every placement. A voxel is
 * never placed over a target cell still waiting below it. The report counts deferrals. When no
 * remaining voxel can be placed, the order is tried again in other modes (simulateSingle); when all
 * dead-end the result is 'stuck' and the cells left are named. 'unbuildable' is kept for what
 * buildability.ts proves (the static rules and the reach rule, checked before planning).
 */
import { DEFAULT_ROBOT } from '../robot/description.ts';
import { EMPTY, Occupancy, VOXEL } from '../robot/occupancy.ts';
import { HEADING, ORIENTS, type Pose } from '../robot/pose.ts';
import { MOVE_TYPES, MoveTable, ReachTable, idToPose, poseToId, type MotionType } from '../robot/primitives.ts';
import { PoseField, PoseSearch } from './astar.ts';
import { checkBuildability, fmtCells as fmt, growthProblems, reachProblems, type BuildProblem } from './buildability.ts';
import { lowerBound, type Bound } from './bounds.ts';
import { ProgressMeter, type ProgressHook } from './progress.ts';
import { ArgKind, DEFAULT_PITCH_MM, MotionLog, PLAN_FORMAT, PLAN_VERSION, type Cell, type PlanHeader } from './planfile.ts';
import { sequenceOf, type SequenceName } from './sequence.ts';
import { manhattan, type BuildSpec } from './spec.ts';

// Imported constants as module locals: under tsx every read of an import is a getter call (profiled).
const VOX = VOXEL, EMP = EMPTY, NO = ORIENTS, HEAD = HEADING;

/** Face id of +z (lattice/faces.ts order +x -x +y -y +z -z). */
const UP_FACE = 4;

/**
 * Seconds for a motion type that no timing table names (the paper's Table II: about 10 s a motion).
 * The single-robot planner's defaults are the robot description's `durations_s` (robot/description.ts).
 */
export const DEFAULT_MOTION_S = 10;
/** Seconds per primitive; missing types take the robot description's duration. */
export type TimingTable = Partial<Record<MotionType, number>>;

export interface SimOptions {
  /** Build order (sequence.ts; default 'manhattan', algorithm 1). */
  sequence?: SequenceName;
  timing?: TimingTable;
  /** A* expansion limit per path (default 2 000 000). */
  maxExpansions?: number;
  /**
   * Within a layer, try the voxels whose pose to place from is farthest from the station first (the
   * robot retreats towards the way out instead of walling it up). Default: the sequence's own order,
   * and when that dead-ends the build is planned again with this on (reported as `farthest_first`).
   */
  farthestFirst?: boolean;
  /**
   * When no voxel of the layer can be placed without cutting a pose off, first one that cuts off no
   * pose to place a voxel of a later layer (one that could be placed now) from, then a voxel of a later
   * layer over what is built that harms nothing, and only then one that cuts later layers off. Without
   * it, the last voxel of a pyramid's ring walls in the only way up to the rings above. Default: off,
   * and when every order without it dead-ends (also farthest-first, and algorithm 1 after the stepped
   * or pyramid order) they are tried again with it on (reported as `lookahead`).
   */
  lookahead?: boolean;
  /**
   * When every order dead-ends on a build of at most BACKTRACK_MAX_VOXELS voxels, try again with a few of
   * the last placements undone (bounded backtracking; `backtrack_runs` in the report). Default: on;
   * false: the orders alone.
   */
  backtrack?: boolean;
  /** Wall-clock budget in ms (default: none); when it runs out the result has status 'limit'. */
  maxMs?: number;
  /** Start pose; default: a pose on the seed that can pick from the first station. */
  start?: Pose;
  /** Wall-clock reader for the report's planning time (ms); default Date.now. */
  now?: () => number;
  /**
   * Progress (progress.ts): voxels placed over voxels × the orders tried, at most every
   * PROGRESS_INTERVAL_MS of `now` while placing; the first order is expected, each later one (after a
   * dead end) adds to the total when it starts. Never required.
   */
  onProgress?: ProgressHook;
}

/** The paper's Table II columns plus path and bound figures. Times in seconds unless named. */
export interface SimReport {
  voxels: number;
  /** Voxels placed (less than `voxels` only when the status is not 'ok'). */
  placed: number;
  motion_types: number;
  total_motions: number;
  avg_motion_s: number;
  build_time_min: number;
  time_per_voxel_min: number;
  makespan_s: number;
  motions_by_type: Record<string, number>;
  paths: number;
  path_motions_mean: number;
  path_motions_max: number;
  /** A* expansions only (walks to a station, returns to another pick pose); walks read off the pose fields count none. */
  expansions: number;
  deferrals: number;
  /** Placements that had to break the keep-reachable rule (see the loop in simulateSingle). */
  forced: number;
  /** True when the sequence's own order dead-ended and the plan was made farthest-first (SimOptions). */
  farthest_first: boolean;
  /** True when the plan was made with SimOptions.lookahead (the orders without it dead-ended). */
  lookahead: boolean;
  /** Attempts of the bounded backtracking (simulateSingle: only when every order dead-ends; 0 when none ran). */
  backtrack_runs: number;
  /** Returns to the station that needed A* (the station pose S could no longer be reached, after a forced placement). */
  return_searches: number;
  lower_bound_s: number;
  ratio_to_lower_bound: number;
  /** The column bound (bounds.ts, Bound.column_s; never below lower_bound_s) and the makespan over it. */
  lower_bound_column_s: number;
  ratio_to_column_bound: number;
  planning_ms: number;
  /** The build order used: the one asked for, or algorithm 1 when the stepped or pyramid order dead-ended (said so). */
  sequence: string;
}

export interface SimResult {
  /**
   * 'unbuildable': no plan can complete the build (the static rules of buildability.ts, cells no pose
   * can place in any order, cells no pose reachable from the robot's start can place (the growth rule from its start,
   * found before any search), or no pose on the seed); 'stuck': this planner's orders dead-ended (another
   * planner, order or robot count may still build it), the problems name the cells left and why;
   * 'limit': the time budget ran out (the plan of the order tried that placed the most). The motions so far
   * are in `log` (the build is incomplete).
   */
  status: 'ok' | 'unbuildable' | 'stuck' | 'limit';
  problems: BuildProblem[];
  /** The plan without its motions; `log` holds them (planDocOf / writePlanStream). */
  header: PlanHeader;
  log: MotionLog;
  report: SimReport;
}


/**
 * Plans and simulates the build with one robot. Runs the buildability checks first (buildability.ts:
 * the static rules, then the growth rule from its start pose before any search; the reach rule when an
 * order dead-ends); an unbuildable structure returns status 'unbuildable' with every
 * offending cell, a build whose orders all dead-end 'stuck', never throws for either.
 * Throws RangeError for malformed input (duplicate cells, a target cell on the seed, no station).
 */
export function simulateSingle(spec: BuildSpec, opts: SimOptions = {}): SimResult {
  const cache: BoundCache = {};
  const seq = opts.sequence ?? 'manhattan';
  // The stepped front can leave the last voxels by the seed where one robot cannot get at them (a thin
  // wall's top corner, say: its simulator window is one rank), and the pyramid's rings, risen from one
  // pad, the voxels beyond them: algorithm 1 then, said in the report. Lookahead comes after those, so
  // that every build they complete keeps its plan.
  const orders: SequenceName[] = seq === 'stepped' || seq === 'pyramid' ? [seq, 'manhattan'] : [seq];
  const attempts: SimOptions[] = [];
  for (const lookahead of opts.lookahead === undefined ? [false, true] : [opts.lookahead]) {
    for (const sequence of orders) {
      for (const farthestFirst of opts.farthestFirst === undefined ? [false, true] : [opts.farthestFirst]) attempts.push({ ...opts, sequence, lookahead, farthestFirst });
    }
  }
  const start = (opts.now ?? Date.now)();
  const meter = new ProgressMeter(opts.onProgress, spec.target.length, opts.now);
  meter.expect(spec.target.length);
  let best: SimResult | null = null, bestAttempt: SimOptions = attempts[0];
  for (const a of attempts) {
    const spent = (opts.now ?? Date.now)() - start;
    meter.begin(`${a.sequence}${a.farthestFirst ? ', farthest first' : ''}${a.lookahead ? ', lookahead' : ''}`, spec.target.length);
    const res = simulateOnce(spec, { ...a, maxMs: opts.maxMs === undefined ? undefined : Math.max(0, opts.maxMs - spent) }, cache, meter);
    meter.placed(res.report.placed);
    meter.end();
    if (a.sequence !== seq) res.report.sequence = `manhattan (the ${seq} order dead-ended)`;
    // Out of time in a later order: the plan of the order that got furthest, said as out of time (some
    // orders were not tried, so 'stuck' would claim too much).
    if (res.status === 'limit' && best?.status === 'stuck' && best.report.placed >= res.report.placed) best = { status: 'limit', problems: [], header: best.header, log: best.log, report: best.report };
    else if (!best || (res.status === 'stuck' && res.report.placed > best.report.placed) || res.status !== 'stuck') { best = res; bestAttempt = a; }
    best.report.planning_ms = (opts.now ?? Date.now)() - start;
    if (res.status !== 'stuck') break;
  }
  if (best!.status === 'stuck' && opts.backtrack !== false && spec.target.length <= BACKTRACK_MAX_VOXELS) {
    const spent = (opts.now ?? Date.now)() - start;
    const left = opts.maxMs === undefined ? undefined : opts.maxMs - spent;
    if (left === undefined || left > 0) {
      meter.begin('backtracking', spec.target.length);
      const { found, runs } = backtrack(spec, { ...bestAttempt, maxMs: left }, best!, cache);
      if (found) {
        meter.placed(found.report.placed);
        found.report.sequence = `${best!.report.sequence} (backtracked)`;
        best = found;
      }
      best!.report.backtrack_runs = runs;
      meter.end();
      best!.report.planning_ms = (opts.now ?? Date.now)() - start;
    }
  }
  meter.finish();
  return named(best!);
}

/** Builds of at most this many voxels are backtracked when every order dead-ends (`backtrack`). */
export const BACKTRACK_MAX_VOXELS = 400;
/** How many of a dead end's last placements are tried again with another voxel. */
const BACKTRACK_WINDOW = 8;
/** Most placements simulated by all of one build's backtracking attempts together. */
const BACKTRACK_PLACEMENTS = 40_000;

/**
 * Bounded backtracking, when every order of simulateSingle dead-ends: depth first over the dead ends'
 * placements. An attempt places a fixed prefix of voxels in its order (each if it can be placed at its
 * turn, else the attempt ends there) and goes on by the greedy rules of `base` (the attempt that placed
 * the most). When it dead-ends after placing q₁ … q_k, each of its last BACKTRACK_WINDOW steps j is tried
 * again with another voxel v in place of q_j (q₁ … q_{j−1}, v), the latest step first; v is a voxel that
 * could touch what stands then (on the table or over a placed cell, beside something placed). The greedy
 * rules keep the robot from walling itself in by the poses it can reach now; what they miss is a
 * placement that strands it a few voxels later (a wall's top corner placed before the cells beside it),
 * which is what this undoes. At most BACKTRACK_PLACEMENTS placements in all and `base.maxMs`; returns the
 * first complete plan (or null) and the attempts run.
 */
function backtrack(spec: BuildSpec, base: Attempt, first: SimResult, cache: BoundCache): { found: SimResult | null; runs: number } {
  const now = base.now ?? Date.now, t0 = now();
  const n = spec.target.length;
  const index = new Map(spec.target.map((c, t) => [c.join(','), t]));
  const placedOf = (r: SimResult): number[] => {
    const out: number[] = [];
    for (let i = 0; i < r.log.length; i++) if (r.log.types[r.log.type[i]] === 'place') out.push(index.get(r.log.cellAt(r.log.arg[i]).join(','))!);
    return out;
  };
  const seedKeys = new Set(spec.seed.map((c) => c.join(',')));
  const key = (c: readonly number[], dx: number, dy: number, dz: number): string => `${c[0] + dx},${c[1] + dy},${c[2] + dz}`;
  /** Could target index v be placed after `placed`: touching something, and with gravity over something and under nothing. */
  const plausible = (v: number, placed: Set<string>): boolean => {
    const c = spec.target[v], has = (k: string) => placed.has(k) || seedKeys.has(k);
    if (spec.gravity && (has(key(c, 0, 0, 1)) || (c[2] > 0 && index.has(key(c, 0, 0, -1)) && !placed.has(key(c, 0, 0, -1))))) return false;
    if (spec.gravity && c[2] === 0) return true;
    return has(key(c, 1, 0, 0)) || has(key(c, -1, 0, 0)) || has(key(c, 0, 1, 0)) || has(key(c, 0, -1, 0)) || has(key(c, 0, 0, 1)) || has(key(c, 0, 0, -1));
  };
  const silent = new ProgressMeter(undefined, n);
  const seen = new Set<string>();
  const stack: number[][] = [];
  let budget = BACKTRACK_PLACEMENTS, runs = 0;
  const expand = (q: number[], from: number): void => {
    for (let j = Math.max(from, q.length - BACKTRACK_WINDOW); j < q.length; j++) {
      const placed = new Set(q.slice(0, j).map((t) => spec.target[t].join(',')));
      const taken = new Set(q.slice(0, j));
      const later = q.slice(j + 1);
      const rest: number[] = [];
      for (let v = 0; v < n; v++) if (!taken.has(v) && v !== q[j] && !later.includes(v)) rest.push(v);
      // Pushed last is tried first: the latest step, the dead end's own later voxels before the others.
      const options = later.concat(rest).filter((v) => plausible(v, placed));
      for (let k = options.length - 1; k >= 0; k--) {
        const prefix = q.slice(0, j).concat(options[k]);
        const id = prefix.join(' ');
        if (!seen.has(id)) { seen.add(id); stack.push(prefix); }
      }
    }
  };
  expand(placedOf(first), 0);
  while (stack.length > 0 && budget > 0) {
    const left = base.maxMs === undefined ? undefined : base.maxMs - (now() - t0);
    if (left !== undefined && left <= 0) break;
    const prefix = stack.pop()!;
    const r = simulateOnce(spec, { ...base, prefix, maxMs: left }, cache, silent);
    runs++;
    budget -= Math.max(1, r.report.placed);
    if (r.status === 'ok') return { found: r, runs };
    if (r.status !== 'stuck') break;
    const q = placedOf(r);
    // A prefix that could not be placed as given is no branch: its own dead end is the one it came from.
    if (q.length >= prefix.length) expand(q, prefix.length);
  }
  return { found: null, runs };
}

/** The plan file's stats name the build order and the lower bound, as the report does (a loaded plan says how it was made). */
function named(res: SimResult): SimResult {
  res.header.stats = { ...res.header.stats, lower_bound_s: res.report.lower_bound_s, sequence: res.report.sequence };
  return res;
}

/** The lower bound and the growth rule's problems from the robot's start (null: cut short by the budget) of a build, made once for all the orders tried (the same for each). */
interface BoundCache { bound?: Bound; far?: BuildProblem[] | null }

/** One run of the loop: SimOptions and, for backtracking, target indices placed first, in this order. */
interface Attempt extends SimOptions { prefix?: readonly number[] }

function simulateOnce(spec: BuildSpec, opts: Attempt, cache: BoundCache, meter: ProgressMeter): SimResult {
  const now = opts.now ?? Date.now;
  const t0ms = now();
  if (spec.stations.length === 0) throw new RangeError('a build needs at least one station');
  const timing = (type: MotionType): number => opts.timing?.[type] ?? DEFAULT_ROBOT.durations_s[type] ?? DEFAULT_MOTION_S;
  const supplies = spec.stations.map((s) => s.supply);
  const occ = Occupancy.around(spec.seed, { gravity: spec.gravity, blocked: supplies, include: spec.target });
  const cells = occ.cells;
  const log = new MotionLog({ ox: occ.ox, oy: occ.oy, oz: occ.oz, nx: occ.nx, ny: occ.ny, nz: occ.nz }, 4096);
  const header: PlanHeader = {
    format: PLAN_FORMAT, version: PLAN_VERSION, pitch_mm: spec.pitch_mm ?? DEFAULT_PITCH_MM, gravity: spec.gravity,
    seed: spec.seed, target: spec.target, stations: spec.stations, robots: [], stats: { makespan_s: 0, motions: 0 },
  };
  const seqName = opts.sequence ?? 'manhattan';
  const report: SimReport = {
    voxels: spec.target.length, placed: 0, motion_types: 0, total_motions: 0, avg_motion_s: 0, build_time_min: 0, time_per_voxel_min: 0,
    makespan_s: 0, motions_by_type: {}, paths: 0, path_motions_mean: 0, path_motions_max: 0, expansions: 0, deferrals: 0, forced: 0, backtrack_runs: 0, return_searches: 0, farthest_first: opts.farthestFirst ?? false, lookahead: opts.lookahead ?? false,
    lower_bound_s: 0, ratio_to_lower_bound: 0, lower_bound_column_s: 0, ratio_to_column_bound: 0, planning_ms: 0, sequence: seqName,
  };
  const fail = (problems: BuildProblem[], status: 'unbuildable' | 'stuck' = 'unbuildable'): SimResult => {
    report.planning_ms = now() - t0ms;
    return { status, problems, header, log, report };
  };

  const stat = checkBuildability(spec);
  if (!stat.ok) return fail(stat.problems);
  const seqInput = { target: spec.target, seed: spec.seed, pickup: supplies[0], gravity: spec.gravity };
  const seq = sequenceOf(seqName, seqInput);
  if (seq.status !== 'ok') {
    const stuck = Array.from(seq.stuck, (t) => spec.target[t]);
    return fail([{ rule: 'unsupported', cells: stuck, message: `the build sequence cannot order ${stuck.length} cells (nothing built to start them from): ${fmt(stuck)}` }], 'stuck');
  }

  const table = new MoveTable(occ);
  const search = new PoseSearch(table);
  const geo = new ReachTable(occ);
  const supplyIdx = supplies.map((s) => occ.index(s[0], s[1], s[2]));
  const goals: number[] = [];

  // Start pose: given, or a seed pose that can pick from the first station, or any seed pose; upright
  // (gripping +z faces) first, since a robot on the side of a one-voxel-high row can never turn.
  let pose = -1;
  const upright = (id: number): boolean => (id % ORIENTS) >> 2 === UP_FACE;
  if (opts.start) pose = poseToId(occ, opts.start);
  else {
    geo.posesReaching(cells, supplyIdx[0], goals);
    for (const c of spec.seed) for (let o = 0; o < ORIENTS; o++) {
      const b = occ.index(c[0], c[1], c[2]);
      if (geo.stands(cells, b, o)) goals.push(b * ORIENTS + o);
    }
    pose = goals.find(upright) ?? goals[0] ?? -1;
  }
  if (pose < 0 || !geo.stands(cells, Math.floor(pose / ORIENTS), pose % ORIENTS)) {
    return fail([{ rule: 'no-place-pose', cells: spec.seed.slice(), message: 'the robot has no pose to stand on the seed (it needs two face-adjacent seed voxels with a free face)' }]);
  }
  const startPose = idToPose(occ, pose);
  header.robots = [{ id: 'R1', start: startPose }];
  // The growth rule from this start (buildability.ts): cells no plan from here places (a piece of the
  // design that nothing joins to the robot's pad, a floor the robot cannot climb from) make the build
  // unbuildable before any search spends its budget. Within the budget: cut short (null), the loop below
  // stops at once for the time.
  if (cache.far === undefined) cache.far = growthProblems(spec, [startPose], () => opts.maxMs !== undefined && now() - t0ms > opts.maxMs);
  if (cache.far?.length) return fail(cache.far);
  const moveTime = MOVE_TYPES.map((t) => timing(t));
  // The bound's searches also find the cells no plan can place (the reach rule). Made only when an order
  // dead-ends (unbuildable or stuck?) or completes (the report), never for a run out of time: at 100³
  // they take minutes, far past a small budget.
  const boundOf = (): Bound => cache.bound ??= lowerBound({
    target: spec.target, seed: spec.seed, supplies, gravity: spec.gravity, robots: 1, starts: [startPose],
    moveS: Math.min(...moveTime), pickS: timing('pick'), placeS: timing('place'), onExpanded: (n) => meter.expanded(n),
  });

  const poseArg = (id: number): number => {
    const o = id % NO;
    return ((id - o) / NO) * 36 + (o >> 2) * 6 + HEAD[o];
  };
  const typeIds = MOVE_TYPES.map((t) => log.typeId(t));
  const pickType = log.typeId('pick'), placeType = log.typeId('place');
  let t = 0, pathSum = 0;
  const walk = (goalCell: number, list: number[]): boolean => {
    const r = search.search({ cells, start: pose, goals: list, goalCell, maxExpansions: opts.maxExpansions });
    report.expansions += r.expansions;
    meter.searched(r.expansions);
    if (r.status !== 'found') return false;
    for (let i = 0; i < r.moves.length; i++) {
      const m = r.moves[i];
      log.push(0, typeIds[m], t, moveTime[m], ArgKind.Pose, poseArg(r.poses[i]));
      t += moveTime[m];
    }
    pose = r.goal === -1 ? pose : r.goal;
    report.paths++; pathSum += r.moves.length;
    report.path_motions_max = Math.max(report.path_motions_max, r.moves.length);
    return true;
  };

  const nxy = occ.nx * occ.ny;
  const tIdx = spec.target.map((c) => occ.index(c[0], c[1], c[2]));
  const pendingTarget = new Uint8Array(cells.length);
  for (const i of tIdx) pendingTarget[i] = 1;
  // A voxel right over a supply cell fills what every upright pick from it sweeps (REACH[k].clear), so
  // it and the target cells stacked on it wait until every other voxel is placed (then only a pick from
  // a wall, or another station, serves; picked from the seed it would break rule 5).
  const overSupply = new Uint8Array(cells.length);
  for (const i of supplyIdx) for (let c = i + nxy; c < cells.length && pendingTarget[c]; c += nxy) overSupply[c] = 1;
  let openLeft = 0;
  for (const i of tIdx) if (!overSupply[i]) openLeft++;
  const placeable = (c: number, z: number): boolean => {
    if (cells[c] !== EMP || (overSupply[c] && openLeft > 0)) return false;
    if (spec.gravity && (cells[c + nxy] === VOX || pendingTarget[c - nxy] === 1)) return false;
    if (spec.gravity && z === 0) return true;
    return cells[c + 1] === VOX || cells[c - 1] === VOX || cells[c + occ.nx] === VOX || cells[c - occ.nx] === VOX ||
      cells[c + nxy] === VOX || cells[c - nxy] === VOX;
  };

  // The loop. The robot works from one pick pose S per station. Per voxel, standing at S with a part:
  // - the field: exact BFS distances from S to every pose reachable now (A), kept up to date per cell;
  // - candidates: deferred voxels first, then the sequence, within the current layer;
  // - a candidate c is safe when placing it cuts nothing off: after a tentative placement (the field
  //   updated to B), every pose of A that still stands must stay reachable, and every pending voxel near c
  //   (Chebyshev ≤ 3, where c can take away a pose to place from) that had a pose in A keeps one in B.
  //   A nearest-first order would otherwise wall the robot in, e.g. cover the cell over the first voxel
  //   next to the seed, the only way onto the structure. When no candidate is safe, the first placeable
  //   one is taken anyway and counted as forced; a rejected candidate's update is undone;
  // - walk to c along A's shortest path, place c, and walk back along a shortest path to S, read off a
  //   second field of distances towards S; B is then the next voxel's A.
  const field = new PoseField(table), home = new PoseField(table, true);
  const pending = Array.from(seq.order);
  const done = new Uint8Array(spec.target.length);
  const isDeferred = new Uint8Array(spec.target.length);
  const targetAt = new Int32Array(cells.length).fill(-1);
  tIdx.forEach((c, k) => { targetAt[c] = k; });
  let head = 0;
  const deferred: number[] = [];
  const candidates: number[] = [];
  const place: number[] = [];
  const nearby: number[] = [];
  const anyIn = (list: readonly number[]): boolean => { for (const id of list) if (field.has(id)) return true; return false; };
  const reached = (id: number): boolean => field.has(id), reachedBefore = (id: number): boolean => field.hadBefore(id);
  let backMoves = new Uint8Array(256), backPoses = new Int32Array(256);
  const logMoves = (moves: ArrayLike<number>, poses: ArrayLike<number>): void => {
    for (let i = 0; i < moves.length; i++) {
      const m = moves[i];
      log.push(0, typeIds[m], t, moveTime[m], ArgKind.Pose, poseArg(poses[i]));
      t += moveTime[m];
    }
    if (poses.length > 0) pose = poses[poses.length - 1];
    report.paths++; pathSum += moves.length;
    report.path_motions_max = Math.max(report.path_motions_max, moves.length);
  };
  /** Chebyshev radius around a placed cell within which a pose to place from can lose a body cell. */
  const R = 3;
  /** After a tentative placement of c: true when the field lost a pose other than those whose body cell is c. */
  const cutOff = (c: number): boolean => {
    for (let i = 0; i < field.changes; i++) {
      const id = field.changedAt(i);
      if (field.has(id) || !field.hadBefore(id)) continue;
      const o = id % NO, b = (id - o) / NO;
      if (b + geo.normal[o] !== c && b + geo.front[o] + geo.normal[o] !== c) return true;
    }
    return false;
  };
  /**
   * Lists in `nearby` the pending voxels near c (Chebyshev ≤ R, where placing c can take away a pose to
   * place from) that have a reachable pose to place from now: of layer `layer`, or of any (−1).
   */
  const listNearby = (c: number, tgt: number, layer: number): void => {
    nearby.length = 0;
    const cx = c % occ.nx, cy = Math.floor(c / occ.nx) % occ.ny, cz = Math.floor(c / nxy);
    for (let dz = -R; dz <= R; dz++) for (let dy = -R; dy <= R; dy++) for (let dx = -R; dx <= R; dx++) {
      const x = cx + dx, y = cy + dy, z = cz + dz;
      if (x < 0 || y < 0 || z < 0 || x >= occ.nx || y >= occ.ny || z >= occ.nz) continue;
      const r = targetAt[c + dx + occ.nx * dy + nxy * dz];
      if (r < 0 || r === tgt || done[r] || (layer >= 0 && seq.layer[r] !== layer)) continue;
      if (geo.someReaching(cells, tIdx[r], reached)) nearby.push(r);
    }
  };
  /** After a tentative placement: every voxel of `nearby` still has a reachable pose to place from. */
  const keepsNearby = (): boolean => {
    for (const r of nearby) if (!geo.someReaching(cells, tIdx[r], reached)) return false;
    return true;
  };
  let carrying = false;
  let stuck: number[] | null = null;
  /** The voxel after whose placement the robot found no way back to a station, when that stopped the build. */
  let strandedAfter: Cell | null = null;
  let S = -1, station = -1;
  let outOfTime = false;
  const prefix = opts.prefix ?? [];
  for (let placedCount = 0; placedCount < pending.length; placedCount++) {
    report.placed = placedCount;
    meter.placed(placedCount);
    if (opts.maxMs !== undefined && now() - t0ms > opts.maxMs) { outOfTime = true; break; }
    while (head < pending.length && done[pending[head]]) head++;
    const next = placedCount < prefix.length ? prefix[placedCount] : deferred.length > 0 ? deferred[0] : pending[head];
    // The station nearest the next voxel that the robot can reach (another station's seed may not be
    // joined to the structure yet).
    const byDistance = supplies.map((_, k) => k).sort((a, b) => manhattan(supplies[a], spec.target[next]) - manhattan(supplies[b], spec.target[next]) || a - b);
    let s = byDistance[0];
    // S may have lost its pick: a placement can fill a cell the pick sweeps (the cell over the supply).
    const atS = pose === S && station >= 0 && geo.someReaching(cells, supplyIdx[station], (id) => id === S);
    if (s !== station || !atS) {
      let reached = false;
      for (const k of byDistance) {
        if (k === station && atS) { s = k; reached = true; break; }
        const pickGoals: number[] = [];
        geo.posesReaching(cells, supplyIdx[k], pickGoals);
        if (pickGoals.includes(pose) || walk(supplyIdx[k], pickGoals)) { s = k; reached = true; break; }
      }
      if (!reached) { stuck = remainingOf(pending, done); break; }
      S = pose; station = s;
    }
    if (!carrying) {
      log.push(0, pickType, t, timing('pick'), ArgKind.Station, s);
      t += timing('pick'); carrying = true;
    }
    if (field.start !== S) { field.reset(cells, S); home.reset(cells, S); }
    // Candidates: the deferred, then the sequence, all in the layer of the first; listed as far as
    // they are tried (a layer of a large cube has thousands, and the first is nearly always taken).
    candidates.length = 0;
    const layerNow = seq.layer[next];
    for (const d of deferred) candidates.push(d);
    let scan = head;
    const more = (): boolean => {
      for (; scan < pending.length; scan++) {
        const tgt = pending[scan];
        if (seq.layer[tgt] !== layerNow) { scan = pending.length; break; }
        if (!done[tgt] && !isDeferred[tgt]) { candidates.push(tgt); scan++; return true; }
      }
      return false;
    };
    if (opts.farthestFirst) {
      while (more());
      const far = new Map<number, number>();
      for (const tgt of candidates) { geo.posesReaching(cells, tIdx[tgt], place); const p = field.nearest(place); far.set(tgt, p < 0 ? -1 : field.distance(p)); }
      candidates.sort((a, b) => far.get(b)! - far.get(a)!);
    }
    let chosen = -1, forced = -1, weak = -1, weakAll = -1;
    // Pending voxels with a reachable pose to place from before the tentative placement: the layer's
    // (the first layerGuards), then those of later layers that could be placed now.
    let guarded: number[] | null = null, layerGuards = 0;
    /** Lists the guarded voxels; `had` tells the poses reachable before the tentative placement. */
    const guard = (had: (id: number) => boolean): void => {
      guarded = [];
      while (more());
      for (const r of candidates) if (geo.someReaching(cells, tIdx[r], had)) guarded.push(r);
      layerGuards = guarded.length;
      if (opts.lookahead) for (let k = head; k < pending.length; k++) {
        const r = pending[k];
        if (!done[r] && seq.layer[r] > layerNow && placeable(tIdx[r], spec.target[r][2]) && geo.someReaching(cells, tIdx[r], had)) guarded.push(r);
      }
    };
    /** After a tentative placement of tgt: how many of the guarded voxels, in order, keep a reachable pose to place from. */
    const guardsKept = (tgt: number): number => {
      const g = guarded!;
      for (let k = 0; k < g.length; k++) if (g[k] !== tgt && !geo.someReaching(cells, tIdx[g[k]], reached)) return k;
      return g.length;
    };
    /**
     * The first pending voxel of a later layer, in sequence order, that can be placed now without harm:
     * no pending voxel near it of any layer loses its last pose to place from, and it cuts no pose off
     * or no guarded voxel loses its last one. Left placed in `cells` and `field`; −1 when none.
     */
    const ahead = (): number => {
      for (let k = head; k < pending.length; k++) {
        const tgt = pending[k];
        if (done[tgt] || seq.layer[tgt] <= layerNow) continue;
        const c = tIdx[tgt];
        if (!placeable(c, spec.target[tgt][2])) continue;
        geo.posesReaching(cells, c, place);
        if (!anyIn(place)) continue;
        if (!guarded) guard(reached);
        listNearby(c, tgt, -1);
        cells[c] = VOX;
        field.update(cells, c, EMP);
        home.update(cells, c, EMP);
        // The robot must get back from the pose it places from; that pose itself may be cut off once c
        // is placed (the ring round a pyramid's top, whose turns sweep over it, behind the last voxel).
        let back = false;
        for (const id of place) if (field.hadBefore(id) && home.has(id)) { back = true; break; }
        if (back && keepsNearby() && (!cutOff(c) || guardsKept(tgt) === guarded!.length)) { home.undo(); return tgt; }
        cells[c] = EMP;
        field.undo(); home.undo();
      }
      return -1;
    };
    if (placedCount < prefix.length) {
      // A backtracking attempt's prefix (simulateSingle): this voxel now, if it can be placed at all.
      const tgt = prefix[placedCount], c = tIdx[tgt];
      if (!done[tgt] && placeable(c, spec.target[tgt][2]) && geo.posesReaching(cells, c, place) > 0 && anyIn(place)) chosen = tgt;
    } else {
      for (let ci = 0; ci < candidates.length || more(); ci++) {
        const tgt = candidates[ci];
        const c = tIdx[tgt];
        if (!placeable(c, spec.target[tgt][2])) continue;
        geo.posesReaching(cells, c, place);
        if (!anyIn(place)) continue;
        if (forced < 0) forced = tgt;
        listNearby(c, tgt, layerNow);
        cells[c] = VOX;
        field.update(cells, c, EMP);
        let safe = anyIn(place) && keepsNearby();
        const uncut = !cutOff(c);
        // Some poses were cut off (a nook, say): still fine if no pending voxel of the layer loses its
        // last reachable pose to place from (`weak`), better if no voxel of a later layer that could be
        // placed now loses its last one either (`weakAll`). Checked over the whole layer and the voxels
        // over it, so only when needed.
        if (safe && !uncut && (opts.lookahead ? weakAll < 0 : weak < 0)) {
          if (!guarded) { cells[c] = EMP; guard(reachedBefore); cells[c] = VOX; }
          const keeps = guardsKept(tgt);
          if (keeps >= layerGuards && weak < 0) weak = tgt;
          if (keeps === guarded!.length) weakAll = tgt;
        }
        if (safe && uncut) { chosen = tgt; break; }
        cells[c] = EMP;
        field.undo();
      }
      // No voxel of the layer can be placed without cutting something off. With lookahead, a weak one
      // that leaves the later layers their poses, else a harmless voxel of a later layer over what is
      // built (the last voxel of a pyramid's ring walls in the only way up; the notch a stepped front or
      // the multi-robot ranks leave to climb), before a weak one that cuts later layers off.
      if (chosen < 0 && opts.lookahead) chosen = weakAll >= 0 ? weakAll : ahead();
      if (chosen < 0) chosen = weak;
      if (chosen < 0) { chosen = forced; if (chosen >= 0) report.forced++; }
    }
    if (chosen < 0) { stuck = remainingOf(pending, done); break; }
    if (chosen !== next) report.deferrals++;
    for (const tgt of candidates) {
      if (tgt === chosen) break;
      if (!isDeferred[tgt]) { isDeferred[tgt] = 1; deferred.push(tgt); }
    }
    if (isDeferred[chosen]) { isDeferred[chosen] = 0; deferred.splice(deferred.indexOf(chosen), 1); }
    const c = tIdx[chosen];
    if (cells[c] !== VOX) { cells[c] = VOX; field.update(cells, c, EMP); }
    home.update(cells, c, EMP);
    // The way out, on the structure before the placement (A); prefer a pose to place from that can
    // still get back to S after the placement.
    cells[c] = EMP;
    geo.posesReaching(cells, c, place);
    const both = place.filter((id) => field.hadBefore(id) && home.has(id));
    const out = field.path(cells, field.nearest(both.length ? both : place, true), true);
    cells[c] = VOX;
    if (out.moves.length > 0) logMoves(out.moves, out.poses);
    log.push(0, placeType, t, timing('place'), ArgKind.Cell, c);
    t += timing('place'); carrying = false;
    pendingTarget[c] = 0; done[chosen] = 1;
    if (!overSupply[c]) openLeft--;
    if (placedCount === pending.length - 1) break;
    // The way back: down the distances to S as the structure now stands.
    if (home.has(pose)) {
      const d = home.distance(pose);
      if (d > backMoves.length) { backMoves = new Uint8Array(2 * d); backPoses = new Int32Array(2 * d); }
      const n = home.descend(cells, pose, backMoves, backPoses);
      logMoves(backMoves.subarray(0, n), backPoses.subarray(0, n));
    } else {
      // S cannot be reached from here any more (a forced placement): A* to another pose that can pick.
      report.return_searches++;
      const pickGoals: number[] = [];
      geo.posesReaching(cells, supplyIdx[station], pickGoals);
      if (!walk(supplyIdx[station], pickGoals)) {
        stuck = remainingOf(pending, done); report.placed = placedCount + 1;
        strandedAfter = spec.target[chosen];
        break;
      }
      S = pose;
    }
  }
  if (outOfTime) {
    report.path_motions_mean = report.paths ? pathSum / report.paths : 0;
    report.planning_ms = now() - t0ms;
    header.stats = { makespan_s: t, motions: log.length };
    return { status: 'limit', problems: [], header, log, report };
  }
  if (stuck) {
    meter.phase('bound');
    // The plan so far is valid but for rule 6 (as with a time limit).
    header.stats = { makespan_s: t, motions: log.length };
    const never = reachProblems(spec.target, boundOf().unplaceable);
    if (never.length) return fail(never);
    const cellsOf = stuck.map((k) => spec.target[k]);
    if (strandedAfter) {
      return fail([{ rule: 'unreachable', cells: cellsOf, message: `after placing ${fmt([strandedAfter])} the robot finds no way back to station ${spec.stations[station].id}; ${cellsOf.length} cells left: ${fmt(cellsOf)}` }], 'stuck');
    }
    const noPose = cellsOf.filter((_, k) => geo.posesReaching(cells, tIdx[stuck![k]], goals) === 0);
    const problems: BuildProblem[] = [];
    if (noPose.length) problems.push({ rule: 'no-place-pose', cells: noPose, message: `${noPose.length} cells have no pose to place them from as the structure stands: ${fmt(noPose)}` });
    const rest = cellsOf.filter((c) => !noPose.includes(c));
    if (rest.length) problems.push({ rule: 'unreachable', cells: rest, message: `the robot cannot reach a pose to place ${rest.length} cells as the structure stands: ${fmt(rest)}` });
    return fail(problems, 'stuck');
  }
  if (carrying) throw new Error('internal: the robot ends carrying a voxel');
  report.placed = spec.target.length;

  // Report.
  meter.phase('bound');
  const bound = boundOf();
  Object.assign(report, tableII(log, spec.target.length, bound.bound_s), {
    path_motions_mean: report.paths ? pathSum / report.paths : 0,
    lower_bound_column_s: bound.column_s, ratio_to_column_bound: bound.column_s > 0 ? t / bound.column_s : 1,
  });
  const n = log.length;
  header.stats = { makespan_s: t, motions: n };
  report.planning_ms = now() - t0ms;
  return { status: 'ok', problems: [], header, log, report };
}

/** The paper's Table II columns of a plan's motions, plus the lower bound ratio (times in seconds). */
export interface TableII {
  voxels: number; motion_types: number; total_motions: number; avg_motion_s: number;
  build_time_min: number; time_per_voxel_min: number; makespan_s: number; motions_by_type: Record<string, number>;
  lower_bound_s: number; ratio_to_lower_bound: number;
}

/**
 * Table II of a packed plan: build time is the makespan (last motion's end), the average motion time
 * is over the motions' own durations (waits excluded), so it also fits multi-robot plans.
 */
export function tableII(log: MotionLog, voxels: number, lowerBoundS: number): TableII {
  const n = log.length;
  const byType: Record<string, number> = {};
  let busy = 0, makespan = 0;
  for (let i = 0; i < n; i++) {
    const name = log.types[log.type[i]];
    byType[name] = (byType[name] ?? 0) + 1;
    busy += log.dur[i];
    makespan = Math.max(makespan, log.t1(i));
  }
  return {
    voxels, motion_types: Object.keys(byType).length, total_motions: n, avg_motion_s: n ? busy / n : 0,
    build_time_min: makespan / 60, time_per_voxel_min: voxels ? makespan / 60 / voxels : 0, makespan_s: makespan,
    motions_by_type: byType, lower_bound_s: lowerBoundS, ratio_to_lower_bound: lowerBoundS > 0 ? makespan / lowerBoundS : 1,
  };
}

/** Target indices not yet done, in sequence order. */
function remainingOf(pending: readonly number[], done: Uint8Array): number[] {
  return pending.filter((t) => !done[t]);
}

