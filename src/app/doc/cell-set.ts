import type { Vec3 } from '../../core/lattice/faces.ts';
import { DEFAULT_MAX_CELLS, VoxelGrid, type Bounds } from '../../core/lattice/grid.ts';

/**
 * Most cells the box of one CellSet may span: the core's grid default (512³, 16 MiB of bits). A design
 * whose voxels would spread over a larger box is refused with a RangeError that says so.
 */
export const MAX_BOX_CELLS = DEFAULT_MAX_CELLS;

/**
 * A set of lattice cells stored as one bit per cell of a box that grows to hold them (a core VoxelGrid,
 * index formula in src/core/lattice/grid.ts). Membership and edits are a few integer operations; a
 * copy is one memcpy of the bits (a 268 000-voxel sphere's 81³ box is 66 KB); iteration is in layer
 * order (z, then y, then x, ascending). Coordinates are integers (callers' duty).
 */
export class CellSet {
  private g: VoxelGrid;
  /** Tight bounds of the cells when known (null: none), so the view's several asks cost one pass. */
  private tight: Bounds | null | undefined = undefined;

  constructor(grid: VoxelGrid = new VoxelGrid([0, 0, 0], [0, 0, 0])) { this.g = grid; }

  /** A set of these cells; throws RangeError when their box exceeds MAX_BOX_CELLS. */
  static of(cells: Iterable<Vec3>): CellSet {
    return new CellSet(VoxelGrid.fromCells(cells, 0, MAX_BOX_CELLS));
  }

  /** The grid holding the cells; its box may be larger than their bounds. Read it, never write it. */
  get grid(): VoxelGrid { return this.g; }
  get size(): number { return this.g.count; }

  has(x: number, y: number, z: number): boolean { return this.g.has(x, y, z); }

  /** Adds a cell, growing the box when it is outside (RangeError past MAX_BOX_CELLS); false when already there. */
  add(x: number, y: number, z: number): boolean {
    if (!this.g.inBounds(x, y, z)) this.reserve({ min: [x, y, z], max: [x, y, z] });
    const i = this.g.index(x, y, z);
    if (this.g.getIndex(i)) return false;
    this.g.setIndex(i);
    if (this.tight === null) this.tight = { min: [x, y, z], max: [x, y, z] };
    else if (this.tight) {
      const { min, max } = this.tight;
      min[0] = Math.min(min[0], x); min[1] = Math.min(min[1], y); min[2] = Math.min(min[2], z);
      max[0] = Math.max(max[0], x); max[1] = Math.max(max[1], y); max[2] = Math.max(max[2], z);
    }
    return true;
  }

  /** Removes a cell; false when it was not there. */
  delete(x: number, y: number, z: number): boolean {
    if (!this.g.has(x, y, z)) return false;
    this.g.setIndex(this.g.index(x, y, z), false);
    this.tight = undefined;
    return true;
  }

  clear(): void { this.g = new VoxelGrid([0, 0, 0], [0, 0, 0]); this.tight = null; }

  /**
   * Makes the box hold `b` as well (keeping every cell), with slack on the sides that grow so that
   * growing one cell at a time costs amortised O(1) a cell. Throws RangeError, leaving the set as it
   * was, when the box needed (without slack) exceeds MAX_BOX_CELLS.
   */
  reserve(b: Bounds): void {
    const g = this.g, empty = g.size === 0;
    const org = [g.ox, g.oy, g.oz], top = [g.ox + g.nx - 1, g.oy + g.ny - 1, g.oz + g.nz - 1];
    const l: Vec3 = [0, 0, 0], h: Vec3 = [0, 0, 0], lo: Vec3 = [0, 0, 0], hi: Vec3 = [0, 0, 0];
    for (let a = 0; a < 3; a++) {
      l[a] = empty ? b.min[a] : Math.min(org[a], b.min[a]);
      h[a] = empty ? b.max[a] : Math.max(top[a], b.max[a]);
      const slack = Math.max(4, Math.ceil((h[a] - l[a] + 1) / 2));
      lo[a] = empty || l[a] < org[a] ? l[a] - slack : l[a];
      hi[a] = empty || h[a] > top[a] ? h[a] + slack : h[a];
    }
    if (!empty && lo.every((v, a) => v === org[a]) && hi.every((v, a) => v === top[a])) return;
    const volume = (p: Vec3, q: Vec3) => (q[0] - p[0] + 1) * (q[1] - p[1] + 1) * (q[2] - p[2] + 1);
    if (volume(l, h) > MAX_BOX_CELLS) {
      throw new RangeError(`the design would span ${h[0] - l[0] + 1}×${h[1] - l[1] + 1}×${h[2] - l[2] + 1} cells, more than the ${MAX_BOX_CELLS} cells of box the editor holds`);
    }
    // No room for the slack: grow to exactly what is needed.
    if (volume(lo, hi) > MAX_BOX_CELLS) { lo.splice(0, 3, ...l); hi.splice(0, 3, ...h); }
    const next = new VoxelGrid(lo, [hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1], MAX_BOX_CELLS);
    g.forEach((x, y, z) => next.setIndex(next.index(x, y, z)));
    this.g = next;
  }

  /** Calls fn for every cell in layer order (z, then y, then x). */
  forEach(fn: (x: number, y: number, z: number) => void): void { this.g.forEach(fn); }

  /** Every cell as [x, y, z], in layer order. */
  cells(): Vec3[] { return this.g.cells(); }

  /** Tight bounds of the cells, or null when there are none (a copy; computed once after each delete). */
  bounds(): Bounds | null {
    if (this.tight === undefined) this.tight = this.g.bounds();
    return this.tight && { min: [...this.tight.min], max: [...this.tight.max] };
  }

  /** Makes this set a copy of `other` (its bits copied, its box kept). */
  assign(other: CellSet): void { this.g = other.g.clone(); this.tight = other.bounds(); }

  /** An independent copy (the bits copied, the box kept). */
  clone(): CellSet { return new CellSet(this.g.clone()); }
}
