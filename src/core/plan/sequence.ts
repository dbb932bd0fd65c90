/**
 * Build sequences (paper III.E): algorithm 1 (layer by layer, Manhattan distance to the station, the
 * reference-voxel rule) and algorithm 2 (distance-field ranks per layer, centre first).
 *
 * "Layer" is the z level (counted from the lowest) with gravity. Without gravity there is no up: the z
 * levels are tried first (every area must then touch what is built), and when that cannot order the
 * structure (it hangs below the seed, say), layer n is the set of target cells n face-steps away from
 * the seed through target cells (adaptation: the paper leaves zero-g to future work; this keeps every
 * layer touching the one before).
 *
 * Both return an order in which every voxel touches what is built before it, the first condition for
 * the robot to execute it; whether a pose to place from exists and can be reached at that moment is the
 * simulator's business (simulate.ts defers a voxel when it cannot, and says so in its report).
 */
import type { Cell } from './planfile.ts';
import { IdHeap } from './heap.ts';
import { CellSpace, manhattan } from './spec.ts';

export interface SequenceInput {
  target: readonly Cell[];
  seed: readonly Cell[];
  /** The pickup location (station supply cell) the order is measured from. */
  pickup: Cell;
  /** Every station's supply cell, for orders that split the work between stations (sequencePyramid); default [pickup]. */
  pickups?: readonly Cell[];
  gravity: boolean;
}

export interface Sequence {
  /** 'ok', or 'stuck' when some target cells can never be anchored (listed in `stuck`). */
  status: 'ok' | 'stuck';
  /** Target indices in build order (stuck cells left out). */
  order: Int32Array;
  /** Layer of each target index (−1 for a cell no layer reaches). */
  layer: Int32Array;
  /** Algorithm 2 only: global rank of each target index; rank r + 1 may start once rank r is built. */
  rank?: Int32Array;
  /**
   * Orders that split ranks among the stations (sequencePyramid's jumps): the station (index into
   * `pickups`) whose part of its rank a target index is, or −1 for a rank all share. A voxel of lane L
   * waits only for the earlier ranks' voxels of lane L and of no lane (MultiInput.lanes).
   */
  lane?: Int32Array;
  /** Target indices that no rule can order (unsupported or disconnected areas). */
  stuck: Int32Array;
}

/** Shared setup: box, target index per cell, seed marks, layers. */
interface Setup {
  space: CellSpace; off: Int32Array; cellIdx: Int32Array; targetAt: Int32Array; built: Uint8Array;
  layer: Int32Array; layers: number[][];
  /** Layers are shells of face distance from the seed (zero-g fallback), not z levels. */
  shells: boolean;
}

function setup(input: SequenceInput, shells: boolean): Setup {
  const space = CellSpace.around([input.target, input.seed, [input.pickup]], 1);
  const off = space.offsets();
  const n = input.target.length;
  const cellIdx = new Int32Array(n);
  const targetAt = new Int32Array(space.size).fill(-1);
  const built = new Uint8Array(space.size);
  for (const c of input.seed) built[space.indexOf(c)] = 1;
  for (let t = 0; t < n; t++) {
    const i = space.indexOf(input.target[t]);
    if (targetAt[i] >= 0) throw new RangeError(`target cell [${input.target[t].join(',')}] is listed twice`);
    if (built[i]) throw new RangeError(`target cell [${input.target[t].join(',')}] is also a seed cell`);
    cellIdx[t] = i; targetAt[i] = t;
  }
  const layer = new Int32Array(n).fill(-1);
  if (input.gravity) {
    // Cells below the table (z < 0) belong to no layer and end up stuck.
    for (let t = 0; t < n; t++) layer[t] = input.target[t][2] >= 0 ? input.target[t][2] : -1;
  } else if (!shells) {
    let zmin = Infinity;
    for (const c of input.target) zmin = Math.min(zmin, c[2]);
    for (let t = 0; t < n; t++) layer[t] = input.target[t][2] - zmin;
  } else {
    // Zero-g: BFS shells from the seed through target cells.
    let frontier: number[] = [];
    for (const c of input.seed) frontier.push(space.indexOf(c));
    const seen = new Uint8Array(space.size);
    for (const i of frontier) seen[i] = 1;
    for (let d = 0; frontier.length > 0; d++) {
      const next: number[] = [];
      for (const i of frontier) for (let f = 0; f < 6; f++) {
        const j = i + off[f], t = targetAt[j];
        if (t >= 0 && !seen[j]) { seen[j] = 1; layer[t] = d; next.push(j); }
      }
      frontier = next;
    }
  }
  const layers: number[][] = [];
  for (let t = 0; t < n; t++) if (layer[t] >= 0) (layers[layer[t]] ??= []).push(t);
  return { space, off, cellIdx, targetAt, built, layer, layers, shells };
}

