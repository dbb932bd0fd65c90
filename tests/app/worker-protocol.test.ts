import { describe, expect, it } from 'vitest';
import { PlanClient, PlanFailure, createWorkerHandler, readFromWorker, type FromWorker, type Planner, type PlanRequest, type ToWorker, type WorkerLike } from '../../src/app/sim/worker-protocol.ts';
import type { PlanProgress } from '../../src/core/plan/progress.ts';

const request = (): PlanRequest => ({
  structure: { pitch_mm: 101.6, voxels: [[0, 0, 0]], seed: [], stations: [] },
  robots: 1, stations: 1, layout: 'design', sequence: 'manhattan', gravity: true, timing: { step: 10 }, geometry: { a1_mm: 80, a2_mm: 80 },
});
const report: PlanProgress = { phase: 'placing', done: 3, total: 8, schedule: 1, schedules: 2, sequence: 'stepped', placed: 3, voxels: 4, regions: 0, searches: 5, expansions: 120 };
const tinyPlan = { seed: [], target: [[0, 0, 0]], stations: [], robots: [], motions: [], stats: { makespan_s: 0, motions: 0 } } as any;

describe('worker handler', () => {
  it('posts progress and then the plan with the request id', () => {
    const out: FromWorker[] = [];
    const planner: Planner = (_req, hooks) => { hooks.progress(report); return tinyPlan; };
    createWorkerHandler(planner, (m) => out.push(m), () => 5)({ type: 'plan', id: 7, request: request() });
    expect(out).toEqual([{ type: 'progress', id: 7, progress: report }, { type: 'result', id: 7, planJson: JSON.stringify(tinyPlan), elapsed_ms: 0 }]);
  });

  it('answers a malformed request with an error naming the field instead of throwing', () => {
    const out: FromWorker[] = [];
    const handle = createWorkerHandler(() => tinyPlan, (m) => out.push(m));
    handle({ type: 'plan', id: 3, request: { ...request(), robots: 0 } });
    handle('garbage');
    expect(out[0]).toMatchObject({ type: 'error', id: 3, message: expect.stringMatching(/^bad request: request\.robots/) });
    expect(out[1]).toMatchObject({ type: 'error', id: -1 });
  });

  it('hands the planner each named build order, and no order when the request leaves it out', () => {
    const seen: (string | undefined)[] = [];
    const handle = createWorkerHandler((req) => { seen.push(req.sequence); return tinyPlan; }, () => {});
    for (const sequence of ['manhattan', 'rank', 'stepped'] as const) handle({ type: 'plan', id: 1, request: { ...request(), sequence } });
    const { sequence: _, ...withoutOrder } = request();
    handle({ type: 'plan', id: 2, request: withoutOrder });
    expect(seen).toEqual(['manhattan', 'rank', 'stepped', undefined]);
  });

  it('refuses an unknown build order with one line naming the field and the choices', () => {
    const out: FromWorker[] = [];
    const planner = () => { throw new Error('the planner must not run'); };
    createWorkerHandler(planner, (m) => out.push(m))({ type: 'plan', id: 4, request: { ...request(), sequence: 'zigzag' } });
    expect(out).toHaveLength(1);
    expect(out[0]).toMatchObject({ type: 'error', id: 4, message: expect.stringMatching(/^bad request: request\.sequence: .*"manhattan".*"rank".*"stepped"/) });
    expect((out[0] as { message: string }).message).not.toContain('\n');
  });

  it('turns a planner exception into one error line', () => {
    const out: FromWorker[] = [];
    createWorkerHandler(() => { throw new Error('cell [3,0,0] cannot be built: under-hang\nstack'); }, (m) => out.push(m))({ type: 'plan', id: 1, request: request() });
    expect(out).toEqual([{ type: 'error', id: 1, message: 'cell [3,0,0] cannot be built: under-hang' }]);
  });

  it('passes a PlanFailure on as its headline and its problems with their cells, so the page can list and mark them', () => {
    const out: FromWorker[] = [];
    const problems = [{ rule: 'support', message: 'nothing below: [1,0,2]', cells: [[1, 0, 2]] as [number, number, number][] }];
    createWorkerHandler(() => { throw new PlanFailure('the structure cannot be built', problems); }, (m) => out.push(m))({ type: 'plan', id: 2, request: request() });
    expect(out).toEqual([{ type: 'error', id: 2, message: 'the structure cannot be built', problems: [{ message: 'nothing below: [1,0,2]', cells: [[1, 0, 2]] }] }]);
  });
});

