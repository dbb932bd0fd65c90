// The worker thread of plan-check.ts: reads and verifies one `run` plan at a time off the bridge's event
// loop. It receives the client's frame as text and answers with each robot's motions in flat arrays
// (times transferred, not copied): structured-cloning the parsed plan or 15 000 motion objects would
// cost the event loop 30–100 ms of the time this thread is there to save.
import { parentPort } from 'node:worker_threads';
import { readPlanMotions } from './plan-motions.ts';

/** A job: the text of a `run` frame the bridge has already parsed and validated once. */
export interface CheckJob { id: number; frame: string }
/** One robot's motions in time order: their motion strings and times (s). */
export interface PackedRobot { robot: string; motions: string[]; t0: Float64Array; t1: Float64Array }
/** The verdict: the robots' motions, or the one-line reason the plan is refused. */
export type CheckReply = { id: number; ok: true; robots: PackedRobot[] } | { id: number; ok: false; message: string };

parentPort?.on('message', (job: CheckJob) => {
  const read = readPlanMotions((JSON.parse(job.frame) as { plan?: unknown }).plan);
  if (!read.ok) { parentPort!.postMessage({ id: job.id, ok: false, message: read.message } satisfies CheckReply); return; }
  const robots: PackedRobot[] = [...read.robots].map(([robot, ms]) => ({
    robot, motions: ms.map((m) => m.motion), t0: Float64Array.from(ms, (m) => m.t0), t1: Float64Array.from(ms, (m) => m.t1),
  }));
  parentPort!.postMessage({ id: job.id, ok: true, robots } satisfies CheckReply, robots.flatMap((r) => [r.t0.buffer as ArrayBuffer, r.t1.buffer as ArrayBuffer]));
});
