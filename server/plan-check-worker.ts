// The worker thread of plan-check.ts: parses one client frame at a time off the bridge's event loop and,
// for a `run`, reads and verifies its plan. It receives the frame's bytes (transferred, not copied: on this
// kind of machine a fresh 8 MiB buffer costs the loop 20-30 ms in page faults alone) and answers in two
// steps: the message (a run without its plan) as soon as it is parsed, so the bridge learns the request
// id, then the plan's verdict with each robot's motions packed in flat arrays (plan-motions.ts
// RobotMotions, transferred): structured-cloning the parsed plan or 50 000 motion strings would cost the
// event loop the time this thread is there to save.
import { readlinkSync } from 'node:fs';
import { setPriority } from 'node:os';
import { parentPort } from 'node:worker_threads';
import { parseClientMessage, type ClientMessage, type Parsed } from '../src/core/protocol/messages.ts';
import { readPlanMotions, type RobotMotions } from './plan-motions.ts';

/** A job: the UTF-8 bytes of one client text frame. */
export interface CheckJob { id: number; frame: Uint8Array }
/**
 * `decoded`: the frame's bytes handed back once they are text (if this thread dies parsing them, the bridge
 * still reads the request id from them). `parsed`: the frame's message (a run's `plan` replaced by null)
 * or why it is refused; the last reply unless it is a run. `read`: the run's plan verdict, its robots'
 * motions or the one-line reason.
 */
export type CheckReply = { id: number; stage: 'decoded'; frame: Uint8Array } | { id: number; stage: 'parsed'; parsed: Parsed<ClientMessage> }
  | { id: number; stage: 'read'; ok: true; robots: RobotMotions[]; plan: string } | { id: number; stage: 'read'; ok: false; message: string };

const decoder = new TextDecoder();
const post = (reply: CheckReply, transfer: ArrayBuffer[] = []) => parentPort!.postMessage(reply, transfer);

// A check is background work beside the event loop it protects, in the same process: lowest priority, so
// that the loop's thread wins a contended core. On Linux setpriority on a thread id renices that thread
// alone; elsewhere (no /proc/thread-self) the thread keeps the process's priority.
try { setPriority(Number(readlinkSync('/proc/thread-self').split('/').pop()), 19); } catch { /* not Linux */ }

parentPort?.on('message', (job: CheckJob) => {
  const text = decoder.decode(job.frame);
  post({ id: job.id, stage: 'decoded', frame: job.frame }, [job.frame.buffer as ArrayBuffer]);
  const parsed = parseClientMessage(text);
  if (!parsed.ok || parsed.msg.op !== 'run') { post({ id: job.id, stage: 'parsed', parsed }); return; }
  const { plan, ...request } = parsed.msg;
  post({ id: job.id, stage: 'parsed', parsed: { ok: true, msg: { ...request, plan: null } } });
  const read = readPlanMotions(plan);
  if (!read.ok) { post({ id: job.id, stage: 'read', ok: false, message: read.message }); return; }
  const robots = [...read.robots.values()];
  post({ id: job.id, stage: 'read', ok: true, robots, plan: read.plan }, robots.flatMap((r) => [r.t0, r.t1, r.text, r.ends].map((a) => a.buffer as ArrayBuffer)));
});
