import { FACE_DIR } from '../../lattice/faces.ts';
import { EMPTY as EMPTY_CELL, VOXEL as VOXEL_CELL, type Occupancy } from '../../robot/occupancy.ts';
import { HEADING, ORIENTS as POSE_ORIENTS } from '../../robot/pose.ts';
import { MOVE_COUNT, MOVE_TYPES, MoveTable, ReachTable } from '../../robot/primitives.ts';
import { DEFAULT_MOTION_S, type TimingTable } from '../simulate.ts';
import type { SpaceTimeWorld } from './sipp.ts';

// Module-level copies of imported constants used in hot loops (some loaders turn imports into getters).
const ORIENTS = POSE_ORIENTS, VOXEL = VOXEL_CELL, EMPTY = EMPTY_CELL;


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

  private stamp: Uint32Array | null = null;
  private stampGen = 0;
  private queue = new Int32Array(1024);

  /**
   * Static reachability on the occupancy as it is (no other robots): true when some pose of `goals` can
   * be reached from some pose of `from` (a pose in both counts), within `maxPoses` visited poses; `null`
   * when the budget ran out first (unknown). A breadth-first search over the move graph.
   */
  reaches(from: ArrayLike<number>, fromCount: number, goals: (pose: number) => boolean, maxPoses: number): boolean | null {
    const gen = this.nextGeneration(), stamp = this.stamp!;
    let head = 0, tail = 0;
    const push = (p: number) => {
      if (stamp[p] === gen) return;
      stamp[p] = gen;
      if (tail === this.queue.length) { const q = new Int32Array(tail * 2); q.set(this.queue); this.queue = q; }
      this.queue[tail++] = p;
    };
    for (let i = 0; i < fromCount; i++) push(from[i]);
    while (head < tail) {
      const p = this.queue[head++];
      if (goals(p)) return true;
      if (head > maxPoses) return null;
      const k = this.moves.expand(this.occ.cells, p, this.types, this.poses);
      for (let i = 0; i < k; i++) push(this.poses[i]);
    }
    return false;
  }

  private parent = new Int32Array(1024);

  /** Starts a new search over the visited stamps (one Uint32 per pose, cleared only on wrap-around). */
  private nextGeneration(): number {
    const n = this.occ.cells.length * ORIENTS;
    if (!this.stamp || this.stamp.length < n) this.stamp = new Uint32Array(n);
    if (++this.stampGen === 0xffffffff) { this.stamp.fill(0); this.stampGen = 1; }
    return this.stampGen;
  }

  /**
   * Like `reaches` from one pose, with memory: `good` holds poses known to reach a goal and `bad` poses
   * known not to (both valid for one occupancy and one goal set; the caller clears them when either
   * changes). On success every pose on the path found joins `good`; when the search runs dry every pose
   * visited joins `bad`. Returns null when `maxPoses` ran out first.
   */
  reachesCached(from: number, goals: (pose: number) => boolean, good: Set<number>, bad: Set<number>, maxPoses: number): boolean | null {
    if (good.has(from)) return true;
    if (bad.has(from)) return false;
    const gen = this.nextGeneration(), stamp = this.stamp!;
    let head = 0, tail = 0;
    const push = (p: number, par: number) => {
      if (stamp[p] === gen || bad.has(p)) return;
      stamp[p] = gen;
      if (tail === this.queue.length) {
        const q = new Int32Array(tail * 2); q.set(this.queue); this.queue = q;
        const pa = new Int32Array(tail * 2); pa.set(this.parent); this.parent = pa;
      }
      this.queue[tail] = p; this.parent[tail] = par; tail++;
    };
    push(from, -1);
    while (head < tail) {
      const at = head++;
      const p = this.queue[at];
      if (good.has(p) || goals(p)) {
        for (let k = at; k >= 0; k = this.parent[k]) good.add(this.queue[k]);
        return true;
      }
      if (head > maxPoses) return null;
      const k = this.moves.expand(this.occ.cells, p, this.types, this.poses);
      for (let i = 0; i < k; i++) push(this.poses[i], at);
    }
    for (let k = 0; k < tail; k++) bad.add(this.queue[k]);
    return false;
  }

  /**
   * Writes into `out` every standing pose whose pick/place reach (REACH) contains occupancy index `cell`;
   * returns how many (at most 24 × 6). Known gap: unlike the single-robot simulation this does not yet
   * require the cells a pick/place sweeps (REACH[k].clear) to be empty; with that check the scheduler
   * deadlocks on 5³ cubes with one station, so it waits for the scheduler's access rules to learn it.
   */
  posesReaching(cell: number, out: Int32Array): number {
    return this.reach.posesReachingInto(this.occ.cells, cell, out, false);
  }
}
