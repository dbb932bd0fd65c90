import { FACE_DIR, type Vec3 } from './faces.ts';

/** Inclusive integer cell bounds. */
export interface Bounds { min: Vec3; max: Vec3 }

/** Default ceiling on grid cells (about 134 M cells, 16 MiB of bits); callers may pass another. */
export const DEFAULT_MAX_CELLS = 512 * 512 * 512;

/**
 * A 3D bit matrix of voxels over a fixed box of cells.
 *
 * Storage is one bit per cell in a Uint32Array. The one index formula used everywhere:
 *   index(x, y, z) = (x - ox) + nx * ((y - oy) + ny * (z - oz))
 * where (ox, oy, oz) is the box's minimum cell and nx, ny, nz its size. A 256³ grid takes 2 MiB.
 * Reads outside the box return false; writes outside it throw.
 */
export class VoxelGrid {
  readonly ox: number; readonly oy: number; readonly oz: number;
  readonly nx: number; readonly ny: number; readonly nz: number;
  /** Bit words; bit (i & 31) of word (i >>> 5) is cell i. */
  readonly bits: Uint32Array;
  private _count = 0;

  constructor(min: Vec3, size: Vec3, maxCells = DEFAULT_MAX_CELLS) {
    const [nx, ny, nz] = size;
    for (const n of size) {
      if (!Number.isInteger(n) || n < 0) throw new RangeError(`grid size must be whole numbers ≥ 0, got ${size.join('×')}`);
    }
    for (const v of min) if (!Number.isInteger(v)) throw new RangeError(`grid origin must be integer cells, got ${min.join(',')}`);
    const cells = nx * ny * nz;
    if (cells > maxCells) {
      throw new RangeError(`grid of ${nx}×${ny}×${nz} = ${cells} cells exceeds the limit of ${maxCells} cells`);
    }
    [this.ox, this.oy, this.oz] = min;
    this.nx = nx; this.ny = ny; this.nz = nz;
    this.bits = new Uint32Array(Math.ceil(cells / 32));
  }

  /** A grid over the inclusive bounds, optionally padded by `pad` cells on every side. */
  static fromBounds(b: Bounds, pad = 0, maxCells = DEFAULT_MAX_CELLS): VoxelGrid {
    const min: Vec3 = [b.min[0] - pad, b.min[1] - pad, b.min[2] - pad];
    const size: Vec3 = [b.max[0] - b.min[0] + 1 + 2 * pad, b.max[1] - b.min[1] + 1 + 2 * pad, b.max[2] - b.min[2] + 1 + 2 * pad];
    return new VoxelGrid(min, size.map((n) => Math.max(0, n)) as Vec3, maxCells);
  }

  /** A grid just large enough for the cells (plus `pad`), with those cells set. Empty input gives an empty 0-size grid. */
  static fromCells(cells: Iterable<Vec3>, pad = 0, maxCells = DEFAULT_MAX_CELLS): VoxelGrid {
    const list = Array.from(cells);
    const b = boundsOf(list);
    const g = b ? VoxelGrid.fromBounds(b, pad, maxCells) : new VoxelGrid([0, 0, 0], [0, 0, 0], maxCells);
    for (const c of list) g.set(c[0], c[1], c[2]);
    return g;
  }

  get size(): number { return this.nx * this.ny * this.nz; }
  /** Number of set cells, kept up to date by set/clear. */
  get count(): number { return this._count; }

  inBounds(x: number, y: number, z: number): boolean {
    return x >= this.ox && y >= this.oy && z >= this.oz &&
      x < this.ox + this.nx && y < this.oy + this.ny && z < this.oz + this.nz;
  }

  /** The flat index of a cell (see the class comment); the caller guarantees it is in bounds. */
  index(x: number, y: number, z: number): number {
    return (x - this.ox) + this.nx * ((y - this.oy) + this.ny * (z - this.oz));
  }

  /** Writes the cell of a flat index into `out` (default: a new array). */
  cellOf(i: number, out: Vec3 = [0, 0, 0]): Vec3 {
    const nxy = this.nx * this.ny;
    const z = Math.floor(i / nxy);
    const r = i - z * nxy;
    const y = Math.floor(r / this.nx);
    out[0] = r - y * this.nx + this.ox; out[1] = y + this.oy; out[2] = z + this.oz;
    return out;
  }

