/**
 * Sacrificial supports (docs/planning.md, "Supports"): extra voxels that make a design pass every
 * buildability rule of buildability.ts (the reach rule and the growth rule, from where the robots start too
 * included), so that a planner can build it. Every original voxel is kept; the added ones are built like
 * the others and taken away by hand afterwards. A design that already passes every rule gets nothing (so
 * supports of supports add nothing); one that passes all but the growth rule from the robots' starts (pieces that no robot's pad
 * touches) gets step 5 alone when that is enough, else the whole pipeline (a floor no robot can climb to).
 *
 * Strategy (with gravity), each step a simple rule, the rules themselves the final check:
 * 1. **Fill**: under each voxel a column down to the structure below or the table: every column of the
 *    footprint becomes solid from the table to its top voxel. No area then hangs or floats (every cell
 *    above the table stands on a voxel); what is left is a height field.
 * 2. **Thicken**: tallest first, every column is given a 2 × 2 block of columns at least as tall as it
 *    (of the four blocks that contain it, the one needing the fewest cells). A height field with no
 *    one-wide wall or spire has somewhere for both feet everywhere: a one-wide column three high can be
 *    placed by no plan (docs/planning.md, "Exact optima", 1x1x3), and thin walls are where the
 *    planners' orders dead-end (the knight's staff, the cat's tail: docs/planning.md, "Supports").
 * 3. **Terrace**: from the highest level down, every plateau of the heights more than MAX_DROP layers
 *    above everything beside it gets a 2 × 2 step beside it MAX_DROP lower. The robot builds a tower by
 *    climbing it and must get down again to fetch each voxel; from a 2 × 2 tower five high beside steps
 *    two high the planners' orders left it no way down after the tower's third layer (docs/planning.md,
 *    "Supports").
 * 4. **Anchor**: every connected area of a layer (4-neighbourhood) that has nothing below and no seed
 *    voxel beside it (after steps 1–3, only islands on the table) gets the shortest chain of new cells to
 *    something anchored: a breadth-first search from the area through empty cells, sideways in a layer
 *    or one layer down, to the first cell over a voxel, beside a seed voxel or beside an anchored area of
 *    its layer. Each chain cell is anchored by the next, and the layers are done bottom up, so one pass
 *    anchors everything. Without gravity steps 1–3 are skipped and the chains, in all six directions,
 *    join each part to the seed.
 * 5. **Join** (with gravity): while the design and its pads fall into several pieces (anchoring chains
 *    each island to its nearest pad, and pads do not touch), the shortest strip two cells wide on the
 *    table joins another piece to the first. A robot walks only on voxels: from its pad it never reaches
 *    a piece that nothing joins, so one robot at several stations built one tower of two.
 * 6. **Check**: the static rules, the reach rule and the growth rule from the robots' starts (one search:
 *    from the starts it names all it names from the stations) on the result; whatever fails is returned
 *    as `cannot` with its problems (the reach rule's `unreachable` cells, for instance).
 * The seed and stations are the design's own, or, when it has none, the planners' default layout
 * (multi/layout.ts, one station and robot unless asked for more) of the filled design, returned so that a plan uses the same. What no
 * support fixes is `cannot` at once: cells below the table, on the seed or a supply, right under a seed
 * voxel. Limits: `maxAdded` cells in all; nothing loops (each step is one pass).
 */
import { fmtCells, growthProblems, staticAndReachProblems, type BuildProblem } from './buildability.ts';
import { defaultLayout, placeRobots } from './multi/layout.ts';
import type { Cell, Pose, Station } from './planfile.ts';
import { CellSpace } from './spec.ts';

export interface SupportInput {
  target: readonly Cell[];
  /** The design's seed and stations; both empty: the default layout of the supported design is chosen. */
  seed: readonly Cell[];
  stations: readonly Station[];
  gravity: boolean;
}

export interface SupportOptions {
  /** Most cells added in all (default 10 000, or four times the design when larger); beyond it: `cannot`. */
  maxAdded?: number;
  /**
   * For a design without its own seed and stations: the default layout's stations (1–4) and robots
   * (default 1 and 1); the robots also say how many start on a design's own seed for the growth rule from their starts
   * (placed as the planners place them).
   */
  stations?: number;
  robots?: number;
}

