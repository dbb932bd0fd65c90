import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { scheduleMulti } from '../../src/core/plan/multi/scheduler.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import type { SequenceName } from '../../src/core/plan/sequence.ts';
import { box, planProblems } from '../plan/helpers.ts';

/** Plans a preset with default pads, checks it completes and verifies (bound included), returns the plan. */
function build(shape: string, robots: number, stations: number, sequence?: SequenceName) {
  const doc = shapeFromSpec(shape);
  const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, sequence, maxMs: 120_000 });
  expect(p.report.reason).toBe('');
  expect(p.report.status).toBe('complete');
  if (sequence) expect(p.report.sequence).toBe(sequence);
  // The plan file names the order too, so a plan loaded later says how it was made.
  expect(p.header.stats.sequence).toBe(p.report.sequence);
  expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
  return p;
}

/** Moves (motions other than pick and place) per voxel placed. */
function movesPerVoxel(p: ReturnType<typeof build>): number {
  let moves = 0;
  for (let i = 0; i < p.log.length; i++) {
    const type = p.log.types[p.log.type[i]];
    if (type !== 'pick' && type !== 'place') moves++;
  }
  return moves / p.report.placed;
}

describe('multi-robot builds in a stepped order', () => {
  it('walk fewer moves per voxel on the stepped front than by algorithm 2\'s ranks on a 10³ cube with 4 robots at 4 stations', () => {
    const stepped = build('cube:10', 4, 4, 'stepped');
    const ranks = build('cube:10', 4, 4, 'rank');
    expect(movesPerVoxel(stepped)).toBeLessThan(0.97 * movesPerVoxel(ranks));
    expect(stepped.report.makespan_s).toBeLessThan(ranks.report.makespan_s);
  }, 60_000);

  it('build thin-walled shapes with 2 robots at 2 stations, and the plans verify', () => {
    for (const shape of ['enclosure:3x3x3', 'enclosure:4x4x3', 'stairs:4']) build(shape, 2, 2, 'stepped');
  });

  it('keep by default the shortest of the stepped, the ranked and (stations on four sides) the pyramid schedule on small builds', () => {
    for (const [robots, stations] of [[4, 4], [1, 1]]) {
      const auto = build('cube:5', robots, stations);
      const orders: SequenceName[] = stations === 4 ? ['stepped', 'rank', 'pyramid'] : ['stepped', 'rank'];
      const all = orders.map((q) => build('cube:5', robots, stations, q).report);
      const winner = all.reduce((a, b) => (b.makespan_s < a.makespan_s ? b : a));
      expect(auto.report.sequence).toBe(winner.sequence);
      expect(auto.report.makespan_s).toBe(winner.makespan_s);
      expect(auto.report.searches).toBe(all.reduce((n, r) => n + r.searches, 0));
    }
  });

  it('build a 10³ cube with 2 robots at 4 stations in the stepped pyramid, walking fewer moves per voxel than on the stepped front', () => {
    const pyramid = build('cube:10', 2, 4, 'pyramid');
    const stepped = build('cube:10', 2, 4, 'stepped');
    expect(pyramid.report.makespan_s).toBeLessThan(stepped.report.makespan_s);
    expect(movesPerVoxel(pyramid)).toBeLessThan(0.97 * movesPerVoxel(stepped));
    // The risers are climbed: step_down goes two levels up a riser's face (on the stepped front it
    // mostly comes down a tread).
    const steps = (p: ReturnType<typeof build>) => { let n = 0; for (let i = 0; i < p.log.length; i++) if (p.log.types[p.log.type[i]] === 'step_down') n++; return n; };
    expect(steps(pyramid)).toBeGreaterThan(1.3 * steps(stepped));
  }, 180_000);

  it('take algorithm 1\'s layers as groups when asked for the Manhattan order', () => {
    const p = build('cube:5', 2, 2, 'manhattan');
    // Layer by layer: no voxel goes in before every voxel of the layers under it is placed.
    const firstStart = new Map<number, number>(), lastEnd = new Map<number, number>();
    for (let i = 0; i < p.log.length; i++) {
      if (p.log.types[p.log.type[i]] !== 'place') continue;
      const z = p.log.cellAt(p.log.arg[i])[2];
      firstStart.set(z, Math.min(firstStart.get(z) ?? Infinity, p.log.t0[i]));
      lastEnd.set(z, Math.max(lastEnd.get(z) ?? 0, p.log.t1(i)));
    }
    expect([...firstStart.keys()].sort()).toEqual([0, 1, 2, 3, 4]);
    for (let z = 1; z < 5; z++) expect(firstStart.get(z)!).toBeGreaterThanOrEqual(lastEnd.get(z - 1)!);
  });
});

describe('the scheduler with groups that are not layers', () => {
  it('never places a voxel over a target cell still to be built, when one group holds whole columns', () => {
    // Groups by x: a group holds a slab of whole columns, so only the column rule keeps a voxel from going
    // in over a cell of its own group that is still empty (plan.md rule 5, checked by the verifier).
    for (const target of [box(3, 3, 2), box(4, 4, 2), box(3, 3, 3)]) {
      const lay = defaultLayout(target, 2, 2);
      const groups = Int32Array.from(target, (c) => c[0]);
      const res = scheduleMulti({ target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups, maxMs: 60_000 });
      expect(res.reason).toBe('');
      expect(planProblems(planDocOf(res.header, res.log))).toEqual([]);
    }
  });
});
