import { FACE_DIR } from '../../lattice/faces.ts';
import { EMPTY as EMPTY_CELL, VOXEL as VOXEL_CELL, type Occupancy } from '../../robot/occupancy.ts';
import { HEADING, ORIENTS as POSE_ORIENTS } from '../../robot/pose.ts';
import { MOVE_COUNT, MOVE_TYPES, MoveTable, PRIMITIVES, REACH, ReachTable } from '../../robot/primitives.ts';
import { PoseField } from '../astar.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import type { SpaceTimeWorld } from './sipp.ts';

// Module-level copies of imported constants used in hot loops (some loaders turn imports into getters).
const ORIENTS = POSE_ORIENTS, VOXEL = VOXEL_CELL, EMPTY = EMPTY_CELL, REACH_N = REACH.length;
/** Farthest (cells, along any axis) from a pose's back cell that the legality of a move from it reads. */
const MOVE_RADIUS = Math.max(...Object.values(PRIMITIVES).flatMap((m) => [...m.voxels, ...m.empty].flatMap((c) => c.map(Math.abs))));

/**
 * A set of integers in [0, size) (pose ids, cell indices) on one generation stamp per element, so
 * clearing is O(1) (amortized: one fill every 65 535 clears) and a search allocates nothing. Out-of-range
 * ids are never members. Two bytes per element: the searches are bound by cache misses on these sets
 * (profiled at 15³: a quarter of all time with 32-bit stamps), while one byte made the refills cost 5%
 * at 50³ (6 M pose ids, a refill every 255 searches).
 */
export class StampSet {
  private readonly stamp: Uint16Array;
  private gen = 1;
  constructor(readonly size: number) { this.stamp = new Uint16Array(size); }
  has(i: number): boolean { return this.stamp[i] === this.gen; }
  add(i: number): void { this.stamp[i] = this.gen; }
  clear(): void {
    if (++this.gen === 0x10000) { this.stamp.fill(0); this.gen = 1; }
  }
}

/** Goal cells whose distances a CellGoal keeps one by one; beyond that, only their bounding box. */
const GOAL_LISTED = 8;

/**
 * The cells a reachability search must be able to pick from or place into (occupancy indices), with a
 * distance estimate for a best-first search: Manhattan distance (cells) to the nearest of the first few
 * cells added, or to the bounding box of all of them when there are more.
 */
export class CellGoal {
  readonly cells: StampSet;
  /** Lattice coordinates (box-relative) of each cell: x, y, z at 3 × index. */
  private readonly coords: Int16Array;
  private readonly xyz = new Int32Array(3 * GOAL_LISTED);
  private count = 0;
  private readonly lo = new Int32Array(3);
  private readonly hi = new Int32Array(3);

  constructor(coords: Int16Array) {
    this.cells = new StampSet(coords.length / 3);
    this.coords = coords;
  }

  clear(): void { this.cells.clear(); this.poses?.clear(); this.count = 0; }

  /**
   * Exact moves to the goal for the poses a field reaches, when the caller keeps one (PoseField towards
   * the goal poses): the searches then go best-first on it instead of on cell distance, so a way that
   * exists costs about its length in poses even when it leads far round. Poses it does not reach come last.
   */
  guide: { has(id: number): boolean; distance(id: number): number } | null = null;

  /**
   * When set, only poses in it count as reaching a goal cell (the access checks: poses that can get back
   * to parking, since some climbs cannot be undone); `cell` is the goal cell the pose reaches.
   */
  needs: { has(id: number, cell: number): boolean } | null = null;

  add(cell: number): void {
    if (this.cells.has(cell)) return;
    this.cells.add(cell);
    this.addPoint(cell);
  }

  /** Poses that count as goals themselves (parking endpoints), whatever they reach. */
  private poses: StampSet | null = null;
  addPose(id: number): void {
    this.poses ??= new StampSet(this.cells.size * ORIENTS);
    this.poses.add(id);
    this.addPoint((id - id % ORIENTS) / ORIENTS);
  }
  hasPose(id: number): boolean { return this.poses !== null && this.poses.has(id); }

