/**
 * F-rep → voxel grid. Cell [i, j, k] is sampled at the point (i, j, k) (lattice units, contracts/plan.md)
 * over inclusive bounds and is solid where f ≤ 0 (NaN counts as empty).
 *
 * With the octree (default) the bounds are split into blocks; interval arithmetic over each block decides
 * "wholly outside" (skip), "wholly inside" (fill whole bit runs) or "straddles 0" (split further); only
 * leaf blocks that straddle 0 are evaluated point by point. Without it every cell is evaluated, a row of x
 * at a time. Both give the same grid.
 */
import { VoxelGrid, type Bounds } from '../grid.ts';
import { FrepError } from './parse.ts';
import { BatchEvaluator, IntervalEvaluator, type FrepProgram } from './program.ts';

/** Default ceiling on the cells of the bounds (256³); callers may pass another. */
export const DEFAULT_FREP_MAX_CELLS = 256 ** 3;
/**
 * Operation evaluations allowed per cell of the cell limit (the default work budget is maxCells × 64,
 * about 10⁹). An evaluation costs 8-25 ns here (load 6), so the default budget is 10-25 s of CPU: a
 * gyroid (17 operations) over 256³ cells needs 0.3·10⁹ (6.6 s), while a 4096-character expression of
 * 1 224 operations over 256³ would have needed 2·10¹⁰, 7 minutes with nothing said.
 */
export const FREP_WORK_PER_CELL = 64;
/** What an interval evaluation of one operation counts for, in point evaluations (a scalar loop with a switch). */
const INTERVAL_WORK = 8;

export interface FrepVoxelizeOptions {
  /** Largest accepted number of cells in the bounds; default DEFAULT_FREP_MAX_CELLS. */
  maxCells?: number;
  /** Most operation evaluations (points × operations, intervals counted 8 each); default maxCells × FREP_WORK_PER_CELL. */
  maxWork?: number;
  /** Use the interval octree (default true). */
  octree?: boolean;
  /** Edge of the largest block evaluated point by point (default 8). */
  leafSize?: number;
}

/** What the evaluation did, for benchmarks. */
export interface FrepVoxelizeStats { intervalEvals: number; fullBlocks: number; emptyBlocks: number; pointEvals: number }

/**
 * Evaluates a compiled f-rep over inclusive integer bounds into a grid over exactly those bounds.
 * Throws FrepError when the bounds are not integers, are inverted, or hold more than maxCells cells, or
 * when the evaluation would take more than maxWork operation evaluations (found before that work is done).
 */
export function voxelizeFrep(program: FrepProgram, bounds: Bounds, opts: FrepVoxelizeOptions = {}, stats?: FrepVoxelizeStats): VoxelGrid {
  const { min, max } = bounds;
  for (let a = 0; a < 3; a++) {
    if (!Number.isSafeInteger(min[a]) || !Number.isSafeInteger(max[a])) throw new FrepError(`bounds must be whole cells, got ${min.join(',')},${max.join(',')}`);
    if (min[a] > max[a]) throw new FrepError(`bounds ${'xyz'[a]}0 = ${min[a]} is greater than ${'xyz'[a]}1 = ${max[a]}`);
  }
  const limit = opts.maxCells ?? DEFAULT_FREP_MAX_CELLS;
  const nx = max[0] - min[0] + 1, ny = max[1] - min[1] + 1, nz = max[2] - min[2] + 1;
  const cells = nx * ny * nz;
  if (cells > limit) throw new FrepError(`bounds of ${nx}×${ny}×${nz} = ${cells} cells exceed the limit of ${limit} cells`);
  const grid = VoxelGrid.fromBounds(bounds, 0, Infinity);
  const s = stats ?? { intervalEvals: 0, fullBlocks: 0, emptyBlocks: 0, pointEvals: 0 };
  const ops = Math.max(1, program.code.length / 4);
  const maxWork = opts.maxWork ?? limit * FREP_WORK_PER_CELL;
  /** Throws before evaluating what would take the work past the budget (the octree decides as it goes). */
  const spend = (points: number, intervals: number) => {
    if ((s.pointEvals + points + (s.intervalEvals + intervals) * INTERVAL_WORK) * ops <= maxWork) return;
    throw new FrepError(`evaluating its ${ops} operations over the ${nx}×${ny}×${nz} cells of the bounds takes more than ${maxWork} operation evaluations; narrow the bounds or simplify the expression`);
  };
  if (opts.octree === false) { spend(cells, 0); bruteForce(program, grid, s); }
  else octree(program, grid, Math.max(1, Math.floor(opts.leafSize ?? 8)), s, spend);
  grid.recount();
  return grid;
}

