// The presets' seeds and stations fit the robot model: the planners build them and the verifier agrees.
import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { checkBuildability } from '../../src/core/plan/buildability.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { planProblems } from '../plan/helpers.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';

describe('presets against the planners', () => {
  it.each(['beam:6', 'plate:3x3', 'cube:5', 'enclosure', 'pyramid:5', 'branch', 'stairs'])('%s passes the static buildability rules with gravity', (spec) => {
    const d = shapeFromSpec(spec);
    const b = checkBuildability({ target: d.voxels, seed: d.seed!, stations: d.stations!, gravity: true });
    expect(b.problems.map((p) => p.message)).toEqual([]);
  });

  it.each(['beam:6', 'plate:3x3', 'cube:3', 'enclosure', 'enclosure:4x4x3', 'stairs'])('one robot builds %s from its seed and station, and the plan verifies', (spec) => {
    const d = shapeFromSpec(spec);
    const r = simulateSingle({ pitch_mm: d.pitch_mm, gravity: true, target: d.voxels, seed: d.seed!, stations: d.stations! });
    expect(r.problems.map((p) => p.message)).toEqual([]);
    expect(r.status).toBe('ok');
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  });

  it.each([['branch', 23], ['pyramid:5', 35], ['pyramid:3', 10]])('two robots build %s, one from each seed and station, and the plan verifies', (spec, n) => {
    const d = shapeFromSpec(spec as string);
    const r = planMulti({ pitch_mm: d.pitch_mm, gravity: true, target: d.voxels, seed: d.seed!, stations: d.stations! }, { robots: 2, maxMs: 20_000 });
    expect(r.report.reason).toBe('');
    expect(r.report.status).toBe('complete');
    expect(r.report.placed).toBe(n);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  });
});