  private addPoint(cell: number): void {
    const x = this.coords[3 * cell], y = this.coords[3 * cell + 1], z = this.coords[3 * cell + 2];
    if (this.count < GOAL_LISTED) { this.xyz[3 * this.count] = x; this.xyz[3 * this.count + 1] = y; this.xyz[3 * this.count + 2] = z; }
    if (this.count === 0) { this.lo[0] = this.hi[0] = x; this.lo[1] = this.hi[1] = y; this.lo[2] = this.hi[2] = z; }
    else {
      if (x < this.lo[0]) this.lo[0] = x; else if (x > this.hi[0]) this.hi[0] = x;
      if (y < this.lo[1]) this.lo[1] = y; else if (y > this.hi[1]) this.hi[1] = y;
      if (z < this.lo[2]) this.lo[2] = z; else if (z > this.hi[2]) this.hi[2] = z;
    }
    this.count++;
  }

  /** Estimated cells from occupancy index `cell` to the goal cells (0 when there are none). */
  distance(cell: number): number {
    const x = this.coords[3 * cell], y = this.coords[3 * cell + 1], z = this.coords[3 * cell + 2];
    if (this.count > GOAL_LISTED) {
      const lo = this.lo, hi = this.hi;
      return (x < lo[0] ? lo[0] - x : x > hi[0] ? x - hi[0] : 0) + (y < lo[1] ? lo[1] - y : y > hi[1] ? y - hi[1] : 0) +
        (z < lo[2] ? lo[2] - z : z > hi[2] ? z - hi[2] : 0);
    }
    let best = this.count === 0 ? 0 : Infinity;
    for (let i = 0; i < 3 * this.count; i += 3) {
      const d = Math.abs(x - this.xyz[i]) + Math.abs(y - this.xyz[i + 1]) + Math.abs(z - this.xyz[i + 2]);
      if (d < best) best = d;
    }
    return best;
  }
}

/** What `RobotWorld.reachesCached` has learnt for one occupancy and one goal set. */
export interface ReachMemo { readonly good: StampSet; readonly bad: StampSet }

/**
 * The inchworm robot on a changing structure as a `SpaceTimeWorld`: states are packed pose ids
 * (`backCellIndex * 24 + orient`, robot/primitives.ts), the cells a pose fills are its two body cells
 * (occupancy indices), and moves come from the primitive table's `MoveTable` on the live occupancy.
 * The occupancy is shared and mutated by the scheduler as voxels are placed.
 */
export class RobotWorld implements SpaceTimeWorld {
  readonly moves: MoveTable;
  /** Duration (s) of each move code (index into MOVE_TYPES). */
  readonly moveS: Float64Array;
  readonly minMoveS: number;
  private readonly types = new Uint8Array(MOVE_COUNT);
  private readonly poses = new Int32Array(MOVE_COUNT);
  /** Index delta of each face normal, and of each orientation's heading. */
  readonly faceDelta: Int32Array;
  /** Index delta of each orientation's heading and normal. */
  readonly headDelta: Int32Array;
  readonly normalDelta: Int32Array;
  /** Which poses can pick or place a cell (shared with the single-robot simulation). */
  readonly reach: ReachTable;

  constructor(readonly occ: Occupancy, timing: TimingTable = {}) {
    this.moves = new MoveTable(occ);
    this.moveS = Float64Array.from(MOVE_TYPES, (t) => timing[t] ?? DEFAULT_MOTION_S);
    this.minMoveS = Math.min(...this.moveS);
    const nx = occ.nx, nxy = occ.nx * occ.ny;
    this.faceDelta = Int32Array.from({ length: 6 }, (_, f) => FACE_DIR[3 * f] + nx * FACE_DIR[3 * f + 1] + nxy * FACE_DIR[3 * f + 2]);
    this.headDelta = Int32Array.from({ length: ORIENTS }, (_, o) => this.faceDelta[HEADING[o]]);
    this.normalDelta = Int32Array.from({ length: ORIENTS }, (_, o) => this.faceDelta[o >> 2]);
    this.reach = new ReachTable(occ);
    this.reachDelta = Int32Array.from(this.reach.reachToBack, (d) => -d);
    this.visited = this.poseSet();
    this.coords = new Int16Array(3 * occ.cells.length);
    for (let z = 0, i = 0; z < occ.nz; z++) for (let y = 0; y < occ.ny; y++) for (let x = 0; x < occ.nx; x++, i += 3) {
      this.coords[i] = x; this.coords[i + 1] = y; this.coords[i + 2] = z;
    }
    this.bucketHead = new Int32Array(occ.nx + occ.ny + occ.nz + 1).fill(-1);
  }

