import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { formatCount, formatDuration, progressText, PROGRESS_INTERVAL_MS, ProgressMeter, SEARCHING_AFTER_MS, type PlanProgress } from '../../src/core/plan/progress.ts';
import { FLOOD_BATCH, lowerBound } from '../../src/core/plan/bounds.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { planMultiOnWorkers } from '../../src/cli/plan-workers.ts';
import { planProblems } from './helpers.ts';

const cube = (n: number): BuildSpec => ({ pitch_mm: 101.6, gravity: true, target: shapeFromSpec(`cube:${n}`).voxels, seed: [], stations: [] });

/** A hook that keeps every report. */
function recorder(): { seen: PlanProgress[]; hook: (p: PlanProgress) => void } {
  const seen: PlanProgress[] = [];
  return { seen, hook: (p) => seen.push({ ...p }) };
}

/** Every report's done and total at least the one before, done never above total, the last done = total. */
function expectMonotoneToTotal(seen: readonly PlanProgress[]): void {
  expect(seen.length).toBeGreaterThan(1);
  for (let i = 1; i < seen.length; i++) {
    expect(seen[i].done).toBeGreaterThanOrEqual(seen[i - 1].done);
    expect(seen[i].total).toBeGreaterThanOrEqual(seen[i - 1].total);
  }
  for (const p of seen) expect(p.done).toBeLessThanOrEqual(p.total);
  const last = seen.at(-1)!;
  expect(last).toMatchObject({ phase: 'done', done: last.total });
}

describe('the progress meter', () => {
  it('reports placements at most once an interval, but every schedule start, phase change and the end at once', () => {
    let t = 0;
    const { seen, hook } = recorder();
    const m = new ProgressMeter(hook, 100, () => t);
    m.expect(100, 2);
    m.begin('stepped', 100);
    for (let n = 1; n <= 100; n++) { t += 10; m.placed(n); }
    m.end();
    m.begin('rank', 100);
    m.phase('bound');
    m.finish();
    // 1000 ms of placing at one report per 100 ms, plus two starts, the bound and the end.
    const placing = seen.filter((p) => p.phase === 'placing' && p.placed > 0);
    expect(placing.length).toBe(1000 / PROGRESS_INTERVAL_MS);
    expect(seen).toHaveLength(placing.length + 4);
    expect(seen[0]).toMatchObject({ phase: 'placing', done: 0, total: 200, schedule: 1, schedules: 2, sequence: 'stepped' });
    expect(seen.find((p) => p.sequence === 'rank')).toMatchObject({ done: 100, total: 200, schedule: 2, placed: 0 });
    expect(seen.at(-1)).toMatchObject({ phase: 'done', done: 200, total: 200 });
  });

  it('counts a schedule that stops short as used up and adds an unexpected retry to the total, so neither falls', () => {
    const { seen, hook } = recorder();
    const m = new ProgressMeter(hook, 10, () => 0, 0);
    m.expect(10);
    m.begin('manhattan', 10);
    m.placed(7);
    m.end();
    m.begin('manhattan, farthest first', 10);
    expect(seen.at(-1)).toMatchObject({ done: 10, total: 20, schedule: 2, schedules: 2 });
    m.placed(3);
    expect(seen.at(-1)).toMatchObject({ done: 13, total: 20, placed: 3 });
    m.end();
    m.finish();
    expectMonotoneToTotal(seen);
  });

  it("sums a split build's regions and counts a region finished when it reports done", () => {
    const { seen, hook } = recorder();
    const m = new ProgressMeter(hook, 30, () => 0, 0);
    m.split([10, 20]);
    const region = (done: number, total: number, phase: PlanProgress['phase'] = 'placing'): PlanProgress =>
      ({ phase, done, total, schedule: 1, schedules: 1, sequence: 'stepped', placed: done, voxels: total, regions: 0, searches: 0, expansions: 0 });
    m.part(1, region(5, 20));
    expect(seen.at(-1)).toMatchObject({ done: 5, total: 30, regions: 2, schedule: 0, schedules: 2 });
    m.part(0, region(10, 10, 'done'));
    expect(seen.at(-1)).toMatchObject({ done: 15, total: 30, schedule: 1 });
    m.merge();
    m.finish();
    expect(seen.at(-1)).toMatchObject({ phase: 'done', done: 30, total: 30 });
  });

  it('reports nothing and counts nothing without a hook', () => {
    const m = new ProgressMeter(undefined, 10, () => { throw new Error('the clock must not be read'); });
    m.expect(10); m.begin('rank', 10); m.placed(4); m.searched(50); m.expanded(1000); m.end(); m.phase('bound'); m.split([5, 5]); m.finish();
  });

  it('keeps a heartbeat while nothing is placed: searches and expansions advance in reports at most once an interval, and the phase turns to searching', () => {
    let t = 0;
    const { seen, hook } = recorder();
    const m = new ProgressMeter(hook, 10, () => t);
    m.expect(10);
    m.begin('stepped', 10);
    t += 10; m.placed(1);
    // Two seconds of searches that place nothing (a stuck schedule's deadlock checks), one every 10 ms.
    for (let i = 0; i < 199; i++) { t += 10; m.searched(7); }
    const searching = seen.slice(1);
    expect(searching.length).toBe(2000 / PROGRESS_INTERVAL_MS);
    for (let i = 1; i < searching.length; i++) expect(searching[i].searches).toBeGreaterThan(searching[i - 1].searches);
    expect(searching.every((p) => p.done === 1)).toBe(true);
    // 'placing' until nothing has been placed for SEARCHING_AFTER_MS, then 'searching'.
    expect(searching.filter((p) => p.phase === 'placing')).toHaveLength(SEARCHING_AFTER_MS / PROGRESS_INTERVAL_MS);
    expect(searching.at(-1)).toMatchObject({ phase: 'searching', searches: 199, expansions: 1393 });
    expect(progressText(searching.at(-1)!)).toBe('10 % (stepped), searching · 199 searches');
    // A placement ends it; the lower bound's expansions keep the beat after the placements.
    t += 100; m.placed(2);
    expect(seen.at(-1)).toMatchObject({ phase: 'placing', placed: 2 });
    m.end(); m.phase('bound');
    for (let i = 0; i < 10; i++) { t += 100; m.expanded(FLOOD_BATCH); }
    expect(seen.at(-1)).toMatchObject({ phase: 'bound', expansions: 1393 + 10 * FLOOD_BATCH });
    expect(progressText(seen.at(-1)!)).toBe(`100 %, lower bound · ${formatCount(1393 + 10 * FLOOD_BATCH)} poses searched`);
  });

  it("says a split build's regions are starting until one reports, and sums their heartbeats, keeping them after the merge", () => {
    const { seen, hook } = recorder();
    const m = new ProgressMeter(hook, 30, () => 0, 0);
    m.split([10, 20]);
    expect(seen.at(-1)).toMatchObject({ phase: 'starting', regions: 2, done: 0, total: 30 });
    expect(progressText(seen.at(-1)!)).toBe('0 % (2 regions starting)');
    const region = (searches: number, phase: PlanProgress['phase'] = 'placing'): PlanProgress =>
      ({ phase, done: 1, total: 10, schedule: 1, schedules: 1, sequence: 'stepped', placed: 1, voxels: 10, regions: 0, searches, expansions: 10 * searches });
    m.part(0, region(3, 'searching'));
    expect(seen.at(-1)).toMatchObject({ phase: 'searching', searches: 3, expansions: 30 });
    m.part(1, region(4));
    expect(seen.at(-1)).toMatchObject({ phase: 'placing', searches: 7, expansions: 70 });
    m.merge();
    m.phase('bound');
    expect(seen.at(-1)).toMatchObject({ phase: 'bound', searches: 7, expansions: 70 });
  });
});

