import type { Vec3 } from '../../core/lattice/faces.ts';
import { CellSet } from './cell-set.ts';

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

/** Everything the design tab edits as cell lists (layer order): what files, presets and the planner take. */
export interface DesignSnapshot {
  pitch_mm: number;
  voxels: Vec3[];
  seed: Vec3[];
  stations: StationSpec[];
  /** Which of `voxels` are sacrificial supports (the structure file's `supports` field); absent: none. */
  supports?: Vec3[];
}

/**
 * The same content with the cells as bit sets: what the document holds and undo keeps, so that replacing
 * or restoring a design of a million voxels copies kilobytes of bits instead of a million arrays.
 * Treat one as immutable: the document copies it in and out.
 */
export interface DesignState {
  pitch_mm: number;
  voxels: CellSet;
  seed: CellSet;
  stations: StationSpec[];
  /** The support voxels: a subset of `voxels`. */
  supports: CellSet;
}

const copyStations = (list: StationSpec[]): StationSpec[] => list.map((s) => ({ id: s.id, supply: [...s.supply] as Vec3 }));

/** A state as cell lists in layer order (z, then y, then x), stable across sessions; `supports` only when there are some. */
export function snapshotOf(s: DesignState): DesignSnapshot {
  const snap: DesignSnapshot = { pitch_mm: s.pitch_mm, voxels: s.voxels.cells(), seed: s.seed.cells(), stations: copyStations(s.stations) };
  if (s.supports.size) snap.supports = s.supports.cells();
  return snap;
}

/**
 * A snapshot as a state; throws RangeError when its cells spread over more than MAX_BOX_CELLS (cell-set.ts).
 * Supports that are not among the voxels are left out (the readers refuse such files before this).
 */
export function designState(s: DesignSnapshot): DesignState {
  const voxels = CellSet.of(s.voxels);
  return { pitch_mm: s.pitch_mm, voxels, seed: CellSet.of(s.seed), stations: copyStations(s.stations), supports: CellSet.of((s.supports ?? []).filter((c) => voxels.has(c[0], c[1], c[2]))) };
}

export type ChangeListener = (doc: DesignDocument) => void;

/**
 * The design document: target voxels, seed voxels, pickup stations on the integer lattice, and which
 * target voxels are sacrificial supports (always a subset of the voxels: a removed voxel stops being
 * one). Only commands (commands.ts) change it; every change bumps `revision` and notifies listeners once.
 */
export class DesignDocument {
  pitch_mm = 101.6;
  readonly voxels = new CellSet();
  readonly seed = new CellSet();
  stations: StationSpec[] = [];
  readonly supports = new CellSet();
  /** Increases on every change; views compare it to know whether to redraw. */
  revision = 0;
  private listeners: ChangeListener[] = [];

  has(x: number, y: number, z: number): boolean { return this.voxels.has(x, y, z); }
  /** A voxel or seed voxel occupies the cell (what a click can land on). */
  solid(x: number, y: number, z: number): boolean { return this.voxels.has(x, y, z) || this.seed.has(x, y, z); }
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

  /** The content as cell lists (snapshotOf). */
  snapshot(): DesignSnapshot { return snapshotOf(this); }

  /** A copy of the content as bit sets (cheap: see DesignState). */
  capture(): DesignState {
    return { pitch_mm: this.pitch_mm, voxels: this.voxels.clone(), seed: this.seed.clone(), stations: copyStations(this.stations), supports: this.supports.clone() };
  }

  /** Replaces the whole content with a copy of `s` without notifying; commands call changed() afterwards. */
  restore(s: DesignState): void {
    this.pitch_mm = s.pitch_mm;
    this.voxels.assign(s.voxels); this.seed.assign(s.seed); this.supports.assign(s.supports);
    this.stations = copyStations(s.stations);
  }

  /** restore() from cell lists; throws RangeError as designState() does, leaving the document unchanged. */
  load(s: DesignSnapshot): void { this.restore(designState(s)); }
}
