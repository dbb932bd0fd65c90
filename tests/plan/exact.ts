import { columnSearches, maySearches, voxelTrips } from '../../src/core/plan/bounds.ts';
import { IdHeap } from '../../src/core/plan/heap.ts';
import { EMPTY, Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { ORIENTS } from '../../src/core/robot/pose.ts';
import { MOVE_COUNT, MOVE_TYPES, MoveTable, REACH, ReachTable, idToPose, poseToId } from '../../src/core/robot/primitives.ts';
import type { Cell, Motion, PlanDoc, Pose, Station } from '../../src/core/plan/planfile.ts';

export interface ExactInput {
  target: Cell[]; seed: Cell[]; stations: Station[]; gravity: boolean; start: Pose;
  /** Limit on the search states stored (default 2 000 000); the search stops with status 'limit'. */
  maxStates?: number;
  /** Time budget (ms, default none) by `now`; the search stops with status 'limit'. */
  maxMs?: number;
  /** The clock maxMs is measured by (ms; default Date.now; the bench passes process CPU time). */
  now?: () => number;
  /**
   * The A* heuristic (both admissible): 'manhattan' (default; independent of bounds.ts, so that tests can
   * check the bound against the optimum it finds) or 'bound' (the lower bound's own per-voxel trips,
   * the column bound's with gravity: fewer states, optimal by that bound's proof).
   */
  heuristic?: 'manhattan' | 'bound';
}

export interface ExactResult {
  status: 'optimal' | 'impossible' | 'limit';
  /** Fewest motions of any single-robot plan (picks and places included), when optimal. */
  motions: number;
  /** Proven: no plan has fewer motions. The optimum when optimal, the least f left open at a limit. */
  floor: number;
  /** That plan, every motion 10 s (so the makespan is 10 × motions), when optimal. */
  plan: PlanDoc | null;
  /** Search states stored (a placed set and the pick pose the robot stands at, carrying) and expanded. */
  states: number; expanded: number;
}

/** Most target cells: a placed set is two 26-bit halves of one float key. */
const MAX_CELLS = 52;
const HALF = 26, HALF_MASK = (1 << HALF) - 1;
const FAR = 255;

/**
 * The exact optimum of a small single-robot build (every motion one unit; the test timing is 10 s), by
 * A* over trips. A plan of one robot is: walk to a pick pose, pick, walk to a placing pose, place, walk
 * to a pick pose, pick, ... place. Between a place and the next place the world stands still, so each
 * walk is a shortest path in the world of the voxels placed so far, and the plan is a path over states
 * (placed set, pick pose where the robot just picked, carrying); a transition places one voxel v from a
 * pose q and picks again at pose p': cost dist(p → q) + 1 + dist'(q → p') + 1, the distances by BFS over
 * poses in the world before and after v (the one after cached per placed set, towards each pick pose).
 *
 * The rules are the plan contract's for the primitive table's moves: a place fills an empty target cell
 * in REACH of a standing pose whose swept cells (REACH[k].clear) are empty, touching the structure or the
 * table, with gravity not under a voxel; a pick likewise reaches a supply with its swept cells empty. With
 * gravity a target cell waits for the target cell under it (placed first it would be under a voxel for
 * ever, and the plan incomplete), so placed sets are column prefixes. The optimal plan is returned for the
 * verifier. Placed sets are bit masks in a hash table of typed arrays; explicit limits; deterministic.
 * Throws RangeError for more than 52 target cells or a start pose that does not stand on the seed.
 */
export function optimalSingle(inp: ExactInput): ExactResult {
  const n = inp.target.length;
  if (n > MAX_CELLS) throw new RangeError(`optimalSingle is for at most ${MAX_CELLS} target cells, got ${n}`);
  const supplies = inp.stations.map((s) => s.supply);
  const occ = Occupancy.around(inp.seed, { gravity: inp.gravity, blocked: supplies, include: inp.target });
  const cells = occ.cells, nxy = occ.nx * occ.ny, NO = ORIENTS, NR = REACH.length;
  const table = new MoveTable(occ), geo = new ReachTable(occ);
  const tIdx = Int32Array.from(inp.target, (c) => occ.index(c[0], c[1], c[2]));
  const isTarget = new Int32Array(cells.length).fill(-1);
  tIdx.forEach((c, k) => { isTarget[c] = k; });
  const below = Int32Array.from(tIdx, (c) => (c - nxy >= 0 ? isTarget[c - nxy] : -1));
  const start = poseToId(occ, inp.start);
  if (start < 0 || !table.stands(cells, start)) throw new RangeError('optimalSingle: the start pose does not stand on the seed');

  // Compact pose ids: every pose that stands in some world of the build (feet on seed or target cells,
  // body cells neither seed nor blocked), where all walks and their distance rows live.
  const ever = (c: number) => cells[c] === VOXEL || isTarget[c] >= 0;
  const free = (c: number) => cells[c] === EMPTY;
  const compact = new Int32Array(cells.length * NO).fill(-1);
  let U = 0;
  for (let c = 0; c < cells.length; c++) {
    if (!ever(c)) continue;
    for (let o = 0; o < NO; o++) {
      const f = c + geo.front[o], d = geo.normal[o];
      if (ever(f) && free(c + d) && free(f + d)) compact[c * NO + o] = U++;
    }
  }

  // Pick poses (deduplicated), each with the (station, reach slot) pairs it can pick by.
  const pickId: number[] = [], pickAlt: number[][] = [];
  supplies.forEach((s, st) => {
    const si = occ.index(s[0], s[1], s[2]);
    for (let i = 0; i < NO * NR; i++) {
      const back = si + geo.reachToBack[i], id = back * NO + ((i / NR) | 0);
      if (back < 0 || back >= cells.length || compact[id] < 0) continue;
      let j = pickId.indexOf(id);
      if (j < 0) { j = pickId.length; pickId.push(id); pickAlt.push([]); }
      pickAlt[j].push(st, i);
    }
  });
  const P = pickId.length;
  /** The station pick pose j picks from in the world shown, or −1 (not standing, or every sweep blocked). */
  const pickStation = (j: number): number => {
    const id = pickId[j], o = id % NO, back = (id - o) / NO;
    if (!geo.stands(cells, back, o)) return -1;
    const alt = pickAlt[j];
    for (let a = 0; a < alt.length; a += 2) {
      const i = alt[a + 1], nc = geo.clearCount[i];
      if ((nc < 1 || cells[back + geo.clear[2 * i]] === EMPTY) && (nc < 2 || cells[back + geo.clear[2 * i + 1]] === EMPTY)) return alt[a];
    }
    return -1;
  };

  // The world of a placed set (lo, hi halves), shown by flipping the cells that differ from the last one.
  let shownLo = 0, shownHi = 0;
  const bit = (lo: number, hi: number, k: number): number => (k < HALF ? (lo >> k) & 1 : (hi >> (k - HALF)) & 1);
  const show = (lo: number, hi: number): void => {
    for (let k = 0; k < n; k++) {
      const b = bit(lo, hi, k);
      if (b !== bit(shownLo, shownHi, k)) cells[tIdx[k]] = b ? VOXEL : EMPTY;
    }
    shownLo = lo; shownHi = hi;
  };
  const placeable = (lo: number, hi: number, k: number): boolean => {
    const c = tIdx[k];
    if (bit(lo, hi, k)) return false;
    if (inp.gravity) {
      if (cells[c + nxy] === VOXEL || (below[k] >= 0 && !bit(lo, hi, below[k]))) return false;
      if (inp.target[k][2] === 0) return true;
    }
    return cells[c + 1] === VOXEL || cells[c - 1] === VOXEL || cells[c + occ.nx] === VOXEL || cells[c - occ.nx] === VOXEL ||
      cells[c + nxy] === VOXEL || cells[c - nxy] === VOXEL;
  };

  // Breadth-first searches in the world shown, distances into a row of U bytes (FAR: not reached).
  const queue = new Int32Array(U), types = new Uint8Array(MOVE_COUNT), buf = new Int32Array(Math.max(MOVE_COUNT, table.intoMax));
  const flood = (from: number, dist: Uint8Array, off: number, reverse: boolean): void => {
    dist.fill(FAR, off, off + U);
    let head = 0, tail = 0;
    dist[off + compact[from]] = 0; queue[tail++] = from;
    while (head < tail) {
      const u = queue[head++], du = dist[off + compact[u]] + 1;
      if (du >= FAR) throw new RangeError('optimalSingle: a walk of 255 moves or more (the build is too large for it)');
      const k = reverse ? table.expandInto(cells, u, null, buf, true) : table.expand(cells, u, types, buf);
      for (let i = 0; i < k; i++) {
        const v = buf[i], cv = compact[v];
        if (dist[off + cv] !== FAR) continue;
        dist[off + cv] = du; queue[tail++] = v;
      }
    }
  };
  // Per placed set (a column-prefix set), the distances from every pose to each pick pose (FAR when that
  // pick pose cannot pick there), least recently used dropped first beyond the cache's room.
  const towards = new Map<number, Uint8Array>();
  const cacheRows = Math.max(16, Math.floor(400e6 / Math.max(1, P * U)));
  const towardsOf = (lo: number, hi: number): Uint8Array => {
    const key = hi * 2 ** HALF + lo;
    let rows = towards.get(key);
    if (rows) { towards.delete(key); towards.set(key, rows); return rows; }
    if (towards.size >= cacheRows) towards.delete(towards.keys().next().value!);
    rows = new Uint8Array(P * U).fill(FAR);
    show(lo, hi);
    for (let j = 0; j < P; j++) if (pickStation(j) >= 0) flood(pickId[j], rows, j * U, true);
    towards.set(key, rows);
    return rows;
  };

  // Heuristic: per voxel, a lower bound on its walk from a pick to its place and on to the next pick
  // (round) and on the walk to it alone (last); remaining ≥ Σ round − max (round − last) + places + picks.
  const round = new Int32Array(n), last = new Int32Array(n);
  if (inp.heuristic === 'bound') {
    const m = maySearches({ target: inp.target, seed: inp.seed, supplies, gravity: inp.gravity });
    if (inp.gravity) columnSearches(m);
    const t = voxelTrips(m);
    for (let k = 0; k < n; k++) {
      if (t.last[k] < 0) return { status: 'impossible', motions: 0, floor: Infinity, plan: null, states: 0, expanded: 0 };
      round[k] = t.round[k]; last[k] = t.last[k];
    }
  } else {
    // A reach cell is within Manhattan 2 of the front voxel and a move shifts that voxel's cell by at most 3 (astar.ts).
    for (let k = 0; k < n; k++) {
      let d = Infinity;
      for (const s of supplies) d = Math.min(d, Math.abs(s[0] - inp.target[k][0]) + Math.abs(s[1] - inp.target[k][1]) + Math.abs(s[2] - inp.target[k][2]));
      last[k] = Math.ceil(Math.max(0, d - 4) / 3); round[k] = 2 * last[k];
    }
  }
  /** Moves and motions still needed once the voxels of (lo, hi) are placed and the robot carries the next. */
  const heuristic = (lo: number, hi: number): number => {
    let sum = 0, save = 0, left = 0;
    for (let k = 0; k < n; k++) if (!bit(lo, hi, k)) { sum += round[k]; save = Math.max(save, round[k] - last[k]); left++; }
    return left === 0 ? 0 : sum - save + 2 * left - 1;
  };

  // States: (lo, hi, pick pose j) in a hash table; j = P is the goal (every voxel placed, no pick after).
  const st = new StateTable(1 << 12);
  const heap = new IdHeap();
  const limit = inp.maxStates ?? 2_000_000;
  const now = inp.now ?? Date.now, deadline = inp.maxMs === undefined ? Infinity : now() + inp.maxMs;
  const fullLo = n >= HALF ? HALF_MASK : (1 << n) - 1, fullHi = n > HALF ? (1 << (n - HALF)) - 1 : 0;
  /** A state reached with cost g; h is the heuristic of its placed set (0 for the goal). */
  const relax = (lo: number, hi: number, j: number, g: number, h: number, parent: number, v: number, q: number): void => {
    const s = st.find(lo, hi, j);
    if (s >= 0 && st.g[s] <= g) return;
    const t = s >= 0 ? s : st.add(lo, hi, j);
    st.g[t] = g; st.h[t] = h; st.parent[t] = parent; st.viaV[t] = v; st.viaQ[t] = q; st.closed[t] = 0;
    heap.push(t, g + h, g);
  };

  const fwd = new Uint8Array(U), qs = new Int32Array(NO * NR);
  show(0, 0);
  flood(start, fwd, 0, false);
  for (let j = 0; j < P; j++) if (pickStation(j) >= 0 && fwd[compact[pickId[j]]] !== FAR) relax(0, 0, j, fwd[compact[pickId[j]]] + 1, heuristic(0, 0), -1, -1, -1);
  let expanded = 0, goal = -1;
  while (heap.size > 0) {
    if (st.size > limit || ((expanded & 63) === 0 && now() > deadline)) break;
    const f = heap.peekKey(), s = heap.pop();
    if (st.closed[s] || f > st.g[s] + st.h[s]) continue; // stale entry
    if (st.pick[s] === P) { goal = s; break; }
    st.closed[s] = 1; expanded++;
    const lo = st.lo[s], hi = st.hi[s], g = st.g[s];
    show(lo, hi);
    flood(pickId[st.pick[s]], fwd, 0, false);
    for (let k = 0; k < n; k++) {
      if (!placeable(lo, hi, k)) continue;
      const nq = geo.posesReachingInto(cells, tIdx[k], qs);
      let m = 0;
      for (let i = 0; i < nq; i++) if (fwd[compact[qs[i]]] !== FAR) qs[m++] = qs[i];
      if (m === 0) continue;
      const lo2 = k < HALF ? lo | (1 << k) : lo, hi2 = k < HALF ? hi : hi | (1 << (k - HALF));
      if (lo2 === fullLo && hi2 === fullHi) {
        let best = FAR, bq = -1;
        for (let i = 0; i < m; i++) if (fwd[compact[qs[i]]] < best) { best = fwd[compact[qs[i]]]; bq = qs[i]; }
        relax(lo2, hi2, P, g + best + 1, 0, s, k, bq);
        continue;
      }
      const rows = towardsOf(lo2, hi2), h2 = heuristic(lo2, hi2);
      show(lo, hi);
      for (let j = 0; j < P; j++) {
        let best = Infinity, bq = -1;
        for (let i = 0; i < m; i++) {
          const c = compact[qs[i]], back = rows[j * U + c];
          if (back !== FAR && fwd[c] + back < best) { best = fwd[c] + back; bq = qs[i]; }
        }
        if (bq >= 0) relax(lo2, hi2, j, g + best + 2, h2, s, k, bq);
      }
    }
  }
  if (goal < 0) {
    const open = heap.size > 0;
    return { status: open ? 'limit' : 'impossible', motions: 0, floor: open ? heap.peekKey() : Infinity, plan: null, states: st.size, expanded };
  }

  // The plan: the chain of states, each walk found again by a BFS with parents in its world.
  const chain: number[] = [];
  for (let s = goal; s >= 0; s = st.parent[s]) chain.push(s);
  chain.reverse();
  const motions: Motion[] = [];
  const add = (m: Omit<Motion, 'robot' | 't0' | 't1'>): void => {
    const t0 = 10 * motions.length;
    motions.push({ robot: 'R1', t0, t1: t0 + 10, ...m } as Motion);
  };
  const walk = (from: number, to: number): void => {
    const prev = new Map<number, [number, number]>([[from, [-1, -1]]]);
    const list = [from];
    for (let h = 0; h < list.length && !prev.has(to); h++) {
      const k = table.expand(cells, list[h], types, buf);
      for (let i = 0; i < k; i++) if (!prev.has(buf[i])) { prev.set(buf[i], [list[h], types[i]]); list.push(buf[i]); }
    }
    const way: [number, number][] = [];
    for (let p = to; p !== from; p = prev.get(p)![0]) way.push([p, prev.get(p)![1]]);
    for (const [p, t] of way.reverse()) add({ type: MOVE_TYPES[t], pose: idToPose(occ, p) });
  };
  const pick = (j: number): void => add({ type: 'pick', station: inp.stations[pickStation(j)].id });
  show(0, 0);
  walk(start, pickId[st.pick[chain[0]]]);
  pick(st.pick[chain[0]]);
  for (let i = 1; i < chain.length; i++) {
    const a = chain[i - 1], b = chain[i];
    show(st.lo[a], st.hi[a]);
    walk(pickId[st.pick[a]], st.viaQ[b]);
    add({ type: 'place', cell: inp.target[st.viaV[b]] });
    if (st.pick[b] === P) break;
    show(st.lo[b], st.hi[b]);
    walk(st.viaQ[b], pickId[st.pick[b]]);
    pick(st.pick[b]);
  }
  if (motions.length !== st.g[goal]) throw new Error(`optimalSingle: the plan read back has ${motions.length} motions, the search found ${st.g[goal]}`);
  const plan: PlanDoc = {
    format: 'latticework/plan', version: 1, pitch_mm: 101.6, gravity: inp.gravity,
    seed: inp.seed, target: inp.target, stations: inp.stations, robots: [{ id: 'R1', start: inp.start }],
    motions, stats: { makespan_s: 10 * motions.length, motions: motions.length },
  };
  return { status: 'optimal', motions: motions.length, floor: motions.length, plan, states: st.size, expanded };
}

/** Search states keyed by (lo, hi, pick) in an open-addressing hash table, all in growing typed arrays. */
class StateTable {
  lo = new Int32Array(0); hi = new Int32Array(0); pick = new Int32Array(0);
  g = new Int32Array(0); h = new Int32Array(0); parent = new Int32Array(0); viaV = new Int32Array(0); viaQ = new Int32Array(0);
  closed = new Uint8Array(0);
  size = 0;
  private slots: Int32Array;
  constructor(capacity: number) {
    this.slots = new Int32Array(2 * capacity).fill(-1);
    this.resize(capacity);
  }

  private hash(lo: number, hi: number, pick: number): number {
    return (Math.imul(lo, 0x9e3779b1) ^ Math.imul(hi + 0x7f4a7c15, 0x85ebca77) ^ Math.imul(pick + 1, 0xc2b2ae3d)) >>> 0;
  }

  /** The state's index, or −1. */
  find(lo: number, hi: number, pick: number): number {
    const mask = this.slots.length - 1;
    for (let i = this.hash(lo, hi, pick) & mask; ; i = (i + 1) & mask) {
      const s = this.slots[i];
      if (s < 0) return -1;
      if (this.lo[s] === lo && this.hi[s] === hi && this.pick[s] === pick) return s;
    }
  }

  /** Adds a state known to be absent; returns its index. */
  add(lo: number, hi: number, pick: number): number {
    if (this.size === this.lo.length) this.resize(2 * this.lo.length);
    const s = this.size++;
    this.lo[s] = lo; this.hi[s] = hi; this.pick[s] = pick;
    this.insert(s);
    return s;
  }

  private insert(s: number): void {
    const mask = this.slots.length - 1;
    let i = this.hash(this.lo[s], this.hi[s], this.pick[s]) & mask;
    while (this.slots[i] >= 0) i = (i + 1) & mask;
    this.slots[i] = s;
  }

  private resize(cap: number): void {
    const grow = <T extends Int32Array | Uint8Array>(a: T): T => { const b = new (a.constructor as new (n: number) => T)(cap); b.set(a); return b; };
    this.lo = grow(this.lo); this.hi = grow(this.hi); this.pick = grow(this.pick);
    this.g = grow(this.g); this.h = grow(this.h); this.parent = grow(this.parent); this.viaV = grow(this.viaV); this.viaQ = grow(this.viaQ);
    this.closed = grow(this.closed);
    if (this.slots.length < 2 * cap) {
      this.slots = new Int32Array(2 * cap).fill(-1);
      for (let s = 0; s < this.size; s++) this.insert(s);
    }
  }
}

/** Every flat pose standing on the seed (both feet on seed voxels, both faces exposed), as plan poses. */
export function seedPoses(seed: Cell[], stations: Station[], gravity: boolean): Pose[] {
  const occ = Occupancy.around(seed, { gravity, blocked: stations.map((s) => s.supply) });
  const geo = new ReachTable(occ);
  const out: Pose[] = [];
  for (const c of seed) for (let o = 0; o < ORIENTS; o++) {
    if (geo.stands(occ.cells, occ.index(c[0], c[1], c[2]), o)) out.push(idToPose(occ, occ.index(c[0], c[1], c[2]) * ORIENTS + o));
  }
  return out;
}
