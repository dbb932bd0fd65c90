import { readFileSync } from 'node:fs';
import { expect } from 'vitest';
import { readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { buildabilityProblems } from '../../src/core/plan/buildability.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { addSupports } from '../../src/core/plan/supports.ts';
import { planProblems } from './helpers.ts';

/** Most support voxels ff1.vox may get (it gets 8 622). */
const FF1_MOST_SUPPORTS = 9_000;

/**
 * ff1.vox is unbuildable as drawn (tests/plan/stuck.test.ts, docs/planning.md "Stuck designs"): the
 * growth rule says so, so `addSupports` adds supports, and with them the planner for `robots` (the
 * single-robot one for 1) must complete it with a plan that verifies. Minutes of CPU (a 10 350-voxel
 * build: 3.3 minutes for one robot at load 7–10), so one test file per robot count: they run side by side.
 */
export function buildsFf1WithSupports(robots: number): void {
  const target = structureFromVox(readVox(readFileSync('tests/fixtures/vox/ff1.vox'))).voxels;
  const s = addSupports({ target, seed: [], stations: [], gravity: true }, { robots, stations: 1 });
  expect(s.status, s.message).toBe('ok');
  // Fill, thicken and terrace (docs/planning.md "Supports"): 8 622, five times the design; lighter
  // supports that pass the rules left both planners stranded.
  expect(s.added.length).toBeGreaterThan(0);
  expect(s.added.length).toBeLessThanOrEqual(FF1_MOST_SUPPORTS);
  expect(buildabilityProblems({ target: s.cells, seed: s.seed, stations: s.stations, gravity: true })).toEqual([]);
  const spec = { pitch_mm: 101.6, gravity: true, target: s.cells, seed: s.seed, stations: s.stations };
  if (robots === 1) {
    const r = simulateSingle(spec, { maxMs: 900_000 });
    expect(r.status).toBe('ok');
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  } else {
    const r = planMulti(spec, { robots, maxMs: 900_000 });
    expect(r.report.status, r.report.reason).toBe('complete');
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
  }
}
