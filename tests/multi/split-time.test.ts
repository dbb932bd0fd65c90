import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti, prepareMulti, type MultiOptions, type MultiPlan } from '../../src/core/plan/multi/plan.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { planMultiOnWorkers, regionQueue, regionThreads } from '../../src/cli/plan-workers.ts';
import { planProblems } from '../plan/helpers.ts';

const cubeSpec = (n: number): BuildSpec => ({ pitch_mm: 101.6, gravity: true, target: shapeFromSpec(`cube:${n}`).voxels, seed: [], stations: [] });

/** A clock that moves one ms each time it is read: the same plan reads it at the same points, so budgets in it are exact. */
function ticking(): () => number {
  let t = 0;
  return () => ++t;
}

describe('the time budget of a split build', () => {
  // 10³ with 4 robots at two stations, split: two regions of 500 voxels, planned one after another.
  const OPTS: MultiOptions = { robots: 4, stations: 2, split: true };
  const plan = (maxMs: number): MultiPlan => planMulti(cubeSpec(10), { ...OPTS, maxMs, now: ticking() });
  // What each region needs, in the ticking clock's ms.
  const needs = (() => {
    const p = plan(1e9);
    expect(p.report.status).toBe('complete');
    return p.report.regions!.map((g) => g.planning_ms);
  })();

  it('is one deadline for all regions: with 90 % of what they need, the first completes on more than an even share and the second gets what it left', () => {
    const budget = Math.floor(0.9 * (needs[0] + needs[1]));
    expect(needs[0]).toBeGreaterThan(budget / 2);
    const p = plan(budget);
    const [first, second] = p.report.regions!;
    expect(first).toMatchObject({ status: 'complete', planning_ms: needs[0] });
    expect(second.status).toBe('deadline');
    expect(second.placed).toBeGreaterThan(0);
    // The second ran until the deadline, on everything the first left of the budget.
    expect(first.planning_ms + second.planning_ms).toBeGreaterThan(0.99 * budget);
    // (A schedule looks at the clock between steps, so it may pass the deadline by a step.)
    expect(first.planning_ms + second.planning_ms).toBeLessThan(1.01 * budget);
    expect(p.report.status).toBe('deadline');
    expect(p.report.placed).toBe(500 + second.placed);
    const problems = planProblems(planDocOf(p.header, p.log));
    expect(problems.length).toBeGreaterThan(0);
    expect(problems.every((q) => q.startsWith('rule 6'))).toBe(true);
  });

  it('does not start a region when the regions before it have spent the budget, and says so', () => {
    const p = plan(Math.floor(0.5 * needs[0]));
    const [first, second] = p.report.regions!;
    expect(first.status).toBe('deadline');
    expect(second).toMatchObject({ status: 'deadline', placed: 0, planning_ms: 0, reason: 'planning time ran out before the region started' });
    expect(p.report.placed).toBe(first.placed);
  });
});

describe('threads for the regions of a split build', () => {
  it('gives each region a thread when they do not outnumber the cores', () => {
    expect(regionThreads([5], 2)).toBe(1);
    expect(regionThreads([5, 1], 2)).toBe(2);
    expect(regionThreads([3, 3, 3, 3], 4)).toBe(4);
  });

  it('gives each region a thread when queueing them on one thread per core would end much later than sharing the cores', () => {
    // Three alike on two cores: 2 regions' time queued against 1.5 shared.
    expect(regionThreads([6175, 5700, 3750], 2)).toBe(3);
    expect(regionThreads([5, 5, 5, 5, 5], 2)).toBe(5);
  });

  it('keeps one thread per core when the queue ends about as soon: four alike on two cores, or one region longer than the rest together', () => {
    expect(regionThreads([3775, 4050, 3900, 3900], 2)).toBe(2);
    expect(regionThreads([10, 4, 4], 2)).toBe(2);
    expect(regionThreads([4, 4, 4], 1)).toBe(1);
  });

  it('queues the regions and sizes their threads by split.ts\'s work estimate, not by their voxel counts', () => {
    const job = (work: number, voxels: number) => ({ work, target: Array.from({ length: voxels }, (_, i) => [i, 0, 0]) });
    // By voxels these three are alike (one thread each on two cores); by work the first is longer than the rest together.
    expect(regionQueue([job(10, 5), job(4, 5), job(4, 5)], 2)).toEqual({ order: [0, 1, 2], threads: 2 });
    // The fewest voxels but the most work goes first; equal work keeps index order.
    expect(regionQueue([job(4, 500), job(9, 100), job(4, 900)], 2).order).toEqual([1, 0, 2]);
  });

  it('plans three regions on two cores, one thread each, to the same plan as one after another in-process', async () => {
    const o: MultiOptions = { robots: 3, stations: 3, split: true, maxMs: 120_000 };
    expect(regionQueue(prepareMulti(cubeSpec(10), o).jobs!, 2).threads).toBe(3);
    const alone = planMulti(cubeSpec(10), o);
    const shared = await planMultiOnWorkers(cubeSpec(10), o, 2);
    expect(shared.report.split).toBe('3 regions');
    expect(shared.report.status).toBe('complete');
    const doc = planDocOf(shared.header, shared.log);
    expect(doc).toEqual(planDocOf(alone.header, alone.log));
    expect(planProblems(doc)).toEqual([]);
  }, 120_000);
});