export interface Supports {
  /** 'ok': `cells` passes every buildability rule with `seed` and `stations`; 'cannot': see `problems`. */
  status: 'ok' | 'cannot';
  /** The original target cells, in their order, then the added ones. */
  cells: Cell[];
  /** The support cells added (none for a design that is already buildable). */
  added: Cell[];
  /** The seed and stations the check used: the design's own, or the default layout. */
  seed: Cell[];
  stations: Station[];
  /** Empty when ok; else the problems left, or the limit that stopped it. */
  problems: BuildProblem[];
  /** One line: what was added, or why it is not enough. */
  message: string;
}

/** Cell kinds: BLOCKED is the box's shell and below the table, RESERVED a supply or a cell right under a seed voxel. */
const EMPTY = 0, SEED = 1, TARGET = 2, BLOCKED = 3, RESERVED = 4;
/** Padding round the box: room for chains and thickening, and a blocked shell so no search leaves it. */
const PAD = 3;

/** The design as one flat array of cell kinds (CellSpace's index formula). */
interface World { space: CellSpace; kind: Uint8Array }

function worldOf(input: SupportInput, cells: readonly Cell[]): World {
  const supplies = input.stations.map((s) => s.supply);
  // With gravity the box reaches the table, where fills and chains end.
  const table: Cell[] = input.gravity && cells.length ? [[cells[0][0], cells[0][1], 0]] : [];
  const space = CellSpace.around([cells, input.seed, supplies, table], PAD);
  const kind = new Uint8Array(space.size);
  const { nx, ny, nz } = space;
  for (let i = 0; i < space.size; i++) {
    const x = i % nx, y = Math.floor(i / nx) % ny, z = Math.floor(i / space.nxy);
    if (x === 0 || y === 0 || z === 0 || x === nx - 1 || y === ny - 1 || z === nz - 1) kind[i] = BLOCKED;
    else if (input.gravity && space.z(i) < 0) kind[i] = BLOCKED;
  }
  for (const s of supplies) kind[space.indexOf(s)] = RESERVED;
  for (const c of input.seed) {
    const i = space.indexOf(c);
    kind[i] = SEED;
    // With gravity nothing is placed right under a voxel already there.
    if (input.gravity && kind[i - space.nxy] === EMPTY) kind[i - space.nxy] = RESERVED;
  }
  for (const c of cells) { const i = space.indexOf(c); if (kind[i] === EMPTY) kind[i] = TARGET; }
  return { space, kind };
}

/**
 * Anchoring on `w` (module comment, step 4): anchors every area, appending the new cells' indices to `added`.
 * Returns null when done, or the cells of an area that nothing can anchor, or 'limit'.
 */