  cells(state: number, out: Int32Array): number {
    const o = state % ORIENTS, back = (state - o) / ORIENTS;
    const n = this.normalDelta[o];
    out[0] = back + n;
    out[1] = back + this.headDelta[o] + n;
    return 2;
  }

  expand(state: number, outStates: Int32Array, outDurS: Float64Array, outTypes: Int32Array): number {
    const k = this.moves.expand(this.occ.cells, state, this.types, this.poses);
    for (let i = 0; i < k; i++) {
      outStates[i] = this.poses[i];
      outTypes[i] = this.types[i];
      outDurS[i] = this.moveS[this.types[i]];
    }
    return k;
  }

  /** True when pose `id` stands on the occupancy as it is: both feet on voxels, both body cells empty. */
  canStand(id: number): boolean {
    const o = id % ORIENTS, back = (id - o) / ORIENTS;
    const c = this.occ.cells;
    const front = back + this.headDelta[o], n = this.normalDelta[o];
    return c[back] === VOXEL && c[front] === VOXEL && c[back + n] === EMPTY && c[front + n] === EMPTY;
  }

  private readonly visited: StampSet;
  /** Lattice coordinates (box-relative) of each cell: x, y, z at 3 × index. */
  private readonly coords: Int16Array;
  // The searches' open list: a bucket queue on the integer goal distance (CellGoal.distance), each bucket
  // a stack of queue slots linked through `slotNext`; `bucketMin` is a lower bound on the least non-empty one.
  private bucketHead: Int32Array;
  private slotNext = new Int32Array(1024);
  private bucketMin = 0;
  private bucketMax = -1;
  private queue = new Int32Array(1024);
  private parent = new Int32Array(1024);
  /** Per orientation × REACH cell, the index delta from the back voxel to the reach cell. */
  private readonly reachDelta: Int32Array;

  /**
   * True when pose `id` stands on the occupancy as it is and a pick/place from it reaches a cell of
   * `goal` other than `except` with the cells it sweeps empty (the same poses as `posesReaching` of those
   * cells), or it is one of the goal's own poses.
   */
  reachesCell(id: number, goal: CellGoal, except = -1): boolean {
    const o = id % ORIENTS, back = (id - o) / ORIENTS;
    const c = this.occ.cells;
    const front = back + this.headDelta[o], n = this.normalDelta[o];
    if (c[back] !== VOXEL || c[front] !== VOXEL || c[back + n] !== EMPTY || c[front + n] !== EMPTY) return false;
    if (goal.hasPose(id)) return true;
    const cells = goal.cells, clear = this.reach.clear, clearCount = this.reach.clearCount;
    for (let k = 0, i = o * REACH_N; k < REACH_N; k++, i++) {
      const cell = back + this.reachDelta[i];
      if (cell === except || !cells.has(cell)) continue;
      const nc = clearCount[i];
      if ((nc > 0 && c[back + clear[2 * i]] !== EMPTY) || (nc > 1 && c[back + clear[2 * i + 1]] !== EMPTY)) continue;
      if (goal.needs !== null && !goal.needs.has(id, cell)) continue;
      return true;
    }
    return false;
  }

  /**
   * Static reachability on the occupancy as it is (no other robots): true when from some pose of `from`
   * a pose that reaches a cell of `goal` (other than `except`, see `reachesCell`) can be reached, within
   * `maxPoses` visited poses; `null` when the budget ran out first (unknown). Whether it says false does
   * not depend on the order poses are visited in (false needs the whole reachable set, within the
   * budget), so the search goes best-first towards the goal (`CellGoal.distance`, a bucket queue): a
   * reachable goal costs about the length of the way to it, not a flood of everything nearer. The poses
   * visited are left in `visited`: after false, the whole set reachable from `from`.
   */
  reaches(from: ArrayLike<number>, fromCount: number, goal: CellGoal, maxPoses: number, except = -1, visited = this.visited): boolean | null {
    visited.clear(); this.openClear();
    let tail = 0;
    for (let i = 0; i < fromCount; i++) {
      const p = from[i];
      if (visited.has(p)) continue;
      visited.add(p);
      tail = this.enqueue(tail, p, -1, goal);
    }
    const cells = this.occ.cells, types = this.types, poses = this.poses;
    for (let popped = 1, at = this.openPop(); at >= 0; popped++, at = this.openPop()) {
      const p = this.queue[at];
      if (this.reachesCell(p, goal, except)) { this.foundAt = at; return true; }
      if (popped > maxPoses) { this.lastTail = tail; return null; }
      const k = this.moves.expand(cells, p, types, poses);
      for (let i = 0; i < k; i++) {
        const q = poses[i];
        if (visited.has(q)) continue;
        visited.add(q);
        tail = this.enqueue(tail, q, at, goal);
      }
    }
    return false;
  }

