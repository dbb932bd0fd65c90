import fc from 'fast-check';
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { buildabilityProblems } from '../../src/core/plan/buildability.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { addSupports, type Supports } from '../../src/core/plan/supports.ts';
import { box, key, planProblems, SEED, STATIONS } from './helpers.ts';

const vox = (name: string): Cell[] => structureFromVox(readVox(readFileSync(`tests/fixtures/vox/${name}.vox`))).voxels;

/** The rules of buildability.ts a design breaks, the reach rule included. */
const rulesBroken = (s: Pick<Supports, 'cells' | 'seed' | 'stations'>, gravity = true): string[] =>
  buildabilityProblems({ target: s.cells, seed: s.seed, stations: s.stations, gravity }).map((p) => p.rule);

/** How many pieces the cells fall into, face to face (a robot walks only on voxels). */
function pieces(cells: readonly Cell[]): number {
  const left = new Set(cells.map(key));
  let n = 0;
  for (const c of cells) {
    if (!left.delete(key(c))) continue;
    n++;
    const stack = [c];
    while (stack.length) {
      const [x, y, z] = stack.pop()!;
      for (const d of [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]) {
        const m: Cell = [x + d[0], y + d[1], z + d[2]];
        if (left.delete(key(m))) stack.push(m);
      }
    }
  }
  return n;
}

/** Random sparse designs in a 6 × 4 × 5 box: floating cells, overhangs, islands, thin spires. */
const designs = fc.uniqueArray(fc.tuple(fc.integer({ min: 0, max: 5 }), fc.integer({ min: 0, max: 3 }), fc.integer({ min: 0, max: 4 })), { minLength: 1, maxLength: 25, selector: (c) => c.join(',') });

