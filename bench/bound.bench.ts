// The lower bound (plan/bounds.ts) on solid cubes with the default seed and station: time of its pose
// searches (two for bound_s, three more for the column bound) and the per-voxel minima, per pose reached (the machine-independent figure), and the
// bound itself. `npm run bench bound`. Quote the load average printed with it: machines here are shared.
import { loadavg } from 'node:os';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { lowerBound } from '../src/core/plan/bounds.ts';

export default async function (): Promise<void> {
  console.log(`load average ${loadavg().map((l) => l.toFixed(2)).join(' ')}`);
  console.log('side   voxels     poses   wall_ms    cpu_ms  ns/pose(cpu)  bound_h(1 robot)  bound_h(4 robots)  column_h(1)  column_h(4)');
  for (const n of [10, 25, 50]) {
    const doc = shapeFromSpec(`cube:${n}`);
    const input = { target: doc.voxels, seed: doc.seed!, supplies: doc.stations!.map((s) => s.supply), gravity: true, moveS: 10, pickS: 10, placeS: 10 };
    const t0 = performance.now(), c0 = process.cpuUsage();
    const b1 = lowerBound({ ...input, robots: 1 });
    const c = process.cpuUsage(c0), wall = performance.now() - t0, cpu = (c.user + c.system) / 1000;
    const b4 = lowerBound({ ...input, robots: 4 });
    console.log([
      String(n).padStart(4), String(doc.voxels.length).padStart(8), String(b1.poses).padStart(9), wall.toFixed(0).padStart(9),
      cpu.toFixed(0).padStart(9), (cpu * 1e6 / b1.poses).toFixed(0).padStart(13),
      (b1.bound_s / 3600).toFixed(1).padStart(17), (b4.bound_s / 3600).toFixed(1).padStart(18),
      (b1.column_s / 3600).toFixed(1).padStart(12), (b4.column_s / 3600).toFixed(1).padStart(11),
    ].join(' '));
  }
}