  getIndex(i: number): boolean { return (this.bits[i >>> 5] & (1 << (i & 31))) !== 0; }

  has(x: number, y: number, z: number): boolean {
    return this.inBounds(x, y, z) && this.getIndex(this.index(x, y, z));
  }

  /** Sets (value true) or clears a cell; throws outside the box. */
  set(x: number, y: number, z: number, value = true): void {
    if (!this.inBounds(x, y, z)) {
      throw new RangeError(`cell [${x},${y},${z}] is outside the grid [${this.ox},${this.oy},${this.oz}]..[${this.ox + this.nx - 1},${this.oy + this.ny - 1},${this.oz + this.nz - 1}]`);
    }
    this.setIndex(this.index(x, y, z), value);
  }

  setIndex(i: number, value = true): void {
    const w = i >>> 5, m = 1 << (i & 31);
    const was = (this.bits[w] & m) !== 0;
    if (value === was) return;
    if (value) { this.bits[w] |= m; this._count++; } else { this.bits[w] &= ~m; this._count--; }
  }

  clear(x: number, y: number, z: number): void { this.set(x, y, z, false); }

  clone(): VoxelGrid {
    const g = new VoxelGrid([this.ox, this.oy, this.oz], [this.nx, this.ny, this.nz], Infinity);
    g.bits.set(this.bits);
    g._count = this._count;
    return g;
  }

  /** Calls fn for every set cell in index order (x fastest, then y, then z). */
  forEach(fn: (x: number, y: number, z: number, index: number) => void): void {
    const { bits, nx, ny } = this;
    const nxy = nx * ny;
    for (let w = 0; w < bits.length; w++) {
      let word = bits[w];
      while (word !== 0) {
        const b = 31 - Math.clz32(word & -word);
        word &= word - 1;
        const i = (w << 5) | b;
        const z = Math.floor(i / nxy), r = i - z * nxy, y = Math.floor(r / nx);
        fn(r - y * nx + this.ox, y + this.oy, z + this.oz, i);
      }
    }
  }

  /** All set cells as [x, y, z] triples in index order. */
  cells(): Vec3[] {
    const out: Vec3[] = [];
    this.forEach((x, y, z) => out.push([x, y, z]));
    return out;
  }

  /** Tight bounds of the set cells, or null when the grid is empty. */
  bounds(): Bounds | null {
    if (this._count === 0) return null;
    const min: Vec3 = [Infinity, Infinity, Infinity], max: Vec3 = [-Infinity, -Infinity, -Infinity];
    this.forEach((x, y, z) => {
      if (x < min[0]) min[0] = x; if (y < min[1]) min[1] = y; if (z < min[2]) min[2] = z;
      if (x > max[0]) max[0] = x; if (y > max[1]) max[1] = y; if (z > max[2]) max[2] = z;
    });
    return { min, max };
  }

  /** Number of the six face neighbours of a cell that are set. */
  neighbourCount(x: number, y: number, z: number): number {
    let n = 0;
    for (let f = 0; f < 6; f++) if (this.has(x + FACE_DIR[3 * f], y + FACE_DIR[3 * f + 1], z + FACE_DIR[3 * f + 2])) n++;
    return n;
  }
}

/** Inclusive bounds of a list of cells, or null for an empty list. */
export function boundsOf(cells: Iterable<Vec3>): Bounds | null {
  let any = false;
  const min: Vec3 = [Infinity, Infinity, Infinity], max: Vec3 = [-Infinity, -Infinity, -Infinity];
  for (const c of cells) {
    any = true;
    for (let a = 0; a < 3; a++) { if (c[a] < min[a]) min[a] = c[a]; if (c[a] > max[a]) max[a] = c[a]; }
  }
  return any ? { min, max } : null;
}

export function unionBounds(a: Bounds | null, b: Bounds | null): Bounds | null {
  if (!a) return b; if (!b) return a;
  return {
    min: [Math.min(a.min[0], b.min[0]), Math.min(a.min[1], b.min[1]), Math.min(a.min[2], b.min[2])],
    max: [Math.max(a.max[0], b.max[0]), Math.max(a.max[1], b.max[1]), Math.max(a.max[2], b.max[2])],
  };
}
