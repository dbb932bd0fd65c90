/**
 * A* over robot poses on the structure as it stands (DESIGN §2.4). Nodes are packed pose ids
 * (backCellIndex * 24 + orient, robot/primitives.ts), edges the primitive moves of the shared
 * MoveTable; every move costs one motion. All state lives in flat typed arrays that are reused across
 * queries: a generation counter marks what belongs to the current search, so nothing is cleared.
 *
 * Heuristic: ⌈max(0, |front − goal cell|₁ − slack) / 3⌉ motions, where the goal cell is the voxel to
 * place (or the station supply cell to pick from) and slack is how far (Manhattan) a reach cell can be
 * from the front foot's voxel (2: one across and one up). It is admissible because no move changes a
 * foot's cell by more than 3 in Manhattan distance (step_up and corner_concave move it by 2a + c).
 * Ties on f prefer the larger g (deeper nodes); the heap and the move order are deterministic, so the
 * same query always gives the same path.
 */
import { HEADING, ORIENTS } from '../robot/pose.ts';
import { MOVE_COUNT, type MoveTable } from '../robot/primitives.ts';
import { FACE_DIR } from '../lattice/faces.ts';
import { IdHeap } from './heap.ts';

// Imported constants as module locals: under tsx every read of an import is a getter call (profiled).
const NO = ORIENTS;

/** Largest g (motions) a search may reach: a bound on path length, so a search cannot run away. */
const MAX_DEPTH = 65_535;

export type SearchStatus = 'found' | 'no-path' | 'limit';

export interface SearchResult {
  status: SearchStatus;
  /** Moves of the path in order: MOVE_TYPES index and the pose id after it (empty unless found). */
  moves: Uint8Array; poses: Int32Array;
  /** The goal pose reached (−1 unless found). */
  goal: number;
  expansions: number;
}

/**
 * Optional veto on an edge, for planners that reserve space and time (multi-robot): called with the
 * pose before, the move (MOVE_TYPES index), the pose after and the depth (motions from the start) of
 * the pose before. Return false to forbid the edge.
 */
export type EdgeFilter = (from: number, move: number, to: number, depth: number) => boolean;

export interface SearchQuery {
  /** Occupancy cells (0 empty, 1 voxel, 2 blocked) of the box the MoveTable was built for. */
  cells: Uint8Array;
  start: number;
  /** Goal pose ids (any one ends the search). */
  goals: ArrayLike<number>;
  /** Cell index (in the same box) the heuristic measures to, and the reach slack (default 2). */
  goalCell: number; slack?: number;
  /**
   * Replaces the Manhattan heuristic (motions still to go from pose id). The caller answers for its
   * admissibility; the simulator passes a distance field from a flood, which is near exact and makes
   * a search expand little more than its path.
   */
  heuristic?: (id: number) => number;
  /** Expansion limit (default 2 000 000): the search stops with status 'limit'. */
  maxExpansions?: number;
  edgeOk?: EdgeFilter;
}

/**
 * A reusable A* searcher for one box size. Not re-entrant: one search at a time per instance.
 */
export class PoseSearch {
  readonly nPoses: number;
  private readonly nx: number; private readonly nxy: number;
  private readonly g: Int32Array; private readonly parent: Int32Array; private readonly via: Uint8Array;
  private readonly seen: Uint32Array; private readonly closed: Uint32Array; private readonly goalMark: Uint32Array;
  private gen = 0;
  private readonly heap = new IdHeap();
  private readonly outTypes = new Uint8Array(MOVE_COUNT);
  private readonly outPoses = new Int32Array(MOVE_COUNT);
  /** World delta (x, y, z) of each orientation's heading, to find the front foot. */
  private readonly headDelta: Int8Array;
  private readonly queue: Int32Array;