function anchor(w: World, gravity: boolean, maxAdded: number, added: number[]): Cell[] | 'limit' | null {
  const { space, kind } = w;
  const { size, nxy } = space;
  const off = space.offsets();
  // Area neighbourhood (within a layer with gravity) and search steps (sideways and down with gravity).
  const areaDirs = gravity ? 4 : 6;
  const steps = gravity ? [0, 1, 2, 3, 5] : [0, 1, 2, 3, 4, 5];
  const sup = new Uint8Array(size);
  const stamp = new Uint32Array(size);
  const parent = new Int32Array(size);
  const queue = new Int32Array(size);
  let gen = 0;
  /** A cell is anchored when a voxel is under it (gravity) or it touches the seed or an anchored cell. */
  const anchored = (i: number): boolean => {
    if (gravity && (kind[i - nxy] === SEED || kind[i - nxy] === TARGET)) return true;
    for (let f = 0; f < areaDirs; f++) { const j = i + off[f]; if (kind[j] === SEED || (kind[j] === TARGET && sup[j])) return true; }
    return false;
  };
  /** Marks the area of each start cell anchored. */
  const spread = (starts: readonly number[]): void => {
    const stack = starts.filter((i) => !sup[i]);
    for (const i of stack) sup[i] = 1;
    while (stack.length) {
      const i = stack.pop()!;
      for (let f = 0; f < areaDirs; f++) { const j = i + off[f]; if (kind[j] === TARGET && !sup[j]) { sup[j] = 1; stack.push(j); } }
    }
  };
  // Ascending index is layer by layer (z-major), so one sweep visits the layers bottom up; without
  // gravity "a layer" is the whole box.
  const layerSize = gravity ? nxy : size;
  for (let l0 = 0; l0 < size; l0 += layerSize) {
    const areas: number[][] = [];
    const seen = new Uint8Array(layerSize);
    for (let i = l0; i < l0 + layerSize; i++) {
      if (kind[i] !== TARGET || seen[i - l0]) continue;
      const members = [i]; seen[i - l0] = 1;
      for (let k = 0; k < members.length; k++) {
        for (let f = 0; f < areaDirs; f++) {
          const j = members[k] + off[f];
          if (kind[j] === TARGET && !seen[j - l0]) { seen[j - l0] = 1; members.push(j); }
        }
      }
      areas.push(members);
    }
    for (const a of areas) if (a.some(anchored)) spread(a);
    for (const a of areas) {
      if (sup[a[0]]) continue;
      // An earlier chain may have run under this area or beside it.
      if (a.some(anchored)) { spread(a); continue; }
      gen++;
      let head = 0, tail = 0, found = -1;
      for (const i of a) { stamp[i] = gen; parent[i] = -1; queue[tail++] = i; }
      while (head < tail && found < 0) {
        const i = queue[head++];
        for (const s of steps) {
          const j = i + off[s];
          if (stamp[j] === gen || kind[j] !== EMPTY) continue;
          stamp[j] = gen; parent[j] = i;
          if (anchored(j)) { found = j; break; }
          queue[tail++] = j;
        }
      }
      if (found < 0) return a.map((i) => space.cell(i));
      const chain: number[] = [];
      for (let j = found; parent[j] >= 0; j = parent[j]) chain.push(j);
      if (added.length + chain.length > maxAdded) return 'limit';
      // From the anchored end back to the area, so that each new cell is anchored when it is marked.
      for (const j of chain) { kind[j] = TARGET; added.push(j); }
      spread(chain);
      spread(a);
    }
  }
  return null;
}

/**
 * Steps 1–3 (module comment) on `w`: fills every footprint column from the table to its top, after
 * thickening and terracing the heights; appends the new cells' indices to `added`. Columns holding a seed voxel, a supply or a cell
 * under a seed voxel are left as they are (step 4 anchors what stands over them).
 */
function heightField(w: World, added: number[]): void {
  const { space, kind } = w;
  const { nx, ny, nxy } = space;
  const z0 = space.index(space.ox, space.oy, 0) / nxy;
  const top = new Int32Array(nxy).fill(-1), seedTop = new Int32Array(nxy).fill(-1);
  const closed = new Uint8Array(nxy);
  for (let i = 0; i < space.size; i++) {
    const col = i % nxy, z = (i / nxy) | 0;
    if (kind[i] === TARGET) top[col] = Math.max(top[col], z);
    else if ((kind[i] === SEED || kind[i] === RESERVED) && z >= z0) closed[col] = 1;
    if (kind[i] === SEED && z >= z0) seedTop[col] = Math.max(seedTop[col], z);
  }
  // Thicken on the heights (tallest first, then by index), terrace them, then fill every column up to its new top.
  const cols = Array.from(top.keys()).filter((c) => top[c] >= 0).sort((a, b) => top[b] - top[a] || a - b);
  for (const c of cols) {
    const t = top[c];
    let best = -1, bestCost = Infinity;
    for (const corner of [c, c - 1, c - nx, c - nx - 1]) {
      const cx = corner % nx, cy = (corner / nx) | 0;
      if (cx < 1 || cy < 1 || cx > nx - 3 || cy > ny - 3) continue;
      let cost = 0;
      for (const n of [corner, corner + 1, corner + nx, corner + nx + 1]) cost += top[n] >= t ? 0 : closed[n] ? Infinity : t - Math.max(top[n], z0 - 1);
      if (cost < bestCost) { bestCost = cost; best = corner; }
    }
    if (best >= 0 && bestCost > 0 && bestCost < Infinity) for (const n of [best, best + 1, best + nx, best + nx + 1]) top[n] = Math.max(top[n], t);
  }
  terrace(space, top, closed, seedTop, z0);
  for (let col = 0; col < nxy; col++) {
    if (closed[col]) continue;
    for (let z = z0; z <= top[col]; z++) {
      const i = col + z * nxy;
      if (kind[i] === EMPTY) { kind[i] = TARGET; added.push(i); }
    }
  }
}

