import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { VoxelGrid, boundsOf } from '../../src/core/lattice/grid.ts';

/** Random grid contents from a seed (a small LCG, so that a failing case shrinks to its seed). */
function randomGrid(nx: number, ny: number, nz: number, density: number, seed: number): VoxelGrid {
  const g = new VoxelGrid([-3, 2, 0], [nx, ny, nz]);
  let r = seed | 0;
  for (let i = 0; i < g.size; i++) {
    r = (Math.imul(r, 1103515245) + 12345) | 0;
    if (((r >>> 8) & 0xffff) / 0x10000 < density) g.setIndex(i);
  }
  return g;
}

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

describe('VoxelGrid neighbours and exposed faces', () => {
  it('lists the set face neighbours in face order and counts them', () => {
    const g = VoxelGrid.fromCells([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 0, 1], [1, 1, 0]]);
    expect(g.neighbours(0, 0, 0)).toEqual([[1, 0, 0], [-1, 0, 0], [0, 0, 1]]);
    expect(g.neighbourCount(0, 0, 0)).toBe(3);
    expect(g.neighbours(5, 5, 5)).toEqual([]);
  });

  it('counts 6 exposed faces for a lone voxel, 10 for two, and 6·L² for a solid cube', () => {
    expect(VoxelGrid.fromCells([[3, 3, 3]]).exposedFaceCount()).toBe(6);
    expect(VoxelGrid.fromCells([[0, 0, 0], [0, 0, 1]]).exposedFaceCount()).toBe(10);
    const cube = new VoxelGrid([0, 0, 0], [5, 5, 5]);
    cube.bits.fill(0);
    for (let z = 0; z < 5; z++) for (let y = 0; y < 5; y++) for (let x = 0; x < 5; x++) cube.set(x, y, z);
    expect(cube.exposedFaceCount()).toBe(150);
    // An inner cavity adds its 6 inner faces.
    cube.clear(2, 2, 2);
    expect(cube.exposedFaceCount()).toBe(156);
  });

  it('reports exactly the faces whose neighbour is empty, agreeing with a brute-force check', () => {
    const cells: [number, number, number][] = [];
    for (let i = 0; i < 60; i++) cells.push([(i * 7) % 5, (i * 3) % 4, (i * 11) % 3]);
    const g = VoxelGrid.fromCells(cells);
    const seen: string[] = [];
    g.forEachExposedFace((x, y, z, f) => seen.push(`${x},${y},${z},${f}`));
    const expected: string[] = [];
    g.forEach((x, y, z) => {
      const m = g.exposedMask(x, y, z);
      for (let f = 0; f < 6; f++) if (m & (1 << f)) expected.push(`${x},${y},${z},${f}`);
    });
    expect(seen).toEqual(expected);
    expect(g.exposedFaceCount()).toBe(expected.length);
    expect(g.exposedMask(0, 0, 0) & 0b11).toBe(g.has(1, 0, 0) ? 0b10 : 0b11);
    expect(g.exposedMask(100, 0, 0)).toBe(0);
  });
});

describe('VoxelGrid exposed faces, word-level count', () => {
  it('equals the per-cell count on random grids of any shape, including 1-wide ones', () => {
    fc.assert(fc.property(
      fc.tuple(fc.integer({ min: 1, max: 40 }), fc.integer({ min: 1, max: 9 }), fc.integer({ min: 1, max: 7 })),
      fc.double({ min: 0, max: 1, noNaN: true }), fc.integer(),
      ([nx, ny, nz], density, seed) => {
        const g = randomGrid(nx, ny, nz, density, seed);
        let perCell = 0;
        g.forEachExposedFace(() => { perCell++; });
        return g.exposedFaceCount() === perCell;
      }), { numRuns: 300, seed: 7 });
  });
});

describe('VoxelGrid exposed cells, interior words skipped', () => {
  it('visits exactly the cells with an empty face neighbour, with their masks, on random and nearly solid grids of any shape', () => {
    fc.assert(fc.property(
      fc.tuple(fc.integer({ min: 1, max: 80 }), fc.integer({ min: 1, max: 9 }), fc.integer({ min: 1, max: 7 })),
      fc.constantFrom(0.3, 0.9, 0.99, 1), fc.integer(),
      ([nx, ny, nz], density, seed) => {
        const g = randomGrid(nx, ny, nz, density, seed);
        const seen: number[] = [], expected: number[] = [];
        g.forEachExposed((x, y, z, m) => seen.push(x, y, z, m));
        g.forEach((x, y, z) => { const m = g.exposedMask(x, y, z); if (m) expected.push(x, y, z, m); });
        expect(seen).toEqual(expected);
      }), { numRuns: 300, seed: 11 });
  });
});

describe('VoxelGrid bounds, word by word', () => {
  it('equals the bounds of its cells listed one by one on random sparse and dense grids of any shape', () => {
    fc.assert(fc.property(
      fc.tuple(fc.integer({ min: 1, max: 80 }), fc.integer({ min: 1, max: 9 }), fc.integer({ min: 1, max: 7 })),
      fc.constantFrom(0.002, 0.05, 0.5, 1), fc.integer(),
      ([nx, ny, nz], density, seed) => {
        const g = randomGrid(nx, ny, nz, density, seed);
        expect(g.bounds()).toEqual(boundsOf(g.cells()));
      }), { numRuns: 300, seed: 5 });
  });
});

