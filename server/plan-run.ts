/**
 * Executes a plan on the robots: each robot's motions in order, one at a time (the next starts only
 * when the robot reports done with the placed foot seated), with the plan's timing turned into
 * dependencies: motion m of robot A starts only when every motion of another robot with t1 ≤ m.t0 is
 * done, so no robot enters cells another has not yet left. On a fault a motion is retried
 * `retries` times; then its robot stops, and so does every robot that waits for it.
 */
import type { ErrorCode, RunRobot, RunStatus } from '../src/core/protocol/messages.ts';
import type { RadioHost, MotionResult } from './radio-host.ts';
import { motionAt, type RobotMotions } from './plan-motions.ts';

export interface PlanRunOptions {
  run: string;
  /** The plan's identity (planIdentity), reported in every status. */
  plan?: string;
  /** Extra attempts of a motion after a `seat`, `robot_error` or `busy` fault. */
  retries: number;
  /** Motions already done per robot (a continued run skips them). */
  start?: Record<string, number>;
  /** `expected_ms` (on `started`): how long the host expects the motion to take on the robot. */
  onProgress?: (e: { run: string; robot: string; index: number; motion: string; stage: 'started' | 'done' | 'retry' | 'failed'; expected_ms?: number }) => void;
  onStatus?: (s: RunStatus) => void;
}

interface RobotRun {
  robot: string;
  /** The robot's motions; their t0 and t1 are both ascending (a robot's motions do not overlap). */
  motions: RobotMotions;
  done: number;
  attempts: number;
  inflight: boolean;
  /** When the motion in flight was handed to the host (Date.now() ms) and how long it is expected to take. */
  sentAt: number;
  expectedMs: number;
  state: RunRobot['state'];
  stoppedAt?: RunRobot['stoppedAt'];
}

/** Faults worth another attempt; the others (no reply, stop, unknown robot) are not. */
const RETRYABLE: ReadonlySet<ErrorCode> = new Set(['seat', 'robot_error', 'busy']);

/** Number of entries of ascending `a` that are ≤ x (or < x when `strict`). */
function countBelow(a: Float64Array, x: number, strict: boolean): number {
  let lo = 0, hi = a.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if (strict ? a[mid] < x : a[mid] <= x) lo = mid + 1; else hi = mid;
  }
  return lo;
}

/**
 * One run of a plan. `start()` begins; `status()` is a snapshot (plain data, as sent to clients);
 * `finished` resolves once nothing more will happen. It never rejects, and it cannot deadlock: the
 * dependencies point strictly forward in t0, and while the link is up every motion ends in done or a
 * failure (retransmissions are bounded). While the link is down or the run is paused it waits.
 */
export class PlanRun {
  private state: RunStatus['state'] = 'running';
  private reason: string | undefined;
  private readonly robots: RobotRun[];
  private finish!: (s: RunStatus) => void;
  /** Resolves with the final status once every robot is done, stopped or blocked. */
  readonly finished: Promise<RunStatus> = new Promise((r) => { this.finish = r; });

  constructor(private readonly host: RadioHost, plan: Map<string, RobotMotions>, private readonly opts: PlanRunOptions) {
    this.robots = [...plan.entries()].map(([robot, motions]) => ({
      robot, motions,
      done: Math.min(opts.start?.[robot] ?? 0, motions.t0.length), attempts: 0, inflight: false, sentAt: 0, expectedMs: 0, state: 'waiting',
    }));
  }

  get id(): string { return this.opts.run; }
  /** True until the run is done, failed or stopped. */
  get active(): boolean { return this.state === 'running' || this.state === 'paused'; }
  uses(robot: string): boolean { return this.robots.some((r) => r.robot === robot); }

  status(): RunStatus {
    const now = Date.now();
    return {
      run: this.opts.run, ...(this.opts.plan ? { plan: this.opts.plan } : {}), state: this.state, ...(this.reason ? { reason: this.reason } : {}),
      robots: this.robots.map((r) => ({
        robot: r.robot, done: r.done, total: r.motions.t0.length, state: r.state,
        // A client that connects mid-motion learns from this where in the motion the robot is.
        ...(r.inflight && r.state === 'running' ? { current: { index: r.done, motion: motionAt(r.motions, r.done), elapsed_ms: Math.max(0, now - r.sentAt), expected_ms: r.expectedMs } } : {}),
        ...(r.stoppedAt ? { stoppedAt: r.stoppedAt } : {}),
      })),
    };
  }

  private changed(): void { this.opts.onStatus?.(this.status()); }

