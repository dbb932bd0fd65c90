import { describe, expect, it } from 'vitest';
import { VoxelGrid, boundsOf } from '../../src/core/lattice/grid.ts';

describe('VoxelGrid', () => {
  it('uses index = (x-ox) + nx*((y-oy) + ny*(z-oz)) and inverts it with cellOf', () => {
    const g = new VoxelGrid([-2, 3, 1], [4, 5, 6]);
    expect(g.index(-2, 3, 1)).toBe(0);
    expect(g.index(-1, 3, 1)).toBe(1);
    expect(g.index(-2, 4, 1)).toBe(4);
    expect(g.index(-2, 3, 2)).toBe(20);
    for (const i of [0, 1, 7, 19, 20, 119]) expect(g.index(...g.cellOf(i))).toBe(i);
  });

  it('sets, clears and counts cells and reads false outside the box', () => {
    const g = new VoxelGrid([0, 0, 0], [3, 3, 3]);
    g.set(1, 1, 1); g.set(1, 1, 1); g.set(2, 0, 1);
    expect(g.count).toBe(2);
    expect(g.has(1, 1, 1)).toBe(true);
    expect(g.has(5, 1, 1)).toBe(false);
    g.clear(1, 1, 1);
    expect(g.count).toBe(1);
    expect(() => g.set(3, 0, 0)).toThrow(/outside the grid/);
  });

  it('iterates set cells in index order and reports tight bounds', () => {
    const cells: [number, number, number][] = [[0, 0, 0], [4, -1, 2], [1, 2, 3]];
    const g = VoxelGrid.fromCells(cells, 1);
    expect(g.cells()).toEqual([[0, 0, 0], [4, -1, 2], [1, 2, 3]].sort((a, b) => g.index(...(a as [number, number, number])) - g.index(...(b as [number, number, number]))));
    expect(g.bounds()).toEqual(boundsOf(cells));
    expect(g.bounds()).toEqual({ min: [0, -1, 0], max: [4, 2, 3] });
  });

  it('refuses a grid over the cell limit with a message instead of allocating', () => {
    expect(() => new VoxelGrid([0, 0, 0], [1000, 1000, 1000], 1e6)).toThrow(/exceeds the limit/);
  });

  it('keeps a 256³ grid within 2 MiB', () => {
    const g = new VoxelGrid([0, 0, 0], [256, 256, 256]);
    expect(g.bits.byteLength).toBe(2 * 1024 * 1024);
  });
});