/**
 * May target cell i be started in its layer before any of its layer is built? With gravity: layer 0
 * touches the seed or what is built (adaptation: the paper's "neighbour in layer i−1" is the table for
 * layer 0, but a robot can only place next to a voxel it stands on, so layer 0 grows outwards from the
 * seed); higher layers need the voxel below. Without gravity: touches anything built.
 */
function anchored(s: Setup, i: number, gravity: boolean, layer0: boolean): boolean {
  const { built, off } = s;
  if (gravity && !layer0) return built[i - s.space.nxy] === 1;
  for (let f = 0; f < 6; f++) if (built[i + off[f]]) return true;
  return false;
}

/** The result: every target cell not in `order` is stuck. */
function finish(s: Setup, order: number[], rank?: Int32Array): Sequence {
  const placed = new Uint8Array(s.layer.length);
  for (const t of order) placed[t] = 1;
  const stuck: number[] = [];
  for (let t = 0; t < s.layer.length; t++) if (!placed[t]) stuck.push(t);
  return { status: stuck.length ? 'stuck' : 'ok', order: Int32Array.from(order), layer: s.layer, rank, stuck: Int32Array.from(stuck) };
}

/**
 * Algorithm 1 of the paper, as its pseudo-code: per layer, the reference starts at the pickup; the
 * first voxel is the anchored one closest to it (Manhattan), then the reference becomes that voxel and
 * the layer grows by the closest voxel to the reference that has a neighbour already sorted in this
 * layer; when none is left, the reference returns to the pickup for the next unconnected area.
 * Ties: the lower cell index (x fastest, then y, then z) first. A layer whose remaining cells have no
 * anchored voxel stops the sequence there (status 'stuck'): the paper's loop would never end.
 */
export function sequenceManhattan(input: SequenceInput): Sequence {
  return zeroGFallback(input, manhattanIn);
}

/** With gravity: z layers. Without: z layers when they work, else shells from the seed. */
function zeroGFallback(input: SequenceInput, run: (input: SequenceInput, s: Setup) => Sequence): Sequence {
  if (input.gravity) return run(input, setup(input, false));
  const byZ = run(input, setup(input, false));
  return byZ.status === 'ok' ? byZ : run(input, setup(input, true));
}

function manhattanIn(input: SequenceInput, s: Setup): Sequence {
  const { space, off, cellIdx, targetAt, built, layer, layers } = s;
  const order: number[] = [];
  const heap = new IdHeap();
  const sortedHere = new Uint8Array(input.target.length);
  for (let L = 0; L < layers.length; L++) {
    const cells = layers[L] ?? [];
    let remaining = cells.length;
    while (remaining > 0) {
      // Reference = pickup: the anchored voxel closest to it starts an area.
      let best = -1, bestD = Infinity;
      for (const t of cells) {
        if (sortedHere[t] || !anchored(s, cellIdx[t], input.gravity, L === 0)) continue;
        const d = manhattan(input.target[t], input.pickup);
        if (d < bestD || (d === bestD && cellIdx[t] < cellIdx[best])) { best = t; bestD = d; }
      }
      if (best < 0) return finish(s, order);
      const ref = input.target[best];
      heap.clear();
      const add = (t: number): void => {
        sortedHere[t] = 1; built[cellIdx[t]] = 1; order.push(t); remaining--;
        for (let f = 0; f < 6; f++) {
          const j = cellIdx[t] + off[f], u = targetAt[j];
          if (u >= 0 && layer[u] === L && !sortedHere[u]) heap.push(u, manhattan(input.target[u], ref), -j); // ties: smaller cell index first
        }
      };
      add(best);
      // Reference = that voxel: grow by the closest voxel with a sorted neighbour.
      while (heap.size > 0) {
        const t = heap.pop();
        if (!sortedHere[t]) add(t);
      }
    }
  }
  return finish(s, order);
}

