import { firstIssue } from '../../core/schema-issue.ts';
import { z } from 'zod';
import type { DesignSnapshot } from '../doc/document.ts';
import type { ReplayPlan } from './replay.ts';
import { SEQUENCES, type SequenceName } from '../../core/plan/sequence.ts';
import type { Vec3 } from '../../core/lattice/faces.ts';
import { PLAN_PHASES, type PlanProgress } from '../../core/plan/progress.ts';

/** What the simulate tab asks the planner for. Times in seconds, lengths in mm. */
export interface PlanRequest {
  /** The design; its supports are voxels like the others (the plan is of all voxels, as on the command line). */
  structure: Omit<DesignSnapshot, 'supports'>;
  /** Which of the voxels are sacrificial supports: the plan names them (its `supports` field), for the views to colour. */
  supports?: Vec3[];
  robots: number;
  /** Default stations (1–4) when the layout is 'default' or the design has no seed and stations. */
  stations: number;
  /** Use the design's own seed and stations (when it has both), or the core's default seed pads. */
  layout: 'design' | 'default';
  /**
   * Build order (core/plan/sequence.ts), as `plan --sequence`; absent: the CLI's default, algorithm 1
   * for one robot, for several the better plan of the stepped front and algorithm 2.
   */
  sequence?: SequenceName;
  gravity: boolean;
  /** Seconds per motion type (defaults from Table II when a type is missing). */
  timing: Record<string, number>;
  /** Robot geometry: leg link lengths a1, a2 (mm). */
  geometry: { a1_mm: number; a2_mm: number };
}

/** One reason a structure cannot be planned and the cells it names (the core's BuildProblem, as it crosses to the page). */
export interface PlanProblem { message: string; cells: Vec3[] }

/**
 * Thrown by a planner when the structure cannot be built or the build got stuck: `headline` says which,
 * `problems` name the cells; the message is both on one line.
 */
export class PlanFailure extends Error {
  constructor(readonly headline: string, readonly problems: readonly PlanProblem[]) {
    super(problems.length ? `${headline}: ${problems.map((p) => p.message).join('; ')}` : headline);
  }
}

export type ToWorker = { type: 'plan'; id: number; request: PlanRequest };
export type FromWorker =
  /** The core planner's progress (core/plan/progress.ts), at most every PROGRESS_INTERVAL_MS while placing. */
  | { type: 'progress'; id: number; progress: PlanProgress }
  /**
   * The plan as JSON text: a string crosses to the page as one copy and JSON.parse reads it ~4× faster
   * than the structured clone of its objects (a 10³ cube's 27 658 motions: ~55 ms against ~235 ms of
   * the page's thread), and the stringify runs here, off the page.
   */
  | { type: 'result'; id: number; planJson: string; elapsed_ms: number }
  /** With `problems`, `message` is the headline and the problems say the rest. */
  | { type: 'error'; id: number; message: string; problems?: PlanProblem[] };

/** Whether a request plans in the design's own seed and stations (asked for, and it has both). */
export function ownLayout(layout: PlanRequest['layout'], seedCells: number, designStations: number): boolean {
  return layout === 'design' && seedCells > 0 && designStations > 0;
}

/**
 * Whether a request goes to the single-robot simulation (one robot at one station, as on the command
 * line) rather than planMulti; `seedCells` and `designStations` count the design's own.
 */
export function plansSingle(req: Pick<PlanRequest, 'robots' | 'stations' | 'layout'>, seedCells: number, designStations: number): boolean {
  return req.robots === 1 && (ownLayout(req.layout, seedCells, designStations) ? designStations === 1 : req.stations === 1);
}

const cell = z.tuple([z.number().int(), z.number().int(), z.number().int()]);
const toWorkerSchema = z.object({
  type: z.literal('plan'),
  id: z.number().int(),
  request: z.object({
    structure: z.object({ pitch_mm: z.number().positive(), voxels: z.array(cell), seed: z.array(cell), stations: z.array(z.object({ id: z.string(), supply: cell })) }),
    supports: z.array(cell).optional(),
    robots: z.number().int().min(1).max(64),
    stations: z.number().int().min(1).max(16),
    layout: z.enum(['design', 'default']),
    sequence: z.enum(SEQUENCES).optional(),
    gravity: z.boolean(),
    timing: z.record(z.string(), z.number().positive()),
    geometry: z.object({ a1_mm: z.number().positive(), a2_mm: z.number().positive() }),
  }),
});

/** Progress a planner may report: the core planners' own reports (core/plan/progress.ts). */
export interface PlanHooks { progress(p: PlanProgress): void }
export type Planner = (req: PlanRequest, hooks: PlanHooks) => ReplayPlan & { stats: Record<string, unknown> };

/**
 * The worker's side: validates each message, runs the planner and posts progress, then the plan or
 * one error line. A malformed message gets an error reply (id -1 when even the id is unreadable),
 * never an exception that would kill the worker. Cancelling is terminating the worker (PlanClient),
 * since a synchronous planner cannot read messages while it runs.
 */
