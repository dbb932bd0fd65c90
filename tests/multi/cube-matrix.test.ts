import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { scheduleMulti } from '../../src/core/plan/multi/scheduler.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { sequenceOf } from '../../src/core/plan/sequence.ts';
import { planProblems } from '../plan/helpers.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';

// Issue 5's "done means": 5³ and 10³ cubes with 2, 4 and 8 robots and 1–4 stations all complete and
// verify (and 5³ with 1 and 3 robots, as the study sweeps). One file, so that the 10³ runs (seconds each) share one worker while the other files run.
const cubes: Record<number, ReturnType<typeof shapeFromSpec>> = {};
const cube = (side: number) => (cubes[side] ??= shapeFromSpec(`cube:${side}`));

describe('multi-robot construction: every cube case of issue 5 finishes', () => {
  for (const side of [5, 10]) {
    // 1 and 3 robots at 5³ too: the study sweeps them (3 robots at 4 stations needs a second schedule).
    for (const robots of side === 5 ? [1, 2, 3, 4, 8] : [2, 4, 8]) {
      for (const stations of [1, 2, 3, 4]) {
        it(`${robots} robots and ${stations} station${stations > 1 ? 's' : ''} build a ${side}³ cube, and the plan verifies`, () => {
          const doc = cube(side);
          const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, maxMs: 120_000 });
          expect(p.report.reason).toBe('');
          expect(p.report.status).toBe('complete');
          expect(p.report.placed).toBe(side ** 3);
          expect(verifyPlan(planDocOf(p.header, p.log)).problems.map(formatProblem)).toEqual([]);
          expect(p.report.ratio_to_lower_bound).toBeGreaterThanOrEqual(1);
          // The column bound is tighter and still a bound (bounds.ts): these 32 plans never beat it.
          expect(p.report.lower_bound_column_s).toBeGreaterThanOrEqual(p.report.lower_bound_s);
          expect(p.report.ratio_to_column_bound).toBeGreaterThanOrEqual(1);
        }, 180_000);
      }
    }
  }

  it('16 robots at one station build a 10³ cube, untangling their queue at the station by parking, and the plan verifies', () => {
    // Beyond the cases: with the sweeps, robots queued beside the supply block each other's
    // picks for longer than the no-progress count allowed while the ones in the way parked. Scheduled
    // with all 16 building (planMulti leaves the robots beyond what one station can serve at their
    // starts), in the stepped front with planMulti's candidate counts.
    const target = cube(10).voxels;
    const lay = defaultLayout(target, 1, 16, true);
    const groups = sequenceOf('stepped', { target, seed: lay.seed, pickup: lay.stations[0].supply, gravity: true }).rank!;
    const res = scheduleMulti({ target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups, candidates: [4, 8, 2], maxMs: 120_000 });
    expect(res.reason).toBe('');
    expect(res.status).toBe('complete');
    expect(new Set(Array.from(res.log.robot.subarray(0, res.log.length))).size).toBe(16);
    expect(planProblems(planDocOf(res.header, res.log))).toEqual([]);
  }, 180_000);
});