/**
 * Algorithm 2 of the paper: per layer, each voxel's distance to the closest edge of its area (BFS in
 * the layer from cells with an empty in-layer neighbour) gives a rank, deepest first ("centre first").
 * Voxels of one rank can be built in parallel; within a rank the order is by Manhattan distance to the
 * pickup. Ranks are global: layer n's ranks all come after layer n−1's.
 *
 * Adaptations, so that every rank is buildable once the ranks before it are built:
 * - the lowest z layer ranks by distance from the seed (the robot can only grow it outwards from
 *   where it stands, so "centre first" cannot hold there);
 * - a voxel without support (nothing below with gravity, nothing built around it without) gets at
 *   least the rank after the neighbour that anchors it: ranks are settled Dijkstra-style from the
 *   supported cells, a voxel's rank = max(its distance-field rank, anchoring neighbour's rank + 1).
 */
export function sequenceRanks(input: SequenceInput): Sequence {
  return zeroGFallback(input, ranksIn);
}

function ranksIn(input: SequenceInput, s: Setup): Sequence {
  const { space, off, cellIdx, targetAt, built, layer, layers } = s;
  const n = input.target.length;
  const rank = new Int32Array(n).fill(-1);
  const raw = new Int32Array(n).fill(-1);
  const best = new Int32Array(n);
  const order: number[] = [];
  const heap = new IdHeap();
  const queue = new Int32Array(n);
  let base = 0;
  for (let L = 0; L < layers.length; L++) {
    const cells = layers[L] ?? [];
    const inLayer = (j: number): number => { const u = targetAt[j]; return u >= 0 && layer[u] === L ? u : -1; };
    // Distance field: BFS from the edge (or, in layer 0 with gravity, from the seed).
    let qh = 0, qt = 0;
    const seedStart = L === 0 && !s.shells;
    const planar = input.gravity ? 4 : 6;
    const isEdge = (i: number): boolean => {
      for (let f = 0; f < planar; f++) if (inLayer(i + off[f]) < 0) return true;
      return false;
    };
    const touchesBuilt = (i: number): boolean => {
      for (let f = 0; f < 6; f++) if (built[i + off[f]]) return true;
      return false;
    };
    for (const t of cells) {
      if (seedStart ? touchesBuilt(cellIdx[t]) : isEdge(cellIdx[t])) { raw[t] = 0; queue[qt++] = t; }
    }
    while (qh < qt) {
      const t = queue[qh++];
      for (let f = 0; f < planar; f++) {
        const u = inLayer(cellIdx[t] + off[f]);
        if (u >= 0 && raw[u] < 0) { raw[u] = raw[t] + 1; queue[qt++] = u; }
      }
    }
    // Centre first: rank = (deepest of the area) − depth; the seed-grown layer 0 keeps its distance.
    if (!seedStart) {
      const comp = new Int32Array(n).fill(-1);
      for (const t of cells) {
        if (comp[t] >= 0) continue;
        const members: number[] = [t]; comp[t] = t;
        let deepest = 0;
        for (let k = 0; k < members.length; k++) {
          const m = members[k];
          deepest = Math.max(deepest, raw[m]);
          for (let f = 0; f < 6; f++) {
            const u = inLayer(cellIdx[m] + off[f]);
            if (u >= 0 && comp[u] < 0) { comp[u] = t; members.push(u); }
          }
        }
        for (const m of members) raw[m] = deepest - raw[m];
      }
    }
    // Settle ranks from the supported cells outwards.
    heap.clear();
    // Order: rank, then distance to the pickup, then (tie, larger first) the negated cell index.
    const key = (r: number, t: number): number => r * (space.size + 1) + manhattan(input.target[t], input.pickup);
    for (const t of cells) {
      best[t] = 0x7fffffff;
      if (raw[t] >= 0 && anchored(s, cellIdx[t], input.gravity, L === 0)) { best[t] = raw[t]; heap.push(t, key(raw[t], t), -cellIdx[t]); }
    }
    let top = -1;
    while (heap.size > 0) {
      const t = heap.pop();
      if (rank[t] >= 0) continue;
      const r = best[t];
      rank[t] = base + r; top = Math.max(top, r);
      order.push(t); built[cellIdx[t]] = 1;
      for (let f = 0; f < 6; f++) {
        const u = inLayer(cellIdx[t] + off[f]);
        if (u < 0 || rank[u] >= 0) continue;
        const cand = Math.max(raw[u], r + 1);
        if (cand < best[u]) { best[u] = cand; heap.push(u, key(cand, u), -cellIdx[u]); }
      }
    }
    if (cells.some((t) => rank[t] < 0)) return finish(s, order, rank);
    base += top + 1;
  }
  return finish(s, order, rank);
}