/**
 * Highest drop, in layers, from a plateau of the supported height field to the step beside it (step 3
 * of the module comment): the planners get down two (a 2 × 2 × 3 block beside the pad builds); a step
 * one lower everywhere freed one stuck design more but stranded four that built (docs/planning.md).
 */
const MAX_DROP = 2;

/**
 * Terrace (module comment, step 3) on the column tops `top` (box z indices, −1: empty) of heightField,
 * raised in place: from the highest level k down to MAX_DROP + 2, every connected plateau of columns at
 * least k high (4-neighbourhood) gets a step beside it at most MAX_DROP lower, two columns side by side
 * outside it (where the robot stands, both feet, on its way down), unless it has one: the 2 × 2 block
 * beside it that needs the fewest cells is raised to k − MAX_DROP. Closed columns (seed, supply, under
 * the seed) are never raised; a seed column counts as high as its seed (`seedTop`). Levels below
 * MAX_DROP + 2 need none: their step is the bottom layer or a pad.
 */
function terrace(space: CellSpace, top: Int32Array, closed: Uint8Array, seedTop: Int32Array, z0: number): void {
  const { nx, ny, nxy } = space;
  const height = (c: number): number => Math.max(top[c], seedTop[c]) - z0 + 1;
  const inside = (c: number): boolean => { const x = c % nx, y = (c / nx) | 0; return x >= 1 && y >= 1 && x <= nx - 2 && y <= ny - 2; };
  const side = [1, -1, nx, -nx];
  const mark = new Int32Array(nxy).fill(-1);
  let maxH = 0;
  for (let c = 0; c < nxy; c++) maxH = Math.max(maxH, height(c));
  let comp = 0;
  for (let k = maxH; k >= MAX_DROP + 2; k--) {
    const low = k - MAX_DROP, first = comp;
    for (let c0 = 0; c0 < nxy; c0++) {
      if (height(c0) < k || mark[c0] >= first) continue;
      // The plateau of c0, marked with a number of its own.
      const id = comp++, members = [c0];
      mark[c0] = id;
      for (let m = 0; m < members.length; m++) {
        for (const d of side) { const n = members[m] + d; if (inside(n) && mark[n] !== id && height(n) >= k) { mark[n] = id; members.push(n); } }
      }
      let step = false;
      for (const c of members) for (const d of side) {
        const n = c + d;
        if (!inside(n) || mark[n] === id || height(n) < low) continue;
        for (const e of side) { const m = n + e; if (mark[m] !== id && height(m) >= low) step = true; }
      }
      if (step) continue;
      let best = -1, bestCost = Infinity;
      for (const c of members) for (const d of side) {
        const n = c + d;
        if (mark[n] === id) continue;
        for (const corner of [n, n - 1, n - nx, n - nx - 1]) {
          if (!inside(corner) || !inside(corner + nx + 1)) continue;
          let cost = 0;
          for (const b of [corner, corner + 1, corner + nx, corner + nx + 1]) cost += mark[b] === id || closed[b] ? Infinity : Math.max(0, low - height(b));
          if (cost < bestCost) { bestCost = cost; best = corner; }
        }
      }
      if (best >= 0 && bestCost < Infinity) for (const b of [best, best + 1, best + nx, best + nx + 1]) top[b] = Math.max(top[b], z0 + low - 1);
    }
  }
}

/**
 * Step 5 (module comment) on `w`, with gravity: while the target cells and the seed fall into several
 * pieces (6-neighbourhood), the shortest strip two cells wide on the table from the first piece to
 * another; appends the new cells' indices to `added`. A robot walks only on voxels,
 * so from its pad it never reaches a piece that nothing joins. Returns 'limit' past `maxAdded` cells; a
 * piece no strip reaches (walled in by supplies) is left for the final check.
 */
