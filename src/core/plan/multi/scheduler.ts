import type { Vec3 } from '../../lattice/faces.ts';
import { BLOCKED, EMPTY, Occupancy, VOXEL as VOXEL_CELL } from '../../robot/occupancy.ts';
import { HEADING, ORIENTS as POSE_ORIENTS } from '../../robot/pose.ts';
import { MOVE_TYPES, idToPose, poseToId, poseProblem } from '../../robot/primitives.ts';
import type { Pose } from '../../robot/pose.ts';
import { ArgKind, MotionLog, PLAN_FORMAT, PLAN_VERSION, DEFAULT_PITCH_MM, type PlanHeader, type RobotStart, type Station } from '../planfile.ts';
import { ReservationTable, VOXEL_OWNER } from './reservation.ts';
import { SippPlanner, planWaitingAtStart, type SearchLimits, type SpaceTimeGoal, type SpaceTimeResult } from './sipp.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import { PoseField } from '../astar.ts';
import { KeptField, KeptWay, KeptWays, RobotWorld, type GoalField } from './world.ts';

// Module-level copies of imported constants used in hot loops (some loaders turn imports into getters).
const ORIENTS = POSE_ORIENTS, VOXEL = VOXEL_CELL;

/** How robots avoid each other: safe-interval planning with token-passing endpoints, or the paper's scheme. */
export type Strategy = 'sipp' | 'wait';

export interface MultiInput {
  target: readonly Vec3[];
  seed: readonly Vec3[];
  stations: readonly Station[];
  robots: readonly RobotStart[];
  gravity: boolean;
  /** Build group of each target cell (same order): group g + 1 is placed only after all of group g. */
  groups: Int32Array;
  /**
   * Lane of each target cell (same order; Sequence.lane), for build orders that split groups among the
   * stations: a voxel of lane L ≥ 0 waits only for the earlier groups' voxels of lane L and of no lane
   * (−1), and is a candidate as soon as those are assigned, so one station's robots never wait on
   * another's part of a group (nor walk over to take it). Absent or all −1: every group waits for all
   * earlier ones.
   */
  lanes?: Int32Array;
  pitch_mm?: number;
  /** Seconds per motion type (default 10 s each). */
  timing?: TimingTable;
  strategy?: Strategy;
  /**
   * Candidate voxels of the current group tried per placement (closest to the robot's station first), in
   * turn: the schedule starts with the first count and, each time no robot can make progress, carries on
   * from the state reached with the next (a different order of the voxels still to place). Default (and
   * when empty) [4]; counts below 1 count as 1.
   */
  candidates?: readonly number[];
  /** Node expansions per search. Default 200 000. */
  maxExpansions?: number;
  /** Wall-clock budget for the whole schedule, ms. Default 60 000. */
  maxMs?: number;
  /** Poses a static reachability check (access rules) may visit before it answers "unknown". Default 6 000. */
  accessBudget?: number;
  /** Clock in ms (default performance.now), for deterministic tests of the deadline. */
  now?: () => number;
  /**
   * Columns (x, y) the robots must stay out of: all their cells are BLOCKED, like a station's part, so
   * no foot, body or swept cell goes there (another station's region of a split build, split.ts).
   */
  keepOut?: (x: number, y: number) => boolean;
  /**
   * Cells that hold something that never moves, BLOCKED where they fall in the box: robots that do not
   * build (their body cells) and seed voxels left out of the scheduler's world (planMulti's crew,
   * plan.ts). Never a target cell.
   */
  obstacles?: readonly Vec3[];
  /**
   * The access checks count a pose placing a voxel as one that gets back to parking also when it does so
   * only with that voxel in place (placed from a wall, the voxel is the robot's step down: the order the
   * single-robot planner completed some fuzz designs in, bench/stuck-fuzz.bench.ts). Off by default:
   * planMulti sets it only once every schedule of a small build stopped (finishMulti: the portfolio
   * again, and the schedule in one robot's order), so that every schedule the portfolio completes stays
   * the same.
   */
  wayBackOverPlaced?: boolean;
  /** Called after each placement with the voxels placed so far (planMulti's progress, progress.ts); it must be cheap. */
  onPlaced?: (placed: number) => void;
  /** Called after each path search with its expansions (the progress heartbeat while nothing is placed); it must be cheap. */
  onSearched?: (expansions: number) => void;
}

/** How a schedule ended; 'failed' only for a split build's region whose worker thread threw or died (src/cli/plan-workers.ts). */
export type MultiStatus = 'complete' | 'deadlock' | 'limit' | 'deadline' | 'failed';

export interface MultiResult {
  status: MultiStatus;
  /** Why the schedule stopped early (one line), or '' when complete. */
  reason: string;
  header: PlanHeader;
  log: MotionLog;
  /** Voxels placed, of target.length. */
  placed: number;
  /** Voxels placed when the schedule moved on from each candidate count to the next (MultiInput.candidates). */
  advancedAt: number[];
  makespanS: number;
  searches: number;
  expansions: number;
  planningMs: number;
  /** Where each robot stands at the end of its plan, and whether it still carries a voxel. */
  robots: { id: string; pose: Pose; carrying: boolean; freeS: number }[];
}

const PICK = 'pick', PLACE = 'place';
/**
 * Largest build (voxels) whose pick legs are charged with the walk to the next placement (pickGoal):
 * 10³ with 4 robots and 4 stations 1.83× → 1.76× the bound, 15³ 1.95× → 1.93×, 25³ no shorter but 65 %
 * longer to plan (docs/multi-robot.md).
 */
const CHARGE_MAX_VOXELS = 5_000;
/**
 * Placements between two prunings of the reservation table (everything that ended before the earliest
 * free robot's clock): without it the table keeps every motion's reservations, 24 bytes each, several
 * hundred MB at 50³.
 */
const PRUNE_EVERY = 256;
/** Poses a check of the way to parking with a candidate voxel in place may visit before the field is updated instead. */
const PARK_CHECK_POSES = 1_000;
/**
 * Voxels left from which the access checks keep every voxel left that the stations reach within their
 * reach, and two robots that can still build (sealWatch). 12 beat 6 and 24 on the small shapes (docs/multi-robot.md).
 */
const SEAL_WATCH = 12;
/** Refusals in a row for stranding the placer before placeGoal skips a voxel for some placements (strandCount), and the most placements it skips. */
const STRAND_EXACT = 2, STRAND_SKIP_MAX = 64;
/** Poses a refusal's way-to-parking field update must change for the refusal to count towards skipping (strandCount); 50³'s ramp: about 7 000. */
const STRAND_COSTLY = 2_000;
/** Robots whose back cells are at most this far apart (Manhattan, cells) are checked for blocking each other's way out. */
const NEAR_CELLS = 4;
/**
 * Groups a lane's front may run ahead of the current group (MultiInput.lanes): the pyramid's jumps, a
 * column's second and third voxel. Unbounded, one station's part of pyramid:8 ran far ahead of the rest
 * (2 robots at 4 stations: 3.06× the bound against 1.72× without lanes); 1, 2, 3, 4 gave 10³ with 4
 * robots at 4 stations 1.539×, 1.494×, 1.506×, 1.511× (docs/multi-robot.md).
 */
const LANE_AHEAD = 2;
/**
 * Builds (voxels) whose robots work in crews (scheduleMulti's `crews`): 10³ with 4 robots at 4 stations
 * 1.58× → 1.49× the bound (with the pyramid's lanes), with 8 robots 2–10 % shorter; on the small shapes (up to 216
 * voxels) crews made the mean 1.8 % longer (robots queued at their home station while another was
 * free), and at 25³ they cost about a quarter more planning time for 2 % (docs/multi-robot.md).
 */
const CREW_MIN_VOXELS = 500, CREW_MAX_VOXELS = 5_000;
/** Most robots per station for crews: 16 robots at 4 stations on a 20 × 20 × 4 slab (tests/multi/parking-field) deadlocked at 1 123 of 1 600 voxels with them. */
const CREW_MAX_PER_STATION = 2;

/**
 * Multi-robot construction scheduler (DESIGN.md §2.5, the paper's III.E and III.G, and what surpasses it).
 *
 * Event-driven prioritized planning over a central reservation table: the robot that becomes free
 * earliest plans its next leg (to a station to pick, or to a placement pose), against every other robot's
 * reserved cells in space and time. Each robot's last pose is held until it plans again (token passing's
 * endpoint rule: a leg may only end where no one else's path goes later), so plans never need repair.
 * - A robot at a station takes the voxel of the current group closest to the station (paper, III.E);
 *   group g + 1 is placed only after group g is complete (Fig. 10 C). An empty-handed robot picks
 *   where the pick and the walk on to the current group's nearest placement take least time together
 *   (station and pick pose chosen for the trip, not for the arrival alone).
 * - Start/end conflicts and crossings (Fig. 10 A, B, D) are excluded by the table: a motion fills the body
 *   cells of both its poses, a placed voxel fills its cell for ever from the start of the place, a station
 *   serves one pick at a time.
 * - 'sipp' plans each leg with safe-interval path planning (waits anywhere, in the best place); 'wait' is
 *   the paper's: a path with no waits on the way, delayed at the start until one exists.
 * - A robot that cannot plan waits for the next event (another robot's new plan, a voxel completing).
 *   When nobody has made progress for a while, stuck robots yield: they go back to their start pose (a
 *   parking spot next to the stations). When even that changes nothing, or the limits run out, it stops
 *   with a status, a reason and the plan reached so far, which is valid as far as it goes.
 */
/**
 * The groups renumbered in order without gaps (−1 kept): the ranks of sequence.ts may skip numbers
 * (settled Dijkstra-style, a voxel gets at least its anchor's rank + 1), and every group the scheduler
 * walks must have members (ff1.vox crashed on an empty one).
 */
