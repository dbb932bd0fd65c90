// A worker thread of the pool (pool.ts): receives one job at a time, a study run (it posts back the
// report, never the plan) or a region of a split build (it posts back the region's plan, its packed
// motions' buffers transferred, not copied).
import { parentPort } from 'node:worker_threads';
import { shapeFromSpec } from '../../core/lattice/shapes.ts';
import { planMulti, planRegion, type RegionJob, type RegionResult } from '../../core/plan/multi/plan.ts';
import type { StudyRow, StudyRun } from '../../core/plan/multi/study.ts';
import type { PlanProgress } from '../../core/plan/progress.ts';

/** A job for a worker thread: a study run, or a region of a split build (with `progress`, its progress is posted as it goes). */
export type WorkerJob = { id: number; kind: 'study'; run: StudyRun; maxMs: number }
  | { id: number; kind: 'region'; job: RegionJob; maxMs: number; progress?: boolean };
/** A region job's progress (core/plan/progress.ts), posted before its reply. */
export type WorkerProgress = { id: number; progress: PlanProgress };
/** A reply: the run's row, the region's plan, or how the job failed (`error` follows "its worker thread …": "threw: …", or from the pool "crashed: …", "exited with code N"). */
export type WorkerReply = { id: number; row: StudyRow } | { id: number; region: RegionResult } | { id: number; error: string };

/** Plans one study run (a solid cube on default station pads, gravity on). */
export function runStudyJob(run: StudyRun, maxMs: number): StudyRow {
  const doc = shapeFromSpec(`cube:${run.size}`, { maxVoxels: 1_000_000 });
  const { report } = planMulti({ pitch_mm: doc.pitch_mm ?? 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] },
    { robots: run.robots, stations: run.stations, strategy: run.strategy, maxMs });
  const { robots: _r, stations: _s, strategy: _t, layout: _l, split: _p, regions: _g, ...rest } = report;
  return { ...run, ...rest };
}

/**
 * Does one job on this worker thread and posts the reply to the pool: the study run's row, the region's
 * plan (its motions' buffers transferred), or `error: "threw: …"` when the job throws. worker-entry.mjs
 * feeds it the pool's messages (a test's entry can wrap it to make a thread fail).
 */
export function answer(job: WorkerJob): void {
  const port = parentPort!;
  try {
    if (job.kind === 'study') port.postMessage({ id: job.id, row: runStudyJob(job.run, job.maxMs) } satisfies WorkerReply);
    else {
      const onProgress = job.progress ? (progress: PlanProgress) => port.postMessage({ id: job.id, progress } satisfies WorkerProgress) : undefined;
      const region = planRegion(job.job, job.maxMs, undefined, onProgress);
      const l = region.log;
      port.postMessage({ id: job.id, region } satisfies WorkerReply, [l.robot, l.type, l.kind, l.t0, l.dur, l.arg].map((a) => a.buffer as ArrayBuffer));
    }
  } catch (e) {
    port.postMessage({ id: job.id, error: `threw: ${(e as Error).message.split('\n')[0]}` } satisfies WorkerReply);
  }
}