/**
 * A stepped build order (not in the paper): columns grow bottom-up, but not layer by layer. Layer 0 grows
 * outwards from the seed as in algorithm 2. Above it, a voxel at height z whose column is d columns from
 * the seed (8-neighbour steps over the structure's footprint, from the columns beside a seed column) gets
 * the raw rank run·z − d: far columns rise first, so the front is a ramp that climbs one level every
 * `run` columns away from each seed pad. With run = 2 its treads are two cells deep, what `step_up`
 * climbs (two cells ahead, one up, in one move) where a flat wall costs a move per level; the robots come
 * in at the bottom of the ramp, the low end by their own pad is built last. The contract allows any such
 * order (plan.md rule 5: touch the structure, never go under a voxel), not only whole layers.
 *
 * Ranks are settled Dijkstra-style, so that every rank is buildable once the ranks before it are built:
 * a voxel over a target cell gets at least that cell's rank + 1 (columns grow bottom-up, so nothing is
 * placed under a voxel), any other (layer 0, an overhang) at least the rank + 1 of the first built
 * neighbour that anchors it (the seed counts as built). Ranks are consecutive from 0; within a rank the
 * order is by Manhattan distance to the pickup. `layer` is what the single-robot simulator takes its
 * candidates from: 0 for all of layer 0, the rank above it. Footprint columns that no seed column
 * reaches count as beside one. Without gravity there is no "under": algorithm 2 (sequenceRanks).
 * Throws RangeError when `run` is not a whole number ≥ 1.
 */
export function sequenceStepped(input: SequenceInput, run = STEPPED_RUN): Sequence {
  if (!Number.isInteger(run) || run < 1) throw new RangeError(`a stepped front needs a whole run of columns per level ≥ 1, got ${run}`);
  if (!input.gravity) return sequenceRanks(input);
  const s = setup(input, false);
  const { space, off, cellIdx, layer } = s;
  const nxy = space.nxy;
  // Column distance from the seed: BFS over the footprint, 8 neighbours (square rings round each pad).
  const foot = footprint(s), seedCol = new Uint8Array(nxy);
  for (const c of input.seed) seedCol[space.indexOf(c) % nxy] = 1;
  const dist = new Int32Array(nxy).fill(-1), queue = new Int32Array(nxy);
  let qh = 0, qt = 0;
  for (let col = 0; col < nxy; col++) {
    if (!foot[col]) continue;
    for (let f = 0; f < 4; f++) if (seedCol[col + off[f]]) { dist[col] = 0; queue[qt++] = col; break; }
  }
  let far = 0;
  while (qh < qt) {
    const col = queue[qh++];
    far = dist[col];
    for (const d of planeRing(off)) if (foot[col + d] && dist[col + d] < 0) { dist[col + d] = dist[col] + 1; queue[qt++] = col + d; }
  }
  // Layer 0 first (raw 0: its ranks are the distance from the seed, below n0, its size); then the ramp.
  const n0 = layerZeroSize(s);
  return settleColumns(input, s, (t) => layer[t] === 0 ? 0 : n0 + run * layer[t] + far - Math.max(0, dist[cellIdx[t] % nxy]));
}

/** The footprint: 1 for each column (index mod nxy) that holds a target cell. */
function footprint(s: Setup): Uint8Array {
  const foot = new Uint8Array(s.space.nxy);
  for (const i of s.cellIdx) foot[i % s.space.nxy] = 1;
  return foot;
}

/** Index deltas of a column's 8 neighbours in its plane (square rings). */
function planeRing(off: Int32Array): number[] {
  return [off[0], off[1], off[2], off[3], off[0] + off[2], off[0] + off[3], off[1] + off[2], off[1] + off[3]];
}

