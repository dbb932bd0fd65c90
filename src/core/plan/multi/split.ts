/**
 * Splitting a multi-robot build among its stations (issue #5): each station gets a region of xy columns
 * (a partition of the plane, below), its robots build only the target cells in those columns and never
 * put a foot, body or swept cell outside them. The regions' schedules are then independent (no robot of
 * one fills, sweeps or places into a cell of another, and a column's voxels are all built by one
 * region), so each is scheduled alone, on another thread if there is one, and the plans are merged into
 * one.
 */
import type { Vec3 } from '../../lattice/faces.ts';
import { checkBuildability } from '../buildability.ts';
import { ArgKind, MotionLog, type CellBox, type RobotStart, type Station } from '../planfile.ts';
import { manhattan } from '../spec.ts';

/** The columns [x0, x1) × [y0, y1) (lattice cells; ±Infinity for a side open to the outside) of station `region`'s region. */
export interface Block { x0: number; x1: number; y0: number; y1: number; region: number }
/** Columns [x0, x1) × [y0, y1), ±Infinity for a side open to the outside. */
type Span = Omit<Block, 'region'>;

/**
 * A partition of the plane's columns among the stations (a region per station index), as disjoint
 * blocks that cover the plane; each region is connected and made of rectangles joined along whole
 * sides. `kind` says how it was made: 'pinwheel' (four stations on four sides) or 'cuts' (any number,
 * anywhere). Plain data, so that it crosses to a worker thread.
 */
export interface Partition { kind: 'pinwheel' | 'cuts'; blocks: Block[] }

/** Region (station index) of column (x, y); −1 for none (never for a partition splitBuild made). */
export function regionAt(p: Partition, x: number, y: number): number {
  for (const b of p.blocks) if (x >= b.x0 && x < b.x1 && y >= b.y0 && y < b.y1) return b.region;
  return -1;
}

/** Fewest columns of the footprint across a pinwheel arm or between two cuts. */
const MIN_ARM = 2;
/**
 * Free columns kept between a station's pad or supply and its region's edge, tried in turn (the first
 * that leaves a partition): at 25³ with 16 robots, 1 free column beyond the supply made those regions'
 * makespans 2.61× their bound against 2.15× with 3 (robots queueing for the supply had no lane).
 */
const SUPPLY_ROOM = [3, 2, 1];
/** Free columns round each pad cell, supply and start pose that must be their own region's. */
const PAD_MARGIN = 1;
/** Most ways of parting a side `cutPartition` looks at before it gives up (it backtracks when a side has no valid cut). */
const MAX_CUT_TRIES = 10_000;
/** Most cut trees `cutPartition` refines and compares (all of them up to four stations: at most 6 × 4 × 2). */
const MAX_CUT_TREES = 256;

/** One region of a split build: its station, robots and the part of the build in its columns. */
export interface Region {
  /** Index of the region's station in the layout's stations (also its label in the partition). */
  station: number;
  /** Indices of the region's robots in the layout's robots. */
  robots: number[];
  /** Indices of the region's target cells in the whole target. */
  target: number[];
  seed: Vec3[];
  /** The region's estimated work (WorkSums, in walk units: its makespan came to about 0.72 motions a unit), what the partition balances. */
  work: number;
}

export interface Split { partition: Partition; regions: Region[] }

export interface SplitInput {
  target: readonly Vec3[]; seed: readonly Vec3[]; stations: readonly Station[]; robots: readonly RobotStart[]; gravity: boolean;
}

/** The footprint's bounding box of columns, inclusive. */
interface Footprint { x0: number; x1: number; y0: number; y1: number }

/**
 * The split of a build among S ≥ 2 stations standing anywhere round it, or a reason (one line) why it
 * cannot be split. Each station owns its supply, the seed cells nearest it (its pad) and the robots
 * starting nearest it. Two partitions are made where they can be and the one whose busiest region has
 * the least estimated work is kept (the other tried when the first fails the checks): the pinwheel, for
 * four stations on the footprint's four sides (in any order), and guillotine cuts, for any S. Refused:
 * fewer than two stations; no partition whose regions are MIN_ARM wide and clear the pads by a free
 * column; a station's pad, supply or robots not inside its own region with PAD_MARGIN free columns round
 * them; a region without target cells or robots; or a region's part that cannot be built alone
 * (buildability.ts on the region's cells and seed: e.g. a layer-0 area that only touches another
 * region's pad, or a voxel whose support is in another region's columns; under-hangs never cross
 * regions since columns are whole).
 */
