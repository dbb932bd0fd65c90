import { readFileSync } from 'node:fs';
import { expect } from 'vitest';
import { readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { buildabilityProblems } from '../../src/core/plan/buildability.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { addSupports } from '../../src/core/plan/supports.ts';
import { planProblems } from './helpers.ts';

/**
 * ff1.vox is unbuildable as drawn (tests/plan/stuck.test.ts, docs/planning.md "Stuck designs"): the
 * growth rule says so, so `addSupports` adds supports, and with them the planner for `robots` (the
 * single-robot one for 1) must complete it with a plan that verifies. Minutes of CPU (a 10 254-voxel
 * build: 6 and 2.5 minutes alone at load 12), so one test file per robot count: they run side by side.
 */
export function buildsFf1WithSupports(robots: number): void {
  const target = structureFromVox(readVox(readFileSync('tests/fixtures/vox/ff1.vox'))).voxels;
  const s = addSupports({ target, seed: [], stations: [], gravity: true }, { robots, stations: 1 });
  expect(s.status, s.message).toBe('ok');
  expect(s.added.length).toBeGreaterThan(0);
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