function withoutGaps(groups: Int32Array): Int32Array {
  let top = -1;
  for (const g of groups) top = Math.max(top, g);
  const used = new Uint8Array(top + 1);
  for (const g of groups) if (g >= 0) used[g] = 1;
  const to = new Int32Array(top + 1);
  let k = 0;
  for (let g = 0; g <= top; g++) { to[g] = k; k += used[g]; }
  return k === top + 1 ? groups : groups.map((g) => (g < 0 ? -1 : to[g]));
}

export function scheduleMulti(input: MultiInput): MultiResult {
  const now = input.now ?? (() => performance.now());
  const t0ms = now();
  const deadlineMs = t0ms + (input.maxMs ?? 60_000);
  const strategy = input.strategy ?? 'sipp';
  const Ks = (input.candidates?.length ? input.candidates : [4]).map((k) => Math.max(1, Math.floor(k) || 1));
  let stage = 0, K = Ks[0];
  const advancedAt: number[] = [];
  const accessBudget = input.accessBudget ?? 6_000;
  const timing = input.timing ?? {};
  const pickS = timing.pick ?? DEFAULT_MOTION_S, placeS = timing.place ?? DEFAULT_MOTION_S;
  const R = input.robots.length, S = input.stations.length, N = input.target.length;

  const occ = Occupancy.around(input.seed, {
    gravity: input.gravity, blocked: input.stations.map((s) => s.supply), include: input.target, extra: 2,
  });
  if (input.keepOut) {
    const nxy = occ.nx * occ.ny;
    for (let i = 0; i < nxy; i++) if (input.keepOut(occ.ox + i % occ.nx, occ.oy + Math.floor(i / occ.nx))) for (let j = i; j < occ.cells.length; j += nxy) occ.cells[j] = BLOCKED;
  }
  for (const c of input.obstacles ?? []) if (occ.inBounds(c[0], c[1], c[2])) occ.cells[occ.index(c[0], c[1], c[2])] = BLOCKED;
  const world = new RobotWorld(occ, timing);
  const size = occ.cells.length;
  const table = new ReservationTable(size + S);
  const planner = new SippPlanner(world, table);
  const box = { ox: occ.ox, oy: occ.oy, oz: occ.oz, nx: occ.nx, ny: occ.ny, nz: occ.nz };
  const log = new MotionLog(box);
  const header: PlanHeader = {
    format: PLAN_FORMAT, version: PLAN_VERSION, pitch_mm: input.pitch_mm ?? DEFAULT_PITCH_MM, gravity: input.gravity,
    seed: input.seed.map((c) => [c[0], c[1], c[2]]), target: input.target.map((c) => [c[0], c[1], c[2]]),
    stations: input.stations.map((s) => ({ id: s.id, supply: [s.supply[0], s.supply[1], s.supply[2]] })),
    robots: input.robots.map((r) => ({ id: r.id, start: r.start })),
    stats: { makespan_s: 0, motions: 0 },
  };
  const moveTypeIds = MOVE_TYPES.map((t) => log.typeId(t));
  const pickType = log.typeId(PICK), placeType = log.typeId(PLACE);

  const targetIdx = Int32Array.from(input.target, (c) => occ.index(c[0], c[1], c[2]));
  const supplyIdx = Int32Array.from(input.stations, (s) => occ.index(s.supply[0], s.supply[1], s.supply[2]));
  const poseOf = new Int32Array(R), home = new Int32Array(R);
  const freeT = new Float64Array(R);
  const carrying = new Int8Array(R), station = new Int32Array(R).fill(-1);
  const failed = new Uint8Array(R);
  /** Whether a robot stands where it walked to wait for its voxel in the end game (stageGoal): it does not park. */
  const staged = new Uint8Array(R);
  const lastTry = new Float64Array(R).fill(-1);
  /** Counts every committed leg and completed voxel; a robot that failed at the current epoch need not search again. */
  let epoch = 0, searchLimited = false;
  const failEpoch = new Float64Array(R).fill(-1);
  /** The epoch of each robot's last turn without progress (searched to the end or not). */
  const stuckEpoch = new Float64Array(R).fill(-1);
  const result = (status: MultiStatus, reason: string): MultiResult => {
    let makespan = 0;
    for (let i = 0; i < log.length; i++) makespan = Math.max(makespan, log.t1(i));
    header.stats = { makespan_s: makespan, motions: log.length };
    const robots = input.robots.map((rb, q) => ({ id: rb.id, pose: idToPose(occ, poseOf[q]), carrying: carrying[q] === 1, freeS: freeT[q] }));
    return { status, reason, header, log, placed, advancedAt, makespanS: makespan, searches, expansions, planningMs: now() - t0ms, robots };
  };
  let placed = 0, searches = 0, expansions = 0;

  for (let r = 0; r < R; r++) {
    const p = input.robots[r].start;
    const problem = poseProblem(occ, p);
    const id = poseToId(occ, p);
    if (problem || id < 0) return result('deadlock', `robot ${input.robots[r].id} cannot stand at its start: ${problem ?? 'outside the box'}`);
    poseOf[r] = home[r] = id;
    const cells = new Int32Array(2);
    world.cells(id, cells);
    for (const c of cells) {
      if (!table.isFree(c, 0, Infinity)) return result('deadlock', `robots ${input.robots[r].id} and another start in the same cell`);
    }
    for (const c of cells) table.reserve(c, 0, Infinity, r);
  }

  // Groups: how many voxels each holds and has had assigned, and when the last placed one completes.
  const groups = withoutGaps(input.groups);
  let G = 0;
  for (let v = 0; v < N; v++) G = Math.max(G, groups[v] + 1);
  const groupSize = new Int32Array(G), groupAssigned = new Int32Array(G), groupDone = new Float64Array(G);
  for (let v = 0; v < N; v++) if (groups[v] >= 0) groupSize[groups[v]]++;
  const members: number[][] = Array.from({ length: G }, () => []);
  // A cell the build order could not rank (group −1) is in no group: never assigned, so the schedule stops short of it.
  for (let v = 0; v < N; v++) if (groups[v] >= 0) members[groups[v]].push(v);
  const assigned = new Uint8Array(N);
  let group = 0;
  /** Moves `group` past the groups whose voxels are all assigned; the current group (G when none is left). */
  const advanceGroup = (): number => {
    while (group < G && groupAssigned[group] === groupSize[group]) group++;
    return group;
  };
  // Lanes (MultiInput.lanes): per group and lane (slot 0 no lane, slot L + 1 lane L) the voxels, those
  // assigned and when the last placed one completes.
  const lanes = input.lanes ?? null;
  let W = 1;
  if (lanes) for (let v = 0; v < N; v++) W = Math.max(W, lanes[v] + 2);
  const laneSize = new Int32Array(G * W), laneAssigned = new Int32Array(G * W), laneDone = new Float64Array(G * W);
  const slotOf = (v: number) => (lanes ? lanes[v] + 1 : 0);
  for (let v = 0; v < N; v++) if (groups[v] >= 0) laneSize[groups[v] * W + slotOf(v)]++;
  /** Each lane's front (the first group with one of its own or a shared voxel unassigned), kept while `placed` stays the same. */
  const fronts = new Int32Array(W);
  let frontsAt = -1;
  /** The front group of a lane's slot (0: no lane, the current group), at most LANE_AHEAD groups past the current one. */
  const laneFront = (slot: number): number => {
    if (advanceGroup() >= G || slot === 0) return group;
    if (frontsAt !== placed) { frontsAt = placed; fronts.fill(-1); }
    if (fronts[slot] < 0) {
      let g = group;
      while (g < G && g < group + LANE_AHEAD && laneAssigned[g * W] === laneSize[g * W] && laneAssigned[g * W + slot] === laneSize[g * W + slot]) g++;
      fronts[slot] = g;
    }
    return fronts[slot];
  };
  /** The front group of voxel v's lane: v is current when it is in it. */
  const frontOf = (v: number): number => laneFront(slotOf(v));
  /** The unassigned voxels of the current group and of every lane's front group. */
  const currentVoxels = (): number[] => {
    if (advanceGroup() >= G) return [];
    if (!lanes) return members[group];
    let last = group;
    for (let slot = 1; slot < W; slot++) last = Math.max(last, laneFront(slot));
    const out: number[] = [];
    for (let g = group; g <= last && g < G; g++) for (const w of members[g]) if (!assigned[w] && frontOf(w) === g) out.push(w);
    return out;
  };
  /**
   * When voxel v may be placed at the earliest: once every voxel of an earlier group than its lane's front
   * that it waits for (its own lane's and those of no lane; all for a voxel of no lane) is complete.
   */
  const readyFor = (v: number): number => {
    const f = frontOf(v), slot = slotOf(v);
    let t = 0;
    for (let q = 0; q < f; q++) {
      if (slot === 0) t = Math.max(t, groupDone[q]);
      else t = Math.max(t, laneDone[q * W], laneDone[q * W + slot]);
    }
    return t;
  };
  /** With gravity, the target index of the cell under each target cell, or −1. */
  const below = new Int32Array(N).fill(-1);
  if (input.gravity) {
    const at = new Map<number, number>();
    input.target.forEach((c, v) => at.set(occ.index(c[0], c[1], c[2]), v));
    input.target.forEach((c, v) => { below[v] = at.get(occ.index(c[0], c[1], c[2] - 1)) ?? -1; });
  }

  // Voxels placed but not complete yet are BLOCKED in the occupancy until their place motion ends.
  const pending: { cell: number; t1: number }[] = [];
  /** Cells of the voxels placed so far, in the order placed. */
  const placedCells: number[] = [];
  const applyPending = (t: number) => {
    for (let k = pending.length - 1; k >= 0; k--) {
      if (pending[k].t1 <= t) {
        occ.cells[pending[k].cell] = VOXEL; pickField.changed(pending[k].cell, BLOCKED);
        pending.splice(k, 1); version++; epoch++;
      }
    }
  };

  const cellBuf = new Int32Array(8), cellBuf2 = new Int32Array(8);
  /** Robot q's pose as a one-pose start list for the searches (one buffer: a subarray per call made garbage). */
  const oneStart = new Int32Array(1);
  const poseAt = (q: number): Int32Array => { oneStart[0] = poseOf[q]; return oneStart; };
  const commitPath = (r: number, from: number, steps: SpaceTimeResult['steps']) => {
    epoch++;
    table.release(r, from);
    let pose = poseOf[r], t = from;
    for (const s of steps) {
      const n1 = world.cells(pose, cellBuf);
      for (let i = 0; i < n1; i++) table.reserve(cellBuf[i], t, s.t1, r);
      const n2 = world.cells(s.state, cellBuf2);
      for (let i = 0; i < n2; i++) table.reserve(cellBuf2[i], s.t0, s.t1, r);
      const o = s.state % ORIENTS, back = (s.state - o) / ORIENTS;
      log.push(r, moveTypeIds[s.type], s.t0, s.t1 - s.t0, ArgKind.Pose, back * 36 + (o >> 2) * 6 + HEADING[o]);
      pose = s.state; t = s.t1;
    }
    poseOf[r] = pose;
    return t;
  };
  const hold = (r: number, from: number) => {
    const n = world.cells(poseOf[r], cellBuf);
    for (let i = 0; i < n; i++) table.reserve(cellBuf[i], from, Infinity, r);
  };

  const limits = (): SearchLimits => ({ maxExpansions: input.maxExpansions ?? 200_000, deadlineMs, now });
  const run = (r: number, t: number, goal: SpaceTimeGoal): SpaceTimeResult => {
    searches++;
    const res = strategy === 'sipp'
      ? planner.plan(r, poseOf[r], t, goal, limits())
      : planWaitingAtStart(planner, r, poseOf[r], t, goal, limits(), world.minMoveS, 60);
    expansions += res.expansions;
    input.onSearched?.(res.expansions);
    if (res.status === 'limit') searchLimited = true;
    return res;
  };

  const nx = occ.nx, nxy = occ.nx * occ.ny;
  const goalBuf = new Int32Array(24 * 6);
  // Heuristic: fewest moves to the goal poses on the structure as it stands (exact for uniform timing)
  // out to the search's start, a lower bound beyond.
  // A field is kept while the structure version and goal set stay the same: pick legs keep one, place
  // and park legs another.
  // The pick poses seldom change, so their field is kept up to date cell by cell (every change of the
  // occupancy is reported to it) instead of explored again after every placement.
  const pickField = new KeptField(world), legField = world.distanceField();
  const makeGoal = (goalPoses: Map<number, number>, actionS: number, earliest: (pose: number, t: number) => number,
    field: GoalField = legField, roots?: readonly number[]): SpaceTimeGoal => {
    const goals = [...goalPoses.keys()];
    // `roots`, a superset of the goals, still gives an admissible heuristic, and one that stays the same
    // while the goals are filtered per robot and moment (pick legs: sweeps, access checks).
    field.use(roots ?? goals, version);
    const moveS = world.minMoveS;
    return {
      goals,
      isGoal: (s) => goalPoses.has(s),
      prepare: (start) => { field.moves(start); },
      h: (s) => field.atLeast(s) * moveS,
      actionS,
      earliestAction: earliest,
    };
  };

  /**
   * Primitive moves are not all reversible (a convex corner over the end of a pad cannot be undone, a
   * robot in a one-wide trench cannot turn), so a leg may only end in a pose from which the robot can go on
   * with its next leg on the structure as it stands. Answers are memoized per structure version.
   */
  const leadBuf = new Int32Array(24 * 6);
  const toPlace = world.reachMemo();
  let toPlaceVersion = -1, version = 0;
  /**
   * Cells of the voxels still to place that touch the structure (`placeList`); whether some standing pose
   * can place one of them (`placeable`: 1 yes, 0 no, -1 not known yet) is only worked out when a search
   * finds none, as a cell no pose reaches is never a search's goal anyway.
   */
  const placeCells = world.cellGoal();
  const placeList: number[] = [];
  let placeable = -1;
  /**
   * Per pose leadsToPlace was asked about: the way to a placement its last search found (its poses).
   * Where it still holds after the structure changed, its poses are known good (the tail from
   * pathHoldsFrom), and the pose's search stops at once or where it joins that tail. The answers stay the
   * same: a search stops at a good pose only where it would otherwise go on to a goal (or run out of
   * budget, which counts as yes too).
   */
  const placeWays = new Map<number, { path: Int32Array; n: number }>();
  let placeSpare: Int32Array = new Int32Array(64);
  /** A pick leg's end pose must lead to a placement of some voxel still to be placed. */
  const leadsToPlace = (pose: number): boolean => {
    if (toPlaceVersion !== version) {
      toPlace.good.clear(); toPlace.bad.clear(); toPlaceVersion = version;
      placeCells.clear(); placeList.length = 0; placeable = -1;
      advanceGroup();
      for (let g = group; g < G && layerOf(g) === layerOf(group); g++) {
        for (const w of members[g]) {
          if (!placeableNow(w)) continue;
          placeCells.add(targetIdx[w]); placeList.push(targetIdx[w]);
        }
      }
      // Lanes run ahead of the current group, into other layers.
      if (lanes) for (const w of currentVoxels()) if (!placeCells.cells.has(targetIdx[w]) && placeableNow(w)) { placeCells.add(targetIdx[w]); placeList.push(targetIdx[w]); }
    }
    const good = toPlace.good, way = placeWays.get(pose);
    let holdsFrom = way ? way.n : 0;
    if (way && !good.has(pose)) {
      holdsFrom = world.pathHoldsFrom(way.path, way.n, placeCells);
      for (let i = holdsFrom; i < way.n; i++) good.add(way.path[i]);
    }
    const known = good.has(pose);
    const found = world.reachesCached(pose, placeCells, toPlace, accessBudget);
    if (found && !known) {
      let path = world.lastPath(placeSpare), n = world.pathLength;
      // Ended on the kept way's tail: the way found, then the rest of the kept way.
      let at = holdsFrom;
      while (way && at < way.n && way.path[at] !== path[n - 1]) at++;
      if (way && at < way.n) {
        const total = n + way.n - at - 1;
        if (total > path.length) { const g = new Int32Array(2 * total); g.set(path.subarray(0, n)); path = g; }
        path.set(way.path.subarray(at + 1, way.n), n);
        n = total;
      }
      // Kept only when it ends at a placement (not at another pose's way).
      if (world.reachesCell(path[n - 1], placeCells)) {
        if (way) { placeSpare = way.path; way.path = path; way.n = n; } else { placeWays.set(pose, { path, n }); placeSpare = new Int32Array(64); }
      } else placeSpare = path;
    }
    if (found !== false) return true;
    if (placeable < 0) placeable = placeList.some((c) => world.posesReaching(c, leadBuf) > 0) ? 1 : 0;
    return placeable === 0;
  };

  /**
   * Parking: the robots' start poses, next to the stations and off the structure. There are as many as
   * robots, so one is always free; the search takes the nearest one nobody else holds. Every leg ends
   * where the robot can still get back to one (on the structure as it stands, other robots ignored).
   */
  const parking = new Map<number, number>();
  for (let q = 0; q < R; q++) parking.set(home[q], q);
  const parkGoalCells = world.cellGoal();
  for (let q = 0; q < R; q++) parkGoalCells.addPose(home[q]);
  const toPark = world.reachMemo();
  const waysToPark = new KeptWays(world, R, parkGoalCells, accessBudget);
  /**
   * Exact answer to "can a robot get back to parking" on the committed structure (`built`: every voxel
   * placed so far, those still being placed counted as built; other robots ignored): fewest moves to
   * the nearest parking endpoint, kept up to date placement by placement (PoseField.update costs about
   * what a placement changes). The bounded floods below answer "unknown" once the reachable part of the
   * structure holds more poses than their budget (the top of a 50³ cube alone has 10 000), and counting
   * that as "yes" let placements through that cut every robot on the top off from the pads (issue 5's
   * collapse at 50³, docs/multi-robot.md). A pose the field does not reach cannot get to parking with
   * other robots in the way either, so the floods run only for poses it reaches, and their "unknown"
   * stands for what the field cannot see: other robots.
   */
  const built = occ.cells.slice();
  const toParkField = new PoseField(world.moves, true);
  toParkField.resetRoots(built, home);
  parkGoalCells.guide = toParkField;
  let toParkVersion = -1;
  /**
   * The access checks' "gets back to parking" for a pose placing `cell` (CellGoal.needs): the field, or
   * with MultiInput.wayBackOverPlaced also a flood from the pose with that voxel in place (the field
   * stands for the rest of the structure; unknown counts as yes, as in the checks).
   */
  const wayBack = input.wayBackOverPlaced ? {
    has: (id: number, cell: number): boolean => {
      if (toParkField.has(id)) return true;
      if (built[cell] !== EMPTY) return false;
      built[cell] = VOXEL;
      const yes = toParkField.reachesRoot(built, id, PARK_CHECK_POSES) !== false;
      built[cell] = EMPTY;
      return yes;
    },
  } : toParkField;
  /** Whether a robot in `pose` can get back to a parking endpoint on the structure as it stands. */
  const leadsToParking = (pose: number): boolean => {
    if (toParkVersion !== version) { toPark.good.clear(); toPark.bad.clear(); toParkVersion = version; }
    const found = world.reachesCached(pose, parkGoalCells, toPark, accessBudget);
    return found === null ? toParkField.has(pose) : found;
  };

  /**
   * Fewest moves from a pose to one that places a voxel of the current group now (touching the
   * structure, not assigned yet), on the structure as it stands (a backward field from those placement
   * poses, rebuilt when the structure or the group changes): what a pick pose leaves for the next leg.
   */
  const nextField = world.distanceField();
  let nextVersion = -1, nextGroup = -1;
  const nextGoals: number[] = [];
  const toPlaceMoves = (pose: number): number => {
    advanceGroup();
    if (nextVersion !== version || nextGroup !== group) {
      nextVersion = version; nextGroup = group; nextGoals.length = 0;
      for (const w of currentVoxels()) {
        if (!placeableNow(w)) continue;
        const n = world.posesReaching(targetIdx[w], goalBuf);
        for (let k = 0; k < n; k++) nextGoals.push(goalBuf[k]);
      }
      // A copy: the field keeps the list it was given, and nextGoals is refilled in place.
      nextField.use(nextGoals.slice(), version * (G + 1) + group);
    }
    return nextField.moves(pose);
  };

  /**
   * Earliest start ≥ t of robot r's pick or place of `durS` seconds at `cell` from `pose`: the first time
   * `ready` allows (the station's queue, the placed cell free for ever) at which no one else holds the
   * cells the motion sweeps (world.sweptCells) meanwhile, so that the carried voxel never passes through
   * another robot. Infinity when never.
   */
  const sweepBuf = new Int32Array(2);
  const actionStart = (r: number, pose: number, cell: number, t: number, durS: number, ready: (t: number) => number): number => {
    const n = world.sweptCells(pose, cell, sweepBuf);
    for (;;) {
      const start = ready(t);
      let next = start;
      for (let i = 0; i < n && next < Infinity; i++) next = table.earliestFree(sweepBuf[i], next, durS, r);
      if (next === start || next === Infinity) return next;
      t = next;
    }
  };
  /**
   * Whether robot r's pick or place at `cell` from `pose` can sweep at a time the robot could be there:
   * not when another robot holds a swept cell for ever (until it plans again, after this leg is committed)
   * from before the earliest the robot could arrive (a move shifts the back cell by at most 3 cells,
   * Manhattan). Such poses are left out of a leg's goals, so that its search, and its heuristic (the
   * fewest moves to any goal), is not drawn to poses where it could never act: a search that finds no
   * goal it can act at explores all it can reach first.
   */
  const canSweep = (r: number, pose: number, cell: number, durS: number): boolean => {
    const moves = Math.ceil(cellDist(Math.floor(pose / ORIENTS), Math.floor(poseOf[r] / ORIENTS)) / 3);
    return actionStart(r, pose, cell, freeT[r] + moves * world.minMoveS, durS, (u) => u) < Infinity;
  };
  /** Reserves the cells robot r's pick or place at `cell` from `pose` sweeps over [t0, t1). */
  const reserveSweep = (r: number, pose: number, cell: number, t0: number, t1: number) => {
    const n = world.sweptCells(pose, cell, sweepBuf);
    for (let i = 0; i < n; i++) table.reserve(sweepBuf[i], t0, t1, r);
  };

  /** Goal of robot r's pick leg: any pose that reaches a supply cell; `stationOf` maps such a pose to its station. */
  const pickGoal = (r: number): { goal: SpaceTimeGoal; stationOf: Map<number, number> } => {
    const stationOf = new Map<number, number>();
    const pickRoots: number[] = [];
    // With crews, a robot picks at its home station, and at any only when none of its poses will do.
    const first = crews ? 0 : 1;
    for (let pass = first; pass < 2 && stationOf.size === 0; pass++) {
      for (let s = 0; s < S; s++) {
        const n = world.posesReaching(supplyIdx[s], goalBuf);
        for (let k = 0; k < n; k++) {
          const p = goalBuf[k];
          if (pass === first) pickRoots.push(p);
          if (pass === 0 && homeOf[r] !== s) continue;
          if (!stationOf.has(p) && canSweep(r, p, supplyIdx[s], pickS) && leadsToPlace(p) && leadsToParking(p)) stationOf.set(p, s);
        }
      }
    }
    const goal = makeGoal(stationOf, pickS, (pose, t) => {
      const s = stationOf.get(pose)!;
      return actionStart(r, pose, supplyIdx[s], t, pickS, (u) => table.earliestFree(size + s, u, pickS));
    }, pickField, pickRoots);
    // No pick starts before the first of its stations is free (a queue of robots at 16 robots per 4 stations).
    const used = [...new Set(stationOf.values())];
    goal.actionBound = (t0) => Math.min(...used.map((st) => table.earliestFree(size + st, t0, pickS)));
    // Station and pick pose for the whole trip (issue 5): charge each pick pose with the walk it leaves
    // to the next placement, less the smallest such walk (the same choice, but the search stops sooner
    // once it has found a goal). A pose whose walk is unknown (it reaches only later groups) is not charged.
    // Only on builds up to CHARGE_MAX_VOXELS: the charges' spread makes SIPP expand about twice as many
    // nodes (15³: 0.79 M against 0.40 M), and from 25³ up the builds were no shorter for it.
    if (N > CHARGE_MAX_VOXELS) return { goal, stationOf };
    let least = Infinity;
    for (const p of stationOf.keys()) least = Math.min(least, toPlaceMoves(p));
    goal.afterS = (pose) => { const m = toPlaceMoves(pose); return m === Infinity ? 0 : (m - least) * world.minMoveS; };
    return { goal, stationOf };
  };

  const touchesStructure = (cell: number): boolean => {
    if (input.gravity && Math.floor(cell / nxy) + occ.oz === 0) return true;
    for (let f = 0; f < 6; f++) if (occ.cells[cell + world.faceDelta[f]] === VOXEL) return true;
    return false;
  };
  /**
   * Voxel v may be taken now: not assigned, touching the structure, and (with gravity) not over a target
   * cell still to be built, unless that cell's voxel goes in within an earlier group (whose end every
   * placement of the current group waits for). Never a voxel under one already there (plan.md rule 5),
   * also for build orders that are not layer by layer (sequence.ts, stepped) and the later groups a
   * robot may fall back to.
   */
  const placeableNow = (v: number): boolean => {
    if (assigned[v] || !touchesStructure(targetIdx[v])) return false;
    const b = below[v];
    if (b < 0 || occ.cells[targetIdx[b]] === VOXEL) return true;
    // v waits for b's group only when b is of v's lane or of none (readyFor).
    return assigned[b] === 1 && groups[b] < frontOf(v) && (slotOf(v) === 0 || slotOf(b) === 0 || slotOf(b) === slotOf(v));
  };
  const cellDist = (a: number, b: number): number => {
    const az = Math.floor(a / nxy), bz = Math.floor(b / nxy);
    const ar = a - az * nxy, br = b - bz * nxy;
    const ay = Math.floor(ar / nx), by = Math.floor(br / nx);
    return Math.abs(ar - ay * nx - (br - by * nx)) + Math.abs(ay - by) + Math.abs(az - bz);
  };
  const layerOf = (g: number) => input.target[members[g][0]][2];
  const accessBuf = new Int32Array(24 * 6 * Math.max(1, S));
  /** The target voxel of each occupancy cell, or -1. */
  const voxelAt = new Int32Array(size).fill(-1);
  targetIdx.forEach((c, v) => { voxelAt[c] = v; });
  /**
   * The poses from which robot r may place voxel v: poses it can reach that keep the build going with v
   * in place (voxels under construction count as built). From the pose, r can get back to parking past
   * the other robots where they stand; every other robot can still get to parking, also past r standing
   * there when they are close; from the stations' pick poses some placement of another remaining
   * voxel (of v's layer, or else of the next group) is reachable, and of the layer above when one is now
   * (stationsGoOn); no voxel beside v loses its last reachable placing pose to it (cutsOffNeighbour);
   * and every other carrier still reaches a placement of another remaining voxel. The placements these
   * reach must be ones the robot can get back to parking from (some climbs cannot be undone: a 5×5
   * enclosure's two-high walls, a pyramid's one-deep treads). Unknown (search budget spent) counts as
   * yes. With `alone`, the other robots' bodies do not wall r's own way back; with `last`, r need not get
   * back, nor need the placements the checks reach (the last voxels, see placeGoal), and when every
   * voxel left but v is carried already (in hand), only every other carrier's reach of another one counts,
   * past r standing where it places v. Empty when v should not be placed now.
   */
  const otherCells = world.cellGoal();
  /**
   * Whether robot r may get to a pose placing `cell` (`own`, its poses) on the structure as it stands:
   * `reaches` within accessBudget, not false. Answers other than true are kept, so most candidates are
   * answered without a search: after false the poses visited are all the robot can reach (valid for one
   * structure version); after null (budget spent) no search from that pose can say false until a voxel
   * is placed within the bounds of what it visited (world.visitedBounds).
   */
  const ownCell = world.cellGoal(), reachable = world.poseSet();
  let allPose = -1, allVersion = -1;
  const large = new Map<number, { box: Int32Array; placedAt: number }>();
  const mayReach = (r: number, cell: number, own: readonly number[]): boolean => {
    const pose = poseOf[r];
    if (pose === allPose && version === allVersion) return own.some((p) => reachable.has(p));
    const known = large.get(pose);
    if (known) {
      while (known.placedAt < placedCells.length && !world.inBox(known.box, placedCells[known.placedAt])) known.placedAt++;
      if (known.placedAt === placedCells.length) return true;
      large.delete(pose);
    }
    ownCell.clear(); ownCell.add(cell);
    allPose = -1; // the search overwrites `reachable`
    const found = world.reaches(poseAt(r), 1, ownCell, accessBudget, -1, reachable);
    if (found === null) {
      const box = new Int32Array(6);
      world.visitedBounds(box);
      large.set(pose, { box, placedAt: placedCells.length });
    } else if (!found) { allPose = pose; allVersion = version; }
    return found !== false;
  };
  const access = world.reachMemo();
  /**
   * The unassigned voxels (ids in `others`, cells in otherCells) from the current group to the end of
   * the candidate's layer, or up to the next group with any when that is all (so a voxel taken from a
   * later group never cuts off an earlier one); built by stationsGoOn.
   */
  const others: number[] = [];
  let otherVersion = -1, otherGroup = -1, otherFrom = -1, otherZ = NaN;
  /**
   * With v (and every voxel under construction) in place in the occupancy, and the `np` pick poses of the
   * stations in accessBuf: whether from them some placement of another remaining voxel (the unassigned
   * ones from the current group to the end of v's layer, or of the next group with any: `others`,
   * otherCells) can still be reached, robots ignored, and of the layer above when they reach one now
   * (aboveReached). True when v is the last one left; unknown (search budget spent) counts as yes when
   * some pose can place another of them.
   */
  const listOthers = (v: number, g: number): void => {
    const z = input.target[v][2];
    // The list runs from the current group to the end of v's layer: groups of the stepped orders mix
    // layers, so it is kept per structure version, v's group, the current group and v's layer.
    if (otherVersion !== version || otherGroup !== g || otherFrom !== group || otherZ !== z) {
      // v is one of them (unassigned, in group g), so "another voxel remains" is others.length > 1.
      otherVersion = version; otherGroup = g; otherFrom = group; otherZ = z; otherCells.clear(); others.length = 0;
      for (let q = group; q < G; q++) {
        if (layerOf(q) !== z && others.length > 1) break;
        for (const w of members[q]) if (!assigned[w]) { otherCells.add(targetIdx[w]); others.push(w); }
      }
      // Lanes run ahead of the current group (v may be one of them).
      if (lanes) for (const w of currentVoxels()) if (!otherCells.cells.has(targetIdx[w])) { otherCells.add(targetIdx[w]); others.push(w); }
    }
  };
  // The ways the checks below found last, for the next candidate (KeptWay: true where a search might say null).
  const stationWay = new KeptWay(world), aboveWay = new KeptWay(world);
  const carrierWays = Array.from({ length: R }, () => new KeptWay(world));
  const stationsGoOn = (v: number, g: number, np: number): boolean => {
    const z = input.target[v][2];
    listOthers(v, g);
    const cell = targetIdx[v];
    if (others.length > 1) {
      // A kept way's true stands for null too: its last pose places another voxel, so someOtherPlaceable.
      const found = stationWay.reaches(accessBuf, np, otherCells, accessBudget, cell);
      if (found === false || (found === null && !someOtherPlaceable(v))) return false;
    }
    // Nor the layer above, when they reach it now (enclosure:5x5x3: its layer-1 walls, closed round
    // before anything went on top, are two voxels high and one thick, which robots can climb but not
    // come down from). Needs aboveReached(z) asked before v went in (putIn).
    if (aboveReached(z) === true && aboveWay.reaches(accessBuf, np, aboveCells, accessBudget, cell) === false) return false;
    // In the end game, nor any voxel left that they reach a placement of now (sealWatch).
    for (const w of watched) {
      if (w === v) continue;
      oneCell.clear(); oneCell.add(targetIdx[w]);
      if (world.reaches(accessBuf, np, oneCell, accessBudget) === false) return false;
    }
    return true;
  };
  /**
   * In the end game (SEAL_WATCH voxels left or fewer): the unassigned voxels whose placement the stations'
   * pick poses reach now (`watched`; robots ignored, any pose, unknown counts as no) and the robots that
   * can still build (`builders`, see `builds`), kept while nothing is committed or completed (epoch) and
   * asked before a candidate goes in (putIn). A voxel that leaves a watched one no pose within reach ends
   * the build unless a carrier stands ready (pyramid:9 at two stations: (4,7,1) on the 7×7's +y side cut
   * off the last two of its −y side); one that leaves a single builder makes it place all the rest but
   * the last from poses it can get back from (keepsBuilders).
   */
  const watched: number[] = [], oneCell = world.cellGoal(), leftCells = world.cellGoal();
  const leftBuf = new Int32Array(24 * 6 * Math.max(1, S));
  let leftEpoch = -1, builders = 0;
  const sealWatch = (): void => {
    if (leftEpoch === epoch || N - placed > SEAL_WATCH) return;
    leftEpoch = epoch; leftCells.clear(); watched.length = 0;
    for (let w = 0; w < N; w++) if (!assigned[w]) leftCells.add(targetIdx[w]);
    let np = 0;
    for (let s = 0; s < S; s++) np += world.posesReaching(supplyIdx[s], leftBuf.subarray(np));
    for (let w = 0; w < N; w++) {
      if (assigned[w]) continue;
      oneCell.clear(); oneCell.add(targetIdx[w]);
      if (world.reaches(leftBuf, np, oneCell, accessBudget) === true) watched.push(w);
    }
    builders = 0;
    for (let q = 0; q < R; q++) if (builds(q, poseOf[q], -1)) builders++;
  };
  /**
   * Whether robot q at `pose` can still build: it reaches a placement of a voxel left but `except` (robots
   * ignored, unknown counts as yes) and can get back to parking or carries a voxel (one it can still place).
   */
  const builds = (q: number, pose: number, except: number): boolean =>
    (carrying[q] === 1 || toParkField.has(pose)) && world.reaches([pose], 1, leftCells, accessBudget, except) !== false;
  /**
   * With v in place, in the end game: the poses of `ok` from which robot r placing v leaves as many robots
   * that can still build (`builds`) as there were, up to two (and the voxels left after v). pyramid:9 at
   * two stations: with three voxels of the 7×7's ring left, one robot placed (4,1,1) from a wall it could
   * not leave, and the other, alone, had to place (4,7,1) from the ring's top, where it stays too, before
   * (7,7,1), which then nobody could place.
   */
  const keepsBuilders = (r: number, v: number, ok: number[]): number[] => {
    const need = Math.min(2, builders, N - placed - 1);
    const cell = targetIdx[v];
    let n = 0;
    for (let q = 0; q < R && n < need; q++) if (q !== r && builds(q, poseOf[q], cell)) n++;
    if (n >= need) return ok;
    if (n + 1 < need) return [];
    // r has placed its voxel: it builds on only from a pose it can get back to parking from.
    const was = carrying[r];
    carrying[r] = 0;
    const kept = ok.filter((p) => builds(r, p, cell));
    carrying[r] = was;
    return kept;
  };
  /**
   * Whether the stations' pick poses reach a placement of an unassigned voxel of layer z + 1 (aboveCells)
   * from which the robot can get back to parking, on the structure as it stands (robots ignored; null:
   * unknown), kept per structure version and layer. Asked before a candidate goes in.
   */
  const aboveCells = world.cellGoal(), aboveBuf = new Int32Array(24 * 6 * Math.max(1, S));
  aboveCells.needs = wayBack;
  let aboveVersion = -1, aboveZ = NaN, aboveKnown: boolean | null = false;
  // The target's voxels by layer, so that a layer's unassigned ones are found without a pass over all N.
  const ofLayer = new Map<number, number[]>();
  input.target.forEach((c, w) => { const l = ofLayer.get(c[2]); if (l) l.push(w); else ofLayer.set(c[2], [w]); });
  const aboveReached = (z: number): boolean | null => {
    if (aboveVersion === version && aboveZ === z) return aboveKnown;
    aboveVersion = version; aboveZ = z; aboveKnown = false; aboveCells.clear();
    let any = false;
    for (const w of ofLayer.get(z + 1) ?? []) if (!assigned[w]) { aboveCells.add(targetIdx[w]); any = true; }
    if (any) {
      let np = 0;
      for (let s = 0; s < S; s++) np += world.posesReaching(supplyIdx[s], aboveBuf.subarray(np));
      aboveKnown = world.reaches(aboveBuf, np, aboveCells, accessBudget);
    }
    return aboveKnown;
  };
  /**
   * With a voxel in `cell`: every robot but r that carries one still reaches a placement of another
   * remaining voxel (otherCells, as stationsGoOn left them). A carrier cannot put its voxel down anywhere
   * else (pyramid:7's apex cut a carrier off the last corner).
   */
  const carriersGoOn = (r: number, cell: number): boolean => {
    for (let q = 0; q < R; q++) {
      if (q !== r && carrying[q] && carrierWays[q].reaches(poseAt(q), 1, otherCells, accessBudget, cell) === false) return false;
    }
    return true;
  };
  /**
   * Sets up the checks of a candidate voxel v: counts every voxel under construction as built in the
   * occupancy, runs `withoutV` and aboveReached on that structure, then puts v in the occupancy; writes
   * the stations' pick poses into accessBuf and returns how many. The way-to-parking field learns of v
   * lazily: `parks(p)` answers round the pose (`reachesRoot`: its way still holds, a detour joins one, or
   * it stays walled in) and only when that takes more than PARK_CHECK_POSES poses, or a check reads the
   * whole field (`fieldWithV`), is the field updated. takeOut(v) undoes it all.
   */
  const pendingWas: number[] = [];
  let putCell = -1, fieldUpdated = false;
  const putIn = (v: number, withoutV?: () => void): number => {
    const cell = targetIdx[v];
    pendingWas.length = 0;
    for (const p of pending) { pendingWas.push(occ.cells[p.cell]); occ.cells[p.cell] = VOXEL; }
    withoutV?.();
    aboveReached(input.target[v][2]);
    sealWatch();
    occ.cells[cell] = VOXEL;
    built[cell] = VOXEL; putCell = cell; fieldUpdated = false;
    toParkField.beginDescents();
    let np = 0;
    for (let s = 0; s < S; s++) np += world.posesReaching(supplyIdx[s], accessBuf.subarray(np));
    return np;
  };
  /**
   * The way-to-parking field's update for each candidate that kept poses in this placeGoal (`replays`:
   * poses and distances, PoseField.replay): the one that is placed needs the same update again, on the
   * same field and cells.
   */
  const replays = new Map<number, { ids: Int32Array; dists: Int32Array }>();
  const recordUpdate = (cell: number): void => {
    const n = toParkField.changes, ids = new Int32Array(n), dists = new Int32Array(n);
    for (let i = 0; i < n; i++) { ids[i] = toParkField.changedAt(i); dists[i] = toParkField.distance(ids[i]); }
    replays.set(cell, { ids, dists });
  };
  const fieldWithV = (): void => {
    if (!fieldUpdated) { toParkField.update(built, putCell, EMPTY); fieldUpdated = true; }
  };
  const parks = (p: number): boolean => {
    if (!fieldUpdated) {
      const known = toParkField.reachesRoot(built, p, PARK_CHECK_POSES);
      if (known !== null) return known;
      fieldWithV();
    }
    return toParkField.has(p);
  };
  const takeOut = (v: number): void => {
    const cell = targetIdx[v];
    occ.cells[cell] = EMPTY;
    if (fieldUpdated) toParkField.undo();
    built[cell] = EMPTY; putCell = -1; fieldUpdated = false;
    pending.forEach((p, k) => { occ.cells[p.cell] = pendingWas[k]; });
  };
  /**
   * Whether every carrier but r still reaches a placement of a voxel left other than v, on the occupancy
   * as it is (robots ignored unless blocked there), not counting voxels whose cell is taken (withBodyOf).
   */
  const handGoal = world.cellGoal();
  const carriersReach = (r: number, v: number): boolean => {
    handGoal.clear();
    for (const w of others) if (w !== v && occ.cells[targetIdx[w]] === EMPTY) handGoal.add(targetIdx[w]);
    for (let q = 0; q < R; q++) {
      if (q !== r && carrying[q] && world.reaches(poseAt(q), 1, handGoal, accessBudget) === false) return false;
    }
    return true;
  };
  /** `check()` with the body cells of a robot at `pose` blocked in the occupancy. */
  const withBodyOf = (pose: number, check: () => boolean): boolean => {
    const n = world.cells(pose, cellBuf);
    let k = 0;
    for (let i = 0; i < n; i++) if (occ.cells[cellBuf[i]] === EMPTY) { occ.cells[cellBuf[i]] = BLOCKED; cellBuf2[k++] = cellBuf[i]; }
    const yes = check();
    for (let i = 0; i < k; i++) occ.cells[cellBuf2[i]] = EMPTY;
    return yes;
  };
  const stuckBefore = new Uint8Array(R);
  /**
   * Voxels whose placement strands the placer (no pose placing them gets back to parking with them in
   * place, robots ignored): how many times in a row, the structure version of the last time, and the
   * placement count before which placeGoal's first pass skips them. Answering that costs a way-to-parking
   * field update over all it cuts off: at 50³ the stepped order's ramp down to the pad (every second
   * column of one row, a voxel a layer) is refused at every placement, each at about 7 000 poses, 20×
   * slower from 12 200 placed on (docs/multi-robot.md). Within one version the answer is the same; after
   * STRAND_EXACT refusals in a row that each cost an update of STRAND_COSTLY poses or more, it is asked
   * again only after 1, 2, 4 … STRAND_SKIP_MAX placements (cheap refusals, as on small builds, are asked
   * at every version: skipping those made 10³ with 4 robots at 4 stations 0.5 % longer).
   */
  const strandCount = new Int32Array(N), strandVersion = new Int32Array(N).fill(-1), strandUntil = new Int32Array(N);
  const strands = (v: number, cost: number): void => {
    strandVersion[v] = version;
    const n = cost >= STRAND_COSTLY ? ++strandCount[v] : (strandCount[v] = 0);
    strandUntil[v] = n > STRAND_EXACT ? placed + Math.min(1 << (n - STRAND_EXACT - 1), STRAND_SKIP_MAX) : 0;
  };
  /** Whether placeGoal's first pass skips candidate v (see strandCount); a voxel found placeable starts its count again. */
  const skipStranding = (v: number): boolean => strandVersion[v] === version || placed < strandUntil[v];
  const accessPoses = (r: number, v: number, g: number, alone = false, last = false): number[] => {
    const cell = targetIdx[v];
    const own: number[] = [];
    const nOwn = world.posesReaching(cell, goalBuf);
    for (let k = 0; k < nOwn; k++) own.push(goalBuf[k]);
    if (own.length === 0 || !mayReach(r, cell, own)) return [];
    const np = putIn(v, () => {
      neighbourPoses(v);
      // Robots left where they placed one of the last voxels cannot get back to parking anyway (below).
      for (let q = 0; q < R; q++) stuckBefore[q] = toParkField.has(poseOf[q]) ? 0 : 1;
    });
    // The robot must get from where it places v back to parking, with v in place and past the other
    // robots where they stand (two robots that each need the other's way out, in a one-wide lane, never leave).
    const walled: number[] = [];
    for (let q = 0; q < R && !alone; q++) {
      if (q === r) continue;
      const n = world.cells(poseOf[q], cellBuf);
      for (let i = 0; i < n; i++) if (occ.cells[cellBuf[i]] === EMPTY) { occ.cells[cellBuf[i]] = BLOCKED; walled.push(cellBuf[i]); }
    }
    access.good.clear(); access.bad.clear();
    // The field first: a pose it does not reach cannot get to parking past other robots either.
    // In the last placements (`last`) a robot may stay where it places: nothing is left for it to fetch.
    let parksAny = last;
    let ok: number[] = last ? own : own.filter((p) => parks(p) && (parksAny = true) && world.reachesCached(p, parkGoalCells, access, accessBudget) !== false);
    if (!parksAny) strands(v, fieldUpdated ? toParkField.changes : 0);
    otherCells.needs = nearGoal.needs = last ? null : wayBack;
    for (const c of walled) occ.cells[c] = EMPTY;
    // The checks below read the whole field (and searches consult it through `needs`).
    if (ok.length > 0) fieldWithV();
    // When every voxel left but v is already carried (the last ones: r places v and stays), the stations
    // need reach none of them, nor the parking endpoints a neighbour's poses: the carriers must (below).
    const inHand = last && N - placed - 1 <= carriers() - 1;
    if (inHand) listOthers(v, g);
    if (ok.length > 0 && !inHand && !stationsGoOn(v, g, np)) ok = [];
    if (ok.length > 0 && !inHand && N - placed <= SEAL_WATCH) ok = keepsBuilders(r, v, ok);
    // In the end game (no more voxels left after v than robots that can still get back to parking, r
    // among them), a neighbour may keep only poses its placer cannot leave: each voxel left can have a
    // robot of its own (pyramid:9's 7×7 ring at two stations: (5,7,1) first leaves (4,7,1) placeable only
    // from the ring's top, and (7,7,1) from the pad's side).
    const strandable = N - placed - 1 <= freeRobots(r) + 1;
    if (ok.length > 0 && !inHand && cutsOffNeighbour(v, strandable)) ok = [];
    // In the end game the carriers must reach their voxels past r standing where it places v (it stays).
    if (inHand) ok = ok.filter((p) => withBodyOf(p, () => carriersReach(r, v)));
    if (ok.length > 0 && !carriersGoOn(r, cell)) ok = [];
    // No other robot may be walled in where it stands at the end of its plan (it will need parking).
    // Nor by this robot standing at its placement pose, when it stands close enough to be in the way.
    // Not in the end game with every voxel in hand: nothing is left to fetch.
    for (let q = 0; q < R && ok.length > 0 && !inHand; q++) {
      if (q === r || parking.has(poseOf[q]) || stuckBefore[q]) continue;
      const way = waysToPark.mayReach(q, poseOf[q]);
      if (way === false || (way === null && !parks(poseOf[q]))) { ok = []; break; }
      const qBack = Math.floor(poseOf[q] / ORIENTS);
      ok = ok.filter((p) => {
        if (cellDist(Math.floor(p / ORIENTS), qBack) > NEAR_CELLS) return true;
        // Unknown counts as free: q reaches parking with r elsewhere (above), and only a flood sees r.
        return withBodyOf(p, () => waysToPark.mayReach(q, poseOf[q]) !== false);
      });
    }
    if (ok.length > 0 && fieldUpdated) recordUpdate(cell);
    takeOut(v);
    // mayReach found some pose placing v within r's reach; when the checks left only some of them, in the
    // end game one of those must be (pyramid:9's 7×7 ring: the one pose of (4,7,1) that gets back to
    // parking, on the ring's top, is reached by no robot; the one that is reached, at the other end, is
    // left for the last tier). Earlier the robot waits instead, as the structure may open a way there
    // (stairs:4 by ranks with 4 robots at one station: a side wall's poses, reached later).
    if (ok.length > 0 && ok.length < own.length && strandable) {
      okGoal.clear();
      for (const p of ok) okGoal.addPose(p);
      if (world.reaches(poseAt(r), 1, okGoal, accessBudget) === false) ok = [];
    }
    return ok;
  };
  const okGoal = world.cellGoal();
  /**
   * Placing a voxel takes placing poses from the voxels beside it in its layer: it fills a cell one of
   * their picks/places would sweep (a side placement one level up swings the voxel across the cell beside
   * the robot's back body cell) or a robot's body would fill. Like the single-robot planner, a voxel v is
   * only placed when every unassigned voxel beside it (same layer, Chebyshev distance 1) that loses poses,
   * and whose placing poses could be reached from the parking endpoints before, still has one that can.
   * Without this, a 3³ cube's top layer built centre first leaves the middles of its edges placeable only
   * through the centre voxel (as they were before picks and places had to keep their sweeps empty).
   * `neighbourPoses(v)` counts their poses with v not in place, `cutsOffNeighbour(v, strandable)` decides with
   * v in place; with `strandable` a neighbour that keeps only poses its placer cannot get back from counts as kept.
   */
  const near: number[] = [], nearCount: number[] = [];
  /** Per cell of a voxel not placed yet: the way from parking to a placement of it found last (KeptWay). */
  const nearWays = new Map<number, KeptWay>();
  const nearBuf = new Int32Array(24 * 6), nearGoal = world.cellGoal();
  const neighbourPoses = (v: number) => {
    near.length = nearCount.length = 0;
    const c = targetIdx[v];
    for (let dy = -1; dy <= 1; dy++) for (let dx = -1; dx <= 1; dx++) {
      const w = voxelAt[c + dx + nx * dy];
      if (w < 0 || w === v || assigned[w]) continue;
      near.push(w); nearCount.push(world.posesReaching(targetIdx[w], nearBuf));
    }
  };
  const cutsOffNeighbour = (v: number, strandable: boolean): boolean => {
    const cell = targetIdx[v];
    for (let i = 0; i < near.length; i++) {
      const w = targetIdx[near[i]];
      if (world.posesReaching(w, nearBuf) >= nearCount[i]) continue;
      nearGoal.clear(); nearGoal.add(w);
      let way = nearWays.get(w);
      if (!way) nearWays.set(w, way = new KeptWay(world));
      if (way.reaches(home, R, nearGoal, accessBudget) !== false) continue;
      if (strandable && nearGoal.needs !== null) {
        const needs = nearGoal.needs;
        nearGoal.needs = null;
        const any = world.reaches(home, R, nearGoal, accessBudget);
        nearGoal.needs = needs;
        if (any !== false) continue;
      }
      // Out of reach now: v is to blame only when it was within reach without v.
      occ.cells[cell] = EMPTY; toParkField.undo(); built[cell] = EMPTY;
      const before = world.reaches(home, R, nearGoal, accessBudget);
      occ.cells[cell] = VOXEL; built[cell] = VOXEL; toParkField.update(built, cell, EMPTY);
      if (before !== false) return true;
    }
    return false;
  };
  /** Whether some standing pose can place a voxel of otherCells other than v's (a search that ran out of budget cannot say). */
  const someOtherPlaceable = (v: number): boolean => {
    for (const w of others) if (w !== v && world.posesReaching(targetIdx[w], goalBuf) > 0) return true;
    return false;
  };

  /**
   * The last resort's look-ahead: the poses placing v (none when it fails) when, with v (and every voxel
   * under construction) in place, the stations still reach a placement of another remaining voxel and of
   * the layer above (stationsGoOn), and every other carrier one of its own (carriersGoOn), robots ignored. A voxel that fails it ends the
   * build whatever the robots do (pyramid:8's last 4×4 voxel, placed while two of the 2×2 above were
   * left, cut the 4×4's top off from the pads), whereas waiting lets the robots untangle. In the end game
   * only the poses that keep the builders (keepsBuilders).
   */
  const keepsBuildGoing = (r: number, v: number): number[] => {
    let poses = Array.from(goalBuf.subarray(0, world.posesReaching(targetIdx[v], goalBuf)));
    const np = putIn(v);
    fieldWithV();
    otherCells.needs = nearGoal.needs = wayBack;
    if (!stationsGoOn(v, groups[v], np) || !carriersGoOn(r, targetIdx[v])) poses = [];
    else if (N - placed <= SEAL_WATCH) poses = keepsBuilders(r, v, poses);
    takeOut(v);
    return poses;
  };
  /** Building robots other than r that can still get back to parking on the committed structure (other robots ignored). */
  const freeRobots = (r: number): number => {
    let n = 0;
    for (let q = 0; q < R; q++) if (q !== r && toParkField.has(poseOf[q])) n++;
    return n;
  };
  /**
   * Goal of a place leg: the placement poses of up to K voxels of the current group, closest to the
   * robot's station first, that touch the structure and keep access open. When no voxel of the current
   * group keeps access, voxels of later groups are taken, of any layer (the paper's rank order cannot
   * always hold for this robot, whose climbing needs free lanes; a layer reached only through a gap in
   * the one below needs its voxels before that gap closes: pyramid:9's apex, two layers up, before its
   * 5×5's last gap). Null when nothing can be placed now.
   */
  const placeGoal = (r: number): { goal: SpaceTimeGoal; voxelOf: Map<number, number> } | null => {
    if (advanceGroup() >= G) return null;
    replays.clear();
    const chosen: number[] = [];
    const posesOf = new Map<number, number[]>();
    let fallback: number[] = [];
    const later: number[] = [];
    // Two passes: the first skips the voxels that stranded their placer lately (skipStranding), the second,
    // only when the first chose none, asks all again (their way back may have opened meanwhile).
    const current = currentVoxels();
    let skipped = false;
    for (let pass = 0; pass < 2 && chosen.length === 0 && (pass === 0 || skipped); pass++) {
      for (let g = group; g < G && chosen.length === 0; g++) {
        const cand = closestFirst(r, (g === group ? current : lanes ? members[g].filter((w) => frontOf(w) !== g) : members[g]).filter(placeableNow));
        if (pass === 0 && g === group) fallback = cand.slice(0, K);
        else if (pass === 0 && later.length < K) later.push(...cand.slice(0, K - later.length));
        for (const v of cand) {
          if (chosen.length === K) break;
          if (pass === 0 && skipStranding(v)) { skipped = true; continue; }
          const ok = accessPoses(r, v, g);
          if (ok.length > 0) { chosen.push(v); posesOf.set(v, ok); strandCount[v] = 0; }
        }
      }
    }
    const voxelOf = new Map<number, number>();
    const take = (p: number, v: number) => { if (!voxelOf.has(p) && canSweep(r, p, targetIdx[v], placeS)) voxelOf.set(p, v); };
    for (const v of chosen) for (const p of posesOf.get(v)!) take(p, v);
    // When no voxel keeps access, the closest ones of the current group, in tiers:
    // - among the last voxels, from where the robot cannot get back (a pyramid's last gap, which cuts
    //   the layers above off from the pads), as long as the robots that still can are enough for the rest
    //   or every voxel left is carried already (accessPoses' in-hand rule);
    // - with the other robots ignored where they stand for the robot's own way back (they may still
    //   untangle), but never one that walls a robot in or cuts the stations off the voxels left;
    // - regardless (a robot-position deadlock can still move), but never one that cuts the stations or a
    //   carrier off every voxel left (keepsBuildGoing).
    // Then, when none of those passes, the closest of later groups in the same tiers: a group's last
    // voxels may all have to wait for a later group's (pyramid:9's 7×7 ring at two stations). Only then,
    // as voxels of later groups are nearer to hand at the end of each group, and taking them before the
    // current group's last resorts deadlocked a 20 × 20 × 4 slab with 16 robots.
    const tiers = (voxels: readonly number[]) => {
      if (N - placed - 1 <= freeRobots(r) || N - placed <= carriers()) {
        for (const v of voxels) for (const p of accessPoses(r, v, group, false, true)) take(p, v);
      }
      if (voxelOf.size > 0) return;
      for (const v of voxels) for (const p of accessPoses(r, v, group, true)) take(p, v);
      if (voxelOf.size > 0) return;
      for (const v of voxels) for (const p of keepsBuildGoing(r, v)) take(p, v);
    };
    if (chosen.length === 0) tiers(fallback);
    if (chosen.length === 0 && voxelOf.size === 0) tiers(later);
    if (voxelOf.size === 0) return null;
    const readyOf = new Map<number, number>();
    for (const v of voxelOf.values()) if (!readyOf.has(v)) readyOf.set(v, readyFor(v));
    const goal = makeGoal(voxelOf, placeS, (pose, t) => {
      const v = voxelOf.get(pose)!, cell = targetIdx[v];
      return actionStart(r, pose, cell, Math.max(t, readyOf.get(v)!), placeS,
        (u) => (table.isFree(cell, u, Infinity) ? u : table.earliestFree(cell, u, Infinity)));
    });
    return { goal, voxelOf };
  };

  /** Sorts voxel ids in place, closest (Manhattan) to robot r's station first, or to the robot when it has none. */
  const closestFirst = (r: number, voxels: number[]): number[] => {
    const from = station[r] >= 0 ? supplyIdx[station[r]] : Math.floor(poseOf[r] / ORIENTS);
    return voxels.sort((a, b) => cellDist(targetIdx[a], from) - cellDist(targetIdx[b], from) || a - b);
  };

  const parkGoal = (): SpaceTimeGoal => makeGoal(parking, 0, (_p, t) => t);

  /**
   * Goal of a staging leg, in the end game with every voxel left carried: a voxel can seal the way to
   * the others' placements (stairs:4's last tread: with either of its two voxels in, the other can be
   * placed only from a side wall that only the gap between them leads to). A carrier that can place
   * nothing then walks to a staging pose, one that places a voxel w left now and still will with any
   * other voxel left in place, of a w no other robot stands ready for, and waits there: accessPoses lets
   * a voxel in once every other voxel left is in the hands of a carrier that still reaches it. Null when
   * r stands at such a pose already or there is none.
   */
  const stageBuf = new Int32Array(24 * 6), stageBuf2 = new Int32Array(24 * 6);
  const stageGoal = (r: number): SpaceTimeGoal | null => {
    const left: number[] = [];
    for (let v = 0; v < N; v++) if (!assigned[v]) left.push(v);
    const stages = new Map<number, number>();
    const survives = (w: number, p: number): boolean => {
      for (const u of left) {
        const c = targetIdx[u];
        if (u === w || occ.cells[c] !== EMPTY) continue;
        occ.cells[c] = VOXEL;
        const m = world.posesReaching(targetIdx[w], stageBuf2);
        occ.cells[c] = EMPTY;
        if (!stageBuf2.subarray(0, m).includes(p)) return false;
      }
      return true;
    };
    for (const w of left) {
      if (!placeableNow(w)) continue;
      const n = world.posesReaching(targetIdx[w], stageBuf);
      const poses = Array.from(stageBuf.subarray(0, n)).filter((p) => survives(w, p));
      if (poses.includes(poseOf[r])) return null;
      let ready = false;
      for (let q = 0; q < R && !ready; q++) ready = q !== r && carrying[q] === 1 && poses.includes(poseOf[q]);
      if (!ready) for (const p of poses) if (!stages.has(p)) stages.set(p, w);
    }
    return stages.size === 0 ? null : makeGoal(stages, 0, (_p, t) => t);
  };

  /**
   * Crews: when every station is some robot's home (the station nearest its start), on builds of
   * CREW_MIN_VOXELS to CREW_MAX_VOXELS, each robot works for its home station, picking only there while it can. Free to pick anywhere, the robot free first was
   * drawn to whichever station's part of the build was not taken yet, so the four robots at 10³ roamed
   * round the structure (picks at every station, 9.7 moves a voxel against one robot's 8.8);
   * docs/multi-robot.md, "Where the makespan goes".
   */
  const homeOf = new Int32Array(R);
  const manned = new Uint8Array(S);
  for (let q = 0; q < R; q++) {
    let best = Infinity;
    for (let s = 0; s < S; s++) {
      const d = cellDist(Math.floor(home[q] / ORIENTS), supplyIdx[s]);
      if (d < best) { best = d; homeOf[q] = s; }
    }
    manned[homeOf[q]] = 1;
  }
  const crews = S > 1 && N >= CREW_MIN_VOXELS && N <= CREW_MAX_VOXELS && R <= CREW_MAX_PER_STATION * S && manned.every((m) => m === 1);
  const maxEvents = 200 * (N + R) + 1000;
  let sinceProgress = 0, prunedAt = 0;
  for (let event = 0; placed < N; event++) {
    if (event > maxEvents) return result('limit', `stopped after ${maxEvents} planning events with ${placed} of ${N} voxels placed`);
    if (now() > deadlineMs) return result('deadline', `planning time ran out with ${placed} of ${N} voxels placed`);
    // Next robot: earliest free time; at equal times robots that did not just fail go first, then the
    // one that tried least recently (so every stuck robot gets its turn to yield).
    let r = 0;
    for (let q = 1; q < R; q++) {
      if (freeT[q] < freeT[r] || (freeT[q] === freeT[r] && (failed[q] < failed[r] || (failed[q] === failed[r] && lastTry[q] < lastTry[r])))) r = q;
    }
    lastTry[r] = event;
    const t = freeT[r];
    if (t === Infinity) return result('deadlock', `every robot is parked with ${N - placed} voxels left that none can place`);
    applyPending(t);
    // Robots plan in order of their free time, so nobody asks the table about times before t any more.
    if (placed >= prunedAt + PRUNE_EVERY) { table.prune(t); prunedAt = placed; }
    let ok = false;
    searchLimited = false;
    if (failEpoch[r] === epoch) {
      // Nothing was planned or built since this robot last found no way (and searched to the end): a
      // search from a later start could only wait longer, so it fails again without searching.
    } else if (!carrying[r] && N - placed - carriers() <= 0) {
      // Nothing left to fetch: park out of the others' way, then stop planning this robot.
      if (parking.has(poseOf[r])) { freeT[r] = Infinity; continue; }
      const res = run(r, t, parkGoal());
      if (res.status === 'found') {
        hold(r, commitPath(r, t, res.steps));
        freeT[r] = Infinity;
        continue;
      }
    } else if (!carrying[r]) {
      const pg = pickGoal(r);
      const res = run(r, t, pg.goal);
      if (res.status === 'found') {
        commitPath(r, t, res.steps);
        const s = pg.stationOf.get(res.goal)!;
        table.reserve(size + s, res.actionT0, res.actionT0 + pickS, r);
        reserveSweep(r, res.goal, supplyIdx[s], res.actionT0, res.actionT0 + pickS);
        log.push(r, pickType, res.actionT0, pickS, ArgKind.Station, s);
        hold(r, res.steps.length ? res.steps[res.steps.length - 1].t1 : t);
        freeT[r] = res.actionT0 + pickS;
        carrying[r] = 1; station[r] = s;
        ok = true;
      }
    } else {
      const pg = placeGoal(r);
      if (pg) {
        const res = run(r, t, pg.goal);
        if (res.status === 'found') {
          commitPath(r, t, res.steps);
          const v = pg.voxelOf.get(res.goal)!;
          const cell = targetIdx[v];
          table.reserve(cell, res.actionT0, Infinity, VOXEL_OWNER);
          reserveSweep(r, res.goal, cell, res.actionT0, res.actionT0 + placeS);
          occ.cells[cell] = BLOCKED; pickField.changed(cell, EMPTY); nearWays.delete(cell);
          built[cell] = VOXEL;
          const replay = replays.get(cell);
          if (replay) toParkField.replay(replay.ids, replay.dists, replay.ids.length); else toParkField.update(built, cell, EMPTY);
          replays.clear();
          version++;
          placedCells.push(cell);
          pending.push({ cell, t1: res.actionT0 + placeS });
          log.push(r, placeType, res.actionT0, placeS, ArgKind.Cell, cell);
          hold(r, res.steps.length ? res.steps[res.steps.length - 1].t1 : t);
          freeT[r] = res.actionT0 + placeS;
          assigned[v] = 1;
          const g = groups[v];
          groupAssigned[g]++;
          groupDone[g] = Math.max(groupDone[g], res.actionT0 + placeS);
          laneAssigned[g * W + slotOf(v)]++;
          laneDone[g * W + slotOf(v)] = Math.max(laneDone[g * W + slotOf(v)], res.actionT0 + placeS);
          carrying[r] = 0; staged[r] = 0; placed++;
          input.onPlaced?.(placed);
          ok = true;
        }
      } else if (N - placed <= carriers()) {
        const sg = stageGoal(r);
        const res = sg ? run(r, t, sg) : null;
        if (res?.status === 'found' && res.steps.length > 0) {
          // Not progress (the no-progress count runs on): staging robots could otherwise take turns for ever.
          const end = commitPath(r, t, res.steps);
          hold(r, end);
          freeT[r] = end; failed[r] = 0; staged[r] = 1;
          continue;
        }
      }
    }
    if (ok) { failed[r] = 0; sinceProgress = 0; continue; }

    // Stuck: try to park once nobody has progressed for a round, else wait for the next event.
    sinceProgress++;
    stuckEpoch[r] = epoch;
    if (sinceProgress > R && !parking.has(poseOf[r]) && !staged[r]) {
      const res = run(r, t, parkGoal());
      if (res.status === 'found' && res.steps.length > 0) {
        commitPath(r, t, res.steps);
        const end = res.steps[res.steps.length - 1].t1;
        hold(r, end);
        freeT[r] = end; failed[r] = 0;
        // A robot that parks may free the way for the others: they get a full count of turns again (still
        // in parking mode). Bounded: a parked robot parks again only after a leg of progress.
        sinceProgress = Math.min(sinceProgress, R + 1);
        continue;
      }
    }
    if (sinceProgress > 4 * R + 4 && nobodyCanMove()) {
      if (stage + 1 < Ks.length) {
        // Carry on from the state reached with the next candidate count (another choice of voxels):
        // planning again from nothing would throw away every leg planned so far (at 50³, minutes).
        K = Ks[++stage]; advancedAt.push(placed);
        sinceProgress = 0; epoch++;
        continue;
      }
      const tried = Ks.length > 1 ? `, with ${Ks.join(', ')} candidates per placement in turn` : '';
      return result('deadlock', `no robot can make progress at t = ${t} s (${placed} of ${N} voxels placed${tried}; robot ${input.robots[r].id} ${carrying[r] ? 'carries a voxel and cannot reach a placement' : 'cannot reach a station'}; left in the current group: ${closestLeft(r)})`);
    }
    // Retry at the next event that can change the picture: another robot's turn or a voxel completing.
    let next = Infinity;
    for (let q = 0; q < R; q++) {
      if (q !== r && freeT[q] < next && (freeT[q] > t || (freeT[q] === t && !failed[q]))) next = freeT[q];
    }
    for (const p of pending) if (p.t1 > t && p.t1 < next) next = p.t1;
    if (next === Infinity) next = t; // everyone else waits too: the deadlock count above ends this
    failed[r] = 1;
    if (!searchLimited) failEpoch[r] = epoch;
    freeT[r] = next;
  }
  return result('complete', '');

  /** The cells of up to K voxels of the current group still to place, closest to robot r's station first (for a reason). */
  function closestLeft(r: number): string {
    if (advanceGroup() >= G) return 'any voxel';
    const left = closestFirst(r, members[group].filter((w) => !assigned[w]));
    const cells = left.slice(0, K).map((w) => `(${input.target[w].join(', ')})`).join(', ');
    return left.length > K ? `${cells} and ${left.length - K} more` : cells;
  }
  /**
   * Whether every robot still planning has had a turn without progress since the last change (a leg
   * committed, a voxel completed) and no voxel is still to complete. The no-progress count alone is not
   * enough: robots that wait with nothing new to try (parked, failed at this epoch) use up its turns
   * within one instant, and with 16 robots at one station it ran out before the carriers, free a few
   * seconds later, had theirs (a 6³ cube by ranks stopped at 205 of 216).
   */
  function nobodyCanMove(): boolean {
    if (pending.length > 0) return false;
    for (let q = 0; q < R; q++) if (freeT[q] < Infinity && stuckEpoch[q] !== epoch) return false;
    return true;
  }
  function carriers(): number {
    let n = 0;
    for (let q = 0; q < R; q++) n += carrying[q];
    return n;
  }
}
