/**
 * Plan checking off the bridge's event loop: large client frames are parsed, and `run` plans read and
 * verified (plan-motions.ts), in one worker thread, one frame at a time, so that while a large plan is
 * checked the bridge still answers emergency stops, status and other clients at once.
 */
import { Worker } from 'node:worker_threads';
import type { ClientMessage, Parsed } from '../src/core/protocol/messages.ts';
import type { PlanRead } from './plan-motions.ts';
import type { CheckJob, CheckReply } from './plan-check-worker.ts';

export interface PlanCheckerOptions {
  /** Plans waiting or being checked at most; `check` refuses more. Default 8. */
  maxPending?: number;
  /** An idle worker thread is ended after this many ms (the next check starts a fresh one). Default 30 000. */
  idleMs?: number;
  /** Heap limit of the worker thread, MB: a plan that needs more fails its check, not the bridge. Default 2048. */
  memoryMb?: number;
}

/**
 * Outcome of a check: the frame's message (a run's `plan` is null) or why it is refused, with a run's
 * plan read (valid or with its one-line reason); or the worker's death, with the frame's bytes if the
 * thread had handed them back (empty if it died before: they were transferred to it).
 */
export type CheckOutcome = { ok: true; parsed: Parsed<ClientMessage>; read?: PlanRead } | { ok: false; message: string; frame: Uint8Array };

/** What a check reports: `parsed` as soon as the frame is (before a run's plan is verified), then `done`. */
export interface CheckListener { parsed?: (p: Parsed<ClientMessage>) => void; done: (o: CheckOutcome) => void }

interface Job { id: number; frame: Uint8Array; on: CheckListener; parsed?: Parsed<ClientMessage> }

// The worker is TypeScript: plan-check-entry.mjs registers the tsx loader first.
const ENTRY = new URL('./plan-check-entry.mjs', import.meta.url);

/**
 * A queue of plan checks served by one worker thread, started on demand. A check whose caller cancels it
 * is dropped (the thread is ended if it is working on it, so a dropped 8 MiB plan does not keep a core
 * busy); a thread that dies (an uncaught error, out of memory) fails its check with a one-line message,
 * and a fresh thread takes the next.
 */
export class PlanChecker {
  private readonly opts: Required<PlanCheckerOptions>;
  private readonly queue: Job[] = [];
  private current: Job | null = null;
  private worker: Worker | null = null;
  /** Threads not yet exited, including ones being terminated. */
  private readonly live = new Set<Worker>();
  private idle: NodeJS.Timeout | null = null;
  /** A thread about to be started (on the next turn of the loop). */
  private starting: NodeJS.Immediate | null = null;
  private nextId = 1;
  private closed = false;

  constructor(options: PlanCheckerOptions = {}) {
    this.opts = { maxPending: 8, idleMs: 30_000, memoryMb: 2048, ...options };
  }

  /** Worker threads alive now (0 when idle long enough, 1 while checking; briefly 2 after a cancel). */
  get threads(): number { return this.live.size; }
  /** Checks waiting or running. */
  get pending(): number { return this.queue.length + (this.current ? 1 : 0); }

  /**
   * Queues the check of `frame`, the UTF-8 text of a client message (a run's `plan` is read and verified).
   * When the check starts, `frame`'s memory is handed to the thread (transferred: `frame` is then empty)
   * if it is the whole of its ArrayBuffer, as a large frame from ws is; otherwise it is copied.
   * The listener is called later (`parsed` at most once, then `done` once) unless the returned cancel
   * function is called first. Returns null when `maxPending` checks are already pending or the checker
   * is closed.
   */
  check(frame: Uint8Array, on: CheckListener): (() => void) | null {
    if (this.closed || this.pending >= this.opts.maxPending) return null;
    const job: Job = { id: this.nextId++, frame, on };
    this.queue.push(job);
    this.pump();
    return () => this.cancel(job);
  }

  /** Drops every check (their `done` is not called) and ends the threads. */
  async close(): Promise<void> {
    this.closed = true;
    this.queue.length = 0;
    this.current = null;
    if (this.idle) clearTimeout(this.idle);
    if (this.starting) clearImmediate(this.starting);
    this.worker = null;
    await Promise.all([...this.live].map((w) => w.terminate()));
  }

  private cancel(job: Job): void {
    const i = this.queue.indexOf(job);
    if (i >= 0) { this.queue.splice(i, 1); return; }
    if (this.current !== job) return;
    this.current = null;
    this.retire();
    this.pump();
  }

  /** Ends the current thread; its `exit` comes later and finds no job. */
  private retire(): void {
    const w = this.worker;
    this.worker = null;
    if (w) void w.terminate();
  }

  private pump(): void {
    if (this.current || this.closed || this.starting) return;
    if (!this.queue.length) {
      if (this.worker && !this.idle) this.idle = setTimeout(() => { this.idle = null; if (!this.current) this.retire(); }, this.opts.idleMs);
      this.idle?.unref();
      return;
    }
    if (!this.worker) {
      // Starting a thread holds the loop ~10 ms: on a turn of its own, not on the one that just took an
      // 8 MiB frame (whose reassembly in ws already cost it 25-35 ms here).
      this.starting = setImmediate(() => { this.starting = null; if (!this.closed) this.spawn(); this.pump(); });
      return;
    }
    if (this.idle) { clearTimeout(this.idle); this.idle = null; }
    const job = this.queue.shift()!;
    this.current = job;
    const f = job.frame;
    const own = f.byteOffset === 0 && f.byteLength === f.buffer.byteLength && f.buffer instanceof ArrayBuffer;
    const bytes = own ? f : new Uint8Array(f);
    this.worker.postMessage({ id: job.id, frame: bytes } satisfies CheckJob, [bytes.buffer as ArrayBuffer]);
  }

  private spawn(): void {
    const w = new Worker(ENTRY, { resourceLimits: { maxOldGenerationSizeMb: this.opts.memoryMb } });
    this.worker = w;
    this.live.add(w);
    // The bridge's server keeps the process alive; an idle checker must not.
    w.unref();
    let crash = '';
    w.on('message', (reply: CheckReply) => {
      const job = this.current;
      if (w !== this.worker || !job || job.id !== reply.id) return;
      if (reply.stage === 'decoded') { job.frame = reply.frame; return; }
      if (reply.stage === 'parsed') {
        job.parsed = reply.parsed;
        if (reply.parsed.ok && reply.parsed.msg.op === 'run') { job.on.parsed?.(reply.parsed); return; }
      }
      this.current = null;
      job.on.done({ ok: true, parsed: job.parsed!, ...(reply.stage === 'read' ? { read: planRead(reply) } : {}) });
      this.pump();
    });
    w.on('error', (e) => { crash = e.message.split('\n')[0]; });
    w.on('exit', (code) => {
      this.live.delete(w);
      if (w !== this.worker) return;
      this.worker = null;
      const job = this.current;
      this.current = null;
      job?.on.done({ ok: false, message: `the plan check's worker thread ${crash ? `crashed: ${crash}` : `exited with code ${code}`}`, frame: job.frame });
      this.pump();
    });
  }
}

/** The worker's reply as plan-motions.ts reads it (the packed motions as they came, no copy). */
function planRead(reply: Extract<CheckReply, { stage: 'read' }>): PlanRead {
  return reply.ok ? { ok: true, robots: new Map(reply.robots.map((r) => [r.robot, r])), plan: reply.plan } : { ok: false, message: reply.message };
}
