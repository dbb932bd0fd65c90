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
    const h = (id: number): number => Math.ceil(Math.max(0, this.frontDist(id, gx, gy, gz) - slack) / 3);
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

/** Distance of a pose the field does not reach. */
const UNREACHED = 0x7fffffff;
/** Every move's bit in MoveTable.touching's masks. */
const ALL_MOVES = (1 << MOVE_COUNT) - 1;

/**
 * Exact breadth-first distances (motions) between one root pose and every pose on the structure as it
 * stands (no time, no reservations): from the root to each pose, or with `towards` from each pose to the
 * root (moves are directed: a step up is undone by turning round and stepping down). Kept up to date as
 * single cells change instead of flooded again: a placed voxel changes few distances (on a 25³ cube about
 * 10 of the ~5 300 poses reachable from the station, measured), so an update costs about what it changes.
 *
 * `update` is dynamic BFS on the pose graph in the manner of Ramalingam and Reps: the moves a cell
 * change can remove or add are exactly MoveTable.touching; a pose whose every shortest-path move
 * into it is gone (found level by level, nearest first) loses its distance; those poses and the heads
 * of the new moves are then settled Dijkstra-style from their still-exact neighbours. The result equals
 * a fresh `reset` on the new cells (tests/plan/astar.test.ts checks it on random structures). The last
 * update can be undone, which is how the simulator tries a placement.
 *
 * Flat typed arrays sized for the box (five per pose), generation stamps instead of clearing.
 */
export class PoseField {
  private readonly dist: Int32Array;
  /** Per pose: its distance before the last update (valid where stamp equals gen). */
  private readonly prev: Int32Array;
  private readonly stamp: Uint32Array;
  /** Per pose, within one update: 4·gen + 1 checked and kept, + 2 lost its shortest paths, + 3 settled. */
  private readonly mark: Uint32Array;
  private gen = 1;
  private readonly queue: Int32Array;
  /** Poses whose distance the last update changed (in order of first change). */
  private changed = new Int32Array(1024);
  private changedCount = 0;
  private lost = new Int32Array(1024);
  private readonly heap = new IdHeap();
  private readonly outTypes = new Uint8Array(MOVE_COUNT);
  private readonly outPoses = new Int32Array(MOVE_COUNT);
  private readonly inTypes: Uint8Array; private readonly inPoses: Int32Array;
  private readonly touchFrom: Int32Array; private readonly touchMoves: Uint16Array; private readonly touchStands: Uint8Array;
  /** The edges (tail, head: in the field's direction) a cell change removed, and those it added. */
  private readonly goneTail: Int32Array; private readonly goneHead: Int32Array;
  private readonly addTail: Int32Array; private readonly addHead: Int32Array;
  private readonly nPoses: number;
  /** Per pose: the `beginDescents` generation in which `descends` proved it (allocated on first use). */
  private verified: Uint32Array | null = null;
  private checkGen = 1;
  private chain = new Int32Array(64);
  /** Per pose: the `reachesRoot` call that visited it (allocated on first use). */
  private visited: Uint32Array | null = null;
  private visitGen = 0;
  /** Root pose of the field (−1 before the first reset). */
  start = -1;

  /** `towards`: distances from every pose to the root instead of from the root. */
  constructor(readonly table: MoveTable, readonly towards = false) {
    const n = this.nPoses = table.nx * table.ny * table.nz * ORIENTS;
    this.dist = new Int32Array(n).fill(UNREACHED); this.prev = new Int32Array(n);
    this.stamp = new Uint32Array(n); this.mark = new Uint32Array(n); this.queue = new Int32Array(n);
    this.inTypes = new Uint8Array(table.intoMax); this.inPoses = new Int32Array(table.intoMax);
    this.touchFrom = new Int32Array(table.touchCount); this.touchMoves = new Uint16Array(table.touchCount); this.touchStands = new Uint8Array(table.touchCount);
    const edges = table.touchCount * MOVE_COUNT;
    this.goneTail = new Int32Array(edges); this.goneHead = new Int32Array(edges);
    this.addTail = new Int32Array(edges); this.addHead = new Int32Array(edges);
  }

  /**
   * The field's own edges: legal moves out of id (into id from standing poses when `towards`: the
   * moves into a pose also come from poses that do not stand, which a robot never holds).
   */
  private succ(cells: Uint8Array, id: number, types: Uint8Array, poses: Int32Array): number {
    return this.towards ? this.table.expandInto(cells, id, types, poses, true) : this.table.expand(cells, id, types, poses);
  }

  private pred(cells: Uint8Array, id: number, types: Uint8Array, poses: Int32Array): number {
    if (!this.towards) return this.table.expandInto(cells, id, types, poses);
    return this.table.stands(cells, id) ? this.table.expand(cells, id, types, poses) : 0;
  }

