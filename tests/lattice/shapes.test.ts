import { describe, expect, it } from 'vitest';
import { ShapeError, shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { VoxelGrid } from '../../src/core/lattice/grid.ts';
import { parseStructureJson, stringifyStructure, type StructureDoc } from '../../src/core/lattice/structure-file.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';

const key = (c: Vec3) => c.join(',');
const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const manhattan = (a: Vec3, b: Vec3) => Math.abs(a[0] - b[0]) + Math.abs(a[1] - b[1]) + Math.abs(a[2] - b[2]);

/** Splits a seed list into rows of three and checks each row against the robot model's rules. */
function checkSeedsAndStations(doc: StructureDoc) {
  const seed = doc.seed ?? [], stations = doc.stations ?? [];
  expect(seed.length).toBe(3 * stations.length);
  const target = new Set(doc.voxels.map(key));
  for (let r = 0; r < stations.length; r++) {
    const row = seed.slice(3 * r, 3 * r + 3);
    // On the table, in a straight line of adjacent cells.
    for (const c of row) expect(c[2]).toBe(0);
    const step = sub(row[1], row[0]);
    expect(manhattan(row[1], row[0])).toBe(1);
    expect(sub(row[2], row[1])).toEqual(step);
    // One end touches the structure, and the structure continues the row in line (an edge).
    const near = row[2], dir = sub(row[2], row[1]);
    const next: Vec3 = [near[0] + dir[0], near[1] + dir[1], near[2] + dir[2]];
    expect(target.has(key(next))).toBe(true);
    // The station's supply cell is one beyond the far end, in line, on the table.
    const far = row[0];
    expect(stations[r].supply).toEqual([far[0] - dir[0], far[1] - dir[1], 0]);
  }
  // Seed and supply cells are not part of the target (the structure file would refuse it anyway).
  expect(() => parseStructureJson(stringifyStructure(doc))).not.toThrow();
}

describe('shape presets', () => {
  it.each([
    ['beam:6', 6], ['beam', 6], ['plate:3x3', 9], ['plate:4', 16], ['plate:2x5', 10], ['cube:5', 125], ['cube:1', 1],
    ['enclosure', 24], ['enclosure:4x4x3', 36], ['enclosure:2x2x2', 8], ['pyramid:5', 35], ['pyramid', 35], ['pyramid:4', 20],
    ['branch', 23], ['stairs', 20], ['stairs:4', 20], ['stairs:3x1', 6], ['stairs:3x3', 18],
  ])('%s has %i voxels, all distinct, on the table and face-connected, with valid seeds and stations', (spec, n) => {
    const doc = shapeFromSpec(spec as string);
    expect(doc.voxels).toHaveLength(n as number);
    expect(new Set(doc.voxels.map(key)).size).toBe(n);
    expect(Math.min(...doc.voxels.map((c) => c[2]))).toBe(0);
    expect(VoxelGrid.fromCells(doc.voxels).isConnected()).toBe(true);
    checkSeedsAndStations(doc);
  });

  it('matches the contract example for beam:6', () => {
    const doc = shapeFromSpec('beam:6');
    expect(doc.voxels).toEqual([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0], [5, 0, 0]]);
    expect(doc.seed).toEqual([[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]]);
    expect(doc.stations).toEqual([{ id: 'S1', supply: [-4, 0, 0] }]);
  });

  it('stacks the pyramid as centred 5×5, 3×3 and 1×1 layers', () => {
    const g = VoxelGrid.fromCells(shapeFromSpec('pyramid:5').voxels);
    expect(Array.from(g.layerCounts())).toEqual([25, 9, 1]);
    expect(g.has(2, 2, 2) && g.has(1, 1, 1) && g.has(3, 3, 1) && !g.has(0, 0, 1)).toBe(true);
  });

  it('builds the enclosure as hollow walls', () => {
    const g = VoxelGrid.fromCells(shapeFromSpec('enclosure:4x4x3').voxels);
    expect(g.has(1, 1, 0) || g.has(2, 2, 1)).toBe(false);
    expect(Array.from(g.layerCounts())).toEqual([12, 12, 12]);
  });

  it('gives the branch two seeds, one under each leg, and two stations', () => {
    const doc = shapeFromSpec('branch');
    expect(doc.stations!.map((s) => s.id)).toEqual(['S1', 'S2']);
    expect(doc.seed).toHaveLength(6);
    // The legs meet: removing the middle of the crossbar splits it in two.
    const g = VoxelGrid.fromCells(doc.voxels);
    g.clear(5, 6, 0);
    expect(g.components().count).toBe(2);
  });

  it('refuses bad specs with one line', () => {
    const err = (s: string) => { try { shapeFromSpec(s); } catch (e) { expect(e).toBeInstanceOf(ShapeError); return (e as Error).message; } return 'accepted'; };
    expect(err('foo')).toBe('unknown shape "foo"; expected one of beam:N, plate:WxD, cube:N, enclosure:WxDxH, pyramid:N, branch, stairs:N[xW]');
    expect(err('constructor')).toMatch(/^unknown shape "constructor"/);
    expect(err('beam:0')).toBe('shape "beam:0": size "0" must be a whole number from 1 to 1024');
    expect(err('beam:2.5')).toBe('shape "beam:2.5": size "2.5" must be a whole number from 1 to 1024');
    expect(err('plate:1x2x3')).toBe('shape "plate:1x2x3": expected plate:WxD');
    expect(err('branch:3')).toBe('shape "branch" takes no sizes, got "branch:3"');
    expect(err('cube:1000')).toBe('shape "cube:1000": 1000000000 voxels exceed the limit of 2000000');
    expect(() => shapeFromSpec('cube:20', { maxVoxels: 1000 })).toThrow('8000 voxels exceed the limit of 1000');
  });
});
