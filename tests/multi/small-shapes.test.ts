import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import type { SequenceName } from '../../src/core/plan/sequence.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { planProblems } from '../plan/helpers.ts';

// Small shapes whose schedules used to stop short (issue 5, docs/multi-robot.md "Known limits"),
// planned in one build order (the stepped front) to stay fast.
function plan(shape: string, robots: number, stations: number, sequence: SequenceName) {
  const doc = shapeFromSpec(shape);
  const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, sequence, maxMs: 60_000 });
  return { report: p.report, robots: p.robots, problems: planProblems(planDocOf(p.header, p.log)) };
}

describe('multi-robot construction of small shapes that climbs cannot always be undone on', () => {
  // Each failed before the rule its title names (voxels placed before, in brackets in `was`).
  const cases: { title: string; shape: string; robots: number; stations: number; voxels: number; was: string }[] = [
    // The last resort placed that voxel while two of the 2×2 above were left, which cut the 4×4's top
    // off from the pads.
    { title: 'two robots at one station finish pyramid:8, placing its 4×4\'s last voxel only once nothing above it is left', shape: 'pyramid:8', robots: 2, stations: 1, voxels: 120, was: '118' },
    // A closed ring of two-high, one-thick walls can be climbed but not come down from: its last
    // voxels went in before any of the third layer.
    { title: 'two robots at two stations finish enclosure:5x5x3 by building on its walls before the first ring closes', shape: 'enclosure:5x5x3', robots: 2, stations: 2, voxels: 48, was: '32' },
    // The third layer's centre, built first, left the rim placeable only from poses no robot could get
    // back from.
    { title: 'two robots at four stations finish a 4³ cube without walling in the top of its second layer', shape: 'cube:4', robots: 2, stations: 4, voxels: 64, was: '36' },
  ];
  for (const c of cases) {
    it(`${c.title} (${c.was} of ${c.voxels} before), and the plan verifies`, () => {
      const { report, problems } = plan(c.shape, c.robots, c.stations, 'stepped');
      expect(report.reason).toBe('');
      expect(report.placed).toBe(c.voxels);
      expect(problems).toEqual([]);
    });
  }

  it('stops short of pyramid:9 with a reason and the state reached, and the partial plan breaks no rule but the end state', () => {
    // A known limit: its last three voxels each cut the 5×5's top off, so they need three carriers up
    // there at once.
    const { report, robots, problems } = plan('pyramid:9', 2, 1, 'stepped');
    expect(report.status).toBe('deadlock');
    expect(robots.map((r) => r.id)).toEqual(['R1', 'R2']);
    expect(robots.every((r) => Number.isFinite(r.freeS) && r.pose.back.cell.length === 3)).toBe(true);
    expect(report.reason).toMatch(/^no robot can make progress at t = \d+ s \(\d+ of 165 voxels placed(, with [\d, ]+ candidates per placement in turn)?; robot R\d (carries a voxel and )?cannot reach a (placement|station); left in the current group: \(\d+, \d+, \d+\)/);
    expect(report.placed).toBeLessThan(165);
    expect(problems.length).toBeGreaterThan(0);
    expect(problems.every((p) => p.startsWith('rule 6'))).toBe(true);
  });
});
