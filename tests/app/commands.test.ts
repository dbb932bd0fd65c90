import { describe, expect, it } from 'vitest';
import { DesignDocument, cellKey, designState, keyCell } from '../../src/app/doc/document.ts';
import { EditVoxels, History, ReplaceDesign, boxCells } from '../../src/app/doc/commands.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';

const sorted = (d: DesignDocument) => d.snapshot().voxels;

describe('cell keys', () => {
  it('round-trip every cell within ±1023 on each axis', () => {
    for (const c of [[0, 0, 0], [-1023, 1023, -5], [1023, -1023, 1023], [7, -3, 0]] as Vec3[]) {
      expect(keyCell(cellKey(...c))).toEqual(c);
    }
  });
  it('give distinct keys to neighbouring cells', () => {
    const keys = new Set(boxCells([-1, -1, -1], [1, 1, 1]).map((c) => cellKey(...c)));
    expect(keys.size).toBe(27);
  });
});

describe('EditVoxels with History', () => {
  it('adds voxels, undoes to the exact previous set and redoes', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new EditVoxels('a', [[0, 0, 0], [1, 0, 0]]));
    h.execute(new EditVoxels('b', [[1, 0, 0], [2, 0, 0]], [[0, 0, 0]]));
    expect(sorted(doc)).toEqual([[1, 0, 0], [2, 0, 0]]);
    h.undo();
    expect(sorted(doc)).toEqual([[0, 0, 0], [1, 0, 0]]);
    h.undo();
    expect(doc.count).toBe(0);
    expect(h.canUndo).toBe(false);
    h.redo(); h.redo();
    expect(sorted(doc)).toEqual([[1, 0, 0], [2, 0, 0]]);
    expect(h.canRedo).toBe(false);
  });

  it('does not remove an already present voxel when undoing an add that found it there', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new EditVoxels('a', [[0, 0, 0]]));
    h.execute(new EditVoxels('again', [[0, 0, 0], [0, 1, 0]]));
    h.undo();
    expect(sorted(doc)).toEqual([[0, 0, 0]]);
  });

  it('never turns a seed cell into a target voxel and reports such an edit as a no-op', () => {
    const doc = new DesignDocument();
    doc.load({ pitch_mm: 101.6, voxels: [], seed: [[0, 0, 0]], stations: [] });
    const cmd = new EditVoxels('onto seed', [[0, 0, 0]]);
    expect(cmd.isNoop(doc)).toBe(true);
    new History(doc).execute(cmd);
    expect(doc.count).toBe(0);
  });

  it('clears the redo stack when a new command is executed', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new EditVoxels('a', [[0, 0, 0]]));
    h.undo();
    h.execute(new EditVoxels('b', [[5, 0, 0]]));
    expect(h.canRedo).toBe(false);
    expect(h.redo()).toBeNull();
  });

  it('notifies listeners once per do and undo and bumps the revision', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    let calls = 0;
    doc.onChange(() => calls++);
    h.execute(new EditVoxels('box', boxCells([0, 0, 0], [2, 2, 2])));
    h.undo();
    expect(calls).toBe(2);
    expect(doc.revision).toBe(2);
  });

  it('tells its listeners after the stacks changed, so canUndo/canRedo are already current', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    const seen: [boolean, boolean][] = [];
    h.onChange(() => seen.push([h.canUndo, h.canRedo]));
    h.execute(new EditVoxels('a', [[0, 0, 0]]));
    h.undo();
    h.redo();
    expect(seen).toEqual([[true, false], [false, true], [true, false]]);
  });

  it('forgets the oldest commands beyond its limit but keeps undoing the newer ones', () => {
    const doc = new DesignDocument();
    const h = new History(doc, 3);
    for (let i = 0; i < 5; i++) h.execute(new EditVoxels(`v${i}`, [[i, 0, 0]]));
    let n = 0;
    while (h.undo()) n++;
    expect(n).toBe(3);
    expect(sorted(doc)).toEqual([[0, 0, 0], [1, 0, 0]]);
  });
});

describe('ReplaceDesign', () => {
  it('swaps the whole design, seed and stations, and undo restores the previous one', () => {
    const doc = new DesignDocument();
    const h = new History(doc);
    h.execute(new EditVoxels('a', [[9, 9, 0]]));
    h.execute(new ReplaceDesign('preset', designState({ pitch_mm: 50, voxels: [[0, 0, 0]], seed: [[-1, 0, 0]], stations: [{ id: 'S1', supply: [-2, 0, 0] }] })));
    expect(doc.snapshot()).toEqual({ pitch_mm: 50, voxels: [[0, 0, 0]], seed: [[-1, 0, 0]], stations: [{ id: 'S1', supply: [-2, 0, 0] }] });
    h.undo();
    expect(doc.snapshot()).toEqual({ pitch_mm: 101.6, voxels: [[9, 9, 0]], seed: [], stations: [] });
    h.redo();
    expect(doc.pitch_mm).toBe(50);
  });
});

describe('boxCells', () => {
  it('covers the inclusive box whichever corner comes first', () => {
    expect(boxCells([1, 1, 0], [0, 0, 1])).toHaveLength(8);
    expect(boxCells([2, 0, 0], [2, 0, 0])).toEqual([[2, 0, 0]]);
  });
});
