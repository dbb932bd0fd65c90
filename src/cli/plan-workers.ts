import { availableParallelism } from 'node:os';
import { finishMulti, prepareMulti, unplannedRegion, type MultiOptions, type MultiPlan, type RegionJob, type RegionResult } from '../core/plan/multi/plan.ts';
import type { BuildSpec } from '../core/plan/spec.ts';
import { runWorkers } from './study/pool.ts';
import type { WorkerJob } from './study/worker.ts';

/** How much later (a ratio) the queue of regions on one thread per core may end than sharing the cores, before each region gets a thread. */
const SHARE_GAIN = 1.1;

/**
 * The regions' threads: one per region up to `cores`. With more regions than cores, one per core
 * (a thread takes the next region, the most work first, when its own is done) unless that queue would end
 * more than SHARE_GAIN later than sharing the cores among all the regions at once, in estimated work
 * (split.ts's, RegionJob.work): then one thread per region. 3 regions of about the same size on 2 cores end
 * after 2 regions' time in the queue against 1.5 shared, and the third would start with only what the
 * first two left of the deadline; 4 on 2 end after 2 either way, and the queue saves the memory of two
 * worlds (25³ with 16 robots at four stations: 45 s wall and 358 MB on two threads against 62 s and
 * 558 MB on four, lead, load 4–7).
 */
export function regionThreads(work: readonly number[], cores: number): number {
  const n = work.length;
  if (n <= cores) return n;
  const lanes = new Float64Array(cores);
  for (const w of [...work].sort((a, b) => b - a)) lanes[lanes.indexOf(Math.min(...lanes))] += w;
  const shared = Math.max(...work, work.reduce((a, w) => a + w, 0) / cores);
  return Math.max(...lanes) > SHARE_GAIN * shared ? n : cores;
}

/**
 * How a split build's regions go to threads: `order`, the regions' indices, the most estimated work
 * (RegionJob.work, what the partition balances) first, ties in index order, so that no long region
 * starts last; `threads`, `regionThreads` of that work. The voxel count is not the work: a region far
 * from its station, or with fewer robots, takes longer for the same voxels.
 */
export function regionQueue(jobs: readonly Pick<RegionJob, 'work'>[], cores: number): { order: number[]; threads: number } {
  const work = jobs.map((j) => j.work);
  return { order: work.map((_, i) => i).sort((a, b) => work[b] - work[a] || a - b), threads: regionThreads(work, cores) };
}

/**
 * `planMulti` with a split build's regions (split.ts) planned on worker threads, the most work first
 * (`regionQueue` on `cores`, by default the machine's), every region to the one deadline of the
 * whole budget: a region that starts when another is done gets what that one left (and on one thread
 * per region, a region that is done leaves its core to those still running). A region that stops on
 * the deadline is not planned again: no time is left. A build that is not split is planned here,
 * in-process. The same plan as `planMulti` (the regions are independent and each is planned
 * deterministically), in less wall time. A region whose worker throws or dies gets status 'failed'
 * with how in its reason; the other regions still go on (a dead thread is replaced), and the plan holds
 * their motions (finishMulti: the report's `split` and the plan's `stats` name the region). Throws as
 * `planMulti` does for malformed input. `entry`: the worker threads' script (runWorkers; tests give one
 * that makes threads fail). MultiOptions.onProgress gets the regions' progress from their threads, summed.
 */
export async function planMultiOnWorkers(spec: BuildSpec, opts: MultiOptions, cores = availableParallelism(), entry?: URL): Promise<MultiPlan> {
  const setup = prepareMulti(spec, opts);
  const jobs = setup.jobs;
  if (!jobs) return finishMulti(setup, null);
  const results: RegionResult[] = new Array(jobs.length);
  const { order, threads } = regionQueue(jobs, cores);
  const message = (i: number): WorkerJob => ({ id: i, kind: 'region', job: jobs[i], maxMs: Math.max(0, setup.endMs - setup.now()), progress: opts.onProgress !== undefined });
  await runWorkers(order, threads, message, (i, msg) => {
    results[i] = 'region' in msg ? msg.region
      : unplannedRegion(jobs[i], 'failed', `its worker thread ${'error' in msg ? msg.error : 'answered with no region'}`);
  }, entry, (i, p) => setup.meter.part(i, p));
  return finishMulti(setup, results);
}
