import { describe, expect, it } from 'vitest';
import { walkRay } from '../../src/app/viewer/raywalk.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';

const solidSet = (cells: Vec3[]) => {
  const s = new Set(cells.map((c) => c.join()));
  return (x: number, y: number, z: number) => s.has(`${x},${y},${z}`);
};

describe('walkRay', () => {
  it('hits the top face of a voxel seen from above and reports the +z normal', () => {
    const hit = walkRay([0.2, 0.1, 10], [0, 0, -1], solidSet([[0, 0, 0], [0, 0, 1]]), [0, 0, 0], [0, 0, 1], true);
    expect(hit).toMatchObject({ kind: 'voxel', cell: [0, 0, 1], normal: [0, 0, 1] });
    expect(hit!.t).toBeCloseTo(8.5);
  });

  it('reports the side face a slanted ray enters through', () => {
    const hit = walkRay([-5, 0.1, 0.2], [1, 0.01, 0], solidSet([[2, 0, 0]]), [2, 0, 0], [2, 0, 0], true);
    expect(hit).toMatchObject({ kind: 'voxel', cell: [2, 0, 0], normal: [-1, 0, 0] });
  });

  it('lands on the table in layer 0 when no voxel is in the way', () => {
    const hit = walkRay([3.3, -1.2, 5], [0, 0, -1], solidSet([[0, 0, 0]]), [0, 0, 0], [0, 0, 0], true);
    expect(hit).toMatchObject({ kind: 'table', cell: [3, -1, 0], normal: [0, 0, 1] });
  });

  it('misses when the ray points away and there is no table', () => {
    expect(walkRay([0, 0, 5], [0, 0, 1], solidSet([[0, 0, 0]]), [0, 0, 0], [0, 0, 0], false)).toBeNull();
    expect(walkRay([0, 0, 5], [1, 0, 0], solidSet([[0, 0, 0]]), [0, 0, 0], [0, 0, 0], true)).toBeNull();
  });

  // Its speed is measured in bench/app.bench.ts; a timing assertion here would flake on a loaded machine.
  it('finds the nearest of many voxels along a diagonal through a 50³ box', () => {
    const solid = (x: number, y: number, z: number) => x >= 0 && y >= 0 && z >= 0 && x < 50 && y < 50 && z < 50 && x + y + z > 120;
    const hit = walkRay([-10, -10, -10], [1, 1, 1], solid, [0, 0, 0], [49, 49, 49], false);
    expect(hit!.kind).toBe('voxel');
    const c = hit!.cell;
    expect(c[0] + c[1] + c[2]).toBeGreaterThan(120);
    expect(c[0] + c[1] + c[2]).toBeLessThan(124);
  });
});
