// Splitting a build among its stations (split.ts): per region, the partition's work estimate against
// what the region cost, to see whether the regions come out balanced. The regions are planned
// in-process one after another (the same plans as on worker threads), so each region's CPU time is its
// own. SPLIT_BENCH_SIZES (default 25), SPLIT_BENCH_ROBOTS (default 8,16), SPLIT_BENCH_STATIONS (default
// 2,3,4), SPLIT_BENCH_MAX_S (budget per build, default 600).
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { finishMulti, planRegion, prepareMulti } from '../src/core/plan/multi/plan.ts';
import { manhattan } from '../src/core/plan/spec.ts';

const list = (v: string | undefined, d: number[]) => (v ? v.split(',').map(Number) : d);

export default async function (): Promise<void> {
  const sizes = list(process.env.SPLIT_BENCH_SIZES, [25]);
  const robotCounts = list(process.env.SPLIT_BENCH_ROBOTS, [8, 16]);
  const stationCounts = list(process.env.SPLIT_BENCH_STATIONS, [2, 3, 4]);
  const maxMs = 1000 * Number(process.env.SPLIT_BENCH_MAX_S ?? 600);
  for (const size of sizes) {
    const doc = shapeFromSpec(`cube:${size}`, { maxVoxels: 1_000_000 });
    for (const robots of robotCounts) for (const stations of stationCounts) {
      const setup = prepareMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, maxMs, split: true });
      if (!setup.jobs) { console.log(`${size}³ ${robots}×${stations}: not split: ${setup.split}`); continue; }
      console.log(`${size}³ ${robots}×${stations}: ${setup.jobs[0].partition.kind}`);
      console.log('  region robots voxels  walk/robot  estimate  makespan_h  s/voxel  cpu_s   searches  expansions  status');
      const results = setup.jobs.map((job) => {
        const c0 = process.cpuUsage();
        const r = planRegion(job, setup.endMs - setup.now(), setup.now);
        const c = process.cpuUsage(c0), cpu = (c.user + c.system) / 1e6;
        const supply = job.stations[0].supply;
        const walk = job.target.reduce((a, v) => a + 2 * manhattan(v, supply) + 2, 0) / job.robots.length;
        console.log(`  ${job.stations[0].id.padEnd(6)}${String(job.robots.length).padStart(7)}${String(job.target.length).padStart(7)}${walk.toFixed(0).padStart(12)}` +
          `${job.work.toFixed(0).padStart(10)}${(r.makespanS / 3600).toFixed(1).padStart(12)}${(r.makespanS / job.target.length).toFixed(1).padStart(9)}` +
          `${cpu.toFixed(1).padStart(7)}${String(r.searches).padStart(11)}${String(r.expansions).padStart(12)}  ${r.status}`);
        return r;
      });
      const { report: p } = finishMulti(setup, results);
      console.log(`  whole: ${p.status}, makespan ${(p.makespan_s / 3600).toFixed(1)} h, ${p.ratio_to_lower_bound.toFixed(2)}× the bound`);
    }
  }
}