describe('VoxelGrid components against a naive union-find', () => {
  it('labels the same partition on random grids', () => {
    fc.assert(fc.property(
      fc.tuple(fc.integer({ min: 1, max: 30 }), fc.integer({ min: 1, max: 12 }), fc.integer({ min: 1, max: 6 })),
      fc.double({ min: 0.2, max: 0.8, noNaN: true }), fc.integer(),
      ([nx, ny, nz], density, seed) => {
        const g = randomGrid(nx, ny, nz, density, seed);
        const parent = Array.from({ length: g.size }, (_, i) => i);
        const find = (i: number): number => (parent[i] === i ? i : (parent[i] = find(parent[i])));
        g.forEach((x, y, z, i) => {
          for (const [a, b, c] of [[x + 1, y, z], [x, y + 1, z], [x, y, z + 1]]) if (g.has(a, b, c)) parent[find(g.index(a, b, c))] = find(i);
        });
        const { labels, sizes, count } = g.components();
        const byRoot = new Map<number, number>();
        let ok = true;
        g.forEach((_x, _y, _z, i) => {
          const root = find(i), l = labels[i];
          if (!byRoot.has(root)) byRoot.set(root, l); else if (byRoot.get(root) !== l) ok = false;
        });
        const distinct = new Set(byRoot.values());
        return ok && distinct.size === byRoot.size && count === byRoot.size &&
          sizes.reduce((a, b) => a + b, 0) === g.count && g.isConnected() === (count <= 1);
      }), { numRuns: 200, seed: 11 });
  });
});

describe('VoxelGrid components and layers', () => {
  it('labels face-connected components and ignores edge- and corner-contacts', () => {
    // Two L shapes touching only along an edge, and a lone cell touching by a corner.
    const g = VoxelGrid.fromCells([[0, 0, 0], [1, 0, 0], [1, 1, 0], [2, 2, 0], [2, 3, 0], [3, 3, 1]]);
    const { count, labels, sizes } = g.components();
    expect(count).toBe(3);
    expect(sizes).toEqual([3, 2, 1]);
    expect(labels[g.index(1, 1, 0)]).toBe(0);
    expect(labels[g.index(2, 3, 0)]).toBe(1);
    expect(labels[g.index(3, 3, 1)]).toBe(2);
    expect(labels[g.index(3, 0, 0)]).toBe(-1);
    expect(g.isConnected()).toBe(false);
    g.set(2, 1, 0); g.set(3, 3, 0);
    expect(g.components().count).toBe(1);
    expect(g.isConnected()).toBe(true);
  });

  it('slices z layers as 2D bit sets that agree with the grid, including layers not word-aligned', () => {
    const g = new VoxelGrid([-1, 2, -2], [7, 5, 4]);
    const cells: [number, number, number][] = [[-1, 2, -2], [5, 6, -2], [0, 3, -1], [2, 4, 0], [5, 6, 1], [-1, 2, 1]];
    for (const c of cells) g.set(...c);
    for (let z = -2; z <= 1; z++) {
      const layer = g.layer(z);
      expect(layer.cells()).toEqual(g.cells().filter((c) => c[2] === z));
      expect(layer.count).toBe(layer.cells().length);
      for (let y = 1; y <= 7; y++) for (let x = -2; x <= 6; x++) expect(layer.has(x, y)).toBe(g.has(x, y, z));
    }
    expect(g.layer(5).count).toBe(0);
    expect(Array.from(g.layerCounts())).toEqual([2, 1, 1, 2]);
  });

  it('labels a solid 128³ block and its surface correctly (bulk bits plus recount)', () => {
    const g = new VoxelGrid([0, 0, 0], [128, 128, 128]);
    g.bits.fill(0xffffffff);
    expect(g.recount()).toBe(128 ** 3);
    expect(g.layer(100).count).toBe(128 * 128);
    expect(g.exposedFaceCount()).toBe(6 * 128 * 128);
    // Cut it in two along x = 64 and the halves are separate components.
    for (let z = 0; z < 128; z++) for (let y = 0; y < 128; y++) g.clear(64, y, z);
    const c = g.components();
    expect(c.sizes).toEqual([128 * 128 * 64, 128 * 128 * 63]);
    expect(c.labels[g.index(0, 0, 0)]).toBe(0);
    expect(c.labels[g.index(127, 127, 127)]).toBe(1);
    expect(g.isConnected()).toBe(false);
  });

  it('follows a winding one-cell path through every row (the scanline fill revisits rows)', () => {
    // A serpentine in a 9×9 layer plus a spiral staircase: one component of known size.
    const cells: [number, number, number][] = [];
    for (let y = 0; y < 9; y += 2) {
      for (let x = 0; x < 9; x++) cells.push([x, y, 0]);
      if (y + 1 < 9) cells.push([y % 4 === 0 ? 8 : 0, y + 1, 0]);
    }
    const g = VoxelGrid.fromCells(cells);
    expect(g.components().sizes).toEqual([cells.length]);
    g.clear(8, 1, 0);
    expect(g.components().sizes).toEqual([9, cells.length - 10]);
  });
});
