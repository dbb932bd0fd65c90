import type { Vec3 } from '../../core/lattice/faces.ts';

/**
 * Cells are packed into one integer key so a set of voxels is a Set<number>.
 * Each axis holds -KEY_OFFSET..KEY_OFFSET-1 (±1024 cells, 11 bits), so a key stays below 2^33,
 * well inside a double's exact integer range.
 */
const KEY_OFFSET = 1024;
const KEY_SPAN = 2 * KEY_OFFSET;
export const CELL_LIMIT = KEY_OFFSET - 1;

export function cellKey(x: number, y: number, z: number): number {
  return (x + KEY_OFFSET) + KEY_SPAN * ((y + KEY_OFFSET) + KEY_SPAN * (z + KEY_OFFSET));
}

export function keyCell(k: number, out: Vec3 = [0, 0, 0]): Vec3 {
  const x = k % KEY_SPAN;
  const r = (k - x) / KEY_SPAN;
  const y = r % KEY_SPAN;
  out[0] = x - KEY_OFFSET; out[1] = y - KEY_OFFSET; out[2] = (r - y) / KEY_SPAN - KEY_OFFSET;
  return out;
}

export function inCellRange(c: Vec3): boolean {
  return c.every((v) => Number.isInteger(v) && v >= -CELL_LIMIT && v <= CELL_LIMIT);
}

export interface StationSpec { id: string; supply: Vec3 }

/** Everything the design tab edits; plain data so it can be snapshotted, saved and sent to a worker. */
export interface DesignSnapshot {
  pitch_mm: number;
  voxels: Vec3[];
  seed: Vec3[];
  stations: StationSpec[];
}

export type ChangeListener = (doc: DesignDocument) => void;

/**
 * The design document: target voxels, seed voxels and pickup stations on the integer lattice.
 * Only commands (commands.ts) change it; every change bumps `revision` and notifies listeners once.
 */
export class DesignDocument {
  pitch_mm = 101.6;
  readonly voxels = new Set<number>();
  readonly seed = new Set<number>();
  stations: StationSpec[] = [];
  /** Increases on every change; views compare it to know whether to redraw. */
  revision = 0;
  private listeners: ChangeListener[] = [];

  has(x: number, y: number, z: number): boolean { return this.voxels.has(cellKey(x, y, z)); }
  /** A voxel or seed voxel occupies the cell (what a click can land on). */
  solid(x: number, y: number, z: number): boolean {
    const k = cellKey(x, y, z);
    return this.voxels.has(k) || this.seed.has(k);
  }
  get count(): number { return this.voxels.size; }

  onChange(fn: ChangeListener): () => void {
    this.listeners.push(fn);
    return () => { this.listeners = this.listeners.filter((l) => l !== fn); };
  }

  /** Called by commands after they mutate the document. */
  changed(): void {
    this.revision++;
    for (const l of this.listeners) l(this);
  }

  cells(set: Set<number> = this.voxels): Vec3[] {
    return Array.from(set, (k) => keyCell(k));
  }

  snapshot(): DesignSnapshot {
    return {
      pitch_mm: this.pitch_mm,
      voxels: sortCells(this.cells()),
      seed: sortCells(this.cells(this.seed)),
      stations: this.stations.map((s) => ({ id: s.id, supply: [...s.supply] as Vec3 })),
    };
  }

  /** Replaces the whole content without notifying; commands call changed() afterwards. */
  load(s: DesignSnapshot): void {
    this.pitch_mm = s.pitch_mm;
    this.voxels.clear(); this.seed.clear();
    for (const c of s.voxels) this.voxels.add(cellKey(c[0], c[1], c[2]));
    for (const c of s.seed) this.seed.add(cellKey(c[0], c[1], c[2]));
    this.stations = s.stations.map((st) => ({ id: st.id, supply: [...st.supply] as Vec3 }));
  }
}

/** Sorts cells by z, then y, then x: layer order, stable across sessions. */
export function sortCells(cells: Vec3[]): Vec3[] {
  return cells.sort((a, b) => a[2] - b[2] || a[1] - b[1] || a[0] - b[0]);
}