  /**
   * Like `reaches` from one pose, with memory: `memo.good` holds poses known to reach a goal and
   * `memo.bad` poses known not to (both valid for one occupancy and one goal set; the caller clears them
   * when either changes). On success every pose on the path found joins `good`; when the search runs dry
   * every pose visited joins `bad`. Returns null when `maxPoses` ran out first.
   */
  reachesCached(from: number, goal: CellGoal, memo: ReachMemo, maxPoses: number): boolean | null {
    const good = memo.good, bad = memo.bad;
    if (good.has(from)) { this.foundAt = -1; return true; }
    if (bad.has(from)) return false;
    const visited = this.visited;
    visited.clear(); this.openClear();
    visited.add(from);
    let tail = this.enqueue(0, from, -1, goal);
    const cells = this.occ.cells, types = this.types, poses = this.poses;
    for (let popped = 1, at = this.openPop(); at >= 0; popped++, at = this.openPop()) {
      const p = this.queue[at];
      if (good.has(p) || this.reachesCell(p, goal)) {
        for (let k = at; k >= 0; k = this.parent[k]) good.add(this.queue[k]);
        this.foundAt = at;
        return true;
      }
      if (popped > maxPoses) return null;
      const k = this.moves.expand(cells, p, types, poses);
      for (let i = 0; i < k; i++) {
        const q = poses[i];
        if (visited.has(q) || bad.has(q)) continue;
        visited.add(q);
        tail = this.enqueue(tail, q, at, goal);
      }
    }
    for (let k = 0; k < tail; k++) bad.add(this.queue[k]);
    return false;
  }

  private growQueue(): void {
    const n = this.queue.length * 2;
    const q = new Int32Array(n); q.set(this.queue); this.queue = q;
    const pa = new Int32Array(n); pa.set(this.parent); this.parent = pa;
    const sn = new Int32Array(n); sn.set(this.slotNext); this.slotNext = sn;
  }

  /** Queue slot of the goal pose the last `reaches` that said true found (reachesCached: see lastPath). */
  private foundAt = -1;
  /** Poses the last `reaches` that said null had queued. */
  private lastTail = 0;

  /**
   * After a `reaches` that said null: writes into `box` (lo x, y, z, hi x, y, z, box-relative cells) the
   * bounds of the back cells of every pose it visited, grown by how far a move reads. A later change of
   * the structure outside the box, or one that only turns a cell into a voxel (moves need cells to be
   * voxels or empty, never anything else), leaves every move it made legal: a search from the same start
   * would still visit more than its budget, so it would not say false.
   */
  visitedBounds(box: Int32Array): void {
    box.fill(0x7fffffff, 0, 3); box.fill(-0x7fffffff, 3, 6);
    for (let k = 0; k < this.lastTail; k++) {
      const p = this.queue[k], c = 3 * ((p - p % ORIENTS) / ORIENTS);
      for (let a = 0; a < 3; a++) {
        const v = this.coords[c + a];
        if (v < box[a]) box[a] = v;
        if (v > box[3 + a]) box[3 + a] = v;
      }
    }
    for (let a = 0; a < 3; a++) { box[a] -= MOVE_RADIUS; box[3 + a] += MOVE_RADIUS; }
  }

  /** Whether occupancy index `cell` lies in `box` (as visitedBounds writes it). */
  inBox(box: Int32Array, cell: number): boolean {
    const c = 3 * cell;
    for (let a = 0; a < 3; a++) if (this.coords[c + a] < box[a] || this.coords[c + a] > box[3 + a]) return false;
    return true;
  }

  /**
   * Writes the way the last `reaches` that said true found (its poses, from a start pose to the goal pose)
   * into `out`, grown when too short; returns `out` and leaves the pose count in `pathLength`. Valid until
   * the next search. After a `reachesCached` that said true: the way to the pose where it stopped, a goal
   * pose or one it knew to be good (none when it knew the start).
   */
  lastPath(out: Int32Array): Int32Array {
    let n = 0;
    for (let k = this.foundAt; k >= 0; k = this.parent[k]) n++;
    if (n > out.length) out = new Int32Array(2 * n);
    this.pathLength = n;
    for (let k = this.foundAt, i = n - 1; k >= 0; k = this.parent[k], i--) out[i] = this.queue[k];
    return out;
  }
  pathLength = 0;

