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

  /**
   * Recomputes count from the bits; call after writing `bits` directly (bulk fills by f-rep evaluation and
   * file readers). Bits past the last cell must be left zero.
   */
  recount(): number {
    let n = 0;
    for (let w = 0; w < this.bits.length; w++) n += popcount32(this.bits[w]);
    this._count = n;
    return n;
  }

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

  /**
   * Tight bounds of the set cells, or null when the grid is empty. Word by word: the lowest and highest
   * set bit of each part of a word lying in one row give that row's x extent, so a 905 000-voxel sphere
   * costs a pass over its 55 000 words, not over its cells.
   */
  bounds(): Bounds | null {
    if (this._count === 0) return null;
    const { bits, nx, ny } = this;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity, r0 = Infinity, r1 = -Infinity;
    for (let w = 0; w < bits.length; w++) {
      const word = bits[w];
      if (word === 0) continue;
      // Split the word at row boundaries (index multiples of nx).
      for (let a = w << 5, end = a + 32; a < end;) {
        const row = Math.floor(a / nx), next = Math.min(end, (row + 1) * nx);
        const lo = a - (w << 5), span = next - a;
        const part = span === 32 ? word : (word >>> lo) & ((1 << span) - 1);
        if (part !== 0) {
          const first = 31 - Math.clz32(part & -part), last = 31 - Math.clz32(part);
          const lx = a - row * nx;
          if (lx + first < x0) x0 = lx + first;
          if (lx + last > x1) x1 = lx + last;
          const ly = row % ny;
          if (ly < y0) y0 = ly;
          if (ly > y1) y1 = ly;
          if (row < r0) r0 = row;
          r1 = row;
        }
        a = next;
      }
    }
    return {
      min: [x0 + this.ox, y0 + this.oy, Math.floor(r0 / ny) + this.oz],
      max: [x1 + this.ox, y1 + this.oy, Math.floor(r1 / ny) + this.oz],
    };
  }

  /** Number of the six face neighbours of a cell that are set. */
  neighbourCount(x: number, y: number, z: number): number {
    let n = 0;
    for (let f = 0; f < 6; f++) if (this.has(x + FACE_DIR[3 * f], y + FACE_DIR[3 * f + 1], z + FACE_DIR[3 * f + 2])) n++;
    return n;
  }

  /** The set face neighbours of a cell (any cell, in or out of the box), in face order +x -x +y -y +z -z. */
  neighbours(x: number, y: number, z: number): Vec3[] {
    const out: Vec3[] = [];
    for (let f = 0; f < 6; f++) {
      const a = x + FACE_DIR[3 * f], b = y + FACE_DIR[3 * f + 1], c = z + FACE_DIR[3 * f + 2];
      if (this.has(a, b, c)) out.push([a, b, c]);
    }
    return out;
  }

  /**
   * Bit mask of the exposed faces of a set cell (bit f for face id f, see faces.ts): faces whose neighbour
   * cell is empty or outside the box. 0 for an empty cell.
   */
  exposedMask(x: number, y: number, z: number): number {
    if (!this.has(x, y, z)) return 0;
    let m = 0;
    for (let f = 0; f < 6; f++) if (!this.has(x + FACE_DIR[3 * f], y + FACE_DIR[3 * f + 1], z + FACE_DIR[3 * f + 2])) m |= 1 << f;
    return m;
  }

  /**
   * Calls fn(x, y, z, mask) for every set cell with at least one exposed face, in index order; mask as in
   * exposedMask. Interior cells are skipped 32 at a time: a word's cells whose six neighbours (read as
   * words at offsets ±1, ±nx, ±nx·ny) are all set are dropped without being visited, so a solid 905 000-voxel
   * sphere costs a pass over its words and its ~37 000 surface cells. Words holding a cell on the box's
   * x or y sides, where those offsets wrap into the next row or layer, are checked cell by cell.
   */
  forEachExposed(fn: (x: number, y: number, z: number, mask: number) => void): void {
    const { bits, nx, ny, nz } = this;
    const nxy = nx * ny, n = bits.length;
    const get = (i: number) => (bits[i >>> 5] & (1 << (i & 31))) !== 0;
    /** The 32 bits from index i (any integer; bits outside the grid read as 0). */
    const at = (i: number): number => {
      const q = i >> 5, r = i & 31;
      const lo = q >= 0 && q < n ? bits[q] : 0;
      if (r === 0) return lo;
      const hi = q + 1 >= 0 && q + 1 < n ? bits[q + 1] : 0;
      return (lo >>> r) | (hi << (32 - r));
    };
    for (let w = 0; w < n; w++) {
      const word = bits[w];
      if (word === 0) continue;
      const a = w << 5;
      // A cell with lx = 0 or nx - 1 lies in [a, a + 31] when a multiple of nx lies in [a, a + 32]; one with
      // ly = 0 or ny - 1 when the word's rows reach a layer's first or last row (or cross into the next layer).
      const r0 = a % nxy, r1 = r0 + 31;
      const side = Math.floor((a + 32) / nx) * nx >= a || r0 < nx || r1 >= (ny - 1) * nx;
      let cand = side ? word : word & ~(at(a + 1) & at(a - 1) & at(a + nx) & at(a - nx) & at(a + nxy) & at(a - nxy));
      while (cand !== 0) {
        const i = a | (31 - Math.clz32(cand & -cand));
        cand &= cand - 1;
        const lz = Math.floor(i / nxy), r = i - lz * nxy, ly = Math.floor(r / nx), lx = r - ly * nx;
        let m = 0;
        if (lx === nx - 1 || !get(i + 1)) m |= 1;
        if (lx === 0 || !get(i - 1)) m |= 2;
        if (ly === ny - 1 || !get(i + nx)) m |= 4;
        if (ly === 0 || !get(i - nx)) m |= 8;
        if (lz === nz - 1 || !get(i + nxy)) m |= 16;
        if (lz === 0 || !get(i - nxy)) m |= 32;
        if (m !== 0) fn(lx + this.ox, ly + this.oy, lz + this.oz, m);
      }
    }
  }

  /** Calls fn(x, y, z, face) for every exposed face of every set cell (face id 0..5, see faces.ts). */
  forEachExposedFace(fn: (x: number, y: number, z: number, face: number) => void): void {
    this.forEachExposed((x, y, z, m) => {
      for (let f = 0; f < 6; f++) if (m & (1 << f)) fn(x, y, z, f);
    });
  }

  /**
   * Total number of exposed faces (the surface area in faces): 6 per voxel minus 2 per face-adjacent pair.
   * Pairs are counted a word at a time (AND of the bits with themselves shifted by 1, nx and nx·ny), minus
   * the pairs a shift wrongly makes across a row or layer boundary, so a 256³ grid takes milliseconds.
   */
  exposedFaceCount(): number {
    const { nx, ny, nz } = this;
    const nxy = nx * ny;
    let pairs = this.shiftedPairs(1) + this.shiftedPairs(nx) + this.shiftedPairs(nxy);
    // Shift by 1 pairs the last cell of a row with the first of the next; shift by nx the last row of a
    // layer with the first row of the next. Remove those.
    for (let row = 0; row < ny * nz - 1; row++) {
      const i = row * nx + nx - 1;
      if (this.getIndex(i) && this.getIndex(i + 1)) pairs--;
    }
    for (let z = 0; z < nz - 1; z++) {
      for (let x = 0; x < nx; x++) {
        const i = z * nxy + (ny - 1) * nx + x;
        if (this.getIndex(i) && this.getIndex(i + nx)) pairs--;
      }
    }
    return 6 * this._count - 2 * pairs;
  }

  /** Number of indices i with bits i and i + k both set (k ≥ 1). */
  private shiftedPairs(k: number): number {
    const b = this.bits, n = b.length, q = k >>> 5, r = k & 31;
    let pairs = 0;
    for (let w = 0; w + q < n; w++) {
      const hi = w + q + 1 < n ? b[w + q + 1] : 0;
      const shifted = r === 0 ? b[w + q] : (b[w + q] >>> r) | (hi << (32 - r));
      const v = b[w] & shifted;
      if (v !== 0) pairs += popcount32(v);
    }
    return pairs;
  }

  /**
   * Face-connected components by scanline flood fill over a working copy of the bits (cleared as cells
   * are labelled) with one reusable Int32Array stack.
   * labels[i] is the component (0-based, numbered in order of each component's lowest index) of grid
   * index i, or -1 for an empty cell; sizes[c] is the number of cells of component c.
   * Memory: 4 bytes per grid cell for the labels (64 MiB for 256³).
   */
  components(): { count: number; labels: Int32Array; sizes: number[] } {
    const labels = new Int32Array(this.size).fill(-1);
    const rem = this.bits.slice();
    const stack = { buf: new Int32Array(1024) };
    const sizes: number[] = [];
    for (let w = 0; w < rem.length; w++) {
      while (rem[w] !== 0) {
        const start = (w << 5) | (31 - Math.clz32(rem[w] & -rem[w]));
        sizes.push(this.flood(start, sizes.length, rem, labels, stack));
      }
    }
    return { count: sizes.length, labels, sizes };
  }

  /** Whether all set cells form one face-connected component (true for an empty grid). */
  isConnected(): boolean {
    if (this._count === 0) return true;
    const rem = this.bits.slice();
    let w = 0;
    while (rem[w] === 0) w++;
    const start = (w << 5) | (31 - Math.clz32(rem[w] & -rem[w]));
    return this.flood(start, 0, rem, null, { buf: new Int32Array(1024) }) === this._count;
  }

  /**
   * Clears from `rem` (and labels with `label`) every cell of rem face-connected to `start`; returns how
   * many. Scanline flood fill: each step takes a whole x-run, then pushes one seed per span of remaining
   * cells in the four neighbouring rows (y ± 1, z ± 1), so coordinates are computed once per run.
   */
  private flood(start: number, label: number, rem: Uint32Array, labels: Int32Array | null, stack: { buf: Int32Array }): number {
    const { nx, ny, nz } = this;
    const nxy = nx * ny;
    let sp = 0, n = 0;
    let buf = stack.buf;
    buf[sp++] = start;
    while (sp > 0) {
      const i = buf[--sp];
      if (((rem[i >>> 5] >>> (i & 31)) & 1) === 0) continue;
      const lx = i % nx, row = i - lx, ly = ((row / nx) | 0) % ny, lz = (row / nxy) | 0;
      let l = lx, r = lx;
      while (l > 0 && ((rem[(row + l - 1) >>> 5] >>> ((row + l - 1) & 31)) & 1) !== 0) l--;
      while (r < nx - 1 && ((rem[(row + r + 1) >>> 5] >>> ((row + r + 1) & 31)) & 1) !== 0) r++;
      for (let j = row + l; j <= row + r; j++) rem[j >>> 5] &= ~(1 << (j & 31));
      if (labels) labels.fill(label, row + l, row + r + 1);
      n += r - l + 1;
      for (let side = 0; side < 4; side++) {
        let nb: number;
        if (side === 0) { if (ly === 0) continue; nb = row - nx; }
        else if (side === 1) { if (ly === ny - 1) continue; nb = row + nx; }
        else if (side === 2) { if (lz === 0) continue; nb = row - nxy; }
        else { if (lz === nz - 1) continue; nb = row + nxy; }
        let inSpan = false;
        for (let j = nb + l; j <= nb + r; j++) {
          const o = ((rem[j >>> 5] >>> (j & 31)) & 1) !== 0;
          if (o && !inSpan) {
            if (sp === buf.length) { const b2 = new Int32Array(buf.length * 2); b2.set(buf); buf = stack.buf = b2; }
            buf[sp++] = j;
          }
          inSpan = o;
        }
      }
    }
    return n;
  }

  /**
   * The z layer as a 2D bit set over the grid's x–y box (index (x-ox) + nx·(y-oy)). Because z is the
   * slowest axis of the index formula a layer is one contiguous run of bits, copied word by word.
   * A z outside the box gives an empty layer.
   */
  layer(z: number): LayerSlice {
    const { nx, ny } = this;
    const n = nx * ny;
    const out = new Uint32Array(Math.ceil(n / 32));
    if (z >= this.oz && z < this.oz + this.nz && n > 0) {
      const start = n * (z - this.oz), w0 = start >>> 5, sh = start & 31;
      for (let w = 0; w < out.length; w++) {
        const lo = this.bits[w0 + w] >>> sh;
        const hi = sh === 0 || w0 + w + 1 >= this.bits.length ? 0 : this.bits[w0 + w + 1] << (32 - sh);
        out[w] = lo | hi;
      }
      const tail = n & 31;
      if (tail) out[out.length - 1] &= (1 << tail) - 1;
    }
    return new LayerSlice(this.ox, this.oy, nx, ny, z, out);
  }

  /** Number of set cells in each z layer of the box: counts[k] is layer oz + k. */
  layerCounts(): Int32Array {
    const counts = new Int32Array(this.nz);
    const nxy = this.nx * this.ny;
    this.forEach((_x, _y, _z, i) => { counts[Math.floor(i / nxy)]++; });
    return counts;
  }
}