/** A worker that runs the handler in-process when `flush` is called, so tests control the timing. */
function fakeWorkers(planner: Planner) {
  const spawned: { w: WorkerLike; queue: ToWorker[]; terminated: boolean }[] = [];
  const spawn = (): WorkerLike => {
    const entry = { queue: [] as ToWorker[], terminated: false, w: null as unknown as WorkerLike };
    entry.w = {
      onmessage: null, onerror: null,
      postMessage: (m) => { entry.queue.push(m); },
      terminate: () => { entry.terminated = true; },
    };
    spawned.push(entry);
    return entry.w;
  };
  const flush = () => {
    for (const e of spawned) {
      if (e.terminated) continue;
      const handle = createWorkerHandler(planner, (m) => e.w.onmessage?.({ data: m }));
      for (const m of e.queue.splice(0)) handle(m);
    }
  };
  return { spawn, spawned, flush };
}

describe('PlanClient', () => {
  it('resolves a run with the plan and passes progress through', async () => {
    const f = fakeWorkers((_r, h) => { h.progress(report); return tinyPlan; });
    const client = new PlanClient(f.spawn);
    const progress: PlanProgress[] = [];
    const p = client.run(request(), (d) => progress.push(d));
    expect(client.busy).toBe(true);
    f.flush();
    await expect(p).resolves.toMatchObject({ status: 'done', plan: tinyPlan });
    expect(progress).toEqual([report]);
    expect(client.busy).toBe(false);
  });

  it('cancels by terminating the worker and plans the next run in a fresh one', async () => {
    const f = fakeWorkers(() => tinyPlan);
    const client = new PlanClient(f.spawn);
    const first = client.run(request());
    client.cancel();
    await expect(first).resolves.toEqual({ status: 'cancelled' });
    expect(f.spawned[0].terminated).toBe(true);
    const second = client.run(request());
    f.flush();
    await expect(second).resolves.toMatchObject({ status: 'done' });
    expect(f.spawned).toHaveLength(2);
  });

  it('reports a crashed worker as a failed run', async () => {
    const f = fakeWorkers(() => tinyPlan);
    const client = new PlanClient(f.spawn);
    const p = client.run(request());
    f.spawned[0].w.onerror?.({ message: 'out of memory' });
    await expect(p).resolves.toEqual({ status: 'failed', message: 'planner crashed: out of memory' });
  });

  it('ends a run whose worker sends a malformed progress report, naming the field, and plans the next in a fresh worker', async () => {
    const bad: [Partial<PlanProgress> | string, RegExp][] = [
      [{ done: 9 }, /^the planner sent a malformed message: progress\.done: done exceeds total$/],
      [{ phase: 'thinking' as PlanProgress['phase'] }, /^the planner sent a malformed message: progress\.phase: /],
      [{ total: -1 }, /^the planner sent a malformed message: progress\.total: /],
      [{ sequence: undefined }, /^the planner sent a malformed message: progress\.sequence: /],
    ];
    for (const [over, message] of bad) {
      const f = fakeWorkers(() => tinyPlan);
      const client = new PlanClient(f.spawn);
      const seen: PlanProgress[] = [];
      const p = client.run(request(), (d) => seen.push(d));
      f.spawned[0].w.onmessage?.({ data: { type: 'progress', id: 1, progress: { ...report, ...(over as object) } } as unknown as FromWorker });
      await expect(p).resolves.toEqual({ status: 'failed', message: expect.stringMatching(message) });
      expect(seen).toEqual([]);
      expect(f.spawned[0].terminated).toBe(true);
      const next = client.run(request());
      f.flush();
      await expect(next).resolves.toMatchObject({ status: 'done' });
      expect(f.spawned).toHaveLength(2);
    }
  });

  it('reads every message the worker handler posts as valid, and refuses ones of no known type', () => {
    const out: FromWorker[] = [];
    createWorkerHandler((_r, h) => { h.progress(report); return tinyPlan; }, (m) => out.push(m))({ type: 'plan', id: 1, request: request() });
    createWorkerHandler(() => { throw new PlanFailure('stuck', [{ message: 'm', cells: [[1, 2, 3]] }]); }, (m) => out.push(m))({ type: 'plan', id: 2, request: request() });
    expect(out.map((m) => readFromWorker(m).ok)).toEqual([true, true, true]);
    expect(readFromWorker({ type: 'progres', id: 1 })).toEqual({ ok: false, error: expect.stringMatching(/^the planner sent a malformed message: type: /) });
    expect(readFromWorker(null).ok).toBe(false);
  });

  it('reports a planner error as a failed run with its message', async () => {
    const f = fakeWorkers(() => { throw new Error('no path to [4,0,0]'); });
    const client = new PlanClient(f.spawn);
    const p = client.run(request());
    f.flush();
    await expect(p).resolves.toEqual({ status: 'failed', message: 'no path to [4,0,0]' });
  });
});
