import type { Vec3 } from '../../core/lattice/faces.ts';
import { cellKey, keyCell, type DesignDocument, type DesignState } from './document.ts';
import { boundsOf } from '../../core/lattice/grid.ts';

/** An edit of the design document that can be undone exactly. */
export interface Command {
  readonly label: string;
  do(doc: DesignDocument): void;
  undo(doc: DesignDocument): void;
}

/**
 * Adds and removes target voxels. Only the cells that actually change are remembered on the first
 * do(), so undo restores exactly the previous state even when some cells were already set.
 * Seed cells are never turned into target voxels. A removed support voxel stops being a support, and
 * undo makes it one again; an added voxel is an ordinary one.
 */
export class EditVoxels implements Command {
  private added: number[] | null = null;
  private removed: number[] | null = null;
  /** The removed cells that were supports. */
  private removedSupports: number[] = [];
  constructor(readonly label: string, private readonly add: Vec3[], private readonly remove: Vec3[] = []) {}

  /** True when doing it would change nothing (callers skip pushing such commands). */
  isNoop(doc: DesignDocument): boolean {
    return !this.add.some((c) => !doc.solid(c[0], c[1], c[2])) && !this.remove.some((c) => doc.has(c[0], c[1], c[2]));
  }

  /** Throws RangeError, changing nothing, when the added cells would spread the design over too large a box (cell-set.ts). */
  do(doc: DesignDocument): void {
    if (this.added === null || this.removed === null) {
      const b = boundsOf(this.add);
      if (b) doc.voxels.reserve(b);
      const added: number[] = [], removed: number[] = [];
      for (const c of this.add) {
        if (!doc.seed.has(c[0], c[1], c[2]) && doc.voxels.add(c[0], c[1], c[2])) added.push(cellKey(c[0], c[1], c[2]));
      }
      for (const c of this.remove) {
        if (!doc.voxels.delete(c[0], c[1], c[2])) continue;
        const k = cellKey(c[0], c[1], c[2]);
        removed.push(k);
        if (doc.supports.delete(c[0], c[1], c[2])) this.removedSupports.push(k);
      }
      this.added = added; this.removed = removed;
    } else {
      apply(doc, this.added, true); apply(doc, this.removed, false);
    }
    doc.changed();
  }

  undo(doc: DesignDocument): void {
    apply(doc, this.added ?? [], false); apply(doc, this.removed ?? [], true);
    const c: Vec3 = [0, 0, 0];
    for (const k of this.removedSupports) { keyCell(k, c); doc.supports.add(c[0], c[1], c[2]); }
    doc.changed();
  }
}

/**
 * Marks one target voxel as a sacrificial support, or unmarks one that is (docs/app.md, Support tool);
 * undo turns it back. `of` refuses a cell that holds no target voxel (an empty cell, a seed voxel).
 */
export class ToggleSupport implements Command {
  private constructor(readonly label: string, private readonly cell: Vec3, readonly marks: boolean) {}

  /** The toggle of `cell` in `doc` as it stands, or one line saying why there is none. */
  static of(doc: DesignDocument, cell: Vec3): ToggleSupport | string {
    const [x, y, z] = cell;
    if (!doc.has(x, y, z)) return doc.seed.has(x, y, z) ? 'a seed voxel cannot be a support (the robots start on it)' : `no voxel at ${cell.join(',')} to mark as a support`;
    const marks = !doc.supports.has(x, y, z);
    return new ToggleSupport(`${marks ? 'mark' : 'unmark'} support ${cell.join(',')}`, [x, y, z], marks);
  }

  do(doc: DesignDocument): void { this.set(doc, this.marks); }
  undo(doc: DesignDocument): void { this.set(doc, !this.marks); }

  private set(doc: DesignDocument, support: boolean): void {
    const [x, y, z] = this.cell;
    if (support) doc.supports.add(x, y, z); else doc.supports.delete(x, y, z);
    doc.changed();
  }
}

/** Adds (or removes, supports included) the voxels of packed keys, which a first do() recorded. */
function apply(doc: DesignDocument, keys: number[], add: boolean): void {
  const c: Vec3 = [0, 0, 0];
  for (const k of keys) {
    keyCell(k, c);
    if (add) doc.voxels.add(c[0], c[1], c[2]);
    else { doc.voxels.delete(c[0], c[1], c[2]); doc.supports.delete(c[0], c[1], c[2]); }
  }
}

/**
 * Replaces the whole design (preset, f-rep, import, clear, adding or removing supports); undo brings the
 * previous one back. Both are kept as bit sets (DesignState), so do and undo copy bits, not cell lists.
 */
export class ReplaceDesign implements Command {
  private before: DesignState | null = null;
  constructor(readonly label: string, private readonly after: DesignState) {}
  do(doc: DesignDocument): void {
    this.before ??= doc.capture();
    doc.restore(this.after);
    doc.changed();
  }
  undo(doc: DesignDocument): void {
    if (this.before) doc.restore(this.before);
    doc.changed();
  }
}

/** Undo and redo stacks over one document. A new command clears the redo stack. */
export class History {
  private done: Command[] = [];
  private undone: Command[] = [];
  private listeners: (() => void)[] = [];
  constructor(readonly doc: DesignDocument, private readonly limit = 500) {}

  /**
   * Called after the stacks change. Document listeners run inside do/undo, before the stacks are
   * updated, so anything showing canUndo/canRedo listens here.
   */
  onChange(fn: () => void): void { this.listeners.push(fn); }
  private changed(): void { for (const l of this.listeners) l(); }

  execute(cmd: Command): void {
    cmd.do(this.doc);
    this.done.push(cmd);
    if (this.done.length > this.limit) this.done.shift();
    this.undone = [];
    this.changed();
  }

  undo(): Command | null {
    const cmd = this.done.pop();
    if (!cmd) return null;
    cmd.undo(this.doc);
    this.undone.push(cmd);
    this.changed();
    return cmd;
  }

  redo(): Command | null {
    const cmd = this.undone.pop();
    if (!cmd) return null;
    cmd.do(this.doc);
    this.done.push(cmd);
    this.changed();
    return cmd;
  }

  get canUndo(): boolean { return this.done.length > 0; }
  get canRedo(): boolean { return this.undone.length > 0; }
  /** Label of the command undo() would revert, for tooltips. */
  get undoLabel(): string | null { return this.done.at(-1)?.label ?? null; }
  get redoLabel(): string | null { return this.undone.at(-1)?.label ?? null; }
}

/** Every cell of the inclusive box spanned by two corners. */
export function boxCells(a: Vec3, b: Vec3): Vec3[] {
  const out: Vec3[] = [];
  const lo = [0, 1, 2].map((i) => Math.min(a[i], b[i])), hi = [0, 1, 2].map((i) => Math.max(a[i], b[i]));
  for (let z = lo[2]; z <= hi[2]; z++) for (let y = lo[1]; y <= hi[1]; y++) for (let x = lo[0]; x <= hi[0]; x++) out.push([x, y, z]);
  return out;
}