  constructor(readonly table: MoveTable) {
    this.nx = table.nx; this.nxy = table.nx * table.ny;
    const cells = this.nxy * table.nz;
    this.nPoses = cells * ORIENTS;
    if (this.nPoses > 2 ** 31 - 1) throw new RangeError(`box of ${cells} cells is too large for pose search`);
    this.g = new Int32Array(this.nPoses); this.parent = new Int32Array(this.nPoses); this.via = new Uint8Array(this.nPoses);
    this.seen = new Uint32Array(this.nPoses); this.closed = new Uint32Array(this.nPoses); this.goalMark = new Uint32Array(this.nPoses);
    this.queue = new Int32Array(this.nPoses);
    this.headDelta = new Int8Array(ORIENTS * 3);
    for (let o = 0; o < ORIENTS; o++) for (let a = 0; a < 3; a++) this.headDelta[3 * o + a] = FACE_DIR[3 * HEADING[o] + a];
  }

  private nextGen(): number {
    if (++this.gen === 0xffffffff) { this.seen.fill(0); this.closed.fill(0); this.goalMark.fill(0); this.gen = 1; }
    return this.gen;
  }

  /** Manhattan distance (cells) from pose id's front-foot voxel to the cell (gx, gy, gz) in box coordinates. */
  private frontDist(id: number, gx: number, gy: number, gz: number): number {
    const o = id % NO, b = (id - o) / NO;
    const z = Math.floor(b / this.nxy), r = b - z * this.nxy, y = Math.floor(r / this.nx), x = r - y * this.nx;
    return Math.abs(x + this.headDelta[3 * o] - gx) + Math.abs(y + this.headDelta[3 * o + 1] - gy) + Math.abs(z + this.headDelta[3 * o + 2] - gz);
  }

  /** Runs A* for one query; see SearchQuery. Never throws on a hopeless query: returns 'no-path' or 'limit'. */
  search(q: SearchQuery): SearchResult {
    const gen = this.nextGen();
    const { g, parent, via, seen, closed, goalMark, heap, outTypes, outPoses, table } = this;
    const slack = q.slack ?? 2;
    const maxExp = q.maxExpansions ?? 2_000_000;
    const gz = Math.floor(q.goalCell / this.nxy), gr = q.goalCell - gz * this.nxy, gy = Math.floor(gr / this.nx), gx = gr - gy * this.nx;
    for (let i = 0; i < q.goals.length; i++) goalMark[q.goals[i]] = gen;
    const h = q.heuristic ?? ((id: number): number => Math.ceil(Math.max(0, this.frontDist(id, gx, gy, gz) - slack) / 3));
    heap.clear();
    g[q.start] = 0; parent[q.start] = -1; seen[q.start] = gen;
    // Equal f pops the larger g first (ANCHORS: 5× fewer expansions), then the smaller id.
    heap.push(q.start, h(q.start), 0);
    let expansions = 0;
    while (heap.size > 0) {
      const u = heap.pop();
      if (closed[u] === gen) continue;
      closed[u] = gen;
      if (goalMark[u] === gen) return this.path(u, expansions);
      if (expansions >= maxExp) return { status: 'limit', moves: new Uint8Array(0), poses: new Int32Array(0), goal: -1, expansions };
      expansions++;
      const gu = g[u] + 1;
      if (gu > MAX_DEPTH) continue;
      const n = table.expand(q.cells, u, outTypes, outPoses);
      for (let k = 0; k < n; k++) {
        const v = outPoses[k];
        if (closed[v] === gen) continue;
        if (seen[v] === gen && g[v] <= gu) continue;
        if (q.edgeOk && !q.edgeOk(u, outTypes[k], v, gu - 1)) continue;
        seen[v] = gen; g[v] = gu; parent[v] = u; via[v] = outTypes[k];
        heap.push(v, gu + h(v), gu);
      }
    }
    return { status: 'no-path', moves: new Uint8Array(0), poses: new Int32Array(0), goal: -1, expansions };
  }

  private path(goal: number, expansions: number): SearchResult {
    const len = this.g[goal];
    const moves = new Uint8Array(len), poses = new Int32Array(len);
    for (let v = goal, i = len - 1; i >= 0; v = this.parent[v], i--) { moves[i] = this.via[v]; poses[i] = v; }
    return { status: 'found', moves, poses, goal, expansions };
  }