/** How many target cells lie in layer 0: every rank settled there stays below it. */
function layerZeroSize(s: Setup): number {
  let n0 = 0;
  for (let t = 0; t < s.layer.length; t++) if (s.layer[t] === 0) n0++;
  return n0;
}

/**
 * Ranks for an order whose voxels above layer 0 are keyed by `raw` (whole numbers above layer 0's size,
 * a column's voxel above another always keyed higher; layer 0 keyed 0), settled Dijkstra-style from the
 * seed as sequenceStepped says: layer 0 grows outwards from the seed, a voxel over a target cell waits for
 * it, ranks are consecutive from 0 in order of the settled keys. Gravity only.
 */
function settleColumns(input: SequenceInput, s: Setup, raw: (t: number) => number): Sequence {
  const { space, off, cellIdx, targetAt, built, layer } = s;
  const n = input.target.length, nxy = space.nxy;
  const key = (r: number, t: number): number => r * (space.size + 1) + manhattan(input.target[t], input.pickup);
  const overTarget = (t: number): boolean => targetAt[cellIdx[t] - nxy] >= 0;
  const heap = new IdHeap();
  const settled = new Int32Array(n).fill(-1), rank = new Int32Array(n).fill(-1);
  const push = (t: number, r: number): void => { settled[t] = r; heap.push(t, key(r, t), -cellIdx[t]); };
  for (let t = 0; t < n; t++) {
    if (layer[t] < 0 || overTarget(t)) continue;
    for (let f = 0; f < 6; f++) if (built[cellIdx[t] + off[f]]) { push(t, raw(t)); break; }
  }
  const order: number[] = [];
  let lastRaw = -1, next = -1;
  while (heap.size > 0) {
    const t = heap.pop();
    if (rank[t] >= 0) continue;
    const r = settled[t];
    if (r !== lastRaw) { lastRaw = r; next++; }
    rank[t] = next; built[cellIdx[t]] = 1; order.push(t);
    for (let f = 0; f < 6; f++) {
      const u = targetAt[cellIdx[t] + off[f]];
      if (u < 0 || rank[u] >= 0 || layer[u] < 0) continue;
      // The voxel above waits for this one; a side neighbour over a target cell waits for that cell.
      if (off[f] !== nxy && overTarget(u)) continue;
      // Keys never fall (every push is above the rank popped), so the first push of a cell is its best.
      if (settled[u] < 0) push(u, Math.max(raw(u), r + 1));
    }
  }
  // The simulator's windows: layer 0 whole (it grows from every seed pad, and one robot can only reach
  // its own), then one rank at a time (from layer 1 up no rank holds a layer-0 cell).
  const window = rank.map((r, t) => layer[t] === 0 ? 0 : r);
  return { ...finish(s, order, rank), layer: window };
}

/**
 * A stepped pyramid (not in the paper), for robots that climb two levels a move: columns are grouped in
 * rings, ring k the columns k 8-neighbour steps in from the edge of the footprint (the innermost ring
 * merged into the one around it when it has fewer than 4 columns, so the top is at least 2 wide). At
 * stage s every ring k stands 2k + s high: risers two high on treads one deep, where `step_down` on the
 * risers' faces goes two levels up and one column in per move (docs/multi-robot.md, "Where the makespan
 * goes"). Stages go up from the first that raises the centre above layer 0; within a stage the inner rings
 * rise first (an outer ring raised first would leave a one-high riser, which no move climbs). A ring never
 * stands one level over layer 0 (nothing climbs that either): it goes from one voxel high to three, and
 * that jump goes cell by cell, each column's second and third voxel before the next column's second,
 * nearest the seed first; the columns of a ring that share a nearest station (`pickups`, Manhattan in
 * plan) make one list, so each station's robots jump their own part at once. Layer 0 grows from the
 * seed as in sequenceStepped, and the ranks are settled the same way. Without gravity: algorithm 2
 * (sequenceRanks).
 */
