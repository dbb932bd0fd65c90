import type { Vec3 } from '../lattice/faces.ts';

/** Cell states of an occupancy box. BLOCKED is neither voxel nor free: the table below z = 0, a station's supply cell. */
export const EMPTY = 0, VOXEL = 1, BLOCKED = 2;

/** Voxels must stay this far inside the box so that primitive offsets (at most 3 cells) never leave it. */
export const OCCUPANCY_PAD = 3;

/**
 * Most cells of a build's box (a byte each here, in CellSpace a few words each): 400³. Beyond it a box is
 * refused with one line; two voxels a million cells apart made a box of 10¹⁸ cells, and a single-robot
 * plan died of the typed array's own "Invalid typed array length: 1000027000236000600".
 */
export const MAX_BOX_CELLS = 64_000_000;

/**
 * The world as the robot sees it: a box of cells, each EMPTY, VOXEL or BLOCKED, in a flat Uint8Array with
 * the lattice's index formula `(x - ox) + nx * ((y - oy) + ny * (z - oz))`. Reads outside the box are BLOCKED.
 * Voxels may only be set at least OCCUPANCY_PAD cells from the box's sides, which lets the planner's
 * MoveTable look up neighbours by fixed index deltas without bounds checks.
 */
export class Occupancy {
  readonly cells: Uint8Array;
  readonly ox: number; readonly oy: number; readonly oz: number;
  readonly nx: number; readonly ny: number; readonly nz: number;

  constructor(min: Vec3, size: Vec3) {
    [this.ox, this.oy, this.oz] = min;
    [this.nx, this.ny, this.nz] = size;
    const n = size[0] * size[1] * size[2];
    if (n > MAX_BOX_CELLS) throw new RangeError(`the build's box of ${size.join('×')} cells is over the limit of ${MAX_BOX_CELLS} cells`);
    this.cells = new Uint8Array(n);
  }

  /**
   * A box around the given cells padded by OCCUPANCY_PAD (plus `extra`), with the voxels set, `blocked`
   * cells blocked and, when `gravity` is on, every cell below z = 0 blocked (the build table).
   */
  static around(voxels: Iterable<Vec3>, opts: { gravity?: boolean; blocked?: Iterable<Vec3>; include?: Iterable<Vec3>; extra?: number } = {}): Occupancy {
    const vox = Array.from(voxels), blocked = Array.from(opts.blocked ?? []), include = Array.from(opts.include ?? []);
    const all = vox.concat(blocked, include);
    const pad = OCCUPANCY_PAD + (opts.extra ?? 0);
    const min: Vec3 = [Infinity, Infinity, Infinity], max: Vec3 = [-Infinity, -Infinity, -Infinity];
    for (const c of all) for (let i = 0; i < 3; i++) { min[i] = Math.min(min[i], c[i]); max[i] = Math.max(max[i], c[i]); }
    if (all.length === 0) { min.fill(0); max.fill(0); }
    const lo: Vec3 = [min[0] - pad, min[1] - pad, min[2] - pad];
    const occ = new Occupancy(lo, [max[0] - min[0] + 1 + 2 * pad, max[1] - min[1] + 1 + 2 * pad, max[2] - min[2] + 1 + 2 * pad]);
    if (opts.gravity) occ.blockBelowGround();
    for (const c of blocked) occ.set(c[0], c[1], c[2], BLOCKED);
    for (const c of vox) occ.set(c[0], c[1], c[2], VOXEL);
    return occ;
  }

  inBounds(x: number, y: number, z: number): boolean {
    return x >= this.ox && y >= this.oy && z >= this.oz && x < this.ox + this.nx && y < this.oy + this.ny && z < this.oz + this.nz;
  }

  index(x: number, y: number, z: number): number {
    return (x - this.ox) + this.nx * ((y - this.oy) + this.ny * (z - this.oz));
  }

  cellOf(i: number, out: Vec3 = [0, 0, 0]): Vec3 {
    const nxy = this.nx * this.ny, z = Math.floor(i / nxy), r = i - z * nxy, y = Math.floor(r / this.nx);
    out[0] = r - y * this.nx + this.ox; out[1] = y + this.oy; out[2] = z + this.oz;
    return out;
  }

  get(x: number, y: number, z: number): number {
    return this.inBounds(x, y, z) ? this.cells[this.index(x, y, z)] : BLOCKED;
  }

  /** Sets a cell's state; a VOXEL closer than OCCUPANCY_PAD to the box's sides is refused. */
  set(x: number, y: number, z: number, state: number): void {
    if (!this.inBounds(x, y, z)) throw new RangeError(`cell [${x},${y},${z}] is outside the occupancy box`);
    if (state === VOXEL && !this.isInterior(x, y, z)) {
      throw new RangeError(`voxel [${x},${y},${z}] is within ${OCCUPANCY_PAD} cells of the occupancy box's side`);
    }
    this.cells[this.index(x, y, z)] = state;
  }

  /** True when the cell is at least OCCUPANCY_PAD cells inside the box. */
  isInterior(x: number, y: number, z: number): boolean {
    const p = OCCUPANCY_PAD;
    return x - this.ox >= p && y - this.oy >= p && z - this.oz >= p &&
      this.ox + this.nx - 1 - x >= p && this.oy + this.ny - 1 - y >= p && this.oz + this.nz - 1 - z >= p;
  }

  /** Marks every cell with z < 0 BLOCKED: with gravity the build table is there. */
  blockBelowGround(): void {
    const nxy = this.nx * this.ny;
    for (let z = this.oz; z < Math.min(0, this.oz + this.nz); z++) this.cells.fill(BLOCKED, (z - this.oz) * nxy, (z - this.oz + 1) * nxy);
  }

  clone(): Occupancy {
    const o = new Occupancy([this.ox, this.oy, this.oz], [this.nx, this.ny, this.nz]);
    o.cells.set(this.cells);
    return o;
  }
}
