// Designs in pieces: the growth rule from the robots' starts (buildability.ts `growthProblems`), both planners refusing at once what
// no robot can reach from its start, and supports that join the pieces for the robots there are.
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { checkBuildability, growthProblems, type BuildProblem } from '../../src/core/plan/buildability.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, parsePlan, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { addSupports } from '../../src/core/plan/supports.ts';
import { cli } from '../cli-run.ts';
import { optimalSingle } from './exact.ts';
import { key, planProblems } from './helpers.ts';
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

/** Towers 2 × 2 × 3 on the table with their −x sides at each of `xs`. */
const towers = (...xs: number[]): Cell[] => {
  const out: Cell[] = [];
  for (const x0 of xs) for (let z = 0; z < 3; z++) for (let y = 0; y < 2; y++) for (let x = x0; x < x0 + 2; x++) out.push([x, y, z]);
  return out;
};
const TWO = towers(0, 8);
const spec = (target: Cell[], lay: { seed: Cell[]; stations: { id: string; supply: Cell }[] }) => ({ pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations });
/** The error planMulti throws (or null), with its problems. */
const refusal = (f: () => unknown): (Error & { problems?: BuildProblem[] }) | null => { try { f(); return null; } catch (e) { return e as Error; } };

describe('designs in pieces', () => {
  it('stops at once, naming the far tower\'s cells, when one robot at four stations can reach only the near tower, in both planners', () => {
    const lay = defaultLayout(TWO, 4, 1, true);
    const r = simulateSingle(spec(TWO, lay));
    expect(r.status).toBe('unbuildable');
    // No search: no path, no expansion, no motion.
    expect([r.report.expansions, r.report.paths, r.log.length]).toEqual([0, 0, 0]);
    expect(r.problems).toHaveLength(1);
    expect(r.problems[0].rule).toBe('unreachable');
    expect(r.problems[0].cells.map(key).sort()).toEqual(TWO.filter((c) => c[0] >= 8).map(key).sort());
    expect(r.problems[0].message).toMatch(/^12 of 24 cells can be placed by no plan: no pose that places them can be reached from where the robot starts, .*: \[8,0,0\] \[9,0,0\] \[8,1,0\] \[9,1,0\] \[8,0,1\] and 7 more; join them with supports \(--supports, the app's Add supports\), add robots or put a station nearer$/);
    const e = refusal(() => planMulti(spec(TWO, { seed: [], stations: [] }), { robots: 1, stations: 4 }));
    expect(e).toBeInstanceOf(RangeError);
    expect(e!.message).toBe(`unbuildable: unreachable: ${r.problems[0].message}`);
    expect(e!.problems![0].cells).toEqual(r.problems[0].cells);
  });

  it('builds both towers, unchanged, with a robot on each of their pads', () => {
    // Robots go round-robin to the −x and +x pads, one beside each tower.
    const p = planMulti(spec(TWO, { seed: [], stations: [] }), { robots: 2, stations: 4, maxMs: 60_000 });
    expect(p.report.status, p.report.reason).toBe('complete');
    expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
    expect(addSupports({ target: TWO, seed: [], stations: [], gravity: true }, { stations: 4, robots: 2 }).added).toEqual([]);
  });

  it('joins the towers with a strip on the table for one robot at four stations, and both planners then build them into plans that verify', () => {
    const s = addSupports({ target: TWO, seed: [], stations: [], gravity: true }, { stations: 4, robots: 1 });
    expect(s.status, s.message).toBe('ok');
    expect(s.added.length).toBeGreaterThan(0);
    // The join step's strip: on the table, between the towers.
    expect(s.added.every((c) => c[2] === 0 && c[0] > 1 && c[0] < 8)).toBe(true);
    expect(s.cells.slice(0, TWO.length)).toEqual(TWO);
    expect(addSupports({ target: s.cells, seed: s.seed, stations: s.stations, gravity: true }, { robots: 1 }).added).toEqual([]);
    const one = simulateSingle(spec(s.cells, s));
    expect(one.status).toBe('ok');
    expect(planProblems(planDocOf(one.header, one.log))).toEqual([]);
    const multi = planMulti(spec(s.cells, s), { robots: 1, maxMs: 60_000 });
    expect(multi.report.status, multi.report.reason).toBe('complete');
    expect(planProblems(planDocOf(multi.header, multi.log))).toEqual([]);
  });

  it('joins towers on a seed of their own with two pads for one robot, and leaves them for two, placing the robots as the planners do', () => {
    const own = defaultLayout(TWO, 2, 2, true);
    const one = addSupports({ target: TWO, seed: own.seed, stations: own.stations, gravity: true }, { robots: 1 });
    expect(one.status, one.message).toBe('ok');
    expect(one.added.length).toBeGreaterThan(0);
    expect([one.seed, one.stations]).toEqual([own.seed, own.stations]);
    const p = planMulti(spec(one.cells, one), { robots: 1, maxMs: 60_000 });
    expect(p.report.status, p.report.reason).toBe('complete');
    expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
    expect(addSupports({ target: TWO, seed: own.seed, stations: own.stations, gravity: true }, { robots: 2 }).added).toEqual([]);
  });

  it('joins the middle of three towers that no robot of two at four stations reaches, so that they build all three', () => {
    const three = towers(0, 8, 16);
    const e = refusal(() => planMulti(spec(three, { seed: [], stations: [] }), { robots: 2, stations: 4 }));
    expect(e?.message).toMatch(/^unbuildable: unreachable: 12 of 36 cells can be placed by no plan: .*\[8,0,0\]/);
    const s = addSupports({ target: three, seed: [], stations: [], gravity: true }, { stations: 4, robots: 2 });
    expect(s.status, s.message).toBe('ok');
    const p = planMulti(spec(s.cells, s), { robots: 2, maxMs: 60_000 });
    expect(p.report.status, p.report.reason).toBe('complete');
    expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
  });

  it('keeps to the time budget: one that runs out during the start rule\'s searches ends the plan as out of time, not after them', () => {
    // A 16 × 16 × 6 block (tens of thousands of poses to search) and a tower apart from it.
    const target: Cell[] = [];
    for (let z = 0; z < 6; z++) for (let y = 0; y < 16; y++) for (let x = 0; x < 16; x++) target.push([x, y, z]);
    target.push(...towers(22));
    const lay = defaultLayout(target, 4, 1, true);
    let clock = 0;
    const now = () => (clock += 1);
    expect(simulateSingle(spec(target, lay), { maxMs: 0, now }).status).toBe('limit');
    const p = planMulti(spec(target, { seed: [], stations: [] }), { robots: 1, stations: 4, maxMs: 0, now });
    expect(p.report.status).toBe('deadline');
    expect(p.report.placed).toBe(0);
    // With time for it, the rule has its say.
    expect(simulateSingle(spec(target, lay)).problems[0].message).toMatch(/^12 of 1548 cells can be placed by no plan/);
  });

  it('names only cells that no plan from the robot\'s start places: the exact search finds no complete plan and neither planner completes, over small random designs at one to four stations', () => {
    // Up to 7 columns standing on the table in a 7 × 3 box, 1 to 3 high: pieces, pillars, walls.
    const columns = fc.uniqueArray(fc.tuple(fc.integer({ min: 0, max: 6 }), fc.integer({ min: 0, max: 2 }), fc.integer({ min: 1, max: 3 })), { minLength: 1, maxLength: 7, selector: (c) => `${c[0]},${c[1]}` });
    let named = 0, proved = 0, onlyRule = 0;
    fc.assert(fc.property(columns, fc.integer({ min: 1, max: 4 }), (cols: [number, number, number][], stations: number) => {
      const target: Cell[] = cols.flatMap(([x, y, h]) => Array.from({ length: h }, (_, z): Cell => [x, y, z]));
      const lay = defaultLayout(target, stations, 1, true);
      const start = lay.robots[0].start;
      const far = growthProblems({ target, seed: lay.seed, stations: lay.stations, gravity: true }, [start])!;
      if (far.length === 0) return;
      named++;
      const exact = optimalSingle({ target, seed: lay.seed, stations: lay.stations, gravity: true, start, maxStates: 200_000, maxMs: 5_000 });
      expect(exact.status).not.toBe('optimal');
      if (exact.status === 'impossible') proved++;
      // The planners: the single-robot one from that start, the scheduler from the layout's; where the
      // static rules hold, the start rule is what they say.
      const single = simulateSingle(spec(target, lay), { start });
      expect(single.status).toBe('unbuildable');
      const multi = refusal(() => planMulti(spec(target, { seed: [], stations: [] }), { robots: 1, stations }));
      expect(multi?.message).toMatch(/^unbuildable: /);
      if (checkBuildability({ target, seed: lay.seed, stations: lay.stations, gravity: true }).ok) {
        onlyRule++;
        expect(single.problems).toEqual(far);
        expect(multi!.problems).toEqual(far);
      }
    }), { numRuns: 80, seed: 11 });
    // The property must have been exercised, on designs the static rules pass too, and the exact search
    // must mostly finish on designs this small.
    expect(named).toBeGreaterThanOrEqual(10);
    expect(onlyRule).toBeGreaterThanOrEqual(5);
    expect(proved).toBeGreaterThanOrEqual(0.8 * named);
  }, 120_000);
});

describe('plan with designs in pieces', () => {
  const dir = mkdtempSync(join(tmpdir(), 'lw-pieces-'));
  const file = (voxels: Cell[]): string => {
    const path = join(dir, `t${voxels.length}.json`);
    writeFileSync(path, JSON.stringify({ format: 'latticework/structure', version: 1, voxels }));
    return path;
  };

  it('exits 1 at once with the start rule\'s one line for one robot and for several, and with --supports writes a plan that verifies', async () => {
    const one = await cli('plan', '--structure', file(TWO), '--stations', '4');
    expect(one.status).toBe(1);
    expect(one.stdout).toBe('');
    expect(one.stderr.trim().split('\n')).toHaveLength(1);
    expect(one.stderr).toMatch(/^latticework: plan: unbuildable: unreachable: 12 of 24 cells can be placed by no plan: .*; join them with supports \(--supports/);
    const several = await cli('plan', '--structure', file(towers(0, 8, 16)), '--stations', '4', '--robots', '2');
    expect(several.status).toBe(1);
    expect(several.stderr.trim().split('\n')).toHaveLength(1);
    expect(several.stderr).toMatch(/^latticework: plan: unbuildable: unreachable: 12 of 36 cells can be placed by no plan: .*\[8,0,0\]/);
    const out = join(dir, 'plan.json');
    const supported = await cli('plan', '--structure', file(TWO), '--stations', '4', '--supports', '--out', out);
    expect(supported.status, supported.stderr).toBe(0);
    expect(supported.stderr).toMatch(/^plan: \d+ support voxels added; every buildability rule holds$/m);
    const doc = parsePlan(readFileSync(out, 'utf8'));
    expect((doc.supports as Cell[]).length).toBeGreaterThan(0);
    expect(doc.motions.filter((m) => m.type === 'place')).toHaveLength(doc.target.length);
    expect(planProblems(doc)).toEqual([]);
  }, 60_000);
});