  private nextGen(): void {
    if (++this.gen === 0x3fffffff) { this.stamp.fill(0); this.mark.fill(0); this.gen = 1; }
  }

  /** Floods from root `start` on `cells` (breadth-first over every pose it connects to); forgets any update. */
  reset(cells: Uint8Array, start: number): void {
    this.resetRoots(cells, [start]);
  }

  /**
   * Like `reset` with several roots at distance 0 (a field towards the nearest of them, e.g. every
   * parking endpoint); `start` is the first (−1 for none: then no pose is reached). Roots keep distance
   * 0 through every update.
   */
  resetRoots(cells: Uint8Array, roots: ArrayLike<number>): void {
    this.nextGen(); this.changedCount = 0;
    const { dist, queue, inTypes: outTypes, inPoses: outPoses } = this;
    dist.fill(UNREACHED);
    let head = 0, tail = 0;
    for (let i = 0; i < roots.length; i++) if (dist[roots[i]] !== 0) { queue[tail++] = roots[i]; dist[roots[i]] = 0; }
    const start = roots.length > 0 ? roots[0] : -1;
    while (head < tail) {
      const u = queue[head++];
      const n = this.succ(cells, u, outTypes, outPoses);
      const du = dist[u] + 1;
      for (let k = 0; k < n; k++) {
        const v = outPoses[k];
        if (dist[v] === UNREACHED) { dist[v] = du; queue[tail++] = v; }
      }
    }
    this.start = start;
  }

  private set(id: number, d: number): void {
    if (this.stamp[id] !== this.gen) {
      this.stamp[id] = this.gen; this.prev[id] = this.dist[id];
      if (this.changedCount === this.changed.length) { const b = new Int32Array(2 * this.changed.length); b.set(this.changed); this.changed = b; }
      this.changed[this.changedCount++] = id;
    }
    this.dist[id] = d;
  }

  /**
   * Brings the field up to date after cell index c of `cells` changed from state `was` to its current
   * state. Replaces the undo record with this change. The roots keep distance 0 whatever the cell (only
   * they have distance 0, so the checks below never take one for lost).
   */
  update(cells: Uint8Array, c: number, was: number): void {
    this.nextGen(); this.changedCount = 0;
    const { dist, mark, heap, table, touchFrom, touchMoves, touchStands, goneTail, goneHead, addTail, addHead, outTypes, outPoses, inTypes, inPoses, towards } = this;
    const base = 4 * this.gen, KEPT = base + 1, LOST = base + 2, SETTLED = base + 3;
    const n = table.touching(c, cells.length, touchFrom, touchMoves, touchStands, towards);
    // The moves whose legality reads c (or, towards the root, whose pose's standing does), legal in one
    // of the two states of c and not the other: those are the edges the change removed or added. From
    // the root a move out of an unreached pose cannot matter; towards the root it can (it may lead to the
    // root), and counts only from a pose that stands (so c may also change it by changing that).
    const now = cells[c];
    let gone = 0, added = 0;
    for (let i = 0; i < n; i++) {
      const from = touchFrom[i];
      if (!towards && dist[from] === UNREACHED) continue;
      let moves = touchMoves[i], standsWas = true, standsNow = true;
      if (towards) {
        standsNow = table.stands(cells, from);
        if (touchStands[i]) { cells[c] = was; standsWas = table.stands(cells, from); cells[c] = now; moves = ALL_MOVES; } else standsWas = standsNow;
        if (!standsWas && !standsNow) continue;
      }
      for (; moves !== 0; moves &= moves - 1) {
        const j = 31 - Math.clz32(moves & -moves);
        const toNow = standsNow ? table.moveTo(cells, from, j) : -1;
        cells[c] = was;
        const toWas = standsWas ? table.moveTo(cells, from, j) : -1;
        cells[c] = now;
        if (toWas >= 0 && toNow < 0) { goneTail[gone] = towards ? toWas : from; goneHead[gone++] = towards ? from : toWas; }
        else if (toNow >= 0 && toWas < 0) { addTail[added] = towards ? toNow : from; addHead[added++] = towards ? from : toNow; }
      }
    }
    // Level by level from the root: the head of a vanished edge that was one motion beyond its tail may
    // have lost every shortest path; it has when no edge into it comes from a kept pose one nearer.
    heap.clear();
    for (let i = 0; i < gone; i++) {
      const u = goneTail[i], v = goneHead[i];
      if (dist[v] !== 0 && dist[u] !== UNREACHED && dist[v] === dist[u] + 1) heap.push(v, dist[v], 0);
    }
    let lostCount = 0;
    while (heap.size > 0) {
      const v = heap.pop();
      if (mark[v] === KEPT || mark[v] === LOST) continue;
      const dv = dist[v];
      let kept = false;
      const k = this.pred(cells, v, inTypes, inPoses);
      for (let j = 0; j < k && !kept; j++) { const u = inPoses[j]; kept = dist[u] === dv - 1 && mark[u] !== LOST; }
      if (kept) { mark[v] = KEPT; continue; }
      mark[v] = LOST;
      if (lostCount === this.lost.length) { const b = new Int32Array(2 * lostCount); b.set(this.lost); this.lost = b; }
      this.lost[lostCount++] = v;
      const m = this.succ(cells, v, outTypes, outPoses);
      for (let j = 0; j < m; j++) { const w = outPoses[j]; if (dist[w] === dv + 1 && mark[w] !== LOST) heap.push(w, dv + 1, 0); }
    }
    // Settle: the lost poses from their kept neighbours, the heads of new moves, then outwards.
    for (let i = 0; i < lostCount; i++) this.set(this.lost[i], UNREACHED);
    heap.clear();
    for (let i = 0; i < lostCount; i++) {
      const v = this.lost[i];
      let best = UNREACHED;
      const k = this.pred(cells, v, inTypes, inPoses);
      for (let j = 0; j < k; j++) { const du = dist[inPoses[j]]; if (du !== UNREACHED && du + 1 < best) best = du + 1; }
      if (best !== UNREACHED) { this.set(v, best); heap.push(v, best, 0); }
    }
    for (let i = 0; i < added; i++) {
      const u = addTail[i], v = addHead[i];
      if (dist[u] === UNREACHED || dist[u] + 1 >= dist[v]) continue;
      this.set(v, dist[u] + 1); heap.push(v, dist[v], 0);
    }
    while (heap.size > 0) {
      const v = heap.pop();
      if (mark[v] === SETTLED) continue;
      mark[v] = SETTLED;
      const dv = dist[v] + 1;
      const m = this.succ(cells, v, outTypes, outPoses);
      for (let j = 0; j < m; j++) { const w = outPoses[j]; if (dv < dist[w]) { this.set(w, dv); heap.push(w, dv, 0); } }
    }
  }