export function splitBuild(input: SplitInput): Split | string {
  const { target, stations, robots } = input;
  const S = stations.length;
  if (S < 2) return `a split needs two stations or more, not ${S}`;
  if (target.length === 0) return 'the structure is empty';
  const box: Footprint = { x0: Infinity, x1: -Infinity, y0: Infinity, y1: -Infinity };
  for (const c of target) { box.x0 = Math.min(box.x0, c[0]); box.x1 = Math.max(box.x1, c[0]); box.y0 = Math.min(box.y0, c[1]); box.y1 = Math.max(box.y1, c[1]); }
  // Each seed cell belongs to the pad of its nearest station (the default layout's pads run outwards
  // from their supply's end); a station's pad and supply must fit inside its own region.
  const own: Vec3[][] = stations.map((s) => [s.supply]);
  for (const c of input.seed) own[nearestStation(stations, c)].push(c);
  const crew = stations.map(() => 0);
  for (const r of robots) crew[nearestStation(stations, r.start.back.cell)]++;
  const work = new WorkSums(target, stations, crew, box);
  const made: Partition[] = [];
  const arms = pinwheelArms(stations, box);
  if (arms) {
    const p = SUPPLY_ROOM.reduce<Partition | null>((got, m) => got ?? balancedPinwheel(work, own, arms, box, m), null);
    if (p) made.push(p);
  }
  const cuts = SUPPLY_ROOM.reduce<Partition | null>((got, m) => got ?? cutPartition(work, own, box, m), null);
  if (cuts) made.push(cuts);
  if (made.length === 0) return `the structure's ${box.x1 - box.x0 + 1} × ${box.y1 - box.y0 + 1} columns leave no regions ${MIN_ARM} wide that clear the pads`;
  made.sort((a, b) => work.busiest(a) - work.busiest(b));
  let why = '';
  for (const p of made) {
    const got = regionsOf(input, p, own, work);
    if (typeof got !== 'string') return { partition: p, regions: got };
    why ||= got;
  }
  return why;
}

/** The regions of a partition, or why it does not work (the checks of `splitBuild`). */
function regionsOf(input: SplitInput, p: Partition, own: readonly Vec3[][], work: WorkSums): Region[] | string {
  const { target, stations, robots } = input;
  const per = work.perRegion(p);
  const regions: Region[] = stations.map((_, s) => ({ station: s, robots: [], target: [], seed: [], work: per[s] }));
  const owns = (s: number, c: Vec3, m: number): boolean => {
    for (let dx = -m; dx <= m; dx++) for (let dy = -m; dy <= m; dy++) if (regionAt(p, c[0] + dx, c[1] + dy) !== s) return false;
    return true;
  };
  for (let s = 0; s < stations.length; s++) {
    const bad = own[s].find((c) => !owns(s, c, PAD_MARGIN));
    if (bad) return `station ${stations[s].id}'s pad has no room at [${bad.join(',')}] inside its region`;
  }
  for (let r = 0; r < robots.length; r++) {
    const { back, front } = robots[r].start;
    const s = regionAt(p, back.cell[0], back.cell[1]);
    if (!owns(s, back.cell, PAD_MARGIN) || !owns(s, front.cell, PAD_MARGIN)) return `robot ${robots[r].id} starts on a region's edge`;
    regions[s].robots.push(r);
  }
  target.forEach((c, v) => regions[regionAt(p, c[0], c[1])].target.push(v));
  for (const c of input.seed) regions[regionAt(p, c[0], c[1])].seed.push(c);
  for (const g of regions) {
    const id = stations[g.station].id;
    if (g.target.length === 0) return `station ${id}'s region holds no target cells`;
    if (g.robots.length === 0) return `station ${id}'s region has no robots`;
    const b = checkBuildability({ target: g.target.map((v) => target[v]), seed: g.seed, stations: [stations[g.station]], gravity: input.gravity });
    if (!b.ok) return `station ${id}'s region cannot be built alone: ${b.problems[0].message.split(':')[0]}`;
  }
  return regions;
}

