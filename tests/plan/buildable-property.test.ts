import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { growthUnplaceable } from '../../src/core/plan/bounds.ts';
import { checkBuildability } from '../../src/core/plan/buildability.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { key, planProblems, spec } from './helpers.ts';

/**
 * Random small structures against the seed row: a height map (0–2) on a 4 × 3 footprint (the column
 * at [0,0], which touches the seed, at least one high), then up to two cells added anywhere in the
 * 5 × 3 × 4 box (overhangs, floating bits, under-hangs) and up to two taken away (holes, cut-off
 * columns), so that some complete, some are statically unbuildable and some defeat the planners.
 */
const cell = fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 2 }), fc.integer({ min: 0, max: 3 }));
const structures = fc.record({
  heights: fc.array(fc.integer({ min: 0, max: 2 }), { minLength: 12, maxLength: 12 }),
  add: fc.array(cell, { maxLength: 2 }),
  remove: fc.array(cell, { maxLength: 2 }),
}).map(({ heights, add, remove }) => {
  const cells = new Map<string, Cell>();
  heights.forEach((h, k) => { for (let z = 0; z < Math.max(h, k === 0 ? 1 : 0); z++) cells.set(key([k % 4, (k / 4) | 0, z]), [k % 4, (k / 4) | 0, z]); });
  for (const c of add) cells.set(key(c), c);
  for (const c of remove) if (key(c) !== '0,0,0') cells.delete(key(c));
  return [...cells.values()];
});
/** Two that the single-robot planner called unbuildable (unreachable) before lookahead, found by this generator. */
const FOUND: Cell[][] = [
  [[0, 0, 0], [0, 0, 1], [1, 0, 0], [2, 0, 0], [2, 0, 1], [3, 0, 0], [3, 0, 1], [0, 1, 0], [3, 1, 0], [1, 2, 0], [1, 2, 1], [2, 2, 0], [2, 2, 1], [2, 2, 2], [3, 2, 0]],
  [[0, 0, 0], [0, 0, 1], [2, 0, 0], [3, 0, 0], [0, 1, 0], [0, 1, 1], [3, 1, 0], [3, 1, 1], [3, 1, 2], [0, 2, 0], [0, 2, 1], [1, 2, 0], [1, 2, 1], [2, 2, 0], [2, 2, 1], [3, 2, 0], [3, 2, 1], [2, 0, 1]],
];

describe('buildability against the planners', () => {
  it('never calls a build unbuildable (the growth rule included) that the multi-robot planner completes with one robot, the multi-robot planner refuses what the static rules refuse and, of the rest, only what the growth rule from where its robot starts refuses, and the single-robot plans verify', () => {
    const seen = { complete: 0, unbuildable: 0, singleOk: 0 };
    fc.assert(fc.property(structures, (target) => {
      const s = spec(target);
      const stat = checkBuildability(s);
      // The multi-robot planner refuses what the static rules refuse, with their reasons, then what the
      // growth rule from its robot's start refuses, and plans the rest.
      let multi: ReturnType<typeof planMulti> | null = null;
      try { multi = planMulti(s, { robots: 1, maxMs: 5_000 }); } catch (e) {
        expect(e).toBeInstanceOf(RangeError);
        if (stat.ok) expect((e as Error).message).toMatch(/^unbuildable: unreachable: \d+ of \d+ cells can be placed by no plan: no pose that places them can be reached from where the robot starts/);
        else expect((e as Error).message).toContain(stat.problems[0].message);
      }
      if (multi !== null) expect(stat.ok).toBe(true);
      const built = multi !== null && multi.report.status === 'complete' && planProblems(planDocOf(multi.header, multi.log)).length === 0;
      const single = simulateSingle(s, { maxMs: 5_000 });
      if (single.status === 'unbuildable') seen.unbuildable++;
      if (single.status === 'ok') {
        seen.singleOk++;
        expect(planProblems(planDocOf(single.header, single.log))).toEqual([]);
      }
      if (!built) return;
      seen.complete++;
      expect(stat.problems).toEqual([]);
      // Nor does the growth rule (bounds.ts growthUnplaceable), from any station or from where the plan's
      // robot starts, which a complete plan disproves.
      const supplies = s.stations.map((st) => st.supply);
      expect(growthUnplaceable({ target, seed: s.seed, supplies, gravity: true })).toEqual([]);
      expect(growthUnplaceable({ target, seed: s.seed, supplies, gravity: true }, multi!.header.robots.map((r) => r.start))).toEqual([]);
      expect(single.status, single.problems.map((p) => p.message).join('; ')).not.toBe('unbuildable');
    }), { numRuns: 40, seed: 20261212, examples: FOUND.map((t) => [t]) });
    // The property was exercised both ways.
    expect(seen.complete).toBeGreaterThan(5);
    expect(seen.unbuildable).toBeGreaterThan(5);
    expect(seen.singleOk).toBeGreaterThan(5);
  });
});
