import { execFile } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { parseStructureJson } from '../../src/core/lattice/structure-file.ts';
import { readVox, structureFromVox } from '../../src/core/lattice/vox.ts';

interface Run { code: number; stdout: string; stderr: string }
function cli(...args: string[]): Promise<Run> {
  return new Promise((resolve) => {
    execFile('node', ['bin/latticework.js', ...args], { timeout: 30_000 }, (err, stdout, stderr) => {
      resolve({ code: err ? (typeof err.code === 'number' ? err.code : 1) : 0, stdout, stderr });
    });
  });
}

const dir = mkdtempSync(join(tmpdir(), 'lw-shape-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('latticework shape (spawned CLI)', () => {
  it('prints a preset as a structure file on stdout and an f-rep sphere over --bounds', async () => {
    const [beam, sphere] = await Promise.all([
      cli('shape', 'beam:6'),
      cli('shape', 'frep:sqrt(x^2+y^2+z^2)-8', '--bounds', '-10,-10,-10,10,10,10'),
    ]);
    expect(beam.code).toBe(0);
    expect(parseStructureJson(beam.stdout).stations).toEqual([{ id: 'S1', supply: [-4, 0, 0] }]);
    expect(sphere.code).toBe(0);
    const voxels = parseStructureJson(sphere.stdout).voxels;
    let n = 0;
    for (let k = -8; k <= 8; k++) for (let j = -8; j <= 8; j++) for (let i = -8; i <= 8; i++) if (i * i + j * j + k * k <= 64) n++;
    expect(voxels).toHaveLength(n);
  });

  it('converts a real .vox file to .json and back to .vox by the --out extension', async () => {
    const json = join(dir, 'knight.json'), vox = join(dir, 'knight.vox');
    const a = await cli('shape', 'tests/fixtures/vox/chr_knight.vox', '--out', json);
    expect(a.code).toBe(0);
    expect(a.stderr).toBe(`shape: wrote 398 voxels to ${json}\n`);
    const b = await cli('shape', json, '--out', vox);
    expect(b.code).toBe(0);
    const doc = parseStructureJson(readFileSync(json, 'utf8'));
    expect(structureFromVox(readVox(new Uint8Array(readFileSync(vox))))).toEqual(doc);
  });

  it('voxelizes an .stl at --scale N cells along its longest side', async () => {
    // A binary STL of the unit cube, 12 triangles.
    const c = (i: number) => [i & 1, (i >> 1) & 1, (i >> 2) & 1];
    const quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    const tris = quads.flatMap(([a, b, cc, d]) => [[a, b, cc], [a, cc, d]]);
    const buf = Buffer.alloc(84 + 50 * tris.length);
    buf.writeUInt32LE(tris.length, 80);
    tris.forEach((t, i) => t.forEach((v, k) => c(v).forEach((x, a) => buf.writeFloatLE(x, 84 + 50 * i + 12 + 12 * k + 4 * a))));
    const stl = join(dir, 'cube.stl');
    writeFileSync(stl, buf);
    const [ok, noScale] = await Promise.all([cli('shape', stl, '--scale', '4'), cli('shape', stl)]);
    expect(ok.code).toBe(0);
    expect(parseStructureJson(ok.stdout).voxels).toHaveLength(64);
    expect(noScale.code).toBe(2);
    expect(noScale.stderr).toBe('latticework: shape: an .stl needs --scale (N cells along the longest side, or Nmm mesh units per cell)\n');
  });

  it('fails bad input with one line and exit 1, and bad usage with exit 2', async () => {
    const [frep, usage, missing] = await Promise.all([
      cli('shape', 'frep:x + 2*foo', '--bounds', '0,0,0,1,1,1'),
      cli('shape', 'beam:3', '--out', join(dir, 'x.txt')),
      cli('shape', join(dir, 'missing.json')),
    ]);
    expect(frep).toMatchObject({ code: 1, stdout: '', stderr: 'latticework: shape: f-rep: unknown name "foo" at column 7\n' });
    expect(usage.code).toBe(2);
    expect(usage.stderr).toMatch(/^latticework: shape: --out .*x\.txt: expected a \.json or \.vox file name\n$/);
    expect(missing.code).toBe(1);
    expect(missing.stderr.trim().split('\n')).toHaveLength(1);
    expect(missing.stderr).toMatch(/missing\.json: no such file/);
  });
});
