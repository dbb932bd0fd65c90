import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import type { SequenceName } from '../../src/core/plan/sequence.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { planProblems } from '../plan/helpers.ts';

// Small shapes whose schedules used to stop short (issue 5, docs/multi-robot.md "Known limits"),
// planned in one build order (mostly the stepped front) to stay fast; `sequence` undefined is the
// default portfolio. bench/small-shapes.bench.ts sweeps them all.
function plan(shape: string, robots: number, stations: number, sequence: SequenceName | undefined) {
  const doc = shapeFromSpec(shape);
  const p = planMulti({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: [], stations: [] }, { robots, stations, sequence, maxMs: 60_000 });
  const doc2 = planDocOf(p.header, p.log);
  return { report: p.report, robots: p.robots, problems: planProblems(doc2), movers: new Set(doc2.motions.map((m) => m.robot)) };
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
});

describe('multi-robot construction of small shapes whose last voxels seal each other off', () => {
  // The last voxels of these shapes each leave the others placeable only from poses that are reached
  // through the gaps they fill: carriers wait at such poses before the first of them goes in.
  const cases: { title: string; shape: string; robots: number; stations: number; voxels: number; was: string; sequence?: SequenceName }[] = [
    // With either voxel of the last tread in, the other is placeable only from a side wall that only
    // the gap between them leads to.
    { title: 'two robots at one station finish stairs:4, placing the last tread\'s first voxel while the other carrier still reaches the second (from a side wall)', shape: 'stairs:4', robots: 2, stations: 1, voxels: 20, was: '18' },
    { title: 'four robots at one station finish stairs:4 the same way', shape: 'stairs:4', robots: 4, stations: 1, voxels: 20, was: '18' },
    // Here two carriers that can place nothing walk to poses that will still place their voxel with
    // the other in place (the tread's first from its -y end, the top column's from the +x wall), and wait.
    { title: 'three robots at one station finish stairs:4 by ranks, carriers waiting where they will still place their voxels', shape: 'stairs:4', robots: 3, stations: 1, voxels: 20, was: '18', sequence: 'rank' },
  ];
  for (const c of cases) {
    it(`${c.title} (${c.was} of ${c.voxels} before), and the plan verifies`, () => {
      const { report, problems } = plan(c.shape, c.robots, c.stations, c.sequence ?? 'stepped');
      expect(report.reason).toBe('');
      expect(report.placed).toBe(c.voxels);
      expect(report.active_robots).toBe(c.robots);
      expect(problems).toEqual([]);
    });
  }

  it('four robots at four stations finish pyramid:8 with one of them building while the others stay parked at their starts (114 of 120 before in the stepped front), and the plan verifies', () => {
    // In the stepped front every robot building ends in congestion on the 4×4's top; fewer do not (the
    // default plan now finishes it with all four in the stepped pyramid).
    const { report, problems, movers } = plan('pyramid:8', 4, 4, 'stepped');
    expect(report.reason).toBe('');
    expect(report.placed).toBe(120);
    expect(report.robots).toBe(4);
    expect(report.active_robots).toBe(1);
    expect([...movers]).toEqual(['R1']);
    expect(problems).toEqual([]);
  });

  it('the default plan finishes pyramid:9 with three robots at one station in the stepped pyramid, which the stepped front and the ranks cannot (162 of 165 before), and the plan verifies', () => {
    const { report, problems } = plan('pyramid:9', 3, 1, undefined);
    expect(report.reason).toBe('');
    expect(report.placed).toBe(165);
    expect(report.sequence).toBe('pyramid');
    expect(problems).toEqual([]);
  });
});

describe('multi-robot construction of pyramid:9, whose one-deep 7×7 ring closes its sides off from each other at the end', () => {
  // Each stopped one to three voxels short before the end-game rules of scheduler.ts (voxels placed
  // before in `was`): a placement pose must be one the robot can reach, a neighbour may keep only poses
  // its placer cannot leave when every voxel left can have a robot of its own, and with twelve voxels
  // or fewer left no voxel may leave another without a reachable pose (sealWatch) nor the build with
  // fewer than two robots that can still build (keepsBuilders). Planned in the build order the default
  // plan completes them in, to stay fast.
  const cases: { robots: number; stations: number; sequence: SequenceName; was: number; building: number }[] = [
    { robots: 2, stations: 1, sequence: 'pyramid', was: 163, building: 2 },
    { robots: 2, stations: 2, sequence: 'pyramid', was: 163, building: 2 },
    { robots: 2, stations: 3, sequence: 'stepped', was: 162, building: 2 },
    { robots: 3, stations: 2, sequence: 'pyramid', was: 163, building: 3 },
    { robots: 4, stations: 2, sequence: 'pyramid', was: 162, building: 4 },
    // With all four building the schedule still stops short; halving gives two, which finish, and
    // planMulti's fallback then tries three, the most that finish (halving alone would stop at two).
    { robots: 4, stations: 3, sequence: 'pyramid', was: 163, building: 3 },
    // With all eight building the schedule still stops short; four finish, and of the counts tried
    // between them (six, seven) the schedule kept has six building.
    { robots: 8, stations: 2, sequence: 'pyramid', was: 163, building: 6 },
  ];
  for (const c of cases) {
    const who = c.building === c.robots ? 'every robot building' : `${c.building} of them building`;
    it(`${c.robots} robots at ${c.stations} station${c.stations > 1 ? 's' : ''} finish pyramid:9 in the ${c.sequence} order with ${who} (${c.was} of 165 before), and the plan verifies`, () => {
      const { report, problems, movers } = plan('pyramid:9', c.robots, c.stations, c.sequence);
      expect(report.reason).toBe('');
      expect(report.placed).toBe(165);
      expect(report.active_robots).toBe(c.building);
      expect(movers.size).toBe(c.building);
      expect(problems).toEqual([]);
    });
  }

  it('in algorithm 2\'s ranks alone, two robots at two stations still stop short of pyramid:9 with a reason and the state reached, and the partial plan breaks no rule but the end state', () => {
    // A known limit of that order: its last voxels (the 5×5's gap and the 3×3's last) each cut the 5×5's
    // top off, and the one-wide ring up there has no room for the carriers to wait. The default plan
    // finishes it in the stepped pyramid (above). The fallbacks of a stuck small build (multi/fallback.ts)
    // stop short too: the scheduler again with placed voxels as ways back, and one robot alone from each
    // robot's start, whose backtracking runs out of placements to try (5 s of CPU in all, 13 s wall at load 10).
    const { report, robots, problems } = plan('pyramid:9', 2, 2, 'rank');
    expect(report.status).toBe('deadlock');
    expect(robots.map((r) => r.id)).toEqual(['R1', 'R2']);
    expect(robots.every((r) => Number.isFinite(r.freeS) && r.pose.back.cell.length === 3)).toBe(true);
    expect(report.reason).toMatch(/^no robot can make progress at t = \d+ s \(\d+ of 165 voxels placed(, with [\d, ]+ candidates per placement in turn)?; robot R\d (carries a voxel and )?cannot reach a (placement|station); left in the current group: \(\d+, \d+, \d+\).*; tried with 2, 1 robots building in turn; scheduled again letting placed voxels be ways back: deadlock at \d+ of 165; one robot alone in the single-robot planner: R1: stuck at \d+ of 165; R2: stuck at \d+ of 165$/);
    expect(report.placed).toBeLessThan(165);
    expect(problems.length).toBeGreaterThan(0);
    expect(problems.every((p) => p.startsWith('rule 6'))).toBe(true);
  }, 120_000);
});