/** One z layer of a grid as a 2D bit set: bit (x-ox) + nx·(y-oy). */
export class LayerSlice {
  constructor(
    readonly ox: number, readonly oy: number, readonly nx: number, readonly ny: number,
    readonly z: number, readonly bits: Uint32Array,
  ) {}

  has(x: number, y: number): boolean {
    const lx = x - this.ox, ly = y - this.oy;
    if (lx < 0 || ly < 0 || lx >= this.nx || ly >= this.ny) return false;
    const i = lx + this.nx * ly;
    return (this.bits[i >>> 5] & (1 << (i & 31))) !== 0;
  }

  get count(): number {
    let n = 0;
    for (let w = 0; w < this.bits.length; w++) n += popcount32(this.bits[w]);
    return n;
  }

  /** The layer's set cells as [x, y, z] in index order (x fastest). */
  cells(): Vec3[] {
    const out: Vec3[] = [];
    for (let w = 0; w < this.bits.length; w++) {
      let word = this.bits[w];
      while (word !== 0) {
        const i = (w << 5) | (31 - Math.clz32(word & -word));
        word &= word - 1;
        const y = Math.floor(i / this.nx);
        out.push([i - y * this.nx + this.ox, y + this.oy, this.z]);
      }
    }
    return out;
  }
}

/** Number of set bits of a 32-bit word. */
export function popcount32(v: number): number {
  v = v - ((v >>> 1) & 0x55555555);
  v = (v & 0x33333333) + ((v >>> 2) & 0x33333333);
  return (Math.imul((v + (v >>> 4)) & 0x0f0f0f0f, 0x01010101) >>> 24);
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
