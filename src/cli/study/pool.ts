import { Worker } from 'node:worker_threads';
import type { StudyRow, StudyRun } from '../../core/plan/multi/study.ts';
import type { WorkerJob, WorkerReply } from './worker.ts';

/**
 * Runs the study's runs on `workers` worker threads (independent runs, one at a time per worker),
 * largest first so the long ones do not end up last. Calls `onDone` after each run; resolves with the
 * rows in the order of `runs`. A run that throws becomes a row with status 'deadlock' and its message.
 */
export async function runPool(runs: readonly StudyRun[], workers: number, maxMs: number, onDone: (row: StudyRow, done: number, id: number) => void): Promise<StudyRow[]> {
  const rows: StudyRow[] = new Array(runs.length);
  const order = runs.map((_, i) => i).sort((a, b) => runs[b].size ** 3 * runs[b].robots - runs[a].size ** 3 * runs[a].robots || a - b);
  let next = 0, done = 0;
  const n = Math.max(1, Math.min(workers, runs.length));
  // The worker is TypeScript: worker-entry.mjs registers the tsx loader first (workers do not inherit it).
  const url = new URL('./worker-entry.mjs', import.meta.url);
  const pool = Array.from({ length: n }, () => new Worker(url));
  try {
    await Promise.all(pool.map((w) => new Promise<void>((resolve, reject) => {
      const feed = () => {
        if (next >= order.length) { resolve(); return; }
        const id = order[next++];
        w.postMessage({ id, run: runs[id], maxMs } satisfies WorkerJob);
      };
      w.on('message', (msg: WorkerReply) => {
        const run = runs[msg.id];
        rows[msg.id] = 'row' in msg ? msg.row : failedRow(run, msg.error);
        onDone(rows[msg.id], ++done, msg.id);
        feed();
      });
      w.on('error', reject);
      feed();
    })));
  } finally {
    await Promise.all(pool.map((w) => w.terminate()));
  }
  return rows;
}

function failedRow(run: StudyRun, reason: string): StudyRow {
  return { ...run, status: 'deadlock', reason, voxels: run.size ** 3, placed: 0, makespan_s: 0, build_time_min: 0, total_motions: 0,
    lower_bound_s: 0, ratio_to_lower_bound: Infinity, searches: 0, expansions: 0, planning_ms: 0 };
}
