import { availableParallelism } from 'node:os';
import { finishMulti, prepareMulti, type MultiOptions, type MultiPlan, type RegionResult } from '../core/plan/multi/plan.ts';
import { MotionLog } from '../core/plan/planfile.ts';
import type { BuildSpec } from '../core/plan/spec.ts';
import { runWorkers } from './study/pool.ts';
import type { WorkerJob } from './study/worker.ts';

/**
 * `planMulti` with a split build's regions (split.ts) planned on `workers` worker threads, the largest
 * first, each given the time left of the whole budget when it starts. By default one thread per core
 * (at most one per region): 25³ with 16 robots at four stations took 45 s wall on two threads against
 * 62 s on four (and 358 against 558 MB; lead, load 4–7), 50³ about the same either way (208 s on four,
 * 215 s on two). A region that waits for a thread starts with what the others left of the budget (50³
 * with 16 robots at three stations, split on request, on two threads: the third region started when the
 * first two had spent the 600 s, and placed nothing; three stations are not split by default). A build
 * that is not split is planned here, in-process. The same plan as `planMulti` (the regions are
 * independent and each is planned deterministically), in less wall time. A region whose worker throws
 * or dies gets status 'failed' with how in its reason; the other regions still go on (a dead thread is
 * replaced), and the plan holds their motions (finishMulti: the report's `split` and the plan's `stats`
 * name the region). Throws as `planMulti` does for malformed input. `entry`: the worker threads' script
 * (runWorkers; tests give one that makes threads fail).
 */
export async function planMultiOnWorkers(spec: BuildSpec, opts: MultiOptions, workers?: number, entry?: URL): Promise<MultiPlan> {
  const setup = prepareMulti(spec, opts);
  const jobs = setup.jobs;
  if (!jobs) return finishMulti(setup, null);
  const results: RegionResult[] = new Array(jobs.length);
  const order = jobs.map((_, i) => i).sort((a, b) => jobs[b].target.length - jobs[a].target.length || a - b);
  const message = (i: number): WorkerJob => ({ id: i, kind: 'region', job: jobs[i], maxMs: Math.max(0, setup.endMs - setup.now()) });
  await runWorkers(order, workers ?? Math.min(jobs.length, availableParallelism()), message, (i, msg) => {
    results[i] = 'region' in msg ? msg.region : {
      status: 'failed', reason: `its worker thread ${'error' in msg ? msg.error : 'answered with no region'}`,
      sequence: jobs[i].scheduling.sequence, stuck: 0, placed: 0, makespanS: 0, active: 0, searches: 0, expansions: 0, planningMs: 0,
      log: new MotionLog({ ox: 0, oy: 0, oz: 0, nx: 1, ny: 1, nz: 1 }, 1), robots: jobs[i].robots.map((r) => ({ id: r.id, pose: r.start, carrying: false, freeS: 0 })),
    };
  }, entry);
  return finishMulti(setup, results);
}
