// The small shapes of small-shapes.bench.ts with one robot at one default station (the multi-robot
// default pad, as `plan --shape S --stations 1`): the single-robot planner (simulateSingle) beside the
// multi-robot planner with one robot. Per shape: status (ok / stuck / unbuildable, with voxels placed),
// makespan over the lower bound, the modes the plan needed, CPU time. Every plan of both planners is
// verified (one that stopped short may break rule 6 only); a line per plan that does not verify.
// SINGLE_BENCH_SHAPES (default: those of small-shapes.bench.ts), SINGLE_BENCH_MULTI=0 to leave out the
// multi-robot column.
import { shapeFromSpec } from '../src/core/lattice/shapes.ts';
import { defaultLayout } from '../src/core/plan/multi/layout.ts';
import { planMulti } from '../src/core/plan/multi/plan.ts';
import { simulateSingle } from '../src/core/plan/simulate.ts';
import { planFaults, SHAPES } from './small-shapes.bench.ts';

const cpuMs = (c0: NodeJS.CpuUsage): number => { const d = process.cpuUsage(c0); return Math.round((d.user + d.system) / 1000); };

export default async function (): Promise<void> {
  const shapes = process.env.SINGLE_BENCH_SHAPES?.split(',') ?? SHAPES;
  const multi = process.env.SINGLE_BENCH_MULTI !== '0';
  console.log(`| shape | single robot | ratio | modes | CPU ms |${multi ? ' multi planner, 1 robot | ratio |' : ''}`);
  console.log(`| --- | --- | --- | --- | --- |${multi ? ' --- | --- |' : ''}`);
  const counts: Record<string, number> = {};
  const faults: string[] = [];
  const check = (shape: string, planner: string, faultLines: string[]): void => {
    if (faultLines.length > 0) faults.push(`${shape}, ${planner}: the plan does not verify (${faultLines.length} problems): ${faultLines[0]}`);
  };
  for (const shape of shapes) {
    const doc = shapeFromSpec(shape);
    const { seed, stations } = defaultLayout(doc.voxels, 1, 1);
    const spec = { pitch_mm: doc.pitch_mm, gravity: true, target: doc.voxels, seed, stations };
    const c0 = process.cpuUsage();
    const r = simulateSingle(spec);
    const ms = cpuMs(c0);
    check(shape, 'single robot', planFaults(r.header, r.log, r.status === 'ok'));
    counts[r.status] = (counts[r.status] ?? 0) + 1;
    const modes = [r.report.lookahead && 'lookahead', r.report.farthest_first && 'farthest-first'].filter(Boolean).join(', ') || '–';
    let row = `| ${shape} | ${r.status} ${r.report.placed}/${r.report.voxels} | ${r.status === 'ok' ? r.report.ratio_to_lower_bound.toFixed(3) : '–'} | ${modes} | ${ms} |`;
    if (multi) {
      const p = planMulti({ ...spec, seed: [], stations: [] }, { robots: 1, stations: 1 });
      const complete = p.report.status === 'complete';
      check(shape, 'multi planner', planFaults(p.header, p.log, complete));
      row += ` ${p.report.status} ${p.report.placed}/${p.report.voxels} | ${complete ? p.report.ratio_to_lower_bound.toFixed(3) : '–'} |`;
    }
    console.log(row);
  }
  console.log(`\nsingle robot: ${Object.entries(counts).map(([k, n]) => `${n} ${k}`).join(', ')} of ${shapes.length}`);
  for (const f of faults) console.log(`FAIL ${f}`);
  console.log(`${faults.length} of ${(multi ? 2 : 1) * shapes.length} plans do not verify.`);
}