  start(): void {
    this.changed();
    this.pumpAll();
  }

  /** Starts no new motion; those in flight finish. */
  pause(reason: string): void {
    if (this.state !== 'running') return;
    this.state = 'paused';
    this.reason = reason;
    this.changed();
  }

  resume(): void {
    if (this.state !== 'paused') return;
    this.state = 'running';
    this.reason = undefined;
    this.changed();
    this.pumpAll();
  }

  /** Emergency stop: every unfinished robot stops where it is (the host aborts motions in flight). */
  abort(message: string): void {
    if (!this.active) return;
    this.state = 'stopped';
    this.reason = message;
    for (const r of this.robots) if (r.state !== 'done') this.stop(r, 'stopped', message);
    this.changed();
    this.checkFinished();
  }

  private stop(r: RobotRun, code: ErrorCode, message: string): void {
    r.state = code === 'blocked' ? 'blocked' : 'stopped';
    r.stoppedAt = { index: r.done, code, message };
  }

  private pumpAll(): void {
    // Repeat while a robot's state changes another's (a stop blocks its dependants, transitively).
    for (let changed = true, rounds = 0; changed && rounds <= this.robots.length; rounds++) {
      changed = false;
      for (const r of this.robots) {
        const before = r.state;
        this.pump(r);
        if (r.state !== before && (r.state === 'blocked' || r.state === 'stopped')) changed = true;
      }
    }
    this.checkFinished();
  }

  private pump(r: RobotRun): void {
    if (this.state !== 'running' || r.inflight || r.state === 'stopped' || r.state === 'blocked' || r.state === 'done') return;
    if (r.done >= r.motions.t0.length) { r.state = 'done'; return; }
    const index = r.done;
    const t0 = r.motions.t0[index];
    for (const o of this.robots) {
      if (o === r) continue;
      // Motions of `o` that ended by t0 and also began before it: with zero-length motions at the
      // same instant, "ended by" alone would make two robots wait for each other forever.
      const need = Math.min(countBelow(o.motions.t1, t0, false), countBelow(o.motions.t0, t0, true));
      if (o.done >= need) continue;
      if (o.state === 'stopped' || o.state === 'blocked') {
        this.stop(r, 'blocked', `${r.robot} motion ${index} waits for ${o.robot} motion ${need - 1}, which will not run`);
      } else r.state = 'waiting';
      return;
    }
    r.state = 'running';
    r.inflight = true;
    const motion = motionAt(r.motions, index);
    r.sentAt = Date.now();
    r.expectedMs = this.host.expectedMs(motion);
    this.opts.onProgress?.({ run: this.opts.run, robot: r.robot, index, motion, stage: 'started', expected_ms: r.expectedMs });
    void this.host.send(r.robot, motion).then((res) => this.result(r, index, motion, res));
  }

  private result(r: RobotRun, index: number, motion: string, res: MotionResult): void {
    r.inflight = false;
    const progress = (stage: 'done' | 'retry' | 'failed') => this.opts.onProgress?.({ run: this.opts.run, robot: r.robot, index, motion, stage });
    if (res.ok) {
      r.done++;
      r.attempts = 0;
      if (r.stoppedAt) r.stoppedAt.index = r.done; // it finished just before an emergency stop
      progress('done');
      if (r.state === 'running') r.state = r.done >= r.motions.t0.length ? 'done' : 'waiting';
    } else if (!this.active) {
      // aborted: the robot is already marked stopped at this motion
    } else if (res.code === 'link_down') {
      // Refused before it was sent: try again when the link is back and the run resumed.
      r.state = 'waiting';
      this.pause(res.message);
    } else if (RETRYABLE.has(res.code) && r.attempts < this.opts.retries) {
      r.attempts++;
      r.state = 'waiting';
      progress('retry');
    } else {
      this.stop(r, res.code, res.message);
      progress('failed');
    }
    this.changed();
    this.pumpAll();
  }

  private checkFinished(): void {
    if (this.robots.some((r) => r.inflight || !(r.state === 'done' || r.state === 'stopped' || r.state === 'blocked'))) return;
    if (this.state === 'running' || this.state === 'paused') {
      const stopped = this.robots.filter((r) => r.state !== 'done');
      this.state = stopped.length ? 'failed' : 'done';
      if (stopped.length) this.reason = stopped.map((r) => `${r.robot} stopped at motion ${r.stoppedAt?.index}: ${r.stoppedAt?.message}`).join('; ');
      this.changed();
    }
    this.finish(this.status());
  }
}
