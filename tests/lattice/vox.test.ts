import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { VOXLoader } from 'three/examples/jsm/loaders/VOXLoader.js';
import {
  STRUCTURE_CHUNK, SUPPORT_COLOUR_INDEX, VOXEL_COLOUR_INDEX, VoxError, readVox, structureFromVox, voxCells, voxFromStructure, writeVox, type VoxFile,
} from '../../src/core/lattice/vox.ts';
import { parseStructureJson, type StructureDoc } from '../../src/core/lattice/structure-file.ts';

const DIR = 'tests/fixtures/vox';
const REAL: [string, [number, number, number], number][] = [
  ['chr_knight.vox', [20, 21, 20], 398],
  ['chr_cat.vox', [20, 20, 20], 563],
  ['ff1.vox', [27, 27, 27], 1728],
];
const load = (name: string) => new Uint8Array(readFileSync(`${DIR}/${name}`));

function errorOf(bytes: Uint8Array, opts = {}): string {
  try { readVox(bytes, opts); } catch (e) {
    expect(e).toBeInstanceOf(VoxError);
    expect((e as Error).message).not.toContain('\n');
    return (e as Error).message;
  }
  throw new Error('expected the file to be refused');
}

describe('.vox reader and writer', () => {
  it.each(REAL)('reads %s with the size and voxel count its README gives', (name, size, count) => {
    const f = readVox(load(name));
    expect(f.models).toHaveLength(1);
    expect(f.models[0].size).toEqual(size);
    expect(voxCells(f.models[0])).toHaveLength(count);
    const doc = structureFromVox(f);
    expect(doc.voxels).toHaveLength(count);
  });

  it.each(REAL)('agrees with three.js VOXLoader on %s (size, every voxel and the palette)', (name) => {
    const bytes = load(name);
    const three = new VOXLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer);
    const ours = readVox(bytes);
    expect(three.chunks).toHaveLength(ours.models.length);
    const t = three.chunks[0] as { size: { x: number; y: number; z: number }; data: Uint8Array; palette: number[] };
    expect([t.size.x, t.size.y, t.size.z]).toEqual(ours.models[0].size);
    expect(Array.from(t.data)).toEqual(Array.from(ours.models[0].xyzi));
    // three shifts the palette by one (its entry 0 is "empty"); ours keeps the 256 stored entries.
    if (ours.palette) expect(t.palette.slice(1)).toEqual(Array.from(ours.palette));
  });

  it.each(REAL)('writes %s back byte for byte', (name) => {
    const bytes = load(name);
    expect(Buffer.from(writeVox(readVox(bytes))).equals(Buffer.from(bytes))).toBe(true);
  });

  it('round-trips a structure exactly, including negative cells, seed, stations, supports and pitch', () => {
    const doc: StructureDoc = parseStructureJson(JSON.stringify({
      format: 'latticework/structure', version: 1, pitch_mm: 75,
      voxels: [[0, 0, 0], [1, 0, 0], [1, 0, 1], [-2, 5, 3]],
      seed: [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]],
      stations: [{ id: 'S1', supply: [-4, 0, 0] }],
      supports: [[-2, 5, 3], [1, 0, 0]],
    }));
    const bytes = writeVox(voxFromStructure(doc));
    const back = structureFromVox(readVox(bytes));
    expect(back).toEqual(doc);
    // And three.js reads what we write: the supports (voxels 1 and 3, in the model's order) in their colour.
    const three = new VOXLoader().parse(bytes.buffer as ArrayBuffer);
    expect(three.chunks[0].size).toEqual({ x: 4, y: 6, z: 4 });
    expect(three.chunks[0].data.length).toBe(16);
    expect([3, 7, 11, 15].map((i) => three.chunks[0].data[i])).toEqual([VOXEL_COLOUR_INDEX, SUPPORT_COLOUR_INDEX, VOXEL_COLOUR_INDEX, SUPPORT_COLOUR_INDEX]);
  });

  it('writes several models with a PACK chunk and reads them back', () => {
    const file: VoxFile = {
      version: 200, palette: null, chunks: [],
      models: [{ size: [2, 1, 1], xyzi: Uint8Array.from([0, 0, 0, 1, 1, 0, 0, 2]) }, { size: [1, 1, 3], xyzi: Uint8Array.from([0, 0, 2, 9]) }],
    };
    const back = readVox(writeVox(file));
    expect(back.version).toBe(200);
    expect(back.chunks[0]).toEqual({ id: 'PACK' });
    expect(back.models).toEqual(file.models);
    expect(() => structureFromVox(back)).toThrow('vox: file holds 2 models; only a single model converts to a structure');
  });

  it('refuses a structure too wide for .vox and duplicate voxels in a file', () => {
    expect(() => voxFromStructure({ pitch_mm: 1, voxels: [[0, 0, 0], [300, 0, 0]] })).toThrow(/spans 301×1×1 cells/);
    const dup = writeVox({ version: 150, palette: null, chunks: [], models: [{ size: [1, 1, 1], xyzi: Uint8Array.from([0, 0, 0, 1, 0, 0, 0, 1]) }] });
    expect(() => structureFromVox(readVox(dup))).toThrow('vox: voxels[1]: duplicate cell [0,0,0] (also voxels[0])');
  });

  it('refuses malformed files with one line naming the byte offset', () => {
    const good = load('chr_cat.vox');
    expect(errorOf(new TextEncoder().encode('{"format":1}'))).toBe('vox: not a MagicaVoxel file (no "VOX " magic at byte 0)');
    const v = good.slice(); new DataView(v.buffer).setInt32(4, 7, true);
    expect(errorOf(v)).toBe('vox: unsupported version 7 at byte 4 (reads 150 and 200)');
    expect(errorOf(good.slice(0, 100))).toMatch(/^vox: chunk "MAIN" at byte 8 claims 0 \+ 2292 bytes, past the end/);
    const big = good.slice(); new DataView(big.buffer).setUint32(20 + 24 + 12, 1e9, true); // XYZI count
    expect(errorOf(big, { maxVoxels: 1000 })).toBe('vox: 1000000000 voxels exceed the limit of 1000 (XYZI chunk at byte 44)');
    expect(errorOf(big)).toMatch(/^vox: 1000000000 voxels exceed the limit of 2000000/);
    const out = good.slice(); out[44 + 16] = 200; // first voxel's x beyond the size
    expect(errorOf(out)).toMatch(/^vox: voxel 0 \[200,.*outside the model size 20×20×20$/);
    const bad = writeVox({ version: 150, palette: null, models: [{ size: [1, 1, 1], xyzi: new Uint8Array(0) }],
      chunks: [{ id: 'MODEL', model: 0 }, { id: STRUCTURE_CHUNK, content: new TextEncoder().encode('{'), children: new Uint8Array(0) }] });
    expect(() => structureFromVox(readVox(bad))).toThrow(`vox: ${STRUCTURE_CHUNK} chunk is not JSON`);
    const meta = (m: object) => writeVox({ version: 150, palette: null, models: [{ size: [1, 1, 1], xyzi: Uint8Array.from([0, 0, 0, 1]) }],
      chunks: [{ id: 'MODEL', model: 0 }, { id: STRUCTURE_CHUNK, content: new TextEncoder().encode(JSON.stringify(m)), children: new Uint8Array(0) }] });
    expect(() => structureFromVox(readVox(meta({ origin: [0, 0, 0], supports: [[0, 0, 1]] })))).toThrow('vox: supports[0]: cell [0,0,1] is not one of the voxels');
    expect(() => structureFromVox(readVox(meta({ origin: [0, 0, 0], supports: 'all' })))).toThrow(/^vox: supports: expected an array of cells/);
  });
});
