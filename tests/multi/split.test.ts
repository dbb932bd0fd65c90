import { beforeAll, describe, expect, it } from 'vitest';
import { FACE_DIR, FACES, type Vec3 } from '../../src/core/lattice/faces.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { checkBuildability } from '../../src/core/plan/buildability.ts';
import { planMulti, prepareMulti, type MultiOptions, type MultiPlan } from '../../src/core/plan/multi/plan.ts';
import { regionAt } from '../../src/core/plan/multi/split.ts';
import { planDocOf, type Cell, type PlanDoc, type Pose } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { sweptCells } from '../../src/core/robot/primitives.ts';
import { planMultiOnWorkers } from '../../src/cli/plan-workers.ts';
import { box, planProblems } from '../plan/helpers.ts';

const cubeSpec = (n: number): BuildSpec => ({ pitch_mm: 101.6, gravity: true, target: shapeFromSpec(`cube:${n}`).voxels, seed: [], stations: [] });
// A 10³ cube with 8 robots at 4 stations, split although the default would plan it whole.
const OPTS: MultiOptions = { robots: 8, stations: 4, split: true, maxMs: 60_000 };

/** The cells a pose stands on and fills: both feet's voxels and the body cell in front of each gripped face. */
function poseCells(p: Pose): Cell[] {
  return [p.back, p.front].flatMap((f) => {
    const n = FACES.indexOf(f.face);
    return [f.cell, [f.cell[0] + FACE_DIR[3 * n], f.cell[1] + FACE_DIR[3 * n + 1], f.cell[2] + FACE_DIR[3 * n + 2]] as Cell];
  });
}

describe('splitting a multi-robot build among its stations', () => {
  let plan: MultiPlan, doc: PlanDoc;
  beforeAll(() => {
    plan = planMulti(cubeSpec(10), OPTS);
    doc = planDocOf(plan.header, plan.log);
  });

  it('plans a 10³ cube with 8 robots as 4 regions, one per station, whose merged plan completes and verifies', () => {
    expect(plan.report.split).toBe('4 regions');
    expect(plan.report.status).toBe('complete');
    expect(plan.report.regions!.map((g) => g.station)).toEqual(['S1', 'S2', 'S3', 'S4']);
    expect(plan.report.regions!.reduce((a, g) => a + g.voxels, 0)).toBe(1000);
    expect(plan.report.regions!.every((g) => g.status === 'complete' && g.robots === 2)).toBe(true);
    expect(doc.robots.map((r) => r.id)).toEqual(['R1', 'R2', 'R3', 'R4', 'R5', 'R6', 'R7', 'R8']);
    // The whole build's bound, not a region's: the ratio stays honest.
    expect(plan.report.makespan_s).toBe(Math.max(...plan.report.regions!.map((g) => g.makespan_s)));
    expect(plan.report.ratio_to_lower_bound).toBeCloseTo(plan.report.makespan_s / plan.report.lower_bound_s, 9);
    expect(planProblems(doc)).toEqual([]);
  });

  it('keeps every foot, body cell, swept cell, place and pick of a region\'s robots inside its own columns and at its own station', () => {
    const setup = prepareMulti(cubeSpec(10), OPTS);
    const regionOf = new Map(setup.jobs!.flatMap((j) => j.robots.map((r) => [r.id, j.region])));
    const stationOf = new Map(setup.jobs!.map((j) => [j.region, j.stations[0]]));
    const pinwheel = setup.jobs![0].pinwheel;
    const outside = (robot: string, cells: readonly Vec3[]) => cells.filter((c) => regionAt(pinwheel, c[0], c[1]) !== regionOf.get(robot));
    const pose = new Map(doc.robots.map((r) => [r.id, r.start]));
    const strays: string[] = [];
    let checked = 0;
    for (const r of doc.robots) strays.push(...outside(r.id, poseCells(r.start)).map((c) => `${r.id} starts at [${c}]`));
    for (const m of [...doc.motions].sort((a, b) => a.t0 - b.t0)) {
      const here = pose.get(m.robot)!;
      const cells: Vec3[] = m.pose ? [...poseCells(here), ...poseCells(m.pose)] : [];
      if (m.type === 'place') cells.push(m.cell!, ...sweptCells(here, m.cell!)!);
      if (m.type === 'pick') {
        const station = stationOf.get(regionOf.get(m.robot)!)!;
        if (m.station !== station.id) strays.push(`${m.robot} picks at ${m.station}`);
        cells.push(...sweptCells(here, station.supply)!);
      }
      strays.push(...outside(m.robot, cells).map((c) => `${m.robot} ${m.type} at ${m.t0} s touches [${c}]`));
      checked += cells.length;
      if (m.pose) pose.set(m.robot, m.pose);
    }
    expect(checked).toBeGreaterThan(10_000);
    expect(strays).toEqual([]);
  });

  it('plans the same build on worker threads as in-process: the same motions, report and end state', async () => {
    const onWorkers = await planMultiOnWorkers(cubeSpec(10), OPTS, 2);
    expect(planDocOf(onWorkers.header, onWorkers.log)).toEqual(doc);
    const { planning_ms: _a, regions: ra, ...rest } = onWorkers.report;
    const { planning_ms: _b, regions: rb, ...same } = plan.report;
    expect(rest).toEqual(same);
    expect(ra!.map(({ planning_ms: _, ...g }) => g)).toEqual(rb!.map(({ planning_ms: _, ...g }) => g));
    expect(onWorkers.robots).toEqual(plan.robots);
  });

  it('does not split a build whose part in one region cannot stand alone (a bar at layer 2 held up only by a column in another region)', () => {
    // A 16 × 16 slab with one column on it at [1,1] and a bar along y = 1 at layer 2 resting on that
    // column: buildable whole, but the bar's cells in the −y station's region have nothing below.
    const target = [...box(16, 16, 1), [1, 1, 1] as Cell, ...box(15, 2, 3, (x, y, z) => z === 2 && y === 1 && x >= 1)];
    const spec: BuildSpec = { pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] };
    const setup = prepareMulti(spec, { robots: 8, stations: 4, split: true });
    expect(checkBuildability({ target, seed: setup.seed, stations: setup.stations, gravity: true }).ok).toBe(true);
    expect(setup.jobs).toBeNull();
    expect(setup.split).toMatch(/^no \(station S3's region cannot be built alone: an unconnected area of \d+ cells in layer 2 has nothing below\)$/);
  });

  it('plans the whole build too when a region gets stuck, keeps the better plan and says so', () => {
    // One expansion per search: no robot of any region can leave its pad, nor of the whole build.
    const p = planMulti(cubeSpec(10), { ...OPTS, maxExpansions: 1 });
    expect(p.report.regions!.every((g) => g.status === 'deadlock')).toBe(true);
    expect(p.report.split).toBe('4 regions; region S1 deadlock, planning it whole did no better');
    expect(p.report.status).toBe('deadlock');
    expect(p.report.reason).toMatch(/^region of station S1: no robot can make progress/);
  });

  it('plans small builds whole by default and says why in the report', () => {
    const p = planMulti(cubeSpec(4), { robots: 16, stations: 4, maxMs: 30_000 });
    expect(p.report.split).toBe('no (by default only with stations on four sides, 8000 voxels and 16 robots or more)');
    expect(p.report.regions).toBeUndefined();
  });
});