describe('progress of the planners', () => {
  it('reports a 10³ one-robot plan from 0 to all of its voxels, monotone, a bounded number of times, without changing the plan', () => {
    const target = cube(10).target;
    const lay = defaultLayout(target, 1, 1);
    const spec: BuildSpec = { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations };
    const { seen, hook } = recorder();
    const r = simulateSingle(spec, { onProgress: hook });
    expect(r.status).toBe('ok');
    const doc = planDocOf(r.header, r.log);
    expect(planProblems(doc)).toEqual([]);
    expectMonotoneToTotal(seen);
    expect(seen[0]).toMatchObject({ phase: 'placing', done: 0, total: 1000, schedule: 1, sequence: 'manhattan' });
    expect(seen.some((p) => p.phase === 'bound')).toBe(true);
    expect(seen.at(-1)!.total).toBe(1000 * seen.at(-1)!.schedules);
    // Once per interval of planning, plus each order tried, the bound and the end.
    expect(seen.length).toBeLessThanOrEqual(Math.ceil(r.report.planning_ms / PROGRESS_INTERVAL_MS) + seen.at(-1)!.schedules + 3);
    // The heartbeat: every A* search counted, never falling.
    for (let i = 1; i < seen.length; i++) expect(seen[i].expansions).toBeGreaterThanOrEqual(seen[i - 1].expansions);
    expect(seen.at(-1)!.expansions).toBeGreaterThanOrEqual(r.report.expansions);
    // The hook is never needed and changes nothing.
    const quiet = simulateSingle(spec);
    expect(planDocOf(quiet.header, quiet.log).motions).toEqual(doc.motions);
  });

  it('reports the portfolio of an 8³ cube with 2 robots at 4 stations as four candidates known from the start (the pyramid in lanes and without), ending at 4 × 512', () => {
    const { seen, hook } = recorder();
    const m = planMulti(cube(8), { robots: 2, stations: 4, onProgress: hook });
    expect(m.report.status).toBe('complete');
    expect(planProblems(planDocOf(m.header, m.log))).toEqual([]);
    expectMonotoneToTotal(seen);
    expect(seen[0]).toMatchObject({ done: 0, total: 2048, schedule: 1, schedules: 4, sequence: 'stepped' });
    const starts = seen.filter((p, i) => p.phase === 'placing' && (i === 0 || p.schedule !== seen[i - 1].schedule)).map((p) => `${p.schedule} ${p.sequence}`);
    expect(starts).toEqual(['1 stepped', '2 rank', '3 pyramid', '4 pyramid without lanes']);
    expect(seen.at(-1)!.total).toBe(2048);
    expect(seen.length).toBeLessThanOrEqual(Math.ceil(m.report.planning_ms / PROGRESS_INTERVAL_MS) + 4 + 3);
    expect(progressText(seen.find((p) => p.schedule === 2)!)).toMatch(/^\d+ % \(candidate 2 of 4: rank\)( · \d+ searches)?$/);
    // Every path search of every schedule is in the heartbeat.
    expect(seen.at(-1)!.searches).toBe(m.report.searches);
    expect(seen.at(-1)!.expansions).toBeGreaterThanOrEqual(m.report.expansions);
  });

  it('sums the regions of a split build planned on worker threads, reported from the threads while they plan', async () => {
    const { seen, hook } = recorder();
    const m = await planMultiOnWorkers(cube(8), { robots: 4, stations: 2, split: true, onProgress: hook }, 2);
    expect(m.report.split).toBe('2 regions');
    expect(m.report.status).toBe('complete');
    expect(planProblems(planDocOf(m.header, m.log))).toEqual([]);
    expectMonotoneToTotal(seen);
    const during = seen.filter((p) => p.regions === 2 && p.done > 0 && p.done < p.total);
    expect(during.length).toBeGreaterThan(0);
    expect(seen[0]).toMatchObject({ regions: 2, total: 512 });
    expect(progressText(during[0])).toMatch(/^\d+ % \(2 regions, [01] done\)(, searching)?( · \d+ searches)?$/);
    expect(seen[0]).toMatchObject({ phase: 'starting' });
    expect(seen.at(-1)!.searches).toBe(m.report.searches);
  });
});

