import { Worker } from 'node:worker_threads';
import type { StudyRow, StudyRun } from '../../core/plan/multi/study.ts';
import type { PlanProgress } from '../../core/plan/progress.ts';
import type { WorkerJob, WorkerProgress, WorkerReply } from './worker.ts';

/** The worker threads' script. The worker is TypeScript: worker-entry.mjs registers the tsx loader first (workers do not inherit it). */
const WORKER_ENTRY = new URL('./worker-entry.mjs', import.meta.url);

/**
 * Runs jobs 0 … n − 1 on `workers` worker threads (worker.ts), one at a time per worker, in the order
 * given. `message(i)` is made when job i starts, so it can carry the time left then. Calls `onReply`
 * with each reply as it comes and resolves when every job has replied. A worker thread that dies with a
 * job (an uncaught error, `process.exit`, running out of memory) replies for it with an `error` saying
 * how, and a fresh thread takes the jobs left in its place. The threads are ended either way. `url`:
 * the threads' script (tests give one that wraps worker-entry.mjs's to make threads fail). A job's
 * progress reports (a region job with `progress`) go to `onProgress`, not `onReply`.
 */
export async function runWorkers(order: readonly number[], workers: number, message: (i: number) => WorkerJob, onReply: (i: number, reply: WorkerReply, done: number) => void,
  url: URL = WORKER_ENTRY, onProgress: (i: number, p: PlanProgress) => void = () => {}): Promise<void> {
  let next = 0, done = 0;
  const n = Math.max(1, Math.min(workers, order.length));
  const live = new Set<Worker>();
  /** One worker's share of the jobs, on threads started one after another when one dies. */
  const lane = () => new Promise<void>((resolve) => {
    const start = () => {
      const w = new Worker(url);
      live.add(w);
      let job = -1, crash = '';
      const feed = () => {
        if (next >= order.length) { job = -1; resolve(); return; }
        job = order[next++];
        w.postMessage({ ...message(job), id: job } satisfies WorkerJob);
      };
      w.on('message', (msg: WorkerReply | WorkerProgress) => {
        if ('progress' in msg) { onProgress(msg.id, msg.progress); return; }
        job = -1;
        onReply(msg.id, msg, ++done);
        feed();
      });
      w.on('error', (e) => { crash = e.message.split('\n')[0]; });
      w.on('exit', (code) => {
        live.delete(w);
        if (job < 0) return;
        const id = job;
        job = -1;
        onReply(id, { id, error: crash ? `crashed: ${crash}` : `exited with code ${code}` }, ++done);
        if (next < order.length) start(); else resolve();
      });
      feed();
    };
    start();
  });
  try {
    await Promise.all(Array.from({ length: n }, lane));
  } finally {
    await Promise.all([...live].map((w) => w.terminate()));
  }
}

/**
 * Runs the study's runs on `workers` worker threads (independent runs), largest first so the long ones
 * do not end up last. Calls `onDone` after each run; resolves with the rows in the order of `runs`. A
 * run that throws becomes a row with status 'deadlock' and its message.
 */
export async function runPool(runs: readonly StudyRun[], workers: number, maxMs: number, onDone: (row: StudyRow, done: number, id: number) => void): Promise<StudyRow[]> {
  const rows: StudyRow[] = new Array(runs.length);
  const order = runs.map((_, i) => i).sort((a, b) => runs[b].size ** 3 * runs[b].robots - runs[a].size ** 3 * runs[a].robots || a - b);
  await runWorkers(order, workers, (i) => ({ id: i, kind: 'study', run: runs[i], maxMs }), (i, msg, done) => {
    rows[i] = 'row' in msg ? msg.row : failedRow(runs[i], `its worker thread ${'error' in msg ? msg.error : 'answered with a region'}`);
    onDone(rows[i], done, i);
  });
  return rows;
}

function failedRow(run: StudyRun, reason: string): StudyRow {
  return { ...run, status: 'deadlock', reason, voxels: run.size ** 3, placed: 0, makespan_s: 0, build_time_min: 0, total_motions: 0,
    lower_bound_s: 0, ratio_to_lower_bound: Infinity, searches: 0, expansions: 0, planning_ms: 0 };
}
