/**
 * What a build starts from: the target cells, the seed, the stations and gravity, and a padded box of
 * cells for flat indexing. The default seed and stations for a structure that brings none are
 * multi/layout.ts's `defaultLayout` (one robot, one station is its smallest case).
 */
import type { Cell, Station } from './planfile.ts';
import { MAX_BOX_CELLS } from '../robot/occupancy.ts';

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
  static around(cellLists: readonly (readonly Cell[])[], pad: number, maxCells = MAX_BOX_CELLS): CellSpace {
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
