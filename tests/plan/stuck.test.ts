import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { growthUnplaceable, lowerBound } from '../../src/core/plan/bounds.ts';
import { buildabilityProblems } from '../../src/core/plan/buildability.ts';
import { chooseLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { optimalSingle } from './exact.ts';
import { planProblems } from './helpers.ts';

const ff1 = (): Cell[] => structureFromVox(readVox(readFileSync('tests/fixtures/vox/ff1.vox'))).voxels;

/** A design on its default layout for one robot at `stations` pads, as `plan --stations N` lays it out. */
function onPads(target: Cell[], stations = 1): BuildSpec & { start: ReturnType<typeof chooseLayout>['robots'][number]['start'] } {
  const lay = chooseLayout({ target, seed: [], stations: [], gravity: true }, 1, stations, true);
  return { pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations: lay.stations, start: lay.robots[0].start };
}

describe('the growth rule', () => {
  it('names every cell of ff1.vox above its one-voxel posts, which the static rules and the reach rule pass', () => {
    const s = onPads(ff1());
    const supplies = s.stations.map((st) => st.supply);
    expect(lowerBound({ ...s, supplies, robots: 1, moveS: 1, pickS: 1, placeS: 1 }).unplaceable).toEqual([]);
    const never = growthUnplaceable({ ...s, supplies })!;
    // Layers 0 and 1 (rods on the table, the posts on them) can be built; nothing from layer 2 up.
    expect(never.length).toBe(1553);
    expect(never.every((t) => s.target[t][2] >= 2)).toBe(true);
    expect(s.target.filter((c) => c[2] >= 2).length).toBe(1553);
    const problems = buildabilityProblems(s);
    expect(problems.map((p) => [p.rule, p.cells.length])).toEqual([['unreachable', 1553]]);
    expect(problems[0].message).toMatch(/^1553 cells can be placed by no plan: the robot cannot climb/);
  });

  it('makes the single-robot planner say ff1.vox is unbuildable, not stuck, before any search, and names the cells', () => {
    const r = simulateSingle(onPads(ff1()));
    expect(r.status).toBe('unbuildable');
    expect(r.problems[0].cells.length).toBe(1553);
    expect(r.problems[0].message).toMatch(/^1553 of 1728 cells can be placed by no plan: no pose that places them can be reached from where the robot starts, walking on what can be built before them/);
    expect([r.report.placed, r.report.paths, r.log.length]).toEqual([0, 0, 0]);
  });

  it('makes the multi-robot planner refuse ff1.vox at once, naming the cells no robot can climb to from where they start', () => {
    const s = onPads(ff1());
    expect(() => planMulti({ ...s, seed: [], stations: [] }, { robots: 2, stations: 1, maxMs: 60_000 }))
      .toThrow(/^unbuildable: unreachable: 1553 of 1728 cells can be placed by no plan: no pose that places them can be reached from where the 2 robots start/);
  });

  it('names nothing on a design the exact search builds, and what it names the exact search cannot place', () => {
    // A one-wide rod with a one-high post and two voxels over it (nothing to climb on: every pose that
    // places them stands on the wall they make), and a rod with a three-long step on it, which the
    // robot climbs to place the top.
    const rod: Cell[] = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [3, 0, 1], [3, 0, 2], [2, 0, 2]];
    const bare = onPads(rod);
    const never = growthUnplaceable({ ...bare, supplies: bare.stations.map((st) => st.supply) })!.map((t) => rod[t]);
    expect(never.length).toBeGreaterThan(0);
    const exact = optimalSingle({ ...bare, maxStates: 200_000 });
    expect(exact.status).toBe('impossible');
    const block: Cell[] = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [3, 0, 1], [2, 0, 1], [1, 0, 1], [3, 0, 2]];
    const built = onPads(block);
    expect(growthUnplaceable({ ...built, supplies: built.stations.map((st) => st.supply) })).toEqual([]);
    expect(optimalSingle({ ...built, maxStates: 200_000 }).status).toBe('optimal');
  });
});