function nearestStation(stations: readonly Station[], c: Vec3): number {
  let best = 0;
  for (let s = 1; s < stations.length; s++) if (manhattan(c, stations[s].supply) < manhattan(c, stations[best].supply)) best = s;
  return best;
}

/**
 * How a region's walk and its station's queue make its work (WorkSums): (walk⁴ + (STATION_PER_VOXEL ·
 * voxels / stations)⁴)^¼, in walk units (twice a voxel's Manhattan distance from the supply plus 2,
 * over the robots). A station serves one pick at a time, and each robot's way in, pick and way out hold
 * the next one back, so past some robots a region's makespan follows its voxels, not its walk. Fitted
 * on the 18 regions of 25³'s split builds with 8 and 16 robots at 2, 3 and 4 stations (split.bench.ts;
 * 2–8 robots a region): makespan = 0.72 motions per unit of this, every region within 4.3 % (standard
 * deviation 2 %); the walk alone gave 0.72–1.19 motions per unit (2 robots a region to 8), and three
 * stations' cuts balanced by it gave −y's region 45 % of −x's makespan (16 robots).
 */
const STATION_PER_VOXEL = 10.5, QUEUE_NORM = 4;

/**
 * Robots per station beyond which more cannot work, in multiples of the count at which the work
 * estimate's walk over the robots equals its station's queue (walk / (STATION_PER_VOXEL · voxels)),
 * and at least CREW_MIN (what split regions and issue 5's cases run: 16 robots at four stations).
 * Measured (makespan by robots, 2 cores; docs/multi-robot.md "Many robots"), the shortest plans came
 * at 2.25–2.6 times that count: 10³ at four stations (count 1.78) 12 robots 16 430 s, 16 15 200 s,
 * 20 16 000 s, 24 16 020 s; 10³ at one station (2.61) 4 robots 54 770 s, 6 53 480 s, 8 55 310 s,
 * 16 77 270 s; 5³ at one (1.52) 3 robots 5 360 s, 4 5 330 s, 8 7 020 s; 3³ at one (1.14) 2 robots
 * 1 220 s, 4 1 600 s. At 2.5 the estimate's makespan is within 0.7 % of the queue alone.
 */
const CREW_PER_BALANCE = 2.5, CREW_MIN = 4;

/**
 * How many robots can work at each station (by station index): each target voxel counted at its
 * nearest station (Manhattan from the supply), the walk there (twice the distance plus 2, as in the
 * work estimate) over its station's queue (STATION_PER_VOXEL a voxel), times CREW_PER_BALANCE,
 * rounded up, at least CREW_MIN. A station no voxel is nearest gets CREW_MIN. Stations must not be empty.
 */
export function stationCrews(target: readonly Vec3[], stations: readonly Station[]): number[] {
  const walk = new Float64Array(stations.length), voxels = new Float64Array(stations.length);
  for (const c of target) {
    const s = nearestStation(stations, c);
    walk[s] += 2 * manhattan(c, stations[s].supply) + 2; voxels[s]++;
  }
  return Array.from(walk, (w, s) => Math.max(CREW_MIN, voxels[s] > 0 ? Math.ceil(CREW_PER_BALANCE * w / (STATION_PER_VOXEL * voxels[s])) : 0));
}

/**
 * Estimated work of the regions (STATION_PER_VOXEL): over a region's voxels, the walk, twice the
 * Manhattan distance (cells) from its station's supply plus 2 (the pick and the place), divided by its
 * robots, joined with its station's queue, STATION_PER_VOXEL a voxel. For a set of stations sharing
 * columns (a side of a cut still to be divided), each voxel walks from its nearest station of the set,
 * over the set's robots, and the set's stations share the queue. One 2D prefix sum per set over the
 * footprint (and one of the voxels), made when first asked for, so a rectangle's work costs O(1).
 */
class WorkSums {
  private readonly fields = new Map<string, Float64Array>();
  private readonly W: number;
  private readonly H: number;
  constructor(private readonly target: readonly Vec3[], private readonly stations: readonly Station[], private readonly crew: readonly number[], private readonly box: Footprint) {
    this.W = box.x1 - box.x0 + 1; this.H = box.y1 - box.y0 + 1;
  }

