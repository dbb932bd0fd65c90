import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { scheduleMulti, type MultiResult } from '../../src/core/plan/multi/scheduler.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { sequenceOf } from '../../src/core/plan/sequence.ts';
import { planProblems } from '../plan/helpers.ts';

/** The pyramid's groups and lanes of a cube with default pads, and the scheduler's input for them. */
function pyramidInput(side: number, robots: number, stations: number) {
  const target = shapeFromSpec(`cube:${side}`).voxels;
  const lay = defaultLayout(target, stations, robots, true);
  const seq = sequenceOf('pyramid', { target, seed: lay.seed, pickup: lay.stations[0].supply, pickups: lay.stations.map((s) => s.supply), gravity: true });
  const input = { target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups: seq.rank!, candidates: [4, 8, 2], maxMs: 120_000 };
  return { input, lane: seq.lane! };
}

/** Start and end (s) of each voxel's place motion, by target index. */
function placeTimes(res: MultiResult, target: readonly (readonly number[])[]): { t0: Float64Array; t1: Float64Array } {
  const at = new Map(target.map((c, v) => [c.join(','), v]));
  const t0 = new Float64Array(target.length).fill(NaN), t1 = new Float64Array(target.length).fill(NaN);
  for (let i = 0; i < res.log.length; i++) {
    if (res.log.types[res.log.type[i]] !== 'place') continue;
    const v = at.get(res.log.cellAt(res.log.arg[i]).join(','))!;
    t0[v] = res.log.t0[i]; t1[v] = res.log.t1(i);
  }
  return { t0, t1 };
}

describe('lanes and crews (issue 5: four robots at four stations)', () => {
  it('give the stepped pyramid one lane per station in its jumps and none elsewhere', () => {
    const { input, lane } = pyramidInput(6, 4, 4);
    const used = new Set<number>();
    input.target.forEach((c, v) => {
      if (c[2] === 1 || c[2] === 2) { expect(lane[v]).toBeGreaterThanOrEqual(0); used.add(lane[v]); } else expect(lane[v]).toBe(-1);
    });
    expect([...used].sort()).toEqual([0, 1, 2, 3]);
  });

  it('let a station\'s jumps go on before another station\'s part of an earlier group is placed, never before its own, and the plan verifies', () => {
    const { input, lane } = pyramidInput(6, 4, 4);
    const res = scheduleMulti({ ...input, lanes: lane });
    expect(res.reason).toBe('');
    expect(planProblems(planDocOf(res.header, res.log))).toEqual([]);
    const { t0, t1 } = placeTimes(res, input.target);
    let ranAhead = 0;
    input.target.forEach((c, v) => {
      if (lane[v] < 0) return;
      // The voxel under a jump's third is of its own lane and an earlier group: complete first.
      const under = input.target.findIndex((u) => u[0] === c[0] && u[1] === c[1] && u[2] === c[2] - 1);
      if (c[2] === 2) expect(t0[v]).toBeGreaterThanOrEqual(t1[under]);
      input.target.forEach((_, w) => { if (lane[w] >= 0 && lane[w] !== lane[v] && input.groups[w] < input.groups[v] && t0[v] < t1[w]) ranAhead++; });
    });
    // Without lanes no voxel starts before every earlier group is complete.
    expect(ranAhead).toBeGreaterThan(0);
  });

  it('build a 10³ cube with 4 robots at 4 stations within 1.55× the lower bound, shorter than the pyramid without lanes, each robot picking at its own station', () => {
    const target = shapeFromSpec('cube:10').voxels;
    // The pyramid is the default's pick there (cube-matrix.test.ts plans the default); on a build this
    // small it is scheduled with lanes and without, keeping the better.
    const p = planMulti({ pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] }, { robots: 4, stations: 4, sequence: 'pyramid', maxMs: 120_000 });
    expect(p.report.status).toBe('complete');
    expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
    expect(p.report.ratio_to_lower_bound).toBeLessThan(1.55);
    const { input } = pyramidInput(10, 4, 4);
    const plain = scheduleMulti(input);
    expect(plain.status).toBe('complete');
    expect(p.report.makespan_s).toBeLessThan(0.95 * plain.makespanS);
    // Crews: a robot picks at its home station unless none of its pick poses will do.
    const picks = [0, 1, 2, 3].map(() => [0, 0, 0, 0]);
    for (let i = 0; i < p.log.length; i++) if (p.log.types[p.log.type[i]] === 'pick') picks[p.log.robot[i]][p.log.arg[i]]++;
    for (const row of picks) expect(Math.max(...row)).toBeGreaterThan(0.9 * row.reduce((a, b) => a + b, 0));
  }, 120_000);
});