function join(w: World, maxAdded: number, added: number[]): 'limit' | null {
  const { space, kind } = w;
  const { size, nx, nxy } = space;
  const off = space.offsets();
  const solid = (i: number): boolean => kind[i] === TARGET || kind[i] === SEED;
  const piece = new Int32Array(size).fill(-1);
  const members: number[][] = [];
  for (let i = 0; i < size; i++) {
    if (!solid(i) || piece[i] >= 0) continue;
    const p = members.length, list = [i];
    piece[i] = p;
    for (let k = 0; k < list.length; k++) {
      for (let f = 0; f < 6; f++) { const b = list[k] + off[f]; if (solid(b) && piece[b] < 0) { piece[b] = p; list.push(b); } }
    }
    members.push(list);
  }
  if (members.length < 2) return null;
  // Every other piece is joined to the first, one a round.
  const first = 0;
  // Breadth-first over 2 × 2 blocks of the table layer, a block named by its lowest cell; every cell of
  // a block on the way is empty or solid (the box's shell, supplies and cells under the seed are neither).
  const l0 = space.index(space.ox, space.oy, 0), end = l0 + nxy - nx - 1;
  const block = [0, 1, nx, nx + 1];
  const open = (c: number): boolean => { for (const d of block) if (kind[c + d] !== EMPTY && !solid(c + d)) return false; return true; };
  const touchesFirst = (c: number): boolean => { for (const d of block) if (piece[c + d] === first) return true; return false; };
  const otherPiece = (c: number): number => { for (const d of block) { const q = piece[c + d]; if (q >= 0 && q !== first) return q; } return -1; };
  const parent = new Int32Array(nxy), queue = new Int32Array(nxy);
  for (let round = 1; round < members.length; round++) {
    parent.fill(-2);
    let head = 0, tail = 0, found = -1;
    for (let c = l0; c < end; c++) if (open(c) && touchesFirst(c)) { parent[c - l0] = -1; queue[tail++] = c; }
    while (head < tail) {
      const c = queue[head++];
      if (otherPiece(c) >= 0) { found = c; break; }
      for (let f = 0; f < 4; f++) {
        const d = c + off[f];
        if (d < l0 || d >= end || parent[d - l0] !== -2 || !open(d)) continue;
        parent[d - l0] = c; queue[tail++] = d;
      }
    }
    if (found < 0) return null;
    const other = otherPiece(found);
    for (let c = found; c >= 0; c = parent[c - l0]) {
      for (const d of block) {
        if (kind[c + d] !== EMPTY) continue;
        if (added.length >= maxAdded) return 'limit';
        kind[c + d] = TARGET; piece[c + d] = first; added.push(c + d); members[first].push(c + d);
      }
    }
    for (const i of members[other]) piece[i] = first;
    members[first] = members[first].concat(members[other]);
  }
  return null;
}

/**
 * Adds sacrificial supports to a design (module comment). Never throws on bad geometry: cells below
 * the table, on the seed or a supply, or right under a seed voxel come back as `cannot` with their
 * problems; so does an empty design. Throws RangeError for a default layout of 0 or over 4 stations.
 * Time: linear in the padded box around the design, plus one pass over the footprint per layer (the
 * terrace), one short search per anchored island, and at most two lower bounds (the reach rule: 0.2 s
 * at 25³) and two growth searches (before and after; three when the join alone is tried).
 */
