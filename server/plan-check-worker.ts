// The worker thread of plan-check.ts: reads and verifies one `run` plan at a time off the bridge's event
// loop. It receives the client's frame as text (copying a string is cheap; structured-cloning the parsed
// plan would cost the event loop about half as much as checking it) and posts back the PlanRead.
import { parentPort } from 'node:worker_threads';
import { readPlanMotions, type PlanRead } from './plan-motions.ts';

/** A job: the text of a `run` frame the bridge has already parsed and validated once. */
export interface CheckJob { id: number; frame: string }
export interface CheckReply { id: number; read: PlanRead }

parentPort?.on('message', (job: CheckJob) => {
  const read = readPlanMotions((JSON.parse(job.frame) as { plan?: unknown }).plan);
  parentPort!.postMessage({ id: job.id, read } satisfies CheckReply);
});
