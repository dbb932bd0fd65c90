// The growth rule from the robots' starts (buildability.ts `growthProblems`) changes nothing where it names no cell: the same
// motions with it as with it switched off. Its own file: switching it off replaces the module for
// every importer (the planners), which would change the other tests.
import fc from 'fast-check';
import { describe, expect, it, vi } from 'vitest';
import { checkBuildability, growthProblems } from '../../src/core/plan/buildability.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { planProblems } from './helpers.ts';

const rule = vi.hoisted(() => ({ off: false, calls: 0 }));
vi.mock('../../src/core/plan/buildability.ts', async (importOriginal) => {
  const real = await importOriginal<typeof import('../../src/core/plan/buildability.ts')>();
  return { ...real, growthProblems: (...a: Parameters<typeof real.growthProblems>) => { rule.calls++; return rule.off ? [] : real.growthProblems(...a); } };
});

/** The plan's motions and status with the start rule on, then off. */
function both<T>(plan: () => T, motions: (r: T) => unknown): [unknown, unknown] {
  rule.off = false;
  const on = motions(plan());
  rule.off = true;
  try { return [on, motions(plan())]; } finally { rule.off = false; }
}

describe('the start rule where it names no cell', () => {
  it('leaves both planners\' plans of random connected designs as they were, motion for motion', () => {
    // Columns 1 to 3 high on the table along a random walk from [0,0] (one piece, which passes the static
    // rules: the start rule is then the only thing that could differ), on one default pad.
    const walks = fc.array(fc.tuple(fc.integer({ min: 0, max: 3 }), fc.integer({ min: 1, max: 3 })), { minLength: 1, maxLength: 8 });
    const steps = [[1, 0], [-1, 0], [0, 1], [0, -1]];
    let compared = 0;
    fc.assert(fc.property(walks, (walk: [number, number][]) => {
      const height = new Map<string, number>();
      let x = 0, y = 0;
      for (const [d, h] of walk) {
        height.set(`${x},${y}`, Math.max(h, height.get(`${x},${y}`) ?? 0));
        x = Math.min(4, Math.max(0, x + steps[d][0])); y = Math.min(3, Math.max(0, y + steps[d][1]));
      }
      const target: Cell[] = [...height].flatMap(([k, h]) => { const [cx, cy] = k.split(',').map(Number); return Array.from({ length: h }, (_, z): Cell => [cx, cy, z]); });
      const lay = defaultLayout(target, 1, 1, true);
      const spec = { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations };
      if (!checkBuildability(spec).ok || growthProblems(spec, lay.robots.map((r) => r.start))!.length) return;
      compared++;
      const calls = rule.calls;
      const [single, singleOff] = both(() => simulateSingle(spec, { maxMs: 10_000 }), (r) => ({ status: r.status, motions: planDocOf(r.header, r.log).motions }));
      expect(single).toEqual(singleOff);
      const [multi, multiOff] = both(() => planMulti(spec, { robots: 2, maxMs: 10_000 }), (p) => ({ status: p.report.status, motions: planDocOf(p.header, p.log).motions }));
      expect(multi).toEqual(multiOff);
      // Both planners asked the rule (so the switch was in their way).
      expect(rule.calls - calls).toBeGreaterThanOrEqual(4);
      const plan = planMulti(spec, { robots: 2, maxMs: 10_000 });
      if (plan.report.status === 'complete') expect(planProblems(planDocOf(plan.header, plan.log))).toEqual([]);
    }), { numRuns: 30, seed: 5 });
    expect(compared).toBeGreaterThanOrEqual(10);
  }, 180_000);
});