  /**
   * Where the `n` poses of `path` still are a way to `goal` on the occupancy as it is: the least j such
   * that each pose of path[j..n) after the first is one move from the one before and the last reaches a
   * goal cell other than `except` (`reachesCell`); n when the last no longer does. 0: the whole path
   * holds, and `reaches` from path[0] would not say false. Costs one move's legality per pose checked.
   */
  pathHoldsFrom(path: Int32Array, n: number, goal: CellGoal, except = -1): number {
    if (n === 0 || !this.reachesCell(path[n - 1], goal, except)) return n;
    const cells = this.occ.cells;
    let j = n - 1;
    while (j > 0 && this.moves.leadsTo(cells, path[j - 1], path[j])) j--;
    return j;
  }

  /** Appends pose `p` (found from queue slot `par`) to the search queue and the open list; returns the new tail. */
  private enqueue(tail: number, p: number, par: number, goal: CellGoal): number {
    if (tail === this.queue.length) this.growQueue();
    this.queue[tail] = p; this.parent[tail] = par;
    const guide = goal.guide;
    let d: number;
    if (guide === null) d = goal.distance((p - p % ORIENTS) / ORIENTS);
    else {
      // The last bucket holds the poses the field does not reach; field distances stay below it.
      if (!guide.has(p)) d = this.bucketHead.length - 1;
      else if ((d = guide.distance(p)) >= this.bucketHead.length - 1) this.growBuckets(d + 2);
    }
    this.slotNext[tail] = this.bucketHead[d]; this.bucketHead[d] = tail;
    if (d < this.bucketMin) this.bucketMin = d;
    if (d > this.bucketMax) this.bucketMax = d;
    return tail + 1;
  }

  /** The open queue slot nearest the goal (the latest found among equals), or -1 when none is left. */
  private openPop(): number {
    const head = this.bucketHead;
    while (this.bucketMin <= this.bucketMax) {
      const at = head[this.bucketMin];
      if (at >= 0) { head[this.bucketMin] = this.slotNext[at]; return at; }
      this.bucketMin++;
    }
    return -1;
  }

  private growBuckets(n: number): void {
    const b = new Int32Array(Math.max(n, 2 * this.bucketHead.length)).fill(-1);
    b.set(this.bucketHead); this.bucketHead = b;
  }

  private openClear(): void {
    if (this.bucketMax >= 0) this.bucketHead.fill(-1, 0, this.bucketMax + 1);
    this.bucketMin = this.bucketHead.length; this.bucketMax = -1;
  }

  /** A field of fewest moves to a goal set on this world's structure (see DistanceField). */
  distanceField(): DistanceField { return new DistanceField(this); }

  /** A set over this world's pose ids (24 per cell). */
  poseSet(): StampSet { return new StampSet(this.occ.cells.length * ORIENTS); }
  /** An empty set of goal cells for the reachability searches. */
  cellGoal(): CellGoal { return new CellGoal(this.coords); }
  /** Known-good and known-bad poses for `reachesCached`. */
  reachMemo(): ReachMemo { return { good: this.poseSet(), bad: this.poseSet() }; }

  /**
   * Writes into `out` every standing pose whose pick/place reach (REACH) contains occupancy index `cell`
   * with the cells that pick/place sweeps (REACH[k].clear) empty, as the single-robot simulation asks;
   * returns how many (at most 24 × 6).
   */
  posesReaching(cell: number, out: Int32Array): number {
    return this.reach.posesReachingInto(this.occ.cells, cell, out);
  }

  /**
   * Writes into `out` (room for 2) the occupancy indices of the cells a pick from or place into `cell`
   * sweeps from pose `id` (REACH[k].clear); returns how many, 0 also when `cell` is out of its reach.
   */
  sweptCells(id: number, cell: number, out: Int32Array): number {
    const o = id % ORIENTS, back = (id - o) / ORIENTS;
    for (let i = o * REACH_N, end = i + REACH_N; i < end; i++) {
      if (back + this.reachDelta[i] !== cell) continue;
      const n = this.reach.clearCount[i];
      for (let j = 0; j < n; j++) out[j] = back + this.reach.clear[2 * i + j];
      return n;
    }
    return 0;
  }
}

