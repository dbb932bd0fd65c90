/**
 * Splitting a multi-robot build among its stations (issue #5): each station gets a region of xy columns
 * (a pinwheel, below), its robots build only the target cells in those columns and never put a foot,
 * body or swept cell outside them. The regions' schedules are then independent (no robot of one fills,
 * sweeps or places into a cell of another, and a column's voxels are all built by one region), so each
 * is scheduled alone, on another thread if there is one, and the plans are merged into one.
 */
import type { Vec3 } from '../../lattice/faces.ts';
import { checkBuildability } from '../buildability.ts';
import { ArgKind, MotionLog, type CellBox, type RobotStart, type Station } from '../planfile.ts';
import { manhattan } from '../spec.ts';

/**
 * A pinwheel of four regions over the plane, for stations on the four sides in the default layout's
 * order (−x, +x, −y, +y): arm 0 is x < xa, y < yb (the −x side's lower part, reaching past its
 * middle); arm 1 is x ≥ xb, y ≥ ya; arm 2 is x ≥ xa, y < ya; arm 3 is x < xb, y ≥ yb. The centre
 * [xa, xb) × [ya, yb) is cut at (xm, ym) into four quarters, each going to the arm along whose side it
 * lies (lower left to 0, lower right to 2, upper right to 1, upper left to 3), so every region is
 * connected and made of rectangles joined along whole sides. Nearest-station (Voronoi) regions would be
 * triangles meeting in the middle, where a robot has no room to turn. Lattice cells; plain data so that
 * it crosses to a worker thread.
 */
export interface Pinwheel { xa: number; xb: number; ya: number; yb: number; xm: number; ym: number }

/** Region (0–3) of column (x, y). */
export function regionAt(p: Pinwheel, x: number, y: number): number {
  if (x < p.xa && y < p.yb) return 0;
  if (x >= p.xb && y >= p.ya) return 1;
  if (x >= p.xa && y < p.ya) return 2;
  if (x < p.xb && y >= p.yb) return 3;
  return x < p.xm ? (y < p.ym ? 0 : 3) : (y < p.ym ? 2 : 1);
}

/** Fewest columns across a pinwheel arm. */
const MIN_ARM = 2;
/**
 * Free columns kept between a station's pad or supply and its region's edge, tried in turn (the first
 * that leaves a pinwheel): at 25³ with 16 robots, 1 free column beyond the supply made those regions'
 * makespans 2.61× their bound against 2.15× with 3 (robots queueing for the supply had no lane).
 */
const SUPPLY_ROOM = [3, 2, 1];
/** Free columns round each pad cell, supply and start pose that must be their own region's. */
const PAD_MARGIN = 1;

/** One region of a split build: its station, robots and the part of the build in its columns. */
export interface Region {
  /** Index of the region's station in the layout's stations (also its pinwheel region). */
  station: number;
  /** Indices of the region's robots in the layout's robots. */
  robots: number[];
  /** Indices of the region's target cells in the whole target. */
  target: number[];
  seed: Vec3[];
}

export interface Split { pinwheel: Pinwheel; regions: Region[] }

export interface SplitInput {
  target: readonly Vec3[]; seed: readonly Vec3[]; stations: readonly Station[]; robots: readonly RobotStart[]; gravity: boolean;
}

/**
 * The pinwheel split of a build among four stations on its four sides, or a reason (one line) why it
 * cannot be split: not four stations; a station's pad, supply or robots not inside its own region with
 * PAD_MARGIN free columns round them; a region without target cells or robots; or a region's part that
 * cannot be built alone (buildability.ts on the region's cells and seed: e.g. a layer-0 area that only
 * touches another region's pad, or a voxel whose support is in another region's columns; under-hangs
 * never cross regions since columns are whole). Stations are taken in the default layout's side order
 * (S1 −x, S2 +x, S3 −y, S4 +y), which `defaultLayout` guarantees; the checks refuse any other.
 */
export function splitBuild(input: SplitInput): Split | string {
  const { target, stations, robots } = input;
  if (stations.length !== 4) return `a split needs stations on four sides, not ${stations.length}`;
  if (target.length === 0) return 'the structure is empty';
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const c of target) { x0 = Math.min(x0, c[0]); x1 = Math.max(x1, c[0]); y0 = Math.min(y0, c[1]); y1 = Math.max(y1, c[1]); }
  const W = x1 - x0 + 1, H = y1 - y0 + 1;
  // Each seed cell belongs to the pad of its nearest station (the default layout's pads run outwards
  // from their supply's end); a station's pad and supply must fit inside its own arm.
  const cols: Vec3[][] = stations.map((s) => [s.supply]);
  for (const c of input.seed) cols[nearestStation(stations, c)].push(c);
  const lo = (s: number, a: number) => cols[s].reduce((m, c) => Math.min(m, c[a]), Infinity);
  const hi = (s: number, a: number) => cols[s].reduce((m, c) => Math.max(m, c[a]), -Infinity);
  const crew = [0, 0, 0, 0];
  for (const r of robots) crew[nearestStation(stations, r.start.back.cell)]++;
  let p: Pinwheel | null = null;
  for (const m of SUPPLY_ROOM) {
    p ??= balancedPinwheel(input.target, stations, crew, { x0, x1, y0, y1 }, {
      xa: [x0 + MIN_ARM, lo(2, 0) - m], xb: [hi(3, 0) + 1 + m, x1 + 1 - MIN_ARM],
      ya: [y0 + MIN_ARM, lo(1, 1) - m], yb: [hi(0, 1) + 1 + m, y1 + 1 - MIN_ARM],
    });
  }
  if (!p) return `the structure's ${W} × ${H} columns leave no pinwheel arm ${MIN_ARM} wide that clears the pads`;

  const regions: Region[] = stations.map((_, s) => ({ station: s, robots: [], target: [], seed: [] }));
  const owns = (s: number, c: Vec3, m: number): boolean => {
    for (let dx = -m; dx <= m; dx++) for (let dy = -m; dy <= m; dy++) if (regionAt(p, c[0] + dx, c[1] + dy) !== s) return false;
    return true;
  };
  for (let s = 0; s < 4; s++) {
    const bad = cols[s].find((c) => !owns(s, c, PAD_MARGIN));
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
  return { pinwheel: p, regions };
}

