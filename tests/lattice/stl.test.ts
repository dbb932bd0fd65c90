import { describe, expect, it } from 'vitest';
import { StlError, voxelizeStl } from '../../src/io/stl.ts';

type V = [number, number, number];
type Tri = [V, V, V];

/** The 12 triangles of an axis-aligned box, wound outwards. */
function boxMesh(min: V, max: V): Tri[] {
  const c = (i: number): V => [i & 1 ? max[0] : min[0], i & 2 ? max[1] : min[1], i & 4 ? max[2] : min[2]];
  const quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
  return quads.flatMap(([a, b, cc, d]) => [[c(a), c(b), c(cc)], [c(a), c(cc), c(d)]] as Tri[]);
}

/** A UV sphere of radius r at the centre, with `n` segments around and n/2 rings. */
function sphereMesh(r: number, centre: V, n: number): Tri[] {
  const p = (i: number, j: number): V => {
    const th = (Math.PI * j) / (n / 2), ph = (2 * Math.PI * i) / n;
    return [centre[0] + r * Math.sin(th) * Math.cos(ph), centre[1] + r * Math.sin(th) * Math.sin(ph), centre[2] + r * Math.cos(th)];
  };
  const out: Tri[] = [];
  for (let j = 0; j < n / 2; j++) for (let i = 0; i < n; i++) {
    const a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
    if (j > 0) out.push([a, c, b]);
    if (j < n / 2 - 1) out.push([a, d, c]);
  }
  return out;
}

function binaryStl(tris: Tri[]): Uint8Array {
  const b = new Uint8Array(84 + 50 * tris.length), v = new DataView(b.buffer);
  b.set(new TextEncoder().encode('binary test mesh'), 0);
  v.setUint32(80, tris.length, true);
  tris.forEach((t, i) => {
    const o = 84 + 50 * i + 12;
    t.forEach((p, k) => p.forEach((x, a) => v.setFloat32(o + 12 * k + 4 * a, x, true)));
  });
  return b;
}

function asciiStl(tris: Tri[]): Uint8Array {
  const lines = ['solid test'];
  for (const t of tris) {
    lines.push('  facet normal 0 0 0', '    outer loop');
    for (const p of t) lines.push(`      vertex ${p.map((x) => x.toExponential(9)).join(' ')}`);
    lines.push('    endloop', '  endfacet');
  }
  lines.push('endsolid test');
  return new TextEncoder().encode(lines.join('\n'));
}

describe('STL import (voxelized onto the lattice)', () => {
  it('fills a 10-unit cube at 10 cells along its longest side with exactly 10³ voxels, from binary and ASCII alike', () => {
    const tris = boxMesh([5, -3, 2], [15, 7, 12]);
    const bin = voxelizeStl(binaryStl(tris), { cellsAlongLongest: 10 });
    const asc = voxelizeStl(asciiStl(tris), { cellsAlongLongest: 10 });
    expect(bin.triangles).toBe(12);
    expect(bin.size).toEqual([10, 10, 10]);
    expect(bin.doc.voxels).toHaveLength(1000);
    expect(asc.doc.voxels).toEqual(bin.doc.voxels);
    // It stands on the table with its corner at the origin.
    expect(Math.min(...bin.doc.voxels.map((c) => c[2]))).toBe(0);
    expect(bin.doc.voxels[0]).toEqual([0, 0, 0]);
  });

  it('scales by mesh units per cell too, and keeps a box of 20×10×5 units in proportion', () => {
    const r = voxelizeStl(binaryStl(boxMesh([0, 0, 0], [20, 10, 5])), { unitsPerCell: 2.5 });
    expect(r.size).toEqual([8, 4, 2]);
    expect(r.doc.voxels).toHaveLength(64);
  });

  it('voxelizes a sphere-ish mesh of radius 10 cells close to its volume, the same from binary and ASCII', () => {
    const tris = sphereMesh(50, [0, 0, 0], 48);
    const bin = voxelizeStl(binaryStl(tris), { unitsPerCell: 5 });
    const asc = voxelizeStl(asciiStl(tris), { unitsPerCell: 5 });
    expect(asc.doc.voxels).toEqual(bin.doc.voxels);
    const ideal = (4 / 3) * Math.PI * 10 ** 3;
    expect(Math.abs(bin.doc.voxels.length - ideal) / ideal).toBeLessThan(0.03);
    // Symmetric: mirror every voxel through the centre of the 20³ grid and it is still there.
    const set = new Set(bin.doc.voxels.map((c) => c.join(',')));
    for (const [x, y, z] of bin.doc.voxels) expect(set.has([19 - x, 19 - y, 19 - z].join(','))).toBe(true);
  });

  it('leaves a hollow box hollow (two nested shells, parity counts both)', () => {
    const outer = boxMesh([0, 0, 0], [10, 10, 10]);
    const inner = boxMesh([3, 3, 3], [7, 7, 7]).map(([a, b, c]) => [a, c, b] as Tri); // inward facing
    const r = voxelizeStl(binaryStl([...outer, ...inner]), { cellsAlongLongest: 10 });
    expect(r.doc.voxels).toHaveLength(1000 - 64);
    expect(r.doc.voxels.some(([x, y, z]) => x === 5 && y === 5 && z === 5)).toBe(false);
  });

  it('refuses bad files, a bad scale and grids over the limit with one line', () => {
    const cube = binaryStl(boxMesh([0, 0, 0], [1, 1, 1]));
    const err = (fn: () => unknown) => { try { fn(); } catch (e) { expect(e).toBeInstanceOf(StlError); return (e as Error).message; } return 'accepted'; };
    expect(err(() => voxelizeStl(new TextEncoder().encode('hello world, not a mesh at all, but long enough to have a header of eighty-four bytes'), { cellsAlongLongest: 4 })))
      .toMatch(/^stl: not an STL file \(binary size \d+ does not match its triangle count/);
    expect(err(() => voxelizeStl(new TextEncoder().encode('solid x\nendsolid x'), { cellsAlongLongest: 4 }))).toBe('stl: the mesh has 0 triangles; a closed solid needs at least 4');
    expect(err(() => voxelizeStl(cube, {}))).toMatch(/^stl: give the scale/);
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 0 }))).toMatch(/whole number ≥ 1, got 0/);
    expect(err(() => voxelizeStl(cube, { unitsPerCell: -1 }))).toMatch(/positive number, got -1/);
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 1000 }))).toBe('stl: at this scale the mesh needs 1000×1000×1000 = 1000000000 cells, over the limit of 134217728');
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 20, maxVoxels: 100 }))).toBe('stl: the voxelized mesh exceeds the limit of 100 voxels');
  });
});