/**
 * Fewest moves from any pose to a set of goal poses on the structure as it stands (other robots ignored):
 * an exact heuristic for space-time searches towards those goals, and a proof that a pose cannot reach
 * them at all. A breadth-first search backwards from the goals (MoveTable.expandInto), resumed only as
 * far as the poses asked about with `moves` need (after "reverse resumable A*"); `atLeast` answers from
 * what is explored, so a search that asks `moves` of its start and `atLeast` of the rest explores a ball
 * around the goals out to the start and no further. Valid for one occupancy: `reset` when the
 * structure or the goals change. Memory: two 32-bit numbers per pose id of the box.
 */
export class DistanceField implements GoalField {
  private readonly seen: StampSet;
  private readonly dist: Int32Array;
  private queue = new Int32Array(1024);
  private head = 0;
  private tail = 0;
  private readonly pred = new Int32Array(ORIENTS * MOVE_COUNT);

  constructor(private readonly world: RobotWorld) {
    this.seen = world.poseSet();
    this.dist = new Int32Array(this.seen.size);
  }

  private goals: readonly number[] = [];
  private version = NaN;

  /**
   * Makes this the field of `goals` on the structure at `version` (a number the caller changes whenever
   * the occupancy changes): what was explored is kept when both are the same as last time.
   */
  use(goals: readonly number[], version: number): void {
    if (version === this.version && goals.length === this.goals.length && goals.every((g, i) => g === this.goals[i])) return;
    this.goals = goals; this.version = version;
    this.seen.clear();
    this.head = this.tail = 0;
    for (const g of goals) if (!this.seen.has(g)) this.discover(g, 0);
  }

  /**
   * A lower bound on `moves(id)` from what has been explored so far, without exploring further: exact
   * for the poses found, one more than the distance of the last pose expanded for the others (every pose
   * nearer than that has been found), Infinity once everything reachable has been explored.
   */
  atLeast(id: number): number {
    if (this.seen.has(id)) return this.dist[id];
    if (this.head === this.tail) return Infinity;
    return this.head === 0 ? 1 : this.dist[this.queue[this.head - 1]] + 1;
  }

  /** Fewest moves from pose `id` to a goal; Infinity when no sequence of moves gets there. */
  moves(id: number): number {
    const seen = this.seen;
    if (seen.has(id)) return this.dist[id];
    const cells = this.world.occ.cells, moves = this.world.moves, pred = this.pred;
    while (this.head < this.tail) {
      const q = this.queue[this.head++];
      const d = this.dist[q] + 1;
      const n = moves.expandInto(cells, q, null, pred, true);
      for (let i = 0; i < n; i++) if (!seen.has(pred[i])) this.discover(pred[i], d);
      if (seen.has(id)) return this.dist[id];
    }
    return Infinity;
  }

  private discover(p: number, d: number): void {
    this.seen.add(p);
    this.dist[p] = d;
    if (this.tail === this.queue.length) { const q = new Int32Array(this.tail * 2); q.set(this.queue); this.queue = q; }
    this.queue[this.tail++] = p;
  }
}

/** Fewest moves to a goal set, as a space-time search's heuristic reads it (DistanceField, KeptField). */
export interface GoalField {
  /** Makes this the field of `goals` on the structure at `version` (see DistanceField.use). */
  use(goals: readonly number[], version: number): void;
  /** Fewest moves from pose `id` to a goal; Infinity when none can be reached. */
  moves(id: number): number;
  /** A lower bound on `moves(id)` from what is known without exploring further. */
  atLeast(id: number): number;
}

/**
 * Fewest moves to a goal set that seldom changes (the stations' pick poses), for the whole structure,
 * kept up to date as single cells change (`changed`, PoseField.update: about what a placement changes)
 * where a DistanceField is explored again after every placement. The same distances as a DistanceField
 * of the same goals on the same occupancy; `use` floods anew only when the goals change (the version
 * is not needed: the caller reports every change of the occupancy).
 */
export class KeptField implements GoalField {
  private readonly field: PoseField;
  private goals: number[] = [];
  private valid = false;

  constructor(private readonly world: RobotWorld) { this.field = new PoseField(world.moves, true); }