describe('connected designs the greedy orders left unbuilt', () => {
  const placements = (r: ReturnType<typeof simulateSingle>): string[] =>
    planDocOf(r.header, r.log).motions.filter((m) => m.type === 'place').map((m) => (m as { cell: Cell }).cell.join(','));

  it('builds a 10-cell design whose every order strands the robot on its top by backtracking, and the plan verifies', () => {
    // Found by a fuzz of random connected designs: a two-wide column with a ledge; every order placed [6,1,2]
    // while [7,1,1] was still missing, and the robot found no way down from there.
    const target: Cell[] = [[6, 1, 0], [7, 1, 0], [6, 1, 1], [6, 0, 1], [6, 0, 0], [6, 1, 2], [5, 0, 1], [6, 0, 2], [7, 0, 2], [7, 1, 1]];
    const s = onPads(target);
    const greedy = simulateSingle(s, { backtrack: false });
    expect(greedy.status).toBe('stuck');
    expect(greedy.problems[0].message).toMatch(/finds no way back/);
    const r = simulateSingle(s, { start: s.start });
    expect(r.status).toBe('ok');
    expect(r.report.backtrack_runs).toBeGreaterThan(0);
    expect(r.report.sequence).toBe('manhattan (backtracked)');
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    // The exact optimum from the same start is a floor under it.
    const exact = optimalSingle({ ...s, maxStates: 200_000 });
    expect(exact.status).toBe('optimal');
    expect(r.header.stats.motions).toBeGreaterThanOrEqual(exact.motions);
  });

  it('stops backtracking at its budget: a build no attempt completes stays stuck, with the attempts counted', () => {
    // Found by the same fuzz: 27 cells that the exact search proves impossible from this
    // pad (no rule says so; tests/plan/exact.ts), so every attempt dead-ends.
    const target: Cell[] = [[1, 3, 0], [1, 3, 1], [1, 3, 2], [1, 2, 2], [1, 2, 3], [1, 3, 3], [1, 4, 2], [2, 3, 3], [2, 4, 2], [2, 2, 3], [2, 4, 3], [1, 4, 1],
      [2, 2, 4], [1, 2, 1], [1, 2, 0], [0, 4, 1], [2, 2, 5], [1, 4, 0], [2, 4, 0], [0, 2, 0], [1, 2, 4], [0, 2, 1], [2, 4, 1], [0, 2, 3], [2, 2, 2], [1, 4, 3], [1, 3, 4]];
    const s = onPads(target);
    expect(optimalSingle({ ...s, maxStates: 200_000 }).status).toBe('impossible');
    const greedy = simulateSingle(s, { backtrack: false });
    const r = simulateSingle(s);
    expect(r.status).toBe('stuck');
    expect(r.report.backtrack_runs).toBeGreaterThan(100);
    // The plan kept is the orders' own (the attempt that placed the most), valid but for rule 6.
    expect(r.report.placed).toBe(greedy.report.placed);
    expect(planProblems(planDocOf(r.header, r.log)).filter((p) => !/^rule 6/.test(p))).toEqual([]);
    // A budget in ms ends it sooner, said as stuck all the same (every order was tried).
    const quick = simulateSingle(s, { maxMs: greedy.report.planning_ms + 50 });
    expect(quick.status).toBe('stuck');
    expect(quick.report.backtrack_runs).toBeLessThan(r.report.backtrack_runs);
  });

  it('builds the column over the station\'s supply last, so that no pick sweeps through a voxel, and the plan verifies', () => {
    // Found by the same fuzz: [5,3,1] to [5,3,3] stand on the supply cell [5,3,0]. The
    // planner used to place them early and go on picking from the pose it had, through [5,3,1] (rule 5).
    const target: Cell[] = [[7, 0, 0], [7, 0, 1], [7, 1, 0], [6, 0, 0], [6, 1, 0], [6, 0, 1], [7, 1, 1], [7, 1, 2], [6, 2, 0], [7, 1, 3], [6, 1, 1], [6, 1, 3],
      [6, 0, 2], [6, 3, 0], [7, 2, 1], [7, 1, 4], [7, 2, 2], [7, 0, 3], [7, 3, 0], [7, 2, 3], [7, 2, 4], [6, 2, 1], [6, 2, 2], [7, 0, 2], [7, 0, 4],
      [6, 1, 4], [6, 1, 2], [6, 3, 1], [7, 1, 5], [5, 3, 1], [7, 3, 1], [7, 0, 5], [6, 2, 3], [5, 3, 2], [5, 3, 3]];
    const s = onPads(target);
    expect(s.stations[0].supply).toEqual([5, 3, 0]);
    const r = simulateSingle(s);
    expect(r.status).toBe('ok');
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    expect(placements(r).slice(-3)).toEqual(['5,3,1', '5,3,2', '5,3,3']);
  });
});