function bruteForce(p: FrepProgram, g: VoxelGrid, s: FrepVoxelizeStats): void {
  const ev = new BatchEvaluator(p, g.nx);
  for (let k = 0; k < g.nx; k++) ev.xs[k] = g.ox + k;
  const bits = g.bits;
  for (let z = g.oz; z < g.oz + g.nz; z++) {
    ev.zs.fill(z);
    for (let y = g.oy; y < g.oy + g.ny; y++) {
      ev.ys.fill(y);
      const f = ev.run(g.nx);
      const base = g.index(g.ox, y, z);
      for (let k = 0; k < g.nx; k++) if (f[k] <= 0) { const i = base + k; bits[i >>> 5] |= 1 << (i & 31); }
    }
  }
  s.pointEvals += g.size;
}

function octree(p: FrepProgram, g: VoxelGrid, leaf: number, s: FrepVoxelizeStats, spend: (points: number, intervals: number) => void): void {
  const iv = new IntervalEvaluator(p);
  const ev = new BatchEvaluator(p, leaf * leaf * leaf);
  const bits = g.bits;
  const { lo, hi, nan } = iv;

  const block = (x0: number, y0: number, z0: number, sx: number, sy: number, sz: number): void => {
    spend(0, 1);
    const r = iv.run(x0, x0 + sx - 1, y0, y0 + sy - 1, z0, z0 + sz - 1);
    s.intervalEvals++;
    if (lo[r] > 0) { s.emptyBlocks++; return; }
    if (hi[r] <= 0 && !nan[r]) {
      s.fullBlocks++;
      for (let z = z0; z < z0 + sz; z++) for (let y = y0; y < y0 + sy; y++) setRun(bits, g.index(x0, y, z), sx);
      return;
    }
    if (sx <= leaf && sy <= leaf && sz <= leaf) {
      spend(sx * sy * sz, 0);
      let n = 0;
      for (let z = z0; z < z0 + sz; z++) for (let y = y0; y < y0 + sy; y++) for (let x = x0; x < x0 + sx; x++) {
        ev.xs[n] = x; ev.ys[n] = y; ev.zs[n] = z; n++;
      }
      const f = ev.run(n);
      s.pointEvals += n;
      n = 0;
      for (let z = z0; z < z0 + sz; z++) for (let y = y0; y < y0 + sy; y++) {
        const base = g.index(x0, y, z);
        for (let k = 0; k < sx; k++, n++) if (f[n] <= 0) { const i = base + k; bits[i >>> 5] |= 1 << (i & 31); }
      }
      return;
    }
    // Halve every axis longer than a leaf.
    const hx = sx > leaf ? Math.ceil(sx / 2) : sx, hy = sy > leaf ? Math.ceil(sy / 2) : sy, hz = sz > leaf ? Math.ceil(sz / 2) : sz;
    for (let cz = 0; cz < sz; cz += hz) for (let cy = 0; cy < sy; cy += hy) for (let cx = 0; cx < sx; cx += hx) {
      block(x0 + cx, y0 + cy, z0 + cz, Math.min(hx, sx - cx), Math.min(hy, sy - cy), Math.min(hz, sz - cz));
    }
  };
  block(g.ox, g.oy, g.oz, g.nx, g.ny, g.nz);
}

/** Sets bits i .. i+n-1. */
function setRun(bits: Uint32Array, i: number, n: number): void {
  const end = i + n;
  while (i < end && (i & 31) !== 0) { bits[i >>> 5] |= 1 << (i & 31); i++; }
  while (i + 32 <= end) { bits[i >>> 5] = 0xffffffff; i += 32; }
  for (; i < end; i++) bits[i >>> 5] |= 1 << (i & 31);
}
