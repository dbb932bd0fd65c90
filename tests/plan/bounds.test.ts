import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { boundTrip, columnSearches, countingBound, lowerBound, maySearches, type BoundInput } from '../../src/core/plan/bounds.ts';
import { FACE_DIR, faceId } from '../../src/core/lattice/faces.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { idToPose } from '../../src/core/robot/primitives.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { optimalSingle, seedPoses } from './exact.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { planDocOf, type Cell, type Pose, type Station } from '../../src/core/plan/planfile.ts';
import { SEED, STATIONS, box, planProblems } from './helpers.ts';

/**
 * The bound for a single robot at the exhaustive search's timing (every motion 10 s): the column bound,
 * which is never below bound_s (checked below), so every comparison with an optimum checks both.
 */
const bound1 = (target: Cell[], start: Pose, seed: Cell[] = SEED, stations: Station[] = STATIONS, gravity = true): number =>
  lowerBound({ target, seed, supplies: stations.map((s) => s.supply), gravity, robots: 1, starts: [start], moveS: 10, pickS: 10, placeS: 10 }).column_s;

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
  ])('never exceeds the optimum of %s and is within 15 percent of it', (_name, target) => {
    const opt = optimum(target, atStation);
    const b = bound1(target, atStation);
    expect(b).toBeLessThanOrEqual(opt);
    expect(b).toBeGreaterThanOrEqual(0.85 * opt);
  });

  it.each([
    ['a 2×2×2 cube', 1, box(2, 2, 2)], ['a 2×2×2 cube', 4, box(2, 2, 2)], ['a 2×3×2 block', 1, box(2, 3, 2)],
    ['pyramid:3', 1, shapeFromSpec('pyramid:3').voxels], ['a 2×2 plate', 4, box(2, 2, 1)],
  ])('never exceeds the optimum of %s on the default layout at %i station(s), the column bound within a fifth of it', (_name, stations, target) => {
    const lay = defaultLayout(target, stations, 1), start = lay.robots[0].start;
    const opt = optimum(target, start, lay.seed, lay.stations);
    const b = lowerBound({ target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true, robots: 1, starts: [start], moveS: 10, pickS: 10, placeS: 10 });
    expect(b.bound_s).toBeLessThanOrEqual(b.column_s);
    expect(b.column_s).toBeLessThanOrEqual(opt);
    expect(b.column_s).toBeGreaterThanOrEqual(0.8 * opt);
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

  it('never exceeds the optimum when a second station beside the build shortens the later trips', () => {
    // Loose here (the optimum is 1.6× it): the bound lets every trip use S2, which only the built beam reaches.
    const stations: Station[] = [...STATIONS, { id: 'S2', supply: [2, 1, 0] }];
    const target = box(5, 1, 1);
    const b = bound1(target, atStation, SEED, stations);
    expect(b).toBeLessThanOrEqual(optimum(target, atStation, SEED, stations));
    expect(b).toBeLessThan(bound1(target, atStation));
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

describe('lowerBound against multi-robot plans', () => {
  it('is never beaten by a complete two- or three-robot plan of a random small structure', () => {
    let complete = 0;
    fc.assert(fc.property(fc.integer({ min: 2, max: 4 }), fc.integer({ min: 1, max: 3 }), fc.integer({ min: 1, max: 2 }), fc.integer({ min: 2, max: 3 }), fc.integer({ min: 1, max: 2 }),
      (w, d, h, robots, stations) => {
        const p = planMulti({ pitch_mm: 101.6, gravity: true, target: box(w, d, h), seed: [], stations: [] }, { robots, stations, maxMs: 5000 });
        if (p.report.status !== 'complete') return true;
        complete++;
        const doc = planDocOf(p.header, p.log);
        expect(planProblems(doc)).toEqual([]);
        return p.report.makespan_s >= p.report.lower_bound_column_s && p.report.lower_bound_column_s >= p.report.lower_bound_s;
      }), { seed: 5, numRuns: 12 });
    expect(complete).toBeGreaterThan(6);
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

  it('keeps the column bound a number at least the plain bound when its searches leave out more cells than the plain ones', () => {
    // Statically unbuildable (the y = 2 cells and [1,1,0] do not touch the seed's area): the plain
    // searches place 4 of the 6 cells, the column bound's 3, fewer than there are robots.
    const target: Cell[] = [[0, 0, 0], [0, 2, 0], [0, 2, 1], [1, 1, 0], [1, 2, 0], [1, 2, 1]];
    const b = lowerBound(input(target, 4));
    expect(b.unplaceable.length).toBeGreaterThan(b.unreachable);
    expect(Number.isFinite(b.column_s)).toBe(true);
    expect(b.column_s).toBeGreaterThanOrEqual(b.bound_s);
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

  it('is never below the counting bound (a pick and a place a voxel, one motion at a time, one pick at a time a station)', () => {
    for (const [target, robots, pickS] of [[box(5, 5, 2), 1, 10], [box(5, 5, 2), 8, 10], [box(4, 4, 1), 16, 1000], [box(8, 1, 1), 50, 10]] as const) {
      const b = lowerBound({ ...input(target, robots), pickS });
      expect(b.bound_s).toBeGreaterThanOrEqual(countingBound(target.length, robots, 1, pickS, 10));
    }
  });

  it('never grows as robots are added and stays above zero', () => {
    const target = box(5, 5, 2);
    const bs = [1, 2, 4, 8].map((r) => lowerBound(input(target, r)).bound_s);
    for (let i = 1; i < bs.length; i++) expect(bs[i]).toBeLessThanOrEqual(bs[i - 1]);
    expect(bs[3]).toBeGreaterThan(0);
  });
});

describe("the bound's optimal trips (boundTrip)", () => {
  it('go from a pick pose by may-world moves through a pose that places the voxel back to a pick pose, and their lengths sum to the bound\'s Σ round', () => {
    const target = box(4, 4, 3);
    const lay = defaultLayout(target, 2, 2);
    const inp = { target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true };
    const m = maySearches(inp);
    const picks = new Set(m.pick), buf = new Int32Array(24 * 16);
    let sum = 0;
    target.forEach((_c, t) => {
      const { way, place } = boundTrip(m, t)!;
      expect(picks.has(way[0]) && picks.has(way[way.length - 1])).toBe(true);
      for (let i = 1; i < way.length; i++) {
        const k = m.table.expandMay(m.may, way[i - 1], buf);
        expect(Array.from(buf.subarray(0, k))).toContain(way[i]);
      }
      const k = m.geo.posesMayReachInto(m.may, m.tIdx[t], buf);
      expect(Array.from(buf.subarray(0, k))).toContain(way[place]);
      sum += way.length - 1;
    });
    expect(sum).toBe(lowerBound({ ...inp, robots: 2, moveS: 10, pickS: 10, placeS: 10 }).sum_round);
  });

  it('keep to the column rule after columnSearches, never place over the robot\'s own body (the plain trips do), and are never shorter than the plain trips, some longer on a 5³ cube', () => {
    const target = box(5, 5, 5);
    const lay = defaultLayout(target, 4, 4);
    const inp = { target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true };
    const plain = maySearches(inp), col = maySearches(inp);
    columnSearches(col);
    // Whether the placing pose's body fills a cell of the voxel's own column below it (a solid cube: all
    // target cells between).
    const overBody = (m: typeof plain, q: number, c: Cell): boolean => {
      const p = idToPose(m.occ, q);
      return [p.back, p.front].some((f) => {
        const d = FACE_DIR.slice(3 * faceId(f.face), 3 * faceId(f.face) + 3);
        return f.cell[0] + d[0] === c[0] && f.cell[1] + d[1] === c[1] && f.cell[2] + d[2] < c[2];
      });
    };
    let longer = 0, plainOver = 0;
    target.forEach((c, t) => {
      const a = boundTrip(plain, t)!, b = boundTrip(col, t)!;
      for (let i = 1; i < b.way.length; i++) expect(col.rule!.allows(b.way[i - 1], b.way[i])).toBe(true);
      expect(overBody(col, b.way[b.place], c)).toBe(false);
      if (overBody(plain, a.way[a.place], c)) plainOver++;
      expect(b.way.length).toBeGreaterThanOrEqual(a.way.length);
      if (b.way.length > a.way.length) longer++;
    });
    expect(longer).toBeGreaterThan(0);
    expect(plainOver).toBeGreaterThan(0);
  });

  it('is null for a target cell that no pose reachable from a station can place', () => {
    const m = maySearches({ target: [...box(2, 1, 1), [20, 20, 0]], seed: SEED, supplies: [[-4, 0, 0]], gravity: true });
    expect(boundTrip(m, 0)).not.toBeNull();
    expect(boundTrip(m, 2)).toBeNull();
  });
});

describe('the column bound', () => {
  const cube = (side: number, robots: number) => {
    const target = box(side, side, side), lay = defaultLayout(target, 4, robots);
    return { target, lay, input: { target, seed: lay.seed, supplies: lay.stations.map((s) => s.supply), gravity: true, robots, starts: lay.robots.map((r) => r.start), moveS: 10, pickS: 10, placeS: 10 } };
  };

  it('is never below the plain bound, and equals it without gravity', () => {
    fc.assert(fc.property(fc.integer({ min: 1, max: 5 }), fc.integer({ min: 1, max: 4 }), fc.integer({ min: 1, max: 4 }), fc.integer({ min: 1, max: 4 }), fc.boolean(), (w, d, h, robots, gravity) => {
      const b = lowerBound({ target: box(w, d, h), seed: SEED, supplies: [[-4, 0, 0]], gravity, robots, moveS: 10, pickS: 10, placeS: 10 });
      return gravity ? b.column_s >= b.bound_s : b.column_s === b.bound_s;
    }), { seed: 7, numRuns: 40 });
  });

  it('is above the plain bound on a 10³ cube, where the plain bound\'s robot climbs onto voxels over the cells its body fills', () => {
    const b = lowerBound(cube(10, 4).input);
    expect(b.column_s).toBeGreaterThan(1.005 * b.bound_s);
  });

  it('is not beaten by the complete plans of one robot at four stations on a 5³ cube, from the multi-robot scheduler and from algorithm 1', () => {
    const { target, lay, input } = cube(5, 1);
    const b = lowerBound(input);
    expect(b.column_s).toBeGreaterThan(b.bound_s);
    const multi = planMulti({ pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations }, { robots: 1, maxMs: 60_000 });
    expect(multi.report.status).toBe('complete');
    expect(planProblems(planDocOf(multi.header, multi.log))).toEqual([]);
    expect(multi.report.makespan_s).toBeGreaterThanOrEqual(b.column_s);
    const single = simulateSingle({ pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations }, { start: lay.robots[0].start });
    expect(single.report.placed).toBe(target.length);
    expect(planProblems(planDocOf(single.header, single.log))).toEqual([]);
    expect(single.header.stats.makespan_s).toBeGreaterThanOrEqual(b.column_s);
  }, 60_000);
});
