/**
 * What a build starts from: the target cells, the seed, the stations and gravity, plus the default
 * seed and station for a structure that brings none, and a padded box of cells for flat indexing.
 */
import type { Cell, Station } from './planfile.ts';

/** A build problem in lattice cells. Seed and target must not share cells. */
export interface BuildSpec {
  pitch_mm: number;
  gravity: boolean;
  target: Cell[];
  seed: Cell[];
  stations: Station[];
}

/**
 * A box of cells with the one index formula of the code base,
 * index = (x-ox) + nx*((y-oy) + ny*(z-oz)); neighbour offsets are ±1, ±nx, ±nx*ny.
 */
export class CellSpace {
  readonly nxy: number; readonly size: number;
  constructor(readonly ox: number, readonly oy: number, readonly oz: number,
    readonly nx: number, readonly ny: number, readonly nz: number) {
    this.nxy = nx * ny; this.size = this.nxy * nz;
  }

  /** The tight box around all the cells, grown by `pad` on every side. */
  static around(cellLists: readonly (readonly Cell[])[], pad: number, maxCells = 64_000_000): CellSpace {
    const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
    for (const list of cellLists) for (const c of list) for (let a = 0; a < 3; a++) {
      if (c[a] < min[a]) min[a] = c[a]; if (c[a] > max[a]) max[a] = c[a];
    }
    if (min[0] === Infinity) { min.fill(0); max.fill(0); }
    const s = new CellSpace(min[0] - pad, min[1] - pad, min[2] - pad,
      max[0] - min[0] + 1 + 2 * pad, max[1] - min[1] + 1 + 2 * pad, max[2] - min[2] + 1 + 2 * pad);
    if (s.size > maxCells) throw new RangeError(`the build's box of ${s.nx}×${s.ny}×${s.nz} cells is over the limit of ${maxCells} cells`);
    return s;
  }

  index(x: number, y: number, z: number): number { return (x - this.ox) + this.nx * ((y - this.oy) + this.ny * (z - this.oz)); }
  indexOf(c: Cell): number { return this.index(c[0], c[1], c[2]); }
  contains(x: number, y: number, z: number): boolean {
    return x >= this.ox && y >= this.oy && z >= this.oz && x < this.ox + this.nx && y < this.oy + this.ny && z < this.oz + this.nz;
  }
  x(i: number): number { return (i % this.nx) + this.ox; }
  y(i: number): number { return (Math.floor(i / this.nx) % this.ny) + this.oy; }
  z(i: number): number { return Math.floor(i / this.nxy) + this.oz; }
  cell(i: number): Cell { return [this.x(i), this.y(i), this.z(i)]; }
  /** Offsets of the six face neighbours, in face-id order +x -x +y -y +z -z. */
  offsets(): Int32Array { return Int32Array.from([1, -1, this.nx, -this.nx, this.nxy, -this.nxy]); }
}

export const manhattan = (a: Cell, b: Cell): number => Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]) + Math.abs(a[2] - b[2]);

/**
 * The default seed and station for a structure that has none (the paper's setup): a row of three
 * voxels on the table (lowest layer) along x, ending against the structure's voxel with the smallest
 * x in the lowest layer (the middle one of those in y), and the station's supply cell one further out
 * in line, so that a robot standing on the seed facing −x has the supply in front of it.
 * Empty target → a seed at the origin.
 */
export function defaultSeedAndStations(target: readonly Cell[]): { seed: Cell[]; stations: Station[] } {
  let zmin = Infinity;
  for (const c of target) if (c[2] < zmin) zmin = c[2];
  if (zmin === Infinity) zmin = 0;
  const bottom = target.filter((c) => c[2] === zmin);
  let xmin = Infinity;
  for (const c of bottom) if (c[0] < xmin) xmin = c[0];
  const edge = bottom.filter((c) => c[0] === xmin).sort((a, b) => a[1] - b[1]);
  const anchor: Cell = edge.length > 0 ? edge[Math.floor((edge.length - 1) / 2)] : [3, 0, zmin];
  const [x, y, z] = anchor;
  return { seed: [[x - 3, y, z], [x - 2, y, z], [x - 1, y, z]], stations: [{ id: 'S1', supply: [x - 4, y, z] }] };
}

/**
 * Default stations for `--stations N` (1 ≤ N ≤ 4): the first as above, the others each at the end
 * of its own three-voxel seed row against the +x, −y and +y sides of the lowest layer.
 */
export const MAX_DEFAULT_STATIONS = 4;

export function defaultSeedsAndStations(target: readonly Cell[], count: number): { seed: Cell[]; stations: Station[] } {
  const first = defaultSeedAndStations(target);
  if (count < 1 || count > MAX_DEFAULT_STATIONS) throw new RangeError(`default stations: 1 to ${MAX_DEFAULT_STATIONS}, got ${count}`);
  if (count === 1 || target.length === 0) return first;
  let zmin = Infinity;
  for (const c of target) if (c[2] < zmin) zmin = c[2];
  const bottom = target.filter((c) => c[2] === zmin);
  const seed = [...first.seed], stations = [...first.stations];
  // Side k: axis and sign of the outward direction.
  const sides: [number, number][] = [[0, 1], [1, -1], [1, 1]];
  for (let k = 0; k < count - 1; k++) {
    const [axis, sign] = sides[k];
    const other = 1 - axis;
    const ext = sign > 0 ? Math.max(...bottom.map((c) => c[axis])) : Math.min(...bottom.map((c) => c[axis]));
    const edge = bottom.filter((c) => c[axis] === ext).sort((a, b) => a[other] - b[other]);
    const anchor = edge[Math.floor((edge.length - 1) / 2)];
    const cellAt = (d: number): Cell => {
      const c: Cell = [anchor[0], anchor[1], anchor[2]];
      c[axis] += sign * d;
      return c;
    };
    seed.push(cellAt(1), cellAt(2), cellAt(3));
    stations.push({ id: `S${stations.length + 1}`, supply: cellAt(4) });
  }
  return { seed, stations };
}
