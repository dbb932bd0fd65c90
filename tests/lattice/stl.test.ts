import { describe, expect, it } from 'vitest';
import { StlError, voxelizeStl } from '../../src/io/stl.ts';
import { asciiStl, binaryStl, boxMesh, sphereMesh, type Tri } from './stl-meshes.ts';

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
      .toBe('stl: not an STL file: text that does not start with "solid"');
    expect(err(() => voxelizeStl(new TextEncoder().encode('solid x\nendsolid x'), { cellsAlongLongest: 4 }))).toBe('stl: the mesh has 0 triangles; a closed solid needs at least 4');
    expect(err(() => voxelizeStl(cube, {}))).toMatch(/^stl: give the scale/);
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 0 }))).toMatch(/whole number ≥ 1, got 0/);
    expect(err(() => voxelizeStl(cube, { unitsPerCell: -1 }))).toMatch(/positive number, got -1/);
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 1000 }))).toBe('stl: at this scale the mesh needs 1000×1000×1000 = 1000000000 cells, over the limit of 134217728');
    expect(err(() => voxelizeStl(cube, { cellsAlongLongest: 20, maxVoxels: 100 }))).toBe('stl: the voxelized mesh exceeds the limit of 100 voxels');
  });

  it('names what is wrong and where for empty files, cut triangles, counts that lie, billions of claimed facets, NaN and infinite coordinates and flat meshes', () => {
    const err = (bytes: Uint8Array) => { try { voxelizeStl(bytes, { cellsAlongLongest: 8 }); } catch (e) { expect(e).toBeInstanceOf(StlError); return (e as Error).message; } return 'accepted'; };
    const cube = binaryStl(boxMesh([0, 0, 0], [1, 1, 1]));
    const withCount = (n: number) => { const b = cube.slice(); new DataView(b.buffer).setUint32(80, n, true); return b; };
    const withFloat = (at: number, x: number) => { const b = cube.slice(); new DataView(b.buffer).setFloat32(at, x, true); return b; };
    expect(err(new Uint8Array(0))).toBe('stl: not an STL file: 0 bytes, too short for binary (84 at least), and it does not start with "solid"');
    expect(err(cube.slice(0, 84 + 50 * 11 + 20))).toBe('stl: the binary header (byte 80) claims 12 triangles, 684 bytes, but the file has 654: 11 triangles and 20 bytes of one more (cut short, or not an STL)');
    expect(err(withCount(13))).toBe('stl: the binary header (byte 80) claims 13 triangles, 734 bytes, but the file has 684: 12 triangles (cut short, or not an STL)');
    expect(err(withCount(2 ** 32 - 1))).toBe('stl: the binary header (byte 80) claims 4294967295 triangles, 214748364834 bytes, but the file has 684: 12 triangles (cut short, or not an STL)');
    // A header that says "solid" is still read as binary when its count fits; when it lies, it is named as binary.
    const solidHeader = cube.slice(); solidHeader.set(new TextEncoder().encode('solid exported as binary'), 0);
    expect(voxelizeStl(solidHeader, { cellsAlongLongest: 2 }).doc.voxels).toHaveLength(8);
    new DataView(solidHeader.buffer).setUint32(80, 99, true);
    expect(err(solidHeader)).toMatch(/^stl: the binary header \(byte 80\) claims 99 triangles/);
    expect(err(withFloat(84 + 50 * 4 + 12 + 4 * 7, NaN))).toBe('stl: triangle 5 (byte 324): vertex 3 has a coordinate that is NaN, not a finite number');
    expect(err(withFloat(84 + 12, -Infinity))).toBe('stl: triangle 1 (byte 96): vertex 1 has a coordinate that is -Infinity, not a finite number');
    expect(err(binaryStl(boxMesh([0, 0, 0], [1, 1, 0])))).toBe('stl: no cell centre of the 8×8×1 grid is inside the mesh: is it closed, and thicker than a cell at this scale?');
    // Extents near float32's largest still give a grid of the asked size.
    expect(voxelizeStl(binaryStl(boxMesh([-3e38, -3e38, -3e38], [3e38, 3e38, 3e38])), { cellsAlongLongest: 4 }).doc.voxels).toHaveLength(64);

    const text = new TextDecoder().decode(asciiStl(boxMesh([0, 0, 0], [1, 1, 1])));
    const ascii = (t: string) => err(new TextEncoder().encode(t));
    expect(ascii(text.replace(/endsolid test$/, ''))).toBe('stl: the file ends at line 85 inside a solid, without "endsolid": cut short?');
    expect(ascii(text.slice(0, text.indexOf('endloop', 300)))).toMatch(/^stl: the file ends at line 14 inside a facet, without "endsolid": cut short\?$/);
    expect(ascii(text.replace('vertex 1.000000000e+0', 'vertex 1e400'))).toMatch(/^stl: line \d+: the coordinate "1e400" is not a finite number$/);
    expect(ascii(text.replace('    outer loop\n', ''))).toBe('stl: line 3: expected "outer", got "vertex 0.000000000e+0 0.000000000e+0...');
    expect(ascii(text.replace('    endloop\n  endfacet\n  facet', '    endloop\n  facet'))).toBe('stl: line 8: expected "endfacet", got "facet normal 0 0 0"');
    expect(ascii('solid only\n')).toBe('stl: the file ends at line 1 inside a solid, without "endsolid": cut short?');
  });

  it('refuses a soup of 50 000 random triangles, which crosses every row hundreds of times, in seconds: 100 000 ran over 5 minutes', () => {
    let state = 7;
    const r = () => { state = (Math.imul(state, 1103515245) + 12345) >>> 0; return (state / 2 ** 32) * 100; };
    const soup = Array.from({ length: 50_000 }, () => [[r(), r(), r()], [r(), r(), r()], [r(), r(), r()]] as Tri);
    const t0 = performance.now();
    expect(() => voxelizeStl(binaryStl(soup), { cellsAlongLongest: 128 })).toThrow(/^stl: the mesh crosses the grid's rows more than 32 times a row on average \(\d+ by row y \d+, z \d+\): it is not a closed surface/);
    expect(performance.now() - t0).toBeLessThan(20_000);
  }, 60_000);
});