  /**
   * A field towards the root: true when, on `cells` (the field's cells with changes not yet reported by
   * `update`), pose `from` stands and a chain of legal moves, each to a pose the field puts one motion
   * nearer, leads to a root. Then `from` reaches a root on those cells, and `has(from)` after `update`
   * would be true; false says nothing (a detour may remain, or a pose not reached may now be): ask
   * `update`. Costs a move expansion per pose of the chain, far less than an update when a change lies
   * off most shortest paths; what one call proves (every pose of its chain) answers later calls at once,
   * until `beginDescents`, which the caller calls whenever `cells` change.
   */
  descends(cells: Uint8Array, from: number): boolean {
    const dist = this.dist, table = this.table, types = this.outTypes, next = this.outPoses;
    if (!this.verified) this.verified = new Uint32Array(this.nPoses);
    const verified = this.verified, gen = this.checkGen;
    if (verified[from] === gen) return true;
    if (dist[from] === UNREACHED || !table.stands(cells, from)) return false;
    // From a pose that stands every legal move ends standing (MoveTable.expand), so the chain is a way.
    let n = 0;
    for (let v = from; dist[v] > 0;) {
      if (n === this.chain.length) { const b = new Int32Array(2 * n); b.set(this.chain); this.chain = b; }
      this.chain[n++] = v;
      const k = table.expand(cells, v, types, next), d = dist[v] - 1;
      let w = -1;
      for (let j = 0; j < k; j++) {
        if (dist[next[j]] !== d) continue;
        if (verified[next[j]] === gen) { w = -2; break; }
        if (w < 0) w = next[j];
      }
      if (w === -1) return false;
      if (w === -2) break;
      v = w;
    }
    for (let i = 0; i < n; i++) verified[this.chain[i]] = gen;
    return true;
  }

