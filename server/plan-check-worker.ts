// The worker thread of plan-check.ts: parses one client frame at a time off the bridge's event loop and,
// for a `run`, reads and verifies its plan. It receives the frame's bytes (transferred: turning 2 MB into
// a string and copying it to a thread costs the loop 10–40 ms) and answers in two steps: the
// message (a run without its plan) as soon as it is parsed, so the bridge learns the request id, then the
// plan's verdict with each robot's motions in flat arrays (times transferred, not copied): structured-
// cloning the parsed plan or 15 000 motion objects would cost the event loop 30–100 ms of the time this
// thread is there to save.
import { parentPort } from 'node:worker_threads';
import { parseClientMessage, type ClientMessage, type Parsed } from '../src/core/protocol/messages.ts';
import { readPlanMotions } from './plan-motions.ts';

/** A job: the UTF-8 bytes of one client text frame. */
export interface CheckJob { id: number; frame: Uint8Array }
/** One robot's motions in time order: their motion strings and times (s). */
export interface PackedRobot { robot: string; motions: string[]; t0: Float64Array; t1: Float64Array }
/**
 * `parsed`: the frame's message (a run's `plan` replaced by null) or why it is refused; the last reply
 * unless it is a run. `read`: the run's plan verdict, its robots' motions or the one-line reason.
 */
export type CheckReply = { id: number; stage: 'parsed'; parsed: Parsed<ClientMessage> }
  | { id: number; stage: 'read'; ok: true; robots: PackedRobot[] } | { id: number; stage: 'read'; ok: false; message: string };

const decoder = new TextDecoder();
const post = (reply: CheckReply, transfer: ArrayBuffer[] = []) => parentPort!.postMessage(reply, transfer);

parentPort?.on('message', (job: CheckJob) => {
  const parsed = parseClientMessage(decoder.decode(job.frame));
  if (!parsed.ok || parsed.msg.op !== 'run') { post({ id: job.id, stage: 'parsed', parsed }); return; }
  const { plan, ...request } = parsed.msg;
  post({ id: job.id, stage: 'parsed', parsed: { ok: true, msg: { ...request, plan: null } } });
  const read = readPlanMotions(plan);
  if (!read.ok) { post({ id: job.id, stage: 'read', ok: false, message: read.message }); return; }
  const robots: PackedRobot[] = [...read.robots].map(([robot, ms]) => ({
    robot, motions: ms.map((m) => m.motion), t0: Float64Array.from(ms, (m) => m.t0), t1: Float64Array.from(ms, (m) => m.t1),
  }));
  post({ id: job.id, stage: 'read', ok: true, robots }, robots.flatMap((r) => [r.t0.buffer as ArrayBuffer, r.t1.buffer as ArrayBuffer]));
});