describe("the lower bound's heartbeat", () => {
  it('hears of its pose searches in batches, without changing the bound', () => {
    const target = cube(12).target;
    const lay = defaultLayout(target, 1, 1);
    const inp = { target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true, robots: 1, moveS: 10, pickS: 10, placeS: 10 };
    let heard = 0, calls = 0;
    const b = lowerBound({ ...inp, onExpanded: (n) => { heard += n; calls++; } });
    // Five searches with gravity (two plain, three for the column bound), each over at most the poses reached.
    expect(calls).toBeGreaterThan(0);
    expect(heard).toBe(calls * FLOOD_BATCH);
    expect(heard).toBeLessThanOrEqual(5 * b.poses);
    expect(lowerBound(inp)).toEqual(b);
  });
});

describe('progress and duration text', () => {
  const p = (over: Partial<PlanProgress>): PlanProgress => ({ phase: 'placing', done: 41, total: 100, schedule: 1, schedules: 1, sequence: 'manhattan', placed: 41, voxels: 100, regions: 0, searches: 0, expansions: 0, ...over });

  it('rounds the percentage down and names the candidate, the single order, the bound or the end', () => {
    expect(progressText(p({ done: 999, total: 1000 }))).toBe('99 % (manhattan)');
    expect(progressText(p({ schedule: 2, schedules: 3, sequence: 'rank' }))).toBe('41 % (candidate 2 of 3: rank)');
    expect(progressText(p({ phase: 'bound', done: 100 }))).toBe('100 %, lower bound');
    expect(progressText(p({ phase: 'done', done: 100 }))).toBe('100 %');
    expect(progressText(p({ total: 0, done: 0, schedule: 0 }))).toBe('0 %');
  });

  it('writes durations as s, min and s, or h and min from an hour, leaving out zero parts', () => {
    expect(formatDuration(0)).toBe('0 s');
    expect(formatDuration(59.4)).toBe('59 s');
    expect(formatDuration(59.6)).toBe('1 min');
    expect(formatDuration(725)).toBe('12 min 5 s');
    expect(formatDuration(3600)).toBe('1 h');
    // A 10³ cube with one robot: 4609.67 min.
    expect(formatDuration(4609.67 * 60)).toBe('76 h 50 min');
    expect(formatDuration(-1)).toBe('—');
    expect(formatDuration(Number.NaN)).toBe('—');
  });
});
