/**
 * Parametric preset structures, parsed from specs such as `beam:6` or `enclosure:4x4x3`.
 *
 * Every preset sits on the table (z ≥ 0) with its minimum corner at the origin and comes with a default
 * seed and station that match the robot model: the seed is a row of three voxels at z = 0 that continues
 * an edge of the structure and touches it; the station's supply cell is on the table one cell beyond the
 * far end of the seed, in line with it. For beam:6 that is cells [0..5,0,0], seed [-3..-1,0,0] and
 * station S1 at [-4,0,0] (the contract's example). Two-robot presets (branch, pyramid) carry two seed rows
 * and two stations, S1 and S2.
 */
import type { Vec3 } from './faces.ts';
import { DEFAULT_MAX_VOXELS, DEFAULT_PITCH_MM, type Station, type StructureDoc } from './structure-file.ts';

/** Largest accepted size along any axis of a preset. */
export const MAX_SHAPE_SIDE = 1024;

/** The spec forms, as shown in error messages and help. */
export const SHAPE_FORMS = ['beam:N', 'plate:WxD', 'cube:N', 'enclosure:WxDxH', 'pyramid:N', 'branch', 'stairs:N[xW]'] as const;

/** A bad shape spec; the message is one line. */
export class ShapeError extends Error {
  override name = 'ShapeError';
}

interface Preset {
  /** Numbers the spec may give (after the colon, separated by x) and the defaults when it gives none. */
  dims: { min: number; max: number; defaults: number[]; repeatOne: boolean };
  /** Exact voxel count, computed before building so that huge specs are refused cheaply. */
  count: (d: number[]) => number;
  build: (d: number[]) => { voxels: Vec3[]; seed: Vec3[]; stations: Station[] };
}

/** The seed row of three and its station, running from `touch` (the cell next to the structure) along `dir`. */
function seedRow(touch: Vec3, dir: Vec3, id: string): { seed: Vec3[]; station: Station } {
  const at = (k: number): Vec3 => [touch[0] + k * dir[0], touch[1] + k * dir[1], touch[2] + k * dir[2]];
  return { seed: [at(2), at(1), at(0)], station: { id, supply: at(3) } };
}

/** Structure cells with the default single seed: continuing the y = 0 edge along -x, touching [0,0,0]. */
function withWestSeed(voxels: Vec3[]): { voxels: Vec3[]; seed: Vec3[]; stations: Station[] } {
  const { seed, station } = seedRow([-1, 0, 0], [-1, 0, 0], 'S1');
  return { voxels, seed, stations: [station] };
}

function box(x0: number, x1: number, y0: number, y1: number, z0: number, z1: number, keep: (x: number, y: number, z: number) => boolean = () => true): Vec3[] {
  const out: Vec3[] = [];
  for (let z = z0; z <= z1; z++) for (let y = y0; y <= y1; y++) for (let x = x0; x <= x1; x++) if (keep(x, y, z)) out.push([x, y, z]);
  return out;
}