  /**
   * Static reachability: breadth-first over poses from `start` on `cells` (no time, no reservations),
   * stopping at the first goal or after `maxNodes`. Cheap insurance before a search that could
   * otherwise run long towards an unreachable goal (a time-expanded one, say). Returns the number of
   * motions to the nearest goal, −1 when none is reachable, or −2 when maxNodes was hit first.
   */
  reachable(cells: Uint8Array, start: number, goals: ArrayLike<number>, maxNodes = 10_000_000): number {
    const gen = this.nextGen();
    const { g, seen, goalMark, queue, table, outTypes, outPoses } = this;
    for (let i = 0; i < goals.length; i++) goalMark[goals[i]] = gen;
    let head = 0, tail = 0;
    queue[tail++] = start; seen[start] = gen; g[start] = 0;
    while (head < tail) {
      const u = queue[head++];
      if (goalMark[u] === gen) return g[u];
      if (head > maxNodes) return -2;
      const n = table.expand(cells, u, outTypes, outPoses);
      for (let k = 0; k < n; k++) {
        const v = outPoses[k];
        if (seen[v] !== gen) { seen[v] = gen; g[v] = g[u] + 1; queue[tail++] = v; }
      }
    }
    return -1;
  }
}

/**
 * Breadth-first search over all poses reachable from a start on the structure as it stands (no time,
 * no reservations): exact motion counts and a shortest-path tree from the start to every pose it
 * reaches. Own buffers, so a planner can keep two floods (before and after a tentative placement) next
 * to a PoseSearch; generation counters mean nothing is ever cleared.
 */
export class PoseFlood {
  private readonly mark: Uint32Array;
  private readonly queue: Int32Array;
  private readonly dist: Int32Array;
  private readonly parent: Int32Array;
  private readonly via: Uint8Array;
  private gen = 0;
  private readonly outTypes = new Uint8Array(MOVE_COUNT);
  private readonly outPoses = new Int32Array(MOVE_COUNT);
  /** Start pose of the last flood (−1 before the first). */
  start = -1;
  /** Poses reached by the last flood. */
  count = 0;
  /** Of those, how many the `other` flood passed to `flood` had reached too. */
  overlap = 0;

  constructor(readonly table: MoveTable) {
    const n = table.nx * table.ny * table.nz * ORIENTS;
    this.mark = new Uint32Array(n); this.queue = new Int32Array(n);
    this.dist = new Int32Array(n); this.parent = new Int32Array(n); this.via = new Uint8Array(n);
  }

  /** Floods from `start` on `cells`; counts in `overlap` the poses `other` (if given) also reached. */
  flood(cells: Uint8Array, start: number, other?: PoseFlood): void {
    if (++this.gen === 0xffffffff) { this.mark.fill(0); this.gen = 1; }
    const { mark, queue, dist, parent, via, table, outTypes, outPoses, gen } = this;
    let head = 0, tail = 0, overlap = 0;
    queue[tail++] = start; mark[start] = gen; dist[start] = 0; parent[start] = -1;
    while (head < tail) {
      const u = queue[head++];
      if (other && other.has(u)) overlap++;
      const n = table.expand(cells, u, outTypes, outPoses);
      const du = dist[u] + 1;
      for (let k = 0; k < n; k++) {
        const v = outPoses[k];
        if (mark[v] !== gen) { mark[v] = gen; dist[v] = du; parent[v] = u; via[v] = outTypes[k]; queue[tail++] = v; }
      }
    }
    this.start = start; this.count = tail; this.overlap = overlap;
  }

  /** True when the last flood reached pose id. */
  has(id: number): boolean { return this.mark[id] === this.gen; }

  /** Motions from the start to a reached pose id. */
  distance(id: number): number { return this.dist[id]; }

  /** The reached pose of `ids` nearest the start (first on ties), or −1 when none was reached. */
  nearest(ids: ArrayLike<number>): number {
    let best = -1;
    for (let i = 0; i < ids.length; i++) if (this.has(ids[i]) && (best < 0 || this.dist[ids[i]] < this.dist[best])) best = ids[i];
    return best;
  }

  /** The shortest path from the start to reached pose `goal`: moves (MOVE_TYPES index) and poses after each. */
  path(goal: number): { moves: Uint8Array; poses: Int32Array } {
    const len = this.dist[goal];
    const moves = new Uint8Array(len), poses = new Int32Array(len);
    for (let v = goal, i = len - 1; i >= 0; v = this.parent[v], i--) { moves[i] = this.via[v]; poses[i] = v; }
    return { moves, poses };
  }
}
