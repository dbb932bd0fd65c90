// F-rep evaluation of a 256³ grid (16.7 M cells) with and without the interval octree.
import { compileFrepText, voxelizeFrep, type FrepVoxelizeStats } from '../src/core/lattice/frep/index.ts';
import type { Bounds } from '../src/core/lattice/grid.ts';

const BOUNDS: Bounds = { min: [-128, -128, -128], max: [127, 127, 127] };
const CASES = [
  ['sphere minus box', 'difference(sphere(100), box(60, 60, 60))'],
  ['torus union', 'union(torus(80, 20), rotate(90, 0, 0, torus(80, 20)))'],
  ['contract sphere (sqrt form)', 'sqrt(x^2+y^2+z^2)-100'],
] as const;

function median(xs: number[]): number {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.floor(s.length / 2)];
}

export default async function (): Promise<void> {
  console.log('case                         cells        octree ms   brute ms   ratio   point evals (octree)   same grid');
  for (const [name, text] of CASES) {
    const p = compileFrepText(text);
    const oct: number[] = [], brute: number[] = [];
    let stats: FrepVoxelizeStats = { intervalEvals: 0, fullBlocks: 0, emptyBlocks: 0, pointEvals: 0 };
    let a, b;
    for (let r = 0; r < 3; r++) {
      stats = { intervalEvals: 0, fullBlocks: 0, emptyBlocks: 0, pointEvals: 0 };
      let t0 = performance.now();
      a = voxelizeFrep(p, BOUNDS, {}, stats);
      oct.push(performance.now() - t0);
      t0 = performance.now();
      b = voxelizeFrep(p, BOUNDS, { octree: false });
      brute.push(performance.now() - t0);
    }
    const same = a!.count === b!.count && a!.bits.every((w, i) => w === b!.bits[i]);
    const mo = median(oct), mb = median(brute);
    console.log(`${name.padEnd(28)} ${String(a!.count).padStart(9)} ${mo.toFixed(0).padStart(12)} ${mb.toFixed(0).padStart(10)} ${(mb / mo).toFixed(1).padStart(6)}×` +
      `   ${String(stats.pointEvals).padStart(10)} (${((100 * stats.pointEvals) / a!.size).toFixed(1)}%)      ${same}`);
  }
}
