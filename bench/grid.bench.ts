// Voxel grid operations on a solid 256³ grid (16.7 M cells, the largest grid the app edits).
import { VoxelGrid } from '../src/core/lattice/grid.ts';

function time(label: string, fn: () => unknown): void {
  const t0 = performance.now();
  const r = fn();
  console.log(`${label.padEnd(34)} ${(performance.now() - t0).toFixed(0).padStart(6)} ms  (${String(r)})`);
}

export default async function (): Promise<void> {
  const g = new VoxelGrid([0, 0, 0], [256, 256, 256]);
  g.bits.fill(0xffffffff);
  time('recount', () => g.recount());
  time('layer(128).count', () => g.layer(128).count);
  time('exposedFaceCount', () => g.exposedFaceCount());
  time('isConnected', () => g.isConnected());
  time('components', () => g.components().count);
  time('forEach (visit every set cell)', () => { let n = 0; g.forEach(() => { n++; }); return n; });
}
