import { CliError } from '../errors.ts';
import type { Cell } from '../../core/plan/planfile.ts';
import type { SequenceName } from '../../core/plan/sequence.ts';
import type { BuildSpec } from '../../core/plan/spec.ts';
import { planMultiOnWorkers } from '../plan-workers.ts';
import { planProgressBar } from '../plan-progress.ts';
import { emitPlan } from './plan.ts';

/**
 * `plan --robots N` with N > 1: the multi-robot scheduler, on `o.stations` default station pads (with
 * room for every robot) or, without it, the structure's own seed and stations, or default pads when that
 * seed has no room for every robot (plan.ts's `defaultPadsOf` decides, as for one robot; the --stats
 * report's `layout` says which). A large build is
 * split among its stations (`--split on|off` forces it either way) and the regions planned on worker threads
 * (the report's `split`). Writes the plan
 * (or `--stats`, the report as JSON); a build that cannot be finished fails with the reason after the
 * partial plan has been written. On a terminal, a progress bar on stderr while it plans (plan-progress.ts).
 */
export async function planMultiCli(spec: BuildSpec, o: { robots: number; stations?: number; sequence?: SequenceName; split?: boolean; out?: string; stats?: boolean; supports?: Cell[]; maxMs?: number }): Promise<void> {
  let result;
  const bar = planProgressBar(`${spec.target.length} voxels, ${o.robots} robots:`);
  try { result = await planMultiOnWorkers(spec, { robots: o.robots, stations: o.stations, sequence: o.sequence, split: o.split, padsWhenSeedTooSmall: true, maxMs: o.maxMs, onProgress: bar?.hook }); } catch (e) {
    if (e instanceof RangeError) throw new CliError(`plan: ${e.message}`);
    throw e;
  } finally { bar?.stop(); }
  await emitPlan(result, o);
  if (result.report.status !== 'complete') throw new CliError(`plan: ${result.report.status}: ${result.report.reason}`);
}