  /**
   * The prefix sums of the walk of station set `set` (null: of the voxels, one each): P[(x+1) + (W+1)(y+1)]
   * over columns [x0, x0+x] × [y0, y0+y].
   */
  field(set: readonly number[] | null): Float64Array {
    const key = set ? set.join(' ') : 'voxels';
    let P = this.fields.get(key);
    if (P) return P;
    const { box, W, H } = this, W1 = W + 1;
    P = new Float64Array(W1 * (H + 1));
    const robots = set ? Math.max(1, set.reduce((a, s) => a + this.crew[s], 0)) : 1;
    for (const c of this.target) {
      let d = Infinity;
      if (set) for (const s of set) d = Math.min(d, manhattan(c, this.stations[s].supply));
      P[(c[0] - box.x0 + 1) + W1 * (c[1] - box.y0 + 1)] += set ? (2 * d + 2) / robots : 1;
    }
    for (let y = 1; y <= H; y++) for (let x = 1; x <= W; x++) P[x + W1 * y] += P[x - 1 + W1 * y] + P[x + W1 * (y - 1)] - P[x - 1 + W1 * (y - 1)];
    this.fields.set(key, P);
    return P;
  }

  /** The sum of prefix sums P (`field`) over columns [xl, xh) × [yl, yh) (lattice x, y; clipped to the footprint, so ±Infinity is fine). */
  rect(P: Float64Array, xl: number, xh: number, yl: number, yh: number): number {
    const { box, W, H } = this, W1 = W + 1;
    const a = Math.max(0, xl - box.x0), b = Math.min(W, xh - box.x0), c = Math.max(0, yl - box.y0), d = Math.min(H, yh - box.y0);
    if (a >= b || c >= d) return 0;
    return P[b + W1 * d] - P[a + W1 * d] - P[b + W1 * c] + P[a + W1 * c];
  }

  /** The work of station set `set` over the blocks `spans` (columns [x0, x1) × [y0, y1) each). */
  work(set: readonly number[], ...spans: readonly Span[]): number {
    const P = this.field(set), V = this.field(null);
    let walk = 0, voxels = 0;
    for (const s of spans) { walk += this.rect(P, s.x0, s.x1, s.y0, s.y1); voxels += this.rect(V, s.x0, s.x1, s.y0, s.y1); }
    const queue = STATION_PER_VOXEL * voxels / set.length;
    return (walk ** QUEUE_NORM + queue ** QUEUE_NORM) ** (1 / QUEUE_NORM);
  }

  /** The work of each region of a partition, by station index. */
  perRegion(p: Partition): Float64Array {
    return Float64Array.from(this.stations, (_, s) => this.work([s], ...p.blocks.filter((b) => b.region === s)));
  }

  /** The work of a partition's busiest region. */
  busiest(p: Partition): number {
    return Math.max(...this.perRegion(p));
  }
}

/** Where own cells lie: the least and greatest coordinate along `axis` (0 x, 1 y) of each station's. */
const lowest = (own: readonly Vec3[][], axis: number) => own.map((cs) => cs.reduce((m, c) => Math.min(m, c[axis]), Infinity));
const highest = (own: readonly Vec3[][], axis: number) => own.map((cs) => cs.reduce((m, c) => Math.max(m, c[axis]), -Infinity));

/**
 * The station on each side of the footprint, in the pinwheel's arm order (−x, +x, −y, +y), or null
 * unless there are four stations, one on each side. A station's side is the one its supply is furthest
 * beyond, measured in half-widths of the footprint from its centre.
 */
function pinwheelArms(stations: readonly Station[], box: Footprint): number[] | null {
  if (stations.length !== 4) return null;
  const cx = (box.x0 + box.x1) / 2, cy = (box.y0 + box.y1) / 2, hx = (box.x1 - box.x0 + 1) / 2, hy = (box.y1 - box.y0 + 1) / 2;
  const arms = [-1, -1, -1, -1];
  stations.forEach((s, i) => {
    const u = (s.supply[0] - cx) / hx, v = (s.supply[1] - cy) / hy;
    const side = Math.abs(u) > Math.abs(v) ? (u < 0 ? 0 : 1) : (v < 0 ? 2 : 3);
    if (arms[side] < 0) arms[side] = i;
  });
  return arms.includes(-1) ? null : arms;
}