describe('addSupports', () => {
  it('makes every random design pass every rule, keeps its voxels, adds nothing the second time, and one robot mostly builds the result', () => {
    let planned = 0, runs = 0;
    fc.assert(fc.property(designs, (target: Cell[]) => {
      runs++;
      const s = addSupports({ target, seed: [], stations: [], gravity: true });
      expect(s.status, s.message).toBe('ok');
      expect(rulesBroken(s)).toEqual([]);
      expect(s.cells.slice(0, target.length)).toEqual(target);
      expect(addSupports({ target: s.cells, seed: s.seed, stations: s.stations, gravity: true }).added).toEqual([]);
      const plan = simulateSingle({ pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations }, { maxMs: 5_000 });
      if (plan.status !== 'ok') return;
      planned++;
      expect(planProblems(planDocOf(plan.header, plan.log))).toEqual([]);
    }), { numRuns: 40, seed: 1 });
    // The rules are necessary, not sufficient: the greedy planner dead-ends on a few (9 of 200 with this seed).
    expect(planned).toBeGreaterThanOrEqual(0.8 * runs);
  }, 60_000);

  for (const name of ['chr_knight', 'chr_cat']) {
    it(`makes the real MagicaVoxel model ${name}.vox buildable, and one robot's plan of it verifies`, () => {
      const target = vox(name);
      expect(rulesBroken({ cells: target, ...defaultLayout(target, 1, 1) }).length).toBeGreaterThan(0);
      const s = addSupports({ target, seed: [], stations: [], gravity: true });
      expect(s.status).toBe('ok');
      expect(s.added.length).toBeGreaterThan(0);
      expect(rulesBroken(s)).toEqual([]);
      const plan = simulateSingle({ pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations }, { maxMs: 60_000 });
      expect(plan.status).toBe('ok');
      expect(planProblems(planDocOf(plan.header, plan.log))).toEqual([]);
    }, 60_000);
  }

  it('keeps every original voxel, in order, and adds only cells that were empty', () => {
    const target = vox('chr_cat');
    const s = addSupports({ target, seed: [], stations: [], gravity: true });
    expect(s.cells.slice(0, target.length)).toEqual(target);
    expect(s.cells.slice(target.length)).toEqual(s.added);
    const taken = new Set([...target, ...s.seed, ...s.stations.map((t) => t.supply)].map(key));
    expect(s.added.filter((c) => taken.has(key(c)))).toEqual([]);
    expect(new Set(s.added.map(key)).size).toBe(s.added.length);
    expect(s.added.every((c) => c[2] >= 0)).toBe(true);
  });

  it('adds nothing to its own result, nor to a design that is already buildable', () => {
    const s = addSupports({ target: vox('chr_knight'), seed: [], stations: [], gravity: true });
    const again = addSupports({ target: s.cells, seed: s.seed, stations: s.stations, gravity: true });
    expect(again).toMatchObject({ status: 'ok', added: [], cells: s.cells, message: 'no supports added; every buildability rule holds' });
    const cube = box(4, 4, 4);
    expect(addSupports({ target: cube, seed: SEED, stations: STATIONS, gravity: true })).toMatchObject({ status: 'ok', added: [], cells: cube, seed: SEED, stations: STATIONS });
  });

  it('puts a column under a floating voxel, down to the table, and joins its foot to the structure', () => {
    const target: Cell[] = [...box(3, 1, 1), [1, 3, 2]];
    const s = addSupports({ target, seed: SEED, stations: STATIONS, gravity: true });
    expect(s.status).toBe('ok');
    expect(rulesBroken(s)).toEqual([]);
    // The column under [1,3,2] (thickened to a 2 × 2 block) and a bridge on the table to the plate.
    expect(s.added.map(key)).toContain('1,3,0');
    expect(s.added.map(key)).toContain('1,3,1');
    expect(s.added.some((c) => c[1] === 1 && c[2] === 0) || s.added.some((c) => c[1] === 2 && c[2] === 0)).toBe(true);
  });

  it('widens a one-wide column three high, which no plan can build, so that a plan does', () => {
    const column: Cell[] = [[0, 0, 0], [0, 0, 1], [0, 0, 2]];
    // On the default layout (docs/planning.md, "Exact optima": 1x1x3 is impossible).
    expect(rulesBroken({ cells: column, ...defaultLayout(column, 1, 1) })).toEqual(['unreachable']);
    const s = addSupports({ target: column, seed: [], stations: [], gravity: true });
    expect(s.status).toBe('ok');
    expect(s.added.length).toBe(9); // the 2 × 2 block three high around it
    const plan = simulateSingle({ pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations });
    expect(plan.status).toBe('ok');
    expect(planProblems(planDocOf(plan.header, plan.log))).toEqual([]);
  });

  it('gives a support tower five high a step down beside it, so that one robot, which used to be stranded on it, and four robots build the design into plans that verify', () => {
    // One of the random designs below (fast-check seed 1): a voxel four up stood on a 2 × 2 tower five
    // high beside steps two high, and after placing the tower's third layer the robot had no way down to
    // the station (stuck after 26 of 28 voxels, in every order and after backtracking).
    const target: Cell[] = [[1, 3, 4], [3, 3, 0], [0, 1, 1], [2, 2, 1]];
    const s = addSupports({ target, seed: [], stations: [], gravity: true });
    expect(s.status, s.message).toBe('ok');
    const height = (x: number, y: number) => 1 + Math.max(-1, ...s.cells.filter((c) => c[0] === x && c[1] === y).map((c) => c[2]));
    expect(height(1, 3)).toBe(5);
    // The step: two columns side by side beside the tower, at most two layers lower.
    expect(height(1, 2) >= 3 && height(2, 2) >= 3).toBe(true);
    const one = simulateSingle({ pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations });
    expect(one.status).toBe('ok');
    expect(planProblems(planDocOf(one.header, one.log))).toEqual([]);
    const s4 = addSupports({ target, seed: [], stations: [], gravity: true }, { robots: 4 });
    const four = planMulti({ pitch_mm: 101.6, gravity: true, target: s4.cells, seed: s4.seed, stations: s4.stations }, { robots: 4 });
    expect(four.report.status, four.report.reason).toBe('complete');
    expect(planProblems(planDocOf(four.header, four.log))).toEqual([]);
  });

  it('stands a design above the table on columns and lays its default pad on the table, not beside it in the air', () => {
    const s = addSupports({ target: [[5, 1, 4]], seed: [], stations: [], gravity: true });
    expect(s.status).toBe('ok');
    // The 2 × 2 block five high, less the voxel itself, and a 2 × 2 step three high beside it (the terrace).
    expect(s.added.length).toBe(19 + 12);
    expect(s.seed.every((c) => c[2] === 0)).toBe(true);
    expect(rulesBroken(s)).toEqual([]);
  });

  it('joins the towers under two voxels floating apart on the table, so that one robot at four stations builds both', () => {
    // Each tower got a chain to its own pad, and the robot on the first pad never reached the other: 3 of 40 placed.
    const s = addSupports({ target: [[6, 3, 4], [1, 4, 4]], seed: [], stations: [], gravity: true }, { stations: 4, robots: 1 });
    expect(s.status, s.message).toBe('ok');
    expect(pieces([...s.cells, ...s.seed])).toBe(1);
    const plan = planMulti({ pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations }, { robots: 1 });
    expect(plan.report.status, plan.report.reason).toBe('complete');
    expect(planProblems(planDocOf(plan.header, plan.log))).toEqual([]);
  });

  it('leaves every random design with its pads in one piece at two to four stations', () => {
    fc.assert(fc.property(designs, fc.integer({ min: 2, max: 4 }), (target: Cell[], stations: number) => {
      const s = addSupports({ target, seed: [], stations: [], gravity: true }, { stations, robots: stations });
      expect(s.status, s.message).toBe('ok');
      expect(pieces([...s.cells, ...s.seed])).toBe(1);
    }), { numRuns: 40, seed: 2 });
  });

  it('joins a part that touches nothing to the seed without gravity, by the shortest chain, and says cannot where that chain leaves a pillar no plan from the start finishes', () => {
    const target: Cell[] = [[0, 0, 0], [0, 3, 0]];
    const s = addSupports({ target, seed: SEED, stations: STATIONS, gravity: false });
    expect(s.status).toBe('ok');
    expect(s.added.map(key).sort()).toEqual(['0,1,0', '0,2,0']);
    expect(rulesBroken(s, false)).toEqual([]);
    // Straight up the chain would make a one-wide pillar four high, whose third and fourth cells no plan
    // from the robot's start places (the growth rule from its start): cannot, naming them.
    const up = addSupports({ target: [[0, 0, 0], [0, 0, 3]], seed: SEED, stations: STATIONS, gravity: false });
    expect(up.added.map(key).sort()).toEqual(['0,0,1', '0,0,2']);
    expect(rulesBroken(up, false)).toEqual([]);
    expect(up.status).toBe('cannot');
    expect(up.message).toMatch(/^supports cannot make it buildable \(2 support voxels added\): unreachable: 2 of 4 cells can be placed by no plan: .*\[0,0,3\] \[0,0,2\]$/);
  });

  it('says in one line that it cannot fix a voxel right under a seed voxel', () => {
    const s = addSupports({ target: [[0, 0, 0], [-2, 0, 0], [5, 5, 0]], seed: [[0, 0, 1], [-1, 0, 0], [-2, 0, 1]], stations: STATIONS, gravity: true });
    expect(s.status).toBe('cannot');
    expect(s.added).toEqual([]);
    expect(s.message).toMatch(/^supports cannot make it buildable \(no supports added\): under-hang: 2 target cells lie right under a seed voxel, where nothing can be placed: \[0,0,0\] \[-2,0,0\]$/);
    expect(s.message).not.toContain('\n');
  });

  it('stops at its limit with status cannot and names the limit', () => {
    const s = addSupports({ target: vox('chr_cat'), seed: [], stations: [], gravity: true }, { maxAdded: 100 });
    expect(s.status).toBe('cannot');
    expect(s.message).toMatch(/^supports cannot make it buildable \(no supports added\): unsupported: filling needs \d+ support voxels, over the limit of 100$/);
  });

  it('reports cells below the table and an empty design as cannot, without throwing', () => {
    expect(addSupports({ target: [[0, 0, -1]], seed: SEED, stations: STATIONS, gravity: true })).toMatchObject({ status: 'cannot', added: [] });
    expect(addSupports({ target: [], seed: [], stations: [], gravity: true }).message).toBe('supports cannot make it buildable (no supports added): unsupported: the design has no voxels');
  });
});
