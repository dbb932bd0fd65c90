// Cost of the planners' progress hook (src/core/plan/progress.ts). Planning time on a loaded machine
// varies by more than the 1 % the hook may cost, so the cost is measured directly: ns per placement
// and per path search counted (one clock read and a compare each) and per report passed to a hook
// (here the text the CLI and the app show), times the placements, searches and reports of real plans,
// over their planning CPU time. The same
// plans with and without a hook are timed too (CPU, alternated) as a check that nothing else changed.
import { loadavg } from 'node:os';
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { defaultLayout } from '../src/core/plan/multi/layout.ts';
import { planMulti } from '../src/core/plan/multi/plan.ts';
import { progressText, ProgressMeter, type PlanProgress } from '../src/core/plan/progress.ts';
import { simulateSingle } from '../src/core/plan/simulate.ts';
import type { BuildSpec } from '../src/core/plan/spec.ts';

const cpuMs = (f: () => void): number => { const c = process.cpuUsage(); f(); const d = process.cpuUsage(c); return (d.user + d.system) / 1000; };

/** ns per call of `meter.placed` and of `meter.searched` without a report due, and per report made (hook included). */
function perCall(): { placedNs: number; searchedNs: number; reportNs: number } {
  let sink = 0;
  const hook = (p: PlanProgress) => { sink += progressText(p).length; };
  const n = 2_000_000;
  const quiet = new ProgressMeter(hook, n);
  quiet.expect(n); quiet.begin('stepped', n);
  let t0 = performance.now();
  for (let i = 1; i <= n; i++) quiet.placed(i);
  const placedNs = ((performance.now() - t0) * 1e6) / n;
  t0 = performance.now();
  for (let i = 1; i <= n; i++) quiet.searched(i & 255);
  const searchedNs = ((performance.now() - t0) * 1e6) / n;
  const loud = new ProgressMeter(hook, n, () => performance.now(), 0);
  loud.expect(n); loud.begin('stepped', n);
  const m = 200_000;
  t0 = performance.now();
  for (let i = 1; i <= m; i++) loud.placed(i);
  if (sink < 0) console.log(sink);
  return { placedNs, searchedNs, reportNs: ((performance.now() - t0) * 1e6) / m };
}

export default async function bench(): Promise<void> {
  const { placedNs, searchedNs, reportNs } = perCall();
  console.log(`meter.placed: ${placedNs.toFixed(0)} ns and meter.searched: ${searchedNs.toFixed(0)} ns a call with no report due; ${reportNs.toFixed(0)} ns a report (progressText as the hook); load ${loadavg()[0].toFixed(1)}`);
  const target = shapeFromSpec('cube:10').voxels;
  const lay = defaultLayout(target, 1, 1);
  const single: BuildSpec = { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations };
  const whole: BuildSpec = { pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] };
  const cases: [string, (hook?: (p: PlanProgress) => void) => number, number][] = [
    ['10³, 1 robot', (hook) => simulateSingle(single, { onProgress: hook }).header.stats.makespan_s, 7],
    ['10³, 4 robots, 4 stations', (hook) => planMulti(whole, { robots: 4, stations: 4, onProgress: hook }).report.makespan_s, 2],
  ];
  console.log('| plan | reports | placements ≤ | searches | hook cost (ms) | planning CPU, fastest with / without hook (ms) | hook share | same plan |');
  console.log('| --- | --- | --- | --- | --- | --- | --- | --- |');
  for (const [name, run, reps] of cases) {
    const withHook: number[] = [], without: number[] = [];
    let reports = 0, placements = 0, searches = 0, same = true;
    for (let k = 0; k < Math.min(3, reps); k++) run(); // warm-up (JIT), not counted
    for (let k = 0; k < reps; k++) {
      let seen: PlanProgress | null = null;
      reports = 0;
      let a = 0, b = 0;
      // Alternated, so neither side always runs first.
      const hooked = () => withHook.push(cpuMs(() => { a = run((p) => { reports++; seen = p; progressText(p); }); }));
      const plain = () => without.push(cpuMs(() => { b = run(); }));
      if (k % 2) { plain(); hooked(); } else { hooked(); plain(); }
      same &&= a === b;
      placements = (seen as PlanProgress | null)?.total ?? 0;
      // The bound's batches (one a FLOOD_BATCH poses) are a few calls: counted as searches, an overestimate.
      searches = (seen as PlanProgress | null)?.searches ?? 0;
    }
    // The fastest run of each: the least disturbed by the machine's other load.
    const fastest = (xs: number[]) => Math.min(...xs);
    const cost = (placements * placedNs + searches * searchedNs + reports * reportNs) / 1e6;
    console.log(`| ${name} | ${reports} | ${placements} | ${searches} | ${cost.toFixed(3)} | ${fastest(withHook).toFixed(0)} / ${fastest(without).toFixed(0)} | ${((100 * cost) / fastest(withHook)).toFixed(4)} % | ${same ? 'yes' : 'NO'} |`);
  }
  console.log(`load average after: ${loadavg()[0].toFixed(1)}`);
}