function nearestStation(stations: readonly Station[], c: Vec3): number {
  let best = 0;
  for (let s = 1; s < stations.length; s++) if (manhattan(c, stations[s].supply) < manhattan(c, stations[best].supply)) best = s;
  return best;
}

/**
 * The pinwheel whose busiest region has the least work, within the ranges given for its arms' edges
 * (inclusive), or null when a range is empty. A region's work is a lower-bound-like estimate: over its
 * voxels, twice the Manhattan distance (cells) from its station's supply plus 2 (the pick and the
 * place), divided by its robots (`crew`); every region's sum comes from a 2D prefix sum per station, so
 * each candidate costs O(1). The arms' edges are chosen with the centre cut in its middle, then the cut
 * for those edges. Ties go to the first candidate in the order of the loops (deterministic).
 */
function balancedPinwheel(target: readonly Vec3[], stations: readonly Station[], crew: readonly number[],
  box: { x0: number; x1: number; y0: number; y1: number }, range: Record<'xa' | 'xb' | 'ya' | 'yb', [number, number]>): Pinwheel | null {
  const { x0, y0 } = box, W = box.x1 - x0 + 1, H = box.y1 - y0 + 1, W1 = W + 1;
  // sums[s][(x+1) + W1 (y+1)] = work for station s over columns [x0, x0+x] × [y0, y0+y].
  const sums = stations.map(() => new Float64Array(W1 * (H + 1)));
  for (const c of target) {
    for (let s = 0; s < 4; s++) sums[s][(c[0] - x0 + 1) + W1 * (c[1] - y0 + 1)] += (2 * manhattan(c, stations[s].supply) + 2) / Math.max(1, crew[s]);
  }
  for (const P of sums) for (let y = 1; y <= H; y++) for (let x = 1; x <= W; x++) P[x + W1 * y] += P[x - 1 + W1 * y] + P[x + W1 * (y - 1)] - P[x - 1 + W1 * (y - 1)];
  /** Work of station s over columns [xl, xh) × [yl, yh) (lattice x, y; clipped to the box). */
  const rect = (s: number, xl: number, xh: number, yl: number, yh: number): number => {
    const a = Math.max(0, xl - x0), b = Math.min(W, xh - x0), c = Math.max(0, yl - y0), d = Math.min(H, yh - y0);
    if (a >= b || c >= d) return 0;
    const P = sums[s];
    return P[b + W1 * d] - P[a + W1 * d] - P[b + W1 * c] + P[a + W1 * c];
  };
  const X1 = box.x1 + 1, Y1 = box.y1 + 1;
  const busiest = (p: Pinwheel): number => Math.max(
    rect(0, x0, p.xa, y0, p.yb) + rect(0, p.xa, p.xm, p.ya, p.ym), rect(1, p.xb, X1, p.ya, Y1) + rect(1, p.xm, p.xb, p.ym, p.yb),
    rect(2, p.xa, X1, y0, p.ya) + rect(2, p.xm, p.xb, p.ya, p.ym), rect(3, x0, p.xb, p.yb, Y1) + rect(3, p.xa, p.xm, p.ym, p.yb));
  let best: Pinwheel | null = null, bestWork = Infinity;
  const consider = (p: Pinwheel) => { const w = busiest(p); if (w < bestWork) { bestWork = w; best = p; } };
  for (let xa = range.xa[0]; xa <= range.xa[1]; xa++) for (let xb = Math.max(xa, range.xb[0]); xb <= range.xb[1]; xb++) {
    for (let ya = range.ya[0]; ya <= range.ya[1]; ya++) for (let yb = Math.max(ya, range.yb[0]); yb <= range.yb[1]; yb++) {
      consider({ xa, xb, ya, yb, xm: (xa + xb) >> 1, ym: (ya + yb) >> 1 });
    }
  }
  const edges: Pinwheel | null = best;
  if (edges === null) return null;
  const { xa, xb, ya, yb } = edges;
  for (let xm = xa; xm <= xb; xm++) for (let ym = ya; ym <= yb; ym++) consider({ xa, xb, ya, yb, xm, ym });
  return best;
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
