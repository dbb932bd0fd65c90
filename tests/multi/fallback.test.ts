import { describe, expect, it } from 'vitest';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { plannedOrder } from '../../src/app/sim/panel.ts';
import { planProblems } from '../plan/helpers.ts';

// Designs of bench/stuck-fuzz.bench.ts (seed 20261213; the design's number there), on default pads as
// `plan --robots R --stations S` lays them out. Every schedule of the scheduler's portfolio deadlocks on
// them (a voxel carried to a placement no pose reaches any more: the greedy choice sealed it).
/** Design 15: a two-high bar on the table with a bump. */
const BAR: Cell[] = [[1, 0, 0], [1, 0, 1], [0, 0, 0], [0, 0, 1], [2, 0, 1], [1, 0, 2], [1, 1, 1], [2, 0, 2]];
/** Design 10: a column five high beside one three high. */
const COLUMNS: Cell[] = [[0, 3, 0], [1, 3, 0], [0, 3, 1], [0, 3, 2], [1, 3, 1], [0, 4, 0], [0, 3, 3], [0, 3, 4], [0, 4, 1], [0, 4, 2]];
/** Design 39: a column four high on a two-wide wall. */
const WALL: Cell[] = [[2, 5, 0], [3, 5, 0], [2, 5, 1], [3, 5, 1], [2, 5, 2], [2, 4, 0], [2, 5, 3], [2, 4, 1], [2, 4, 2]];
/** Design 27: a block three wide with a post and a tail. */
const BLOCK: Cell[] = [[5, 1, 0], [5, 1, 1], [5, 2, 0], [6, 1, 1], [6, 0, 1], [6, 1, 0], [5, 2, 1], [5, 1, 2], [6, 2, 0], [6, 2, 1], [5, 1, 3], [6, 0, 0], [6, 1, 2], [7, 1, 1], [6, 2, 2], [5, 0, 0], [7, 1, 0], [4, 1, 0]];
/** Design 13: a tower six high on an L of walls; the single-robot planner's orders and backtracking stop short of it on this layout. */
const TOWER: Cell[] = [[3, 5, 0], [3, 5, 1], [2, 5, 0], [3, 5, 2], [1, 5, 0], [3, 4, 1], [3, 4, 2], [3, 3, 2], [3, 4, 0], [2, 5, 1], [4, 4, 0], [4, 4, 1], [4, 4, 2], [2, 4, 0], [5, 4, 0], [3, 3, 1], [5, 4, 1], [3, 3, 0], [4, 4, 3], [2, 5, 2], [4, 5, 0], [2, 5, 3], [3, 4, 3], [2, 4, 3], [3, 5, 3], [2, 4, 1], [2, 4, 4], [2, 5, 4], [2, 5, 5], [3, 3, 3], [4, 5, 1], [4, 3, 3], [5, 4, 2], [3, 5, 4]];
/** Design 3: an arch of three over a gap; the exact search (tests/plan/exact.ts) proves one robot cannot build it from its pad. */
const ARCH: Cell[] = [[2, 5, 0], [3, 5, 0], [1, 5, 0], [1, 5, 1], [2, 5, 1], [2, 4, 1], [1, 5, 2], [2, 5, 2], [3, 5, 2]];

/**
 * Each test plans with every fallback (the portfolio twice, the single-robot planner per start): 3–17 s
 * alone at load 8, up to 36 s at load 16.
 */
const SLOW = 120_000;

const plan = (target: Cell[], robots: number, stations: number) =>
  planMulti({ pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] }, { robots, stations, maxMs: 60_000 });

