import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { lowerBound, type BoundInput } from '../../src/core/plan/bounds.ts';
import type { Cell, Pose, Station } from '../../src/core/plan/planfile.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { optimalSingle, seedPoses } from './exact.ts';
import { SEED, STATIONS, box } from './helpers.ts';

/** The bound for a single robot at the exhaustive search's timing (every motion 10 s). */
const bound1 = (target: Cell[], start: Pose, seed: Cell[] = SEED, stations: Station[] = STATIONS, gravity = true): number =>
  lowerBound({ target, seed, supplies: stations.map((s) => s.supply), gravity, robots: 1, starts: [start], moveS: 10, pickS: 10, placeS: 10 }).bound_s;

/** The seed pose that picks from S1 without moving (the planner's default start). */
const atStation = seedPoses(SEED, STATIONS, true).find((p) => p.back.cell[0] === -2 && p.front.cell[0] === -3 && p.back.face === '+z')!;

/** Optimum by exhaustive search, its plan checked by the verifier; returns the optimal makespan (s). */
function optimum(target: Cell[], start: Pose, seed: Cell[] = SEED, stations: Station[] = STATIONS, gravity = true): number {
  const r = optimalSingle({ target, seed, stations, gravity, start });
  expect(r.status).toBe('optimal');
  expect(verifyPlan(r.plan!).problems.map(formatProblem)).toEqual([]);
  return r.plan!.stats.makespan_s;
}

describe('lowerBound against the exact single-robot optimum', () => {
  it.each([
    ['one voxel', box(1, 1, 1)], ['a beam of 2', box(2, 1, 1)], ['a beam of 4', box(4, 1, 1)],
    ['a 2×2 plate', box(2, 2, 1)], ['a 2×3 plate', box(2, 3, 1)], ['a column of 2', box(1, 1, 2)],
    ['an L of three', [[0, 0, 0], [1, 0, 0], [1, 1, 0]] as Cell[]], ['a beam of 3 with a voxel on top', [...box(3, 1, 1), [2, 0, 1]] as Cell[]],
    ["a 3×3 plate (the paper's 2D demonstration)", box(3, 3, 1)],
  ])('never exceeds the optimum and is within 15 %% of it for %s', (_name, target) => {
    const opt = optimum(target, atStation);
    const b = bound1(target, atStation);
    expect(b).toBeLessThanOrEqual(opt);
    expect(b).toBeGreaterThanOrEqual(0.85 * opt);
  });

  it('counts the walk from a start pose away from the station, and stays below the optimum from every seed pose', () => {
    const target = box(2, 1, 1);
    const poses = seedPoses(SEED, STATIONS, true);
    expect(poses.length).toBeGreaterThan(2);
    const bounds = poses.map((p) => bound1(target, p));
    for (let i = 0; i < poses.length; i++) {
      const r = optimalSingle({ target, seed: SEED, stations: STATIONS, gravity: true, start: poses[i] });
      if (r.status !== 'optimal') continue; // a pose on the side of the seed row may have no way anywhere
      expect(bounds[i]).toBeLessThanOrEqual(r.plan!.stats.makespan_s);
    }
    expect(Math.max(...bounds)).toBeGreaterThan(bound1(target, atStation));
  });

  it('never exceeds the optimum without gravity either', () => {
    const target: Cell[] = [[0, 0, 0], [1, 0, 0], [1, 0, 1]];
    const opt = optimum(target, atStation, SEED, STATIONS, false);
    expect(bound1(target, atStation, SEED, STATIONS, false)).toBeLessThanOrEqual(opt);
  });

  it('never exceeds the optimum on random small structures grown from the seed, from random seed poses', () => {
    // Upright poses only: on the side of a one-voxel-high row the robot can never turn, so nothing is buildable from there.
    const poses = seedPoses(SEED, STATIONS, true).filter((q) => q.back.face === '+z');
    const grow = (steps: number[]): Cell[] => {
      // Each step adds a face neighbour (+x, ±y, +z) of a cell already there, starting next to the seed.
      const cells: Cell[] = [[0, 0, 0]];
      const has = (c: Cell) => cells.some((d) => d[0] === c[0] && d[1] === c[1] && d[2] === c[2]);
      for (const s of steps) {
        const from = cells[s % cells.length];
        const dir = [[1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]][(s >> 4) % 4];
        const c: Cell = [from[0] + dir[0], from[1] + dir[1], from[2] + dir[2]];
        if (!has(c) && c[0] >= 0) cells.push(c);
      }
      return cells;
    };
    let checked = 0;
    fc.assert(fc.property(fc.array(fc.nat(255), { minLength: 0, maxLength: 4 }), fc.nat(poses.length - 1), (steps, p) => {
      const target = grow(steps);
      const r = optimalSingle({ target, seed: SEED, stations: STATIONS, gravity: true, start: poses[p], maxStates: 1_500_000 });
      if (r.status !== 'optimal') return true;
      checked++;
      return bound1(target, poses[p]) <= r.plan!.stats.makespan_s;
    }), { seed: 20261212, numRuns: 40 });
    expect(checked).toBeGreaterThan(30);
  });
});

describe('lowerBound terms', () => {
  const input = (target: Cell[], robots: number, supplies: Cell[] = [[-4, 0, 0]]): BoundInput =>
    ({ target, seed: SEED, supplies, gravity: true, robots, moveS: 10, pickS: 10, placeS: 10 });

  it('is zero for an empty target and refuses no robots or no station', () => {
    expect(lowerBound(input([], 1)).bound_s).toBe(0);
    expect(() => lowerBound(input(box(2, 1, 1), 0))).toThrow(/at least one robot/);
    expect(() => lowerBound(input(box(2, 1, 1), 1, []))).toThrow(/one station/);
  });

  it('leaves out target cells that no pose reachable from a station can place, and counts them', () => {
    const far: Cell = [20, 20, 0];
    const b = lowerBound(input([...box(2, 1, 1), far], 1));
    expect(b.unreachable).toBe(1);
    expect(b.bound_s).toBe(lowerBound(input(box(2, 1, 1), 1)).bound_s);
  });

  it('is bound by the busiest station when picks dominate: ⌈N/S⌉ picks one after another', () => {
    const target = box(4, 4, 1);
    const b = lowerBound({ ...input(target, 16), pickS: 1000 });
    expect(b.bound_s).toBe(b.station_s);
    expect(b.station_s).toBeGreaterThanOrEqual(16 * 1000);
  });

  it('with many robots is held up by the longest single trip', () => {
    const b = lowerBound(input(box(8, 1, 1), 50));
    expect(b.bound_s).toBe(b.trip_s);
    expect(b.trip_s).toBe(10 * b.max_last + 20);
  });

  it('never grows as robots are added and stays above zero', () => {
    const target = box(5, 5, 2);
    const bs = [1, 2, 4, 8].map((r) => lowerBound(input(target, r)).bound_s);
    for (let i = 1; i < bs.length; i++) expect(bs[i]).toBeLessThanOrEqual(bs[i - 1]);
    expect(bs[3]).toBeGreaterThan(0);
  });
});