/**
 * A pinwheel of four regions for four stations on the footprint's four sides (`arms[k]`: the station of
 * arm k): arm 0 (−x) is x < xa, y < yb (the −x side's lower part, reaching past its middle); arm 1 (+x)
 * is x ≥ xb, y ≥ ya; arm 2 (−y) is x ≥ xa, y < ya; arm 3 (+y) is x < xb, y ≥ yb. The centre [xa, xb) ×
 * [ya, yb) is cut at (xm, ym) into four quarters, each going to the arm along whose side it lies (lower
 * left to 0, lower right to 2, upper right to 1, upper left to 3). Nearest-station (Voronoi) regions
 * would be triangles meeting in the middle, where a robot has no room to turn.
 *
 * Of the pinwheels with arms at least MIN_ARM wide whose arms keep `room` free columns between their
 * station's own cells and the next arm, the one whose busiest region has the least work (WorkSums); the
 * arms' edges are chosen with the centre cut in its middle, then the cut for those edges. Ties go to the
 * first candidate in the order of the loops (deterministic). Null when no pinwheel fits.
 */
function balancedPinwheel(work: WorkSums, own: readonly Vec3[][], arms: readonly number[], box: Footprint, room: number): Partition | null {
  const { x0, y0 } = box, X1 = box.x1 + 1, Y1 = box.y1 + 1;
  const loX = lowest(own, 0), hiX = highest(own, 0), loY = lowest(own, 1), hiY = highest(own, 1);
  const range = {
    xa: [x0 + MIN_ARM, loX[arms[2]] - room], xb: [hiX[arms[3]] + 1 + room, X1 - MIN_ARM],
    ya: [y0 + MIN_ARM, loY[arms[1]] - room], yb: [hiY[arms[0]] + 1 + room, Y1 - MIN_ARM],
  };
  const [s0, s1, s2, s3] = arms.map((s) => [s]);
  const span = (sx0: number, sx1: number, sy0: number, sy1: number): Span => ({ x0: sx0, x1: sx1, y0: sy0, y1: sy1 });
  const busiest = (xa: number, xb: number, ya: number, yb: number, xm: number, ym: number): number => Math.max(
    work.work(s0, span(x0, xa, y0, yb), span(xa, xm, ya, ym)), work.work(s1, span(xb, X1, ya, Y1), span(xm, xb, ym, yb)),
    work.work(s2, span(xa, X1, y0, ya), span(xm, xb, ya, ym)), work.work(s3, span(x0, xb, yb, Y1), span(xa, xm, ym, yb)));
  // (Assigned in `consider`: declared through `as` so that TypeScript does not narrow it to null here.)
  let best = null as number[] | null, bestWork = Infinity;
  const consider = (...p: number[]) => { const w = busiest(p[0], p[1], p[2], p[3], p[4], p[5]); if (w < bestWork) { bestWork = w; best = p; } };
  for (let xa = range.xa[0]; xa <= range.xa[1]; xa++) for (let xb = Math.max(xa, range.xb[0]); xb <= range.xb[1]; xb++) {
    for (let ya = range.ya[0]; ya <= range.ya[1]; ya++) for (let yb = Math.max(ya, range.yb[0]); yb <= range.yb[1]; yb++) {
      consider(xa, xb, ya, yb, (xa + xb) >> 1, (ya + yb) >> 1);
    }
  }
  if (best === null) return null;
  const [xa, xb, ya, yb] = best;
  for (let xm = xa; xm <= xb; xm++) for (let ym = ya; ym <= yb; ym++) consider(xa, xb, ya, yb, xm, ym);
  const [, , , , xm, ym] = best;
  const I = Infinity, [a0, a1, a2, a3] = arms;
  return {
    kind: 'pinwheel', blocks: [
      { x0: -I, x1: xa, y0: -I, y1: yb, region: a0 }, { x0: xb, x1: I, y0: ya, y1: I, region: a1 },
      { x0: xa, x1: I, y0: -I, y1: ya, region: a2 }, { x0: -I, x1: xb, y0: yb, y1: I, region: a3 },
      { x0: xa, x1: xm, y0: ya, y1: ym, region: a0 }, { x0: xm, x1: xb, y0: ym, y1: yb, region: a1 },
      { x0: xm, x1: xb, y0: ya, y1: ym, region: a2 }, { x0: xa, x1: xm, y0: ym, y1: yb, region: a3 },
    ],
  };
}

/** A guillotine partition: a leaf is one station's region; a cut at `at` on `axis` (0 x, 1 y) puts `lo` below it, `hi` from it on. */
type CutTree = { station: number } | { axis: 0 | 1; at: number; lo: CutTree; hi: CutTree };

