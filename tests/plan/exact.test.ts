import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { optimalSingle, type ExactInput } from './exact.ts';
import { box, planProblems } from './helpers.ts';

/** The exact search's input for a target on the default layout with one robot. */
const onLayout = (target: Cell[], stations: number, more: Partial<ExactInput> = {}): ExactInput => {
  const lay = defaultLayout(target, stations, 1);
  return { target, seed: lay.seed, stations: lay.stations, gravity: true, start: lay.robots[0].start, ...more };
};

describe('optimalSingle (A* over trips)', () => {
  it.each([
    ['a 2×2×2 cube at one station', box(2, 2, 2), 1], ['a 2×2×2 cube at four stations', box(2, 2, 2), 4],
    ['pyramid:3 at one station', shapeFromSpec('pyramid:3').voxels, 1], ['a 2×3×2 block at one station', box(2, 3, 2), 1],
  ])('finds the same optimum with the bound as heuristic as with the Manhattan one, for %s, and both plans verify', (_name, target, stations) => {
    const a = optimalSingle(onLayout(target, stations, { heuristic: 'manhattan' }));
    const b = optimalSingle(onLayout(target, stations, { heuristic: 'bound' }));
    expect(a.status).toBe('optimal');
    expect(b.motions).toBe(a.motions);
    for (const r of [a, b]) {
      expect(verifyPlan(r.plan!).problems.map(formatProblem)).toEqual([]);
      expect(r.plan!.stats.makespan_s).toBe(10 * r.motions);
      expect(r.plan!.motions.filter((m) => m.type === 'place')).toHaveLength(target.length);
    }
    expect(b.states).toBeLessThanOrEqual(a.states);
  });

  it('is never beaten by the single-robot planner, whose plans verify too', () => {
    for (const target of [box(3, 3, 1), box(2, 2, 2), box(2, 3, 2)]) {
      const inp = onLayout(target, 1);
      const r = optimalSingle(inp);
      const p = simulateSingle({ pitch_mm: 101.6, gravity: true, target, seed: inp.seed, stations: inp.stations }, { start: inp.start });
      expect(p.status).toBe('ok');
      expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
      expect(10 * r.motions).toBeLessThanOrEqual(p.header.stats.makespan_s);
    }
  });

  it('stops at the state limit with status limit and a floor no higher than the optimum', () => {
    const opt = optimalSingle(onLayout(box(2, 3, 2), 1)).motions;
    for (const heuristic of ['manhattan', 'bound'] as const) {
      const r = optimalSingle(onLayout(box(2, 3, 2), 1, { heuristic, maxStates: 200 }));
      expect(r.status).toBe('limit');
      expect(r.plan).toBeNull();
      expect(r.floor).toBeGreaterThan(0);
      expect(r.floor).toBeLessThanOrEqual(opt);
    }
  });

  it('stops at its time budget', () => {
    const r = optimalSingle(onLayout(box(3, 3, 3), 4, { maxMs: 1 }));
    expect(r.status).toBe('limit');
  });

  it('proves a column of three beside the pad impossible (no pose the robot can walk to places its top), a column of two not', () => {
    expect(optimalSingle(onLayout(box(1, 1, 3), 1)).status).toBe('impossible');
    expect(optimalSingle(onLayout(box(1, 1, 2), 1)).status).toBe('optimal');
  });

  it('refuses a start pose off the seed and more cells than its masks hold, with one line', () => {
    const inp = onLayout(box(2, 1, 1), 1);
    expect(() => optimalSingle({ ...inp, start: { back: { cell: [9, 9, 0], face: '+z' }, front: { cell: [10, 9, 0], face: '+z' } } })).toThrow(/start pose does not stand/);
    expect(() => optimalSingle({ ...inp, target: box(53, 1, 1) })).toThrow(/at most 52 target cells/);
  });
});
