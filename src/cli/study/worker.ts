// A study worker thread: receives one run at a time, plans it, posts back the report (never the plan).
import { parentPort } from 'node:worker_threads';
import { shapeFromSpec } from '../../core/lattice/shapes.ts';
import { planMulti } from '../../core/plan/multi/plan.ts';
import type { StudyRow, StudyRun } from '../../core/plan/multi/study.ts';

export interface WorkerJob { id: number; run: StudyRun; maxMs: number }
export type WorkerReply = { id: number; row: StudyRow } | { id: number; error: string };

/** Plans one study run (a solid cube on default station pads, gravity on). */
export function runStudyJob(run: StudyRun, maxMs: number): StudyRow {
  const doc = shapeFromSpec(`cube:${run.size}`, { maxVoxels: 1_000_000 });
  const { report } = planMulti({ pitch_mm: doc.pitch_mm ?? 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] },
    { robots: run.robots, stations: run.stations, strategy: run.strategy, maxMs });
  const { robots: _r, stations: _s, strategy: _t, layout: _l, ...rest } = report;
  return { ...run, ...rest };
}

parentPort?.on('message', (job: WorkerJob) => {
  try {
    parentPort!.postMessage({ id: job.id, row: runStudyJob(job.run, job.maxMs) } satisfies WorkerReply);
  } catch (e) {
    parentPort!.postMessage({ id: job.id, error: (e as Error).message.split('\n')[0] } satisfies WorkerReply);
  }
});