/**
 * Guillotine cuts for any number of stations anywhere round the footprint: the plane is cut by a line
 * x = c or y = c into two sides, each holding some stations' own cells whole with `room` free columns
 * to the line and at least MIN_ARM of the footprint's columns, and each side is cut again until every
 * region has one station. Every region is then a rectangle (open to the outside where it reaches it),
 * so there is no tip without room to turn. Each tree of cuts (which stations a cut parts, in what
 * order; at most MAX_CUT_TREES, and MAX_CUT_TRIES ways looked at) starts with each cut where the worse
 * of its two sides' shared work (WorkSums over a set) is least; then each cut's position is moved in
 * turn to where the busiest region's work is least, until no move helps; the tree whose busiest region
 * has the least work is kept. Deterministic (stable order, ties to the first tree and the lowest
 * position). Null when no such cuts exist.
 */
function cutPartition(work: WorkSums, own: readonly Vec3[][], box: Footprint, room: number): Partition | null {
  const lo = [lowest(own, 0), lowest(own, 1)], hi = [highest(own, 0), highest(own, 1)];
  const foot = [[box.x0, box.x1 + 1], [box.y0, box.y1 + 1]];
  const halves = (span: Span, axis: 0 | 1, at: number): [Span, Span] =>
    axis === 0 ? [{ ...span, x1: at }, { ...span, x0: at }] : [{ ...span, y1: at }, { ...span, y0: at }];
  /** The positions [from, to] a cut on `axis` across `span` may take with stations `below` under it and `above` over it. */
  const positions = (span: Span, axis: 0 | 1, below: readonly number[], above: readonly number[]): [number, number] => {
    const s0 = axis === 0 ? span.x0 : span.y0, s1 = axis === 0 ? span.x1 : span.y1;
    let from = Math.max(s0, foot[axis][0]) + MIN_ARM, to = Math.min(s1, foot[axis][1]) - MIN_ARM;
    for (const s of below) from = Math.max(from, hi[axis][s] + 1 + room);
    for (const s of above) to = Math.min(to, lo[axis][s] - room);
    return [from, to];
  };
  let tries = 0;
  /** Every way of cutting `span` among `set`, the parting whose worse side has the least shared work first, each side's ways in the same order. */
  function* trees(span: Span, set: readonly number[]): Generator<CutTree> {
    if (set.length === 1) { yield { station: set[0] }; return; }
    // Per way of parting the set (a prefix of it in order along an axis: sides separable by a line),
    // the best position; those ways best first.
    const ways: { axis: 0 | 1; at: number; below: number[]; above: number[]; score: number }[] = [];
    for (const axis of [0, 1] as const) {
      const order = [...set].sort((a, b) => lo[axis][a] - lo[axis][b] || a - b);
      for (let k = 1; k < order.length; k++) {
        const below = order.slice(0, k), above = order.slice(k);
        const [from, to] = positions(span, axis, below, above);
        let at = NaN, score = Infinity;
        for (let c = from; c <= to; c++) {
          const [sb, sa] = halves(span, axis, c);
          const w = Math.max(work.work(below, sb), work.work(above, sa));
          if (w < score) { score = w; at = c; }
        }
        if (score < Infinity) ways.push({ axis, at, below, above, score });
      }
    }
    ways.sort((a, b) => a.score - b.score);
    for (const w of ways) {
      if (++tries > MAX_CUT_TRIES) return;
      const [sb, sa] = halves(span, w.axis, w.at);
      for (const l of trees(sb, w.below)) for (const h of trees(sa, w.above)) yield { axis: w.axis, at: w.at, lo: l, hi: h };
    }
  }
  const I = Infinity, plane: Span = { x0: -I, x1: I, y0: -I, y1: I };
  const stationsOf = (t: CutTree): number[] => ('station' in t ? [t.station] : [...stationsOf(t.lo), ...stationsOf(t.hi)]);
  /** The tree's blocks, or null when a cut has left its positions (moving an outer cut shrinks the inner sides). */
  const blocksOf = (t: CutTree, span: Span, out: Block[]): Block[] | null => {
    if ('station' in t) { out.push({ ...span, region: t.station }); return out; }
    const [from, to] = positions(span, t.axis, stationsOf(t.lo), stationsOf(t.hi));
    if (t.at < from || t.at > to) return null;
    const [sb, sa] = halves(span, t.axis, t.at);
    return blocksOf(t.lo, sb, out) && blocksOf(t.hi, sa, out);
  };
  const scoreOf = (tree: CutTree) => { const b = blocksOf(tree, plane, []); return b ? work.busiest({ kind: 'cuts', blocks: b }) : Infinity; };
  /** A copy of the tree with each cut moved in turn to where the busiest region's work is least, until no move helps; and that work. */
  const refined = (t: CutTree): [CutTree, number] => {
    const copy = (u: CutTree): CutTree => ('station' in u ? u : { ...u, lo: copy(u.lo), hi: copy(u.hi) });
    const tree = copy(t), cuts: Extract<CutTree, { at: number }>[] = [];
    const collect = (u: CutTree) => { if (!('station' in u)) { cuts.push(u); collect(u.lo); collect(u.hi); } };
    collect(tree);
    let best = scoreOf(tree);
    for (let moved = true; moved;) {
      moved = false;
      for (const cut of cuts) {
        let at = cut.at;
        for (let c = foot[cut.axis][0]; c <= foot[cut.axis][1]; c++) {
          cut.at = c;
          const w = scoreOf(tree);
          if (w < best) { best = w; at = c; moved = true; }
        }
        cut.at = at;
      }
    }
    return [tree, best];
  };
  // The greedy first tree can part the stations the wrong way round: with three stations on −x, +x and
  // −y of 25³ and 16 robots, parting +x from the others first left −y a strip under −x's pad with half
  // the others' work (3 400 voxels against 7 225); so every tree is refined and the best kept.
  let best: CutTree | null = null, bestWork = Infinity, made = 0;
  for (const t of trees(plane, own.map((_, s) => s))) {
    const [tree, w] = refined(t);
    if (w < bestWork) { best = tree; bestWork = w; }
    if (++made >= MAX_CUT_TREES) break;
  }
  if (!best) return null;
  return { kind: 'cuts', blocks: blocksOf(best, plane, [])! };
}

