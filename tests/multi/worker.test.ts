// The pool's worker thread as shipped (src/cli/study/worker.ts behind worker-entry.mjs): a job is
// planned, whatever else its message carries; failing on purpose is a test entry's business
// (failing-worker-entry.mjs), not the protocol's.
import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { prepareMulti } from '../../src/core/plan/multi/plan.ts';
import { runWorkers } from '../../src/cli/study/pool.ts';
import type { WorkerJob, WorkerReply } from '../../src/cli/study/worker.ts';

describe('shipped worker thread', () => {
  it('plans a region job that asks it to crash, exit or throw: no message field makes it fail', async () => {
    const target = shapeFromSpec('cube:4').voxels;
    const jobs = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] }, { robots: 2, stations: 2, split: true }).jobs!;
    expect(jobs).toHaveLength(2);
    const replies: WorkerReply[] = [];
    // The fields a test-only seam once read; a message is plain data and carries them to the thread.
    const asks = ['exit', 'uncaught', 'throw'];
    await runWorkers([0, 1, 0], 1, (i) => ({ id: i, kind: 'region', job: jobs[i], maxMs: 30_000, crash: asks[replies.length] }) as WorkerJob, (_, r) => { replies.push(r); });
    expect(replies.map((r) => ('region' in r ? r.region.status : r))).toEqual(['complete', 'complete', 'complete']);
  });
});