export function addSupports(input: SupportInput, opts: SupportOptions = {}): Supports {
  const original = input.target.slice();
  const maxAdded = opts.maxAdded ?? Math.max(10_000, 4 * original.length);
  const own = input.seed.length > 0 && input.stations.length > 0;
  let seed = input.seed.slice(), stations = input.stations.slice();
  const finish = (extra: Cell[], problems: BuildProblem[]): Supports => {
    const cells = original.concat(extra);
    const n = extra.length;
    const what = n === 0 ? 'no supports added' : `${n} support voxel${n === 1 ? '' : 's'} added`;
    if (problems.length === 0) return { status: 'ok', cells, added: extra, seed, stations, problems, message: `${what}; every buildability rule holds` };
    const p = problems[0];
    return { status: 'cannot', cells, added: extra, seed, stations, problems, message: `supports cannot make it buildable (${what}): ${p.rule}: ${p.message}` };
  };
  if (original.length === 0) return finish([], [{ rule: 'unsupported', cells: [], message: 'the design has no voxels' }]);
  const robots = opts.robots ?? 1;
  const layout = (cells: readonly Cell[]) => defaultLayout(cells, opts.stations ?? 1, robots, input.gravity);
  let starts: Pose[] = [];
  const lay = (cells: readonly Cell[]): void => { const l = layout(cells); ({ seed, stations } = l); starts = l.robots.map((r) => r.start); };
  const staticAndReach = (cells: readonly Cell[]): BuildProblem[] => staticAndReachProblems({ target: cells, seed, stations, gravity: input.gravity });
  /**
   * The growth rule on `cells` (buildability.ts) from where the robots start: the default layout's
   * starts, or the robots placed on the design's own seed as the planners place them (from the
   * stations when it has no room for them: the planners then lay out pads). One search: from the
   * starts it names whatever it names from the stations and more.
   */
  const growth = (cells: readonly Cell[]): BuildProblem[] => {
    let from: readonly Pose[] | undefined = starts;
    if (own) { const placed = placeRobots(seed, cells, stations, robots, input.gravity); from = typeof placed === 'string' ? undefined : placed.map((r) => r.start); }
    return growthProblems({ target: cells, seed, stations, gravity: input.gravity }, from, undefined, false)!;
  };
  /** Every rule, the growth rule last: the final check. */
  const checkAll = (cells: readonly Cell[]): BuildProblem[] => { const p = staticAndReach(cells); return p.length ? p : growth(cells); };
  if (!own) lay(original);
  const idx: number[] = [];
  let extra: Cell[] = [];
  const limit = (): Supports => finish(extra, [{ rule: 'unsupported', cells: [], message: `more than ${maxAdded} support voxels would be needed (the limit)` }]);
  // Already buildable: nothing to add (this also makes supports of supports add nothing). A design
  // above the table without a seed of its own is not: with gravity its default pad lies on the table.
  const before = staticAndReach(original);
  if (before.length === 0) {
    const far = growth(original);
    if (far.length === 0) return finish([], []);
    // Buildable but for pieces that no robot reaches from where it starts: the join step alone (module
    // comment, step 5), so that nothing else of such a design changes; when that is not enough (or
    // there is nothing to join: a floor no robot can climb to), the whole pipeline.
    if (!input.gravity) return finish([], far);
    const w = worldOf({ ...input, seed, stations }, original);
    if (join(w, maxAdded, idx) === 'limit') return limit();
    if (idx.length > 0) {
      const joined = idx.map((i) => w.space.cell(i));
      const left = checkAll(original.concat(joined));
      if (left.length === 0) return finish(joined, []);
    }
    idx.length = 0;
  }
  // What no support fixes: cells below the table, on the seed or a supply, right under a seed voxel.
  const seedKeys = new Set(input.seed.map((c) => c.join(',')));
  const underSeed = (c: Cell) => seedKeys.has(`${c[0]},${c[1]},${c[2] + 1}`);
  const hopeless = before.filter((p) => p.rule === 'below-ground' || p.rule === 'overlap' || (p.rule === 'under-hang' && p.cells.every(underSeed)));
  if (hopeless.length) return finish([], hopeless);

  if (input.gravity) {
    // The layout waits for the filled design: its pads go beside the bottom layer.
    const w = worldOf({ ...input, seed: own ? seed : [], stations: own ? stations : [] }, original);
    heightField(w, idx);
    extra = idx.map((i) => w.space.cell(i));
    if (extra.length > maxAdded) return finish([], [{ rule: 'unsupported', cells: [], message: `filling needs ${extra.length} support voxels, over the limit of ${maxAdded}` }]);
    if (!own) lay(original.concat(extra));
  }
  const w = worldOf({ ...input, seed, stations }, original.concat(extra));
  idx.length = 0;
  const left = anchor(w, input.gravity, maxAdded - extra.length, idx);
  if (left === 'limit') return limit();
  if (left) return finish(extra, [{ rule: input.gravity ? 'unsupported' : 'not-connected', cells: left, message: `no chain of empty cells joins an area of ${left.length} cells to the seed or to what stands: ${fmtCells(left)}` }]);
  if (input.gravity && join(w, maxAdded - extra.length, idx) === 'limit') return limit();
  extra = extra.concat(idx.map((i) => w.space.cell(i)));
  return finish(extra, checkAll(original.concat(extra)));
}