  /**
   * A field towards the root: whether pose `from` reaches a root on `cells` (the field's cells with
   * changes not yet reported by `update`), as `has(from)` would answer after `update`, or null when that
   * takes more than `maxPoses` poses. First `descends`; else a flood over the legal moves from `from`
   * that stops at a root or a pose that `descends`, and says false once it has visited everything
   * `from` can reach. Either way it looks only round `from`, where an update changes every distance a
   * change alters (a pose walled in before stays so after most placements, and a detour round the
   * change joins a way that still holds).
   */
  reachesRoot(cells: Uint8Array, from: number, maxPoses: number): boolean | null {
    const dist = this.dist, table = this.table;
    if (dist[from] === 0 || this.descends(cells, from)) return true;
    if (!table.stands(cells, from)) return false;
    if (!this.visited) this.visited = new Uint32Array(this.nPoses);
    if (++this.visitGen === 0xffffffff) { this.visited.fill(0); this.visitGen = 1; }
    const visited = this.visited, gen = this.visitGen, queue = this.queue, types = this.inTypes, next = this.inPoses;
    let head = 0, tail = 0;
    queue[tail++] = from; visited[from] = gen;
    // From a pose that stands every legal move ends standing (MoveTable.expand): the flood stays on the field's graph.
    while (head < tail) {
      const u = queue[head++];
      if (u !== from && (dist[u] === 0 || (dist[u] !== UNREACHED && this.descends(cells, u)))) return true;
      if (head > maxPoses) return null;
      const k = table.expand(cells, u, types, next);
      for (let j = 0; j < k; j++) if (visited[next[j]] !== gen) { visited[next[j]] = gen; queue[tail++] = next[j]; }
    }
    return false;
  }

  /** Forgets what `descends` proved (the cells it was asked about changed). */
  beginDescents(): void {
    if (++this.checkGen === 0xffffffff) { this.verified?.fill(0); this.checkGen = 1; }
  }

  /**
   * Does an update again from its record: `n` poses and their distances after it (`changedAt` and
   * `distance` read right after it). The caller vouches that the field and the cells are as they were
   * then (the update undone since, nothing else changed): the distances and the undo record come out as
   * that update's, without its searches.
   */
  replay(ids: ArrayLike<number>, dists: ArrayLike<number>, n: number): void {
    this.nextGen(); this.changedCount = 0;
    for (let i = 0; i < n; i++) this.set(ids[i], dists[i]);
  }

  /** Restores the distances from before the last update (the caller restores the cell). */
  undo(): void {
    for (let i = 0; i < this.changedCount; i++) { const id = this.changed[i]; this.dist[id] = this.prev[id]; }
    this.changedCount = 0;
    this.nextGen();
  }

  /** Number of poses whose distance the last update changed; `changedAt(i)` names them. */
  get changes(): number { return this.changedCount; }
  changedAt(i: number): number { return this.changed[i]; }

  /** True when the field reaches pose id. */
  has(id: number): boolean { return this.dist[id] !== UNREACHED; }

  /** Motions from the start to a reached pose id. */
  distance(id: number): number { return this.dist[id]; }

  /** True when the field reached pose id before the last update. */
  hadBefore(id: number): boolean { return this.before(id) !== UNREACHED; }

  private before(id: number): number { return this.stamp[id] === this.gen ? this.prev[id] : this.dist[id]; }

  /** The reached pose of `ids` nearest the start (first on ties), or −1; `before`: as before the last update. */
  nearest(ids: ArrayLike<number>, before = false): number {
    let best = -1, bestD = UNREACHED;
    for (let i = 0; i < ids.length; i++) {
      const d = before ? this.before(ids[i]) : this.dist[ids[i]];
      if (d < bestD) { best = ids[i]; bestD = d; }
    }
    return best;
  }

  /**
   * A field from the root: a shortest path from the root to reached pose `goal` on `cells`, as moves
   * (MOVE_TYPES index) and the poses after each. `before`: on the distances before the last update (pass
   * the cells as they were).
   */
  path(cells: Uint8Array, goal: number, before = false): { moves: Uint8Array; poses: Int32Array } {
    const len = before ? this.before(goal) : this.dist[goal];
    const moves = new Uint8Array(len), poses = new Int32Array(len);
    const { table, inTypes, inPoses } = this;
    for (let v = goal, i = len - 1; i >= 0; i--) {
      const k = table.expandInto(cells, v, inTypes, inPoses);
      let j = 0;
      while (j < k && (before ? this.before(inPoses[j]) : this.dist[inPoses[j]]) !== i) j++;
      if (j === k) throw new Error('internal: pose field has no shortest path move');
      moves[i] = inTypes[j]; poses[i] = v; v = inPoses[j];
    }
    return { moves, poses };
  }

  /**
   * A field towards the root: a shortest path from reached pose `from` to the root, each move to a pose
   * one motion nearer (first in move order). Writes the moves and the poses after each into the outputs
   * (room for distance(from)) and returns the count.
   */
  descend(cells: Uint8Array, from: number, outMoves: Uint8Array, outPoses: Int32Array): number {
    const { table, outTypes, outPoses: next } = this;
    let n = 0;
    for (let v = from; this.dist[v] > 0; n++) {
      const k = table.expand(cells, v, outTypes, next);
      let j = 0;
      while (j < k && this.dist[next[j]] !== this.dist[v] - 1) j++;
      if (j === k) throw new Error('internal: pose field has no shortest path move');
      outMoves[n] = outTypes[j]; outPoses[n] = next[j]; v = next[j];
    }
    return n;
  }
}
