import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { CellSet, MAX_BOX_CELLS } from '../../src/app/doc/cell-set.ts';
import { cellKey } from '../../src/app/doc/document.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';

const cell = fc.tuple(fc.integer({ min: -40, max: 40 }), fc.integer({ min: -40, max: 40 }), fc.integer({ min: -40, max: 40 }));
const layerOrder = (cells: Vec3[]): Vec3[] => [...cells].sort((a, b) => a[2] - b[2] || a[1] - b[1] || a[0] - b[0]);

describe('CellSet', () => {
  it('holds the same cells as a Set of keys under any sequence of adds and deletes, growing its box as needed', () => {
    fc.assert(fc.property(fc.array(fc.tuple(fc.boolean(), cell), { maxLength: 200 }), (ops) => {
      const s = new CellSet(), ref = new Map<number, Vec3>();
      for (const [add, c] of ops) {
        const k = cellKey(...c);
        if (add) expect(s.add(...c)).toBe(!ref.has(k)); else expect(s.delete(...c)).toBe(ref.has(k));
        if (add) ref.set(k, c); else ref.delete(k);
      }
      expect(s.size).toBe(ref.size);
      expect(s.cells()).toEqual(layerOrder([...ref.values()]));
      for (const c of ref.values()) expect(s.has(...c)).toBe(true);
    }), { numRuns: 60, seed: 7 });
  });

  it('lists its cells in layer order (z, then y, then x) and gives their tight bounds', () => {
    const s = CellSet.of([[2, 0, 1], [0, 5, 0], [-3, 0, 0], [1, 1, 1]]);
    expect(s.cells()).toEqual([[-3, 0, 0], [0, 5, 0], [2, 0, 1], [1, 1, 1]]);
    expect(s.bounds()).toEqual({ min: [-3, 0, 0], max: [2, 5, 1] });
    expect(new CellSet().bounds()).toBeNull();
  });

  it('copies independently: a clone or an assigned set does not see later edits of the original', () => {
    const a = CellSet.of([[0, 0, 0]]);
    const b = a.clone(), c = new CellSet();
    c.assign(a);
    a.add(1, 0, 0); a.delete(0, 0, 0);
    expect(b.cells()).toEqual([[0, 0, 0]]);
    expect(c.cells()).toEqual([[0, 0, 0]]);
  });

  it('grows a box one cell at a time with slack, so a long line of adds reallocates only a few times', () => {
    const s = new CellSet();
    let boxes = 0, last = s.grid;
    for (let x = 0; x < 1000; x++) {
      s.add(x, 0, 0);
      if (s.grid !== last) { boxes++; last = s.grid; }
    }
    expect(s.size).toBe(1000);
    expect(boxes).toBeLessThan(15);
  });

  it('refuses, unchanged, cells that would spread it over more than its box limit, naming the box', () => {
    const s = CellSet.of([[0, 0, 0]]);
    expect(() => s.add(1000, 1000, 1000)).toThrow(/^the design would span 1001×1001×1001 cells, more than the \d+ cells of box the editor holds$/);
    expect(s.cells()).toEqual([[0, 0, 0]]);
    expect(1001 ** 3).toBeGreaterThan(MAX_BOX_CELLS);
    expect(s.has(1000, 1000, 1000)).toBe(false);
  });
});