const PRESETS: Record<string, Preset> = {
  /** A row of N voxels along +x. */
  beam: { dims: { min: 1, max: 1, defaults: [6], repeatOne: false }, count: ([n]) => n, build: ([n]) => withWestSeed(box(0, n - 1, 0, 0, 0, 0)) },
  /** A W × D plate on the table (plate:N is N × N). */
  plate: { dims: { min: 1, max: 2, defaults: [3, 3], repeatOne: true }, count: ([w, d]) => w * d, build: ([w, d]) => withWestSeed(box(0, w - 1, 0, d - 1, 0, 0)) },
  /** A solid N × N × N cube. */
  cube: { dims: { min: 1, max: 1, defaults: [5], repeatOne: false }, count: ([n]) => n ** 3, build: ([n]) => withWestSeed(box(0, n - 1, 0, n - 1, 0, n - 1)) },
  /**
   * The four walls of a W × D × H box (no floor, no roof). The default 3×3×3 has 24 voxels, the nearest
   * box to the paper's 23-voxel 3D enclosure.
   */
  enclosure: {
    dims: { min: 1, max: 3, defaults: [3, 3, 3], repeatOne: true },
    count: ([w, d, h]) => (w <= 2 || d <= 2 ? w * d : 2 * (w + d) - 4) * h,
    build: ([w, d, h]) => withWestSeed(box(0, w - 1, 0, d - 1, 0, h - 1, (x, y) => x === 0 || y === 0 || x === w - 1 || y === d - 1)),
  },
  /**
   * Stacked centred squares N×N, (N-2)×(N-2), ... (pyramid:5 = 25 + 9 + 1 = 35 voxels, the paper's).
   * Built by two robots in the paper: two seeds continue the middle row (y = ⌊N/2⌋) out of the west and
   * east edges. A seed at a corner would leave the apex unreachable: the robot climbs the layers from
   * the middle of a side.
   */
  pyramid: {
    dims: { min: 1, max: 1, defaults: [5], repeatOne: false },
    count: ([n]) => { let c = 0; for (let s = n; s > 0; s -= 2) c += s * s; return c; },
    build: ([n]) => {
      const voxels: Vec3[] = [];
      for (let k = 0; 2 * k < n; k++) voxels.push(...box(k, n - 1 - k, k, n - 1 - k, k, k));
      const mid = Math.floor(n / 2);
      const a = seedRow([-1, mid, 0], [-1, 0, 0], 'S1'), b = seedRow([n, mid, 0], [1, 0, 0], 'S2');
      return { voxels, seed: [...a.seed, ...b.seed], stations: [a.station, b.station] };
    },
  },
  /**
   * The paper's two-robot branching structure, 23 voxels: two single-voxel beams along +y (legs of 7 at
   * x = 0 and x = 10) that turn towards each other at y = 6 and meet in the middle (x = 1..9).
   * Each leg has its own seed below it (continuing the leg along -y) and its own station.
   */
  branch: {
    dims: { min: 0, max: 0, defaults: [], repeatOne: false },
    count: () => 23,
    build: () => {
      const voxels = [...box(0, 0, 0, 6, 0, 0), ...box(1, 9, 6, 6, 0, 0), ...box(10, 10, 0, 6, 0, 0)];
      const a = seedRow([0, -1, 0], [0, -1, 0], 'S1'), b = seedRow([10, -1, 0], [0, -1, 0], 'S2');
      return { voxels, seed: [...a.seed, ...b.seed], stations: [a.station, b.station] };
    },
  },
  /**
   * N steps up along +x, W wide (default 2): column x = k is k + 1 voxels high, N(N+1)/2 · W voxels.
   * Two wide by default because the robot stands with both feet on one level: on a one-wide stair whose
   * steps are one voxel long it has nowhere to stand to place the third step.
   */
  stairs: {
    dims: { min: 1, max: 2, defaults: [4, 2], repeatOne: false },
    count: ([n, w]) => (n * (n + 1) / 2) * w,
    build: ([n, w]) => withWestSeed(box(0, n - 1, 0, w - 1, 0, n - 1, (x, _y, z) => z <= x)),
  },
};

/**
 * The structure of a preset spec: a name, optionally `:` and sizes separated by `x` (see SHAPE_FORMS).
 * Throws ShapeError with one line for an unknown name, malformed or out-of-range sizes, or a structure
 * of more than maxVoxels voxels (checked before building it).
 */
export function shapeFromSpec(spec: string, opts: { maxVoxels?: number; pitch_mm?: number } = {}): StructureDoc {
  const m = /^([a-z]+)(?::(.*))?$/.exec(spec.trim());
  const preset = m ? PRESETS[m[1]] : undefined;
  if (!m || !preset || !Object.hasOwn(PRESETS, m[1])) {
    throw new ShapeError(`unknown shape ${JSON.stringify(spec)}; expected one of ${SHAPE_FORMS.join(', ')}`);
  }
  const name = m[1], { dims } = preset;
  let d: number[];
  if (m[2] === undefined) d = dims.defaults.slice();
  else {
    if (dims.max === 0) throw new ShapeError(`shape "${name}" takes no sizes, got ${JSON.stringify(spec)}`);
    const parts = m[2].split('x');
    if (parts.length < dims.min || parts.length > dims.max) {
      throw new ShapeError(`shape ${JSON.stringify(spec)}: expected ${SHAPE_FORMS.find((f) => f.startsWith(`${name}`))}`);
    }
    d = parts.map((p) => {
      if (!/^\d+$/.test(p) || Number(p) < 1 || Number(p) > MAX_SHAPE_SIDE) {
        throw new ShapeError(`shape ${JSON.stringify(spec)}: size ${JSON.stringify(p)} must be a whole number from 1 to ${MAX_SHAPE_SIDE}`);
      }
      return Number(p);
    });
    if (d.length === 1 && dims.repeatOne) d = dims.defaults.map(() => d[0]);
    for (let i = d.length; i < dims.defaults.length; i++) d.push(dims.defaults[i]);
  }
  const max = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  const count = preset.count(d);
  if (count > max) throw new ShapeError(`shape ${JSON.stringify(spec)}: ${count} voxels exceed the limit of ${max}`);
  const { voxels, seed, stations } = preset.build(d);
  return { pitch_mm: opts.pitch_mm ?? DEFAULT_PITCH_MM, voxels, seed, stations };
}