/** The packed motions of one region's plan: a `MotionLog`'s fields (a copy of one from a worker thread has no methods). */
export type LogData = Pick<MotionLog, 'box' | 'types' | 'length' | 'robot' | 'type' | 'kind' | 't0' | 'dur' | 'arg'>;

/**
 * One log of the whole build from the regions' logs: robot and station indices mapped to the whole
 * plan's (`robotOf[k][i]` for robot i of region k, `stationOf[k]`), cells repacked into `box`, motions
 * in order of start time (ties: region order, then each log's own order, which the verifier keeps).
 */
export function mergeLogs(logs: readonly LogData[], robotOf: readonly (readonly number[])[], stationOf: readonly number[], box: CellBox): MotionLog {
  let total = 0;
  for (const l of logs) total += l.length;
  const out = new MotionLog(box, Math.max(1, total));
  const at = new Int32Array(logs.length);
  const typeMap = logs.map((l) => l.types.map((t) => out.typeId(t)));
  const cell: Vec3 = [0, 0, 0];
  const repack = (l: LogData, i: number): number => {
    const b = l.box, nxy = b.nx * b.ny;
    const z = Math.floor(i / nxy), r = i - z * nxy, y = Math.floor(r / b.nx);
    cell[0] = r - y * b.nx + b.ox; cell[1] = y + b.oy; cell[2] = z + b.oz;
    return out.cellIndex(cell);
  };
  for (let n = 0; n < total; n++) {
    let k = -1;
    for (let j = 0; j < logs.length; j++) if (at[j] < logs[j].length && (k < 0 || logs[j].t0[at[j]] < logs[k].t0[at[k]])) k = j;
    const l = logs[k], i = at[k]++;
    const kind = l.kind[i] as ArgKind;
    let arg = l.arg[i];
    if (kind === ArgKind.Pose) { const o = arg % 36; arg = repack(l, (arg - o) / 36) * 36 + o; }
    else if (kind === ArgKind.Cell) arg = repack(l, arg);
    else if (kind === ArgKind.Station) arg = stationOf[k];
    out.push(robotOf[k][l.robot[i]], typeMap[k][l.type[i]], l.t0[i], l.dur[i], kind, arg);
  }
  return out;
}
