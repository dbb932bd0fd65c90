import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { scheduleMulti } from '../../src/core/plan/multi/scheduler.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { sequenceRanks } from '../../src/core/plan/sequence.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { planProblems } from '../plan/helpers.ts';

/** Schedules a named shape by algorithm 2's ranks on default pads with the given candidate counts. */
function schedule(shape: string, robots: number, stations: number, candidates: number[]) {
  const target = shapeFromSpec(shape).voxels;
  const lay = defaultLayout(target, stations, robots);
  const groups = sequenceRanks({ target, seed: lay.seed, pickup: lay.stations[0].supply, gravity: true }).rank!;
  return scheduleMulti({ target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups, candidates, maxMs: 60_000 });
}

describe('multi-robot schedules that get stuck', () => {
  // 13 robots parked by the station with nothing new to try used up the no-progress count within one
  // instant, before the three carriers on the cube's wall, free seconds later, had their turns: the
  // schedule stopped at 205 of 216 voxels although each carrier could still reach its placements.
  it('16 robots at one station build a 6³ cube by ranks: no deadlock is declared while a robot has yet to try since the last change', () => {
    const res = schedule('cube:6', 16, 1, [4]);
    expect(res.reason).toBe('');
    expect(res.status).toBe('complete');
    expect(res.advancedAt).toEqual([]);
    expect(planProblems(planDocOf(res.header, res.log))).toEqual([]);
  });

  it('a stuck schedule carries on from the state it reached with the next candidate count, keeping its plan motion for motion', () => {
    // pyramid:9 by ranks at two stations: stuck 6 voxels short with 4 candidates (its last way up is a
    // one-wide ring: docs/multi-robot.md, Known limits); every count stays stuck there, which the result
    // must then say. (stairs:4 with two robots at one station, used here before, now completes.)
    const stuck = schedule('pyramid:9', 2, 2, [4]);
    const carried = schedule('pyramid:9', 2, 2, [4, 8, 2]);
    expect(stuck.status).toBe('deadlock');
    expect(carried.advancedAt).toEqual([stuck.placed, carried.placed]);
    expect(carried.log.length).toBeGreaterThanOrEqual(stuck.log.length);
    for (let i = 0; i < stuck.log.length; i++) {
      const a = [stuck.log.robot[i], stuck.log.type[i], stuck.log.t0[i], stuck.log.arg[i]];
      expect([carried.log.robot[i], carried.log.type[i], carried.log.t0[i], carried.log.arg[i]]).toEqual(a);
    }
    expect(carried.status).toBe('deadlock');
    expect(carried.reason).toMatch(/with 4, 8, 2 candidates per placement in turn; robot R\d+ (cannot reach a station|carries a voxel and cannot reach a placement); left in the current group: \(\d+, \d+, \d+\)/);
    // The plan up to there is valid: only the cells never filled (rule 6) are missing.
    const problems = verifyPlan(planDocOf(carried.header, carried.log)).problems;
    expect(problems.filter((p) => p.rule !== 6).map(formatProblem)).toEqual([]);
    expect(problems.length).toBeGreaterThan(0);
  });
});

describe('build orders whose ranks skip numbers', () => {
  // sequence.ts settles ranks Dijkstra-style (a voxel gets at least its anchor's rank + 1), so ranks can
  // skip numbers; the scheduler walked every group number and crashed on an empty one (ff1.vox).
  it('are scheduled exactly as the same ranks without the gaps', () => {
    const target = shapeFromSpec('cube:4').voxels;
    const lay = defaultLayout(target, 2, 2);
    const ranks = sequenceRanks({ target, seed: lay.seed, pickup: lay.stations[0].supply, gravity: true }).rank!;
    const run = (groups: Int32Array) => scheduleMulti({ target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups, maxMs: 60_000 });
    const plain = run(ranks), gapped = run(ranks.map((g) => 3 * g + 2));
    expect(plain.status).toBe('complete');
    expect(gapped.status).toBe('complete');
    expect(Array.from(gapped.log.t0.subarray(0, gapped.log.length))).toEqual(Array.from(plain.log.t0.subarray(0, plain.log.length)));
    expect(Array.from(gapped.log.arg.subarray(0, gapped.log.length))).toEqual(Array.from(plain.log.arg.subarray(0, plain.log.length)));
    expect(planProblems(planDocOf(gapped.header, gapped.log))).toEqual([]);
  });
});