  use(goals: readonly number[]): void {
    if (this.valid && goals.length === this.goals.length && goals.every((g, i) => g === this.goals[i])) return;
    this.goals = goals.slice();
    this.field.resetRoots(this.world.occ.cells, this.goals);
    this.valid = true;
  }

  /** Brings the field up to date after occupancy index `cell` changed from state `was` to what it is now. */
  changed(cell: number, was: number): void {
    if (this.valid) this.field.update(this.world.occ.cells, cell, was);
  }

  moves(id: number): number { return this.field.has(id) ? this.field.distance(id) : Infinity; }
  atLeast(id: number): number { return this.moves(id); }
}

/**
 * The way the last search through it found (the poses `reaches` found), checked again before searching
 * anew: asked again whether some pose of `from` gets to a goal, it answers true at once while that way
 * still holds (it starts at one of `from`, each of its moves is still legal and its last pose still
 * reaches a goal cell other than `except`). Then `reaches` could not say false, but it could run out of
 * budget first (null): for questions that only tell false from the rest. The same checks ask such a
 * question for every candidate voxel, each with the candidate in place, and the way found for the last
 * one mostly holds for the next.
 */
export class KeptWay {
  private path: Int32Array = new Int32Array(64);
  private length = 0;

  constructor(private readonly world: RobotWorld) {}

  /** As world.reaches(from, fromCount, goal, maxPoses, except), but true while the kept way holds (see above). */
  reaches(from: ArrayLike<number>, fromCount: number, goal: CellGoal, maxPoses: number, except = -1): boolean | null {
    const world = this.world;
    if (this.length > 0 && world.pathHoldsFrom(this.path, this.length, goal, except) === 0) {
      for (let i = 0; i < fromCount; i++) if (from[i] === this.path[0]) return true;
    }
    const found = world.reaches(from, fromCount, goal, maxPoses, except);
    if (found) { this.path = world.lastPath(this.path); this.length = world.pathLength; } else this.length = 0;
    return found;
  }
}

/**
 * One way per robot to a fixed goal (the poses `reaches` found), checked again before searching anew:
 * whether a robot may still get to the goal is asked after every small change of the structure (a voxel
 * in place, a cell walled by another robot), and the way found last time mostly still holds.
 */
export class KeptWays {
  private readonly paths: Int32Array[];
  private readonly lengths: Int32Array;
  private readonly from = new Int32Array(1);
  /** The part of a broken way that still holds, as a goal to join it again. */
  private readonly rest: CellGoal;
  private spare: Int32Array = new Int32Array(64);

  constructor(private readonly world: RobotWorld, robots: number, private readonly goal: CellGoal, private readonly maxPoses: number) {
    this.paths = Array.from({ length: robots }, () => new Int32Array(64));
    this.lengths = new Int32Array(robots);
    this.rest = world.cellGoal();
  }

  /**
   * Whether robot `k` in pose `from` can get to the goal on the occupancy as it is, as `reaches` within
   * `maxPoses` answers it (null: unknown, the budget ran out): true at once while its kept way holds;
   * when only its end holds, a search for a way to join that end (usually a short detour); else a new
   * search for the goal.
   */
  mayReach(k: number, from: number): boolean | null {
    const world = this.world, n = this.lengths[k];
    let path = this.paths[k];
    this.from[0] = from;
    if (n > 0 && path[0] === from) {
      const j = world.pathHoldsFrom(path, n, this.goal);
      if (j === 0) return true;
      if (j < n) {
        this.rest.clear();
        for (let i = j; i < n; i++) this.rest.addPose(path[i]);
        if (world.reaches(this.from, 1, this.rest, this.maxPoses)) {
          // The detour found, then the kept way from the pose where it joins.
          const head = this.spare = world.lastPath(this.spare), m = world.pathLength;
          let at = j;
          while (path[at] !== head[m - 1]) at++;
          const total = m + n - at - 1;
          if (total > head.length) { const g = new Int32Array(2 * total); g.set(head.subarray(0, m)); this.spare = g; }
          this.spare.set(path.subarray(at + 1, n), m);
          this.paths[k] = this.spare; this.spare = path; this.lengths[k] = total;
          return true;
        }
      }
    }
    const found = world.reaches(this.from, 1, this.goal, this.maxPoses);
    if (found) { path = this.paths[k] = world.lastPath(path); this.lengths[k] = world.pathLength; }
    return found;
  }
}