export function sequencePyramid(input: SequenceInput): Sequence {
  if (!input.gravity) return sequenceRanks(input);
  const s = setup(input, false);
  const { space, off, cellIdx, layer } = s;
  const nxy = space.nxy, nx = space.nx;
  const foot = footprint(s);
  // Rings: BFS over the footprint from the columns with an 8-neighbour outside it.
  const ring = new Int32Array(nxy).fill(-1), queue = new Int32Array(nxy);
  const around = planeRing(off);
  let qh = 0, qt = 0;
  for (let col = 0; col < nxy; col++) {
    if (foot[col] && around.some((d) => !foot[col + d])) { ring[col] = 0; queue[qt++] = col; }
  }
  let deepest = 0;
  while (qh < qt) {
    const col = queue[qh++];
    deepest = ring[col];
    for (const d of around) if (foot[col + d] && ring[col + d] < 0) { ring[col + d] = ring[col] + 1; queue[qt++] = col + d; }
  }
  let inDeepest = 0;
  for (let col = 0; col < nxy; col++) if (ring[col] === deepest) inDeepest++;
  const top = deepest > 0 && inDeepest < 4 ? deepest - 1 : deepest;
  // Each column's distance to the nearest seed cell and its nearest station (Manhattan in plan).
  const pickups = input.pickups ?? [input.pickup];
  const near = new Int32Array(nxy), region = new Int32Array(nxy);
  for (let col = 0; col < nxy; col++) {
    if (!foot[col]) continue;
    const cx = space.x(col), cy = space.y(col);
    const flat = (c: readonly number[]): number => Math.abs(c[0] - cx) + Math.abs(c[1] - cy);
    near[col] = Math.min(...input.seed.map(flat));
    let best = Infinity;
    pickups.forEach((c, i) => { if (flat(c) < best) { best = flat(c); region[col] = i; } });
  }
  // Jump lists: per (ring, station), nearest the seed first, then by column index.
  const lists = new Map<number, number[]>();
  const ringOf = (col: number): number => Math.min(ring[col], top);
  for (let col = 0; col < nxy; col++) {
    if (!foot[col]) continue;
    const k = ringOf(col) * pickups.length + region[col];
    if (!lists.has(k)) lists.set(k, []);
    lists.get(k)!.push(col);
  }
  const jumpAt = new Int32Array(nxy);
  let longest = 0;
  for (const cols of lists.values()) {
    cols.sort((a, b) => near[a] - near[b] || a % nx - b % nx || a - b);
    cols.forEach((col, i) => { jumpAt[col] = i; });
    longest = Math.max(longest, cols.length);
  }
  const n0 = layerZeroSize(s);
  // Each station's jump list is its own lane: its robots need not wait for the other stations' columns.
  const lane = Int32Array.from(layer, (z, t) => (z === 1 || z === 2 ? region[cellIdx[t] % nxy] : -1));
  // Key above layer 0: stage (from 0), then inner rings first, then the jump's place in its list, then
  // the column's second voxel before its third.
  const seq = settleColumns(input, s, (t) => {
    const z = layer[t];
    if (z === 0) return 0;
    const col = cellIdx[t] % nxy, k = ringOf(col);
    const stage = Math.max(z, 2) - 2 * k + 2 * top;
    const jump = z <= 2 ? jumpAt[col] : 0;
    return n0 + 1 + 2 * (((stage * (top + 1)) + top - k) * longest + jump) + (z === 1 ? 0 : 1);
  });
  return { ...seq, lane };
}

/**
 * Columns per level of the stepped front the planners use: two-deep treads, what step_up climbs (three:
 * 2.044× the bound over the 32 cube cases against 2.001×; one: unclimbable, 29 of 32 deadlock;
 * docs/multi-robot.md, "Where the makespan goes").
 */
const STEPPED_RUN = 2;

/** The build sequences by name: algorithm 1, algorithm 2, the stepped front and the stepped pyramid. */
export const SEQUENCES = ['manhattan', 'rank', 'stepped', 'pyramid'] as const;
export type SequenceName = (typeof SEQUENCES)[number];

/** The named build sequence of a structure (the stepped front at its default run). */
export function sequenceOf(name: SequenceName, input: SequenceInput): Sequence {
  switch (name) {
    case 'rank': return sequenceRanks(input);
    case 'stepped': return sequenceStepped(input);
    case 'pyramid': return sequencePyramid(input);
    default: return sequenceManhattan(input);
  }
}
