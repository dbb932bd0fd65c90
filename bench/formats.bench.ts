// Structure file and .vox throughput: a 2,000,000-voxel structure (the default limit) and a 256³-box .vox.
import { parseStructureJson, stringifyStructure, type StructureDoc } from '../src/core/lattice/structure-file.ts';
import { readVox, structureFromVox, voxFromStructure, writeVox } from '../src/core/lattice/vox.ts';
import type { Vec3 } from '../src/core/lattice/faces.ts';

function time<T>(label: string, fn: () => T): T {
  const t0 = performance.now();
  const r = fn();
  console.log(`${label.padEnd(40)} ${(performance.now() - t0).toFixed(0).padStart(6)} ms`);
  return r;
}

export default async function (): Promise<void> {
  const voxels: Vec3[] = [];
  for (let i = 0; i < 2_000_000; i++) voxels.push([i % 250, Math.floor(i / 250) % 100, Math.floor(i / 25_000)]);
  const doc: StructureDoc = { pitch_mm: 101.6, voxels };
  const text = time('stringify 2 M voxels', () => stringifyStructure(doc));
  console.log(`${''.padEnd(40)} ${(text.length / 2 ** 20).toFixed(0).padStart(6)} MiB`);
  time('parse + validate 2 M voxels', () => parseStructureJson(text));
  const small: StructureDoc = { pitch_mm: 101.6, voxels: voxels.filter((c) => c[0] < 200 && c[2] < 80) };
  const bytes = time(`vox write ${small.voxels.length} voxels`, () => writeVox(voxFromStructure(small)));
  time(`vox read + convert ${small.voxels.length} voxels`, () => structureFromVox(readVox(bytes)));
}
