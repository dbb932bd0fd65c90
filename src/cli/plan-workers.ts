import { availableParallelism } from 'node:os';
import { finishMulti, prepareMulti, type MultiOptions, type MultiPlan, type RegionResult } from '../core/plan/multi/plan.ts';
import { MotionLog } from '../core/plan/planfile.ts';
import type { BuildSpec } from '../core/plan/spec.ts';
import { runWorkers } from './study/pool.ts';

/**
 * `planMulti` with a split build's regions (split.ts) planned on `workers` worker threads (default: one
 * per core), the largest first, each given the time left of the whole budget when it starts; a build
 * that is not split is planned here, in-process. The same plan as `planMulti` (the regions are
 * independent and each is planned deterministically), in less wall time. A worker that fails counts as
 * a region stuck with its message (so the whole build is planned instead, in the time left). Throws as
 * `planMulti` does for malformed input.
 */
export async function planMultiOnWorkers(spec: BuildSpec, opts: MultiOptions, workers = availableParallelism()): Promise<MultiPlan> {
  const setup = prepareMulti(spec, opts);
  const jobs = setup.jobs;
  if (!jobs) return finishMulti(setup, null);
  const results: RegionResult[] = new Array(jobs.length);
  const order = jobs.map((_, i) => i).sort((a, b) => jobs[b].target.length - jobs[a].target.length || a - b);
  await runWorkers(order, workers, (i) => ({ id: i, kind: 'region', job: jobs[i], maxMs: Math.max(0, setup.endMs - setup.now()) }), (i, msg) => {
    results[i] = 'region' in msg ? msg.region : {
      status: 'deadlock', reason: `its worker thread failed: ${'error' in msg ? msg.error : 'no region in the reply'}`, sequence: jobs[i].scheduling.sequence, stuck: 0, placed: 0, makespanS: 0, active: 0,
      searches: 0, expansions: 0, planningMs: 0, log: new MotionLog({ ox: 0, oy: 0, oz: 0, nx: 1, ny: 1, nz: 1 }, 1), robots: jobs[i].robots.map((r) => ({ id: r.id, pose: r.start, carrying: false, freeS: 0 })),
    };
  });
  return finishMulti(setup, results);
}