describe('the multi-robot planner when every schedule deadlocks', () => {
  it('one robot at one station completes a design the scheduler deadlocks on, in the single-robot planner\'s order', () => {
    const r = plan(BAR, 1, 1);
    expect(r.report.reason).toBe('');
    expect(r.report.status).toBe('complete');
    expect(r.report.placed).toBe(BAR.length);
    expect(r.report.fallback).toMatch(/^R1 built alone in the single-robot planner's order \(manhattan.*\): the schedules stopped with deadlock \(no robot can make progress/);
    expect(r.header.stats.sequence).toMatch(/^manhattan.*, one robot$/);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  }, SLOW);

  it('four robots at four stations complete a design they deadlock on: one builds it alone while the others stay on their pads', () => {
    const r = plan(BLOCK, 4, 4);
    expect(r.report.status).toBe('complete');
    expect(r.report.fallback).toMatch(/built alone in the single-robot planner's order/);
    expect(r.report.active_robots).toBe(1);
    // Only the builder moves; the verifier checks its walks and sweeps against the others' bodies.
    expect(new Set(r.log.robot.subarray(0, r.log.length)).size).toBe(1);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  }, SLOW);

  it('four robots at four stations build a design they deadlock on in the order one robot completed, sooner than that robot alone', () => {
    const r = plan(COLUMNS, 4, 4);
    expect(r.report.status).toBe('complete');
    expect(r.report.fallback).toMatch(/^every robot in the order R\d completed alone in the single-robot planner/);
    expect(new Set(r.log.robot.subarray(0, r.log.length)).size).toBeGreaterThan(1);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    // That robot's plan alone, for the comparison: the single planner on the same layout, from its start.
    const builder = r.header.robots.find((q) => r.report.fallback!.startsWith(`every robot in the order ${q.id} `))!;
    const alone = simulateSingle({ pitch_mm: 101.6, gravity: true, target: COLUMNS, seed: r.header.seed, stations: r.header.stations }, { start: builder.start });
    expect(alone.status).toBe('ok');
    expect(r.report.makespan_s).toBeLessThan(alone.report.makespan_s);
  }, SLOW);

  // The wall's top (2,4,2) is placed from the top of the wall, and (2,5,2) then only from the wall's
  // side, from which the robot gets down over (2,5,2) itself: the access checks had refused (2,4,2) for
  // leaving no placement of (2,5,2) that gets back to parking without it.
  it('four robots at four stations complete a design they deadlock on when a placed voxel may be the placer\'s way back', () => {
    const r = plan(WALL, 4, 4);
    expect(r.report.status).toBe('complete');
    expect(r.report.fallback).toMatch(/^scheduled again letting each placement's voxel be the placer's way back: the schedules stopped with deadlock/);
    expect(r.header.stats.sequence).toMatch(/^(stepped|rank|pyramid|manhattan) \(placed voxels as ways back\)$/);
    // The app reads the order's name off it (a name, or a name and why).
    expect(plannedOrder(r.header.stats)).not.toBeNull();
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  }, SLOW);

  it('one robot at four stations completes a design that neither the scheduler nor the single-robot planner completes, with placed voxels as ways back', () => {
    const r = plan(TOWER, 1, 4);
    expect(r.report.status).toBe('complete');
    expect(r.report.fallback).toMatch(/^scheduled again letting each placement's voxel be the placer's way back/);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    const single = simulateSingle({ pitch_mm: 101.6, gravity: true, target: TOWER, seed: r.header.seed, stations: r.header.stations }, { start: r.header.robots[0].start, maxMs: 20_000 });
    expect(single.status).not.toBe('ok');
  }, SLOW);

  it('a design one robot cannot build stops with deadlock and a one-line reason naming where each planner stopped', () => {
    const t0 = performance.now();
    const r = plan(ARCH, 1, 1);
    expect(r.report.status).toBe('deadlock');
    expect(r.report.reason).toMatch(/^no robot can make progress at t = \d+ s \(\d of 9 voxels placed.*; scheduled again letting placed voxels be ways back: deadlock at \d of 9; one robot alone in the single-robot planner: R1: stuck at \d of 9$/);
    expect(r.report.reason).not.toMatch(/\n/);
    expect(r.report.fallback).toBeUndefined();
    // Well within the budget (no hang): the single planner's backtracking runs out of placements to try.
    expect(performance.now() - t0).toBeLessThan(30_000);
    // The plan up to where it stopped is valid but for the cells never filled (contract rule 6).
    expect(planProblems(planDocOf(r.header, r.log)).filter((p) => !p.startsWith('rule 6'))).toEqual([]);
  }, SLOW);
});