export function createWorkerHandler(planner: Planner, post: (m: FromWorker) => void, now: () => number = () => performance.now()): (data: unknown) => void {
  return (data) => {
    const parsed = toWorkerSchema.safeParse(data);
    if (!parsed.success) {
      const id = typeof (data as { id?: unknown })?.id === 'number' ? (data as { id: number }).id : -1;
      post({ type: 'error', id, message: `bad request: ${firstIssue(parsed.error, [], '(message)')}` });
      return;
    }
    const { id, request } = parsed.data;
    const t0 = now();
    try {
      const plan = planner(request as PlanRequest, { progress: (progress) => post({ type: 'progress', id, progress }) });
      post({ type: 'result', id, planJson: JSON.stringify(plan), elapsed_ms: now() - t0 });
    } catch (e) {
      if (e instanceof PlanFailure && e.problems.length) {
        post({ type: 'error', id, message: e.headline, problems: e.problems.map(({ message, cells }) => ({ message, cells })) });
      } else post({ type: 'error', id, message: (e as Error).message.split('\n')[0] });
    }
  };
}

const count = z.number().int().min(0);
const fromWorkerSchema = z.discriminatedUnion('type', [
  z.object({
    type: z.literal('progress'), id: z.number().int(),
    progress: z.object({
      phase: z.enum(PLAN_PHASES), done: count, total: count, schedule: count, schedules: count,
      sequence: z.string(), placed: count, voxels: count, regions: count, searches: count, expansions: count,
    }).refine((p) => p.done <= p.total, { message: 'done exceeds total', path: ['done'] }),
  }),
  z.object({ type: z.literal('result'), id: z.number().int(), planJson: z.string(), elapsed_ms: z.number().min(0) }),
  z.object({ type: z.literal('error'), id: z.number().int(), message: z.string(), problems: z.array(z.object({ message: z.string(), cells: z.array(cell) })).optional() }),
]);

/**
 * Reads a message from the planning worker: a FromWorker, or one line saying what is wrong with it
 * (a worker is the page's own code, but a message is data that crossed a boundary all the same).
 */
export function readFromWorker(data: unknown): { ok: true; value: FromWorker } | { ok: false; error: string } {
  const parsed = fromWorkerSchema.safeParse(data);
  return parsed.success ? { ok: true, value: parsed.data } : { ok: false, error: `the planner sent a malformed message: ${firstIssue(parsed.error, [], '(message)')}` };
}

/** The part of a Worker that PlanClient uses, so tests can pass an in-process fake. */
export interface WorkerLike {
  postMessage(m: ToWorker): void;
  terminate(): void;
  onmessage: ((e: { data: FromWorker }) => void) | null;
  onerror: ((e: { message: string }) => void) | null;
}

export type PlanOutcome =
  /** `planJson`: the plan's file text, as the worker wrote it (what the page keeps for the next visit). */
  | { status: 'done'; plan: ReplayPlan & { stats: Record<string, unknown> }; planJson: string; elapsed_ms: number }
  | { status: 'failed'; message: string; problems?: PlanProblem[] }
  | { status: 'cancelled' };

/**
 * The page's side: one plan at a time in a worker. cancel() terminates the worker (the only way to
 * stop a synchronous planner) and starts a fresh one for the next run, resolving the run as cancelled.
 */
export class PlanClient {
  private worker: WorkerLike | null = null;
  private nextId = 1;
  private current: { id: number; resolve: (o: PlanOutcome) => void; onProgress: (p: PlanProgress) => void } | null = null;

  constructor(private readonly spawn: () => WorkerLike) {}

  get busy(): boolean { return this.current !== null; }

  private ensureWorker(): WorkerLike {
    if (this.worker) return this.worker;
    const w = this.spawn();
    w.onmessage = (e) => {
      const cur = this.current;
      if (!cur) return; // a late reply to a cancelled run
      const read = readFromWorker(e.data);
      // A malformed message ends the run: the worker's state is unknown, so a fresh one takes the next.
      if (!read.ok) { this.current = null; this.worker?.terminate(); this.worker = null; cur.resolve({ status: 'failed', message: read.error }); return; }
      const m = read.value;
      if (m.id !== cur.id) return; // a late reply to a cancelled run
      if (m.type === 'progress') { cur.onProgress(m.progress); return; }
      this.current = null;
      cur.resolve(m.type === 'result' ? { status: 'done', plan: JSON.parse(m.planJson), planJson: m.planJson, elapsed_ms: m.elapsed_ms } : { status: 'failed', message: m.message, ...(m.problems ? { problems: m.problems } : {}) });
    };
    w.onerror = (e) => {
      const cur = this.current;
      this.current = null;
      this.worker?.terminate();
      this.worker = null;
      cur?.resolve({ status: 'failed', message: `planner crashed: ${e.message}` });
    };
    this.worker = w;
    return w;
  }

  /** Runs a plan; a run already under way is cancelled first. `onProgress` gets the planner's validated progress reports. */
  run(request: PlanRequest, onProgress: (p: PlanProgress) => void = () => {}): Promise<PlanOutcome> {
    if (this.current) this.cancel();
    const id = this.nextId++;
    return new Promise((resolve) => {
      this.current = { id, resolve, onProgress };
      this.ensureWorker().postMessage({ type: 'plan', id, request });
    });
  }

  cancel(): void {
    const cur = this.current;
    if (!cur) return;
    this.current = null;
    this.worker?.terminate();
    this.worker = null;
    cur.resolve({ status: 'cancelled' });
  }
}
