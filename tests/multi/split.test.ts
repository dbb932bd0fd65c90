import { beforeAll, describe, expect, it } from 'vitest';
import { FACE_DIR, FACES, type Vec3 } from '../../src/core/lattice/faces.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { checkBuildability } from '../../src/core/plan/buildability.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti, prepareMulti, type MultiOptions, type MultiPlan, type MultiSetup } from '../../src/core/plan/multi/plan.ts';
import { regionAt } from '../../src/core/plan/multi/split.ts';
import { planDocOf, type Cell, type PlanDoc, type Pose } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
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

/**
 * Every cell a region's robot stands on, fills, sweeps or places into outside its region's columns, and
 * every pick at another station (after checking that the plan was looked at closely: many cells).
 */
function strays(setup: MultiSetup, doc: PlanDoc): string[] {
  const regionOf = new Map(setup.jobs!.flatMap((j) => j.robots.map((r) => [r.id, j.region])));
  const stationOf = new Map(setup.jobs!.map((j) => [j.region, j.stations[0]]));
  const partition = setup.jobs![0].partition;
  const outside = (robot: string, cells: readonly Vec3[]) => cells.filter((c) => regionAt(partition, c[0], c[1]) !== regionOf.get(robot));
  const pose = new Map(doc.robots.map((r) => [r.id, r.start]));
  const out: string[] = [];
  let checked = 0;
  for (const r of doc.robots) out.push(...outside(r.id, poseCells(r.start)).map((c) => `${r.id} starts at [${c}]`));
  for (const m of [...doc.motions].sort((a, b) => a.t0 - b.t0)) {
    const here = pose.get(m.robot)!;
    const cells: Vec3[] = m.pose ? [...poseCells(here), ...poseCells(m.pose)] : [];
    if (m.type === 'place') cells.push(m.cell!, ...sweptCells(here, m.cell!)!);
    if (m.type === 'pick') {
      const station = stationOf.get(regionOf.get(m.robot)!)!;
      if (m.station !== station.id) out.push(`${m.robot} picks at ${m.station}`);
      cells.push(...sweptCells(here, station.supply)!);
    }
    out.push(...outside(m.robot, cells).map((c) => `${m.robot} ${m.type} at ${m.t0} s touches [${c}]`));
    checked += cells.length;
    if (m.pose) pose.set(m.robot, m.pose);
  }
  expect(checked).toBeGreaterThan(10 * doc.target.length);
  return out;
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
    expect(strays(prepareMulti(cubeSpec(10), OPTS), doc)).toEqual([]);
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

  /** A 2 × 2 column on a slab's corner, layer 1: a robot stands on it to place a bar over it. */
  const COLUMN: Cell[] = [[1, 1, 1], [2, 1, 1], [1, 2, 1], [2, 2, 1]];

  it('splits by cuts where the pinwheel would leave a region\'s part unable to stand (a bar at layer 2 held up by a column in another arm)', () => {
    // A 16 × 16 slab with a 2 × 2 column on it at [1..2, 1..2] and a bar along x at y = 1, layer 2,
    // resting on that column: the pinwheel gives the bar's far cells to the −y station's arm, where they
    // have nothing below; a strip along y = 1 keeps bar and column together. (On a one-voxel column no
    // robot could stand to place the bar: the growth rule refuses that design before any split.)
    const target = [...box(16, 16, 1), ...COLUMN, ...box(15, 2, 3, (x, y, z) => z === 2 && y === 1 && x >= 1)];
    const setup = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] }, { robots: 8, stations: 4, split: true });
    expect(setup.split).toBe('4 regions');
    const { partition } = setup.jobs![0];
    expect(partition.kind).toBe('cuts');
    const bar = target.filter((c) => c[2] >= 1).map((c) => regionAt(partition, c[0], c[1]));
    expect(new Set(bar).size).toBe(1);
    for (const j of setup.jobs!) expect(checkBuildability({ target: j.target, seed: j.seed, stations: j.stations, gravity: true }).ok).toBe(true);
  });

  it('does not split a build that no partition leaves standing alone, and names the region (bars along x and y on one column)', () => {
    const target = [...box(16, 16, 1), ...COLUMN, ...box(16, 16, 3, (x, y, z) => z === 2 && (y === 1 || x === 1))];
    const setup = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: [], stations: [] }, { robots: 8, stations: 4, split: true });
    expect(checkBuildability({ target, seed: setup.seed, stations: setup.stations, gravity: true }).ok).toBe(true);
    expect(setup.jobs).toBeNull();
    expect(setup.split).toMatch(/^no \(station S\d's region cannot be built alone: an unconnected area of \d+ cells in layer 2 has nothing below\)$/);
  });

  it('plans the whole build too when a region gets stuck, keeps the better plan and says so', () => {
    // One expansion per search: no robot of any region can leave its pad, nor of the whole build.
    const p = planMulti(cubeSpec(10), { ...OPTS, maxExpansions: 1 });
    expect(p.report.regions!.every((g) => g.status === 'deadlock')).toBe(true);
    expect(p.report.split).toBe('4 regions; region S1 deadlock, planning it whole did no better');
    expect(p.report.status).toBe('deadlock');
    expect(p.report.reason).toMatch(/^region of station S1: no robot can make progress/);
  });

  it.each([
    ['2 stations (one cut)', 12, 4, 2, ['S1', 'S2']],
    ['3 stations (two cuts)', 12, 6, 3, ['S1', 'S2', 'S3']],
  ] as const)('splits a %s build among its stations by cuts: each region keeps to its columns and the merged plan completes and verifies', (_, n, robots, stations, ids) => {
    const o: MultiOptions = { robots, stations, split: true, maxMs: 60_000 };
    const p = planMulti(cubeSpec(n), o);
    const d = planDocOf(p.header, p.log);
    expect(p.report.split).toBe(`${stations} regions`);
    expect(p.report.status).toBe('complete');
    expect(p.report.regions!.map((g) => g.station).sort()).toEqual(ids);
    expect(p.report.regions!.reduce((a, g) => a + g.voxels, 0)).toBe(n ** 3);
    const setup = prepareMulti(cubeSpec(n), o);
    expect(setup.jobs![0].partition.kind).toBe('cuts');
    expect(strays(setup, d)).toEqual([]);
    expect(planProblems(d)).toEqual([]);
  });

  it('balances three stations on −x, +x and −y of 25³ with 16 robots as a T: −y under the full width, −x and +x with the same estimated work', () => {
    const setup = prepareMulti(cubeSpec(25), { robots: 16, stations: 3, split: true });
    const [s1, s2, s3] = setup.jobs!;
    const { partition } = s1;
    expect(partition.kind).toBe('cuts');
    // −y's region (station index 2) holds every column below its cut, across the whole width.
    const cut = Math.min(...s1.target.map((c) => c[1]));
    for (let x = -5; x < 30; x++) for (let y = -5; y < 30; y++) expect(regionAt(partition, x, y) === 2).toBe(y < cut);
    expect(s3.target.length).toBe(25 * 25 * cut);
    // The greedy first cut parted +x from the rest and left −y a strip with 45 % of −x's makespan.
    expect(Math.abs(s1.work - s2.work) / s1.work).toBeLessThan(0.01);
    expect(s3.work).toBeLessThan(s1.work);
    expect(s3.work).toBeGreaterThan(0.75 * s1.work);
  });

  it('splits stations given as cells in any order: four on four sides get the pinwheel, each arm following its station\'s side', () => {
    const target = cubeSpec(10).target;
    const lay = defaultLayout(target, 4, 8);
    const order = [3, 0, 1, 2];
    const stations = order.map((i, k) => ({ id: `P${k + 1}`, supply: lay.stations[i].supply }));
    const given = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: lay.seed, stations }, { robots: 8, split: true });
    const usual = prepareMulti(cubeSpec(10), { robots: 8, stations: 4, split: true });
    expect(given.layout).toBe('structure seed');
    const [a, b] = [given.jobs![0].partition, usual.jobs![0].partition];
    expect(a.kind).toBe('pinwheel');
    for (let y = -12; y < 22; y++) for (let x = -12; x < 22; x++) expect(order[regionAt(a, x, y)]).toBe(regionAt(b, x, y));
  });

  it('splits two stations given as cells on the ±y sides by a cut across y, and refuses one station, or two whose pads no line parts, with a reason', () => {
    const target = cubeSpec(10).target;
    const lay = defaultLayout(target, 4, 8);
    const seed = lay.seed.filter((c) => c[1] < 0 || c[1] > 9);
    const two = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed, stations: [lay.stations[2], lay.stations[3]] }, { robots: 4, split: true });
    expect(two.jobs!.map((j) => [j.stations[0].id, j.target.length, j.robots.length])).toEqual([['S3', 500, 2], ['S4', 500, 2]]);
    expect(two.jobs![0].partition.blocks).toEqual([
      { x0: -Infinity, x1: Infinity, y0: -Infinity, y1: 5, region: 0 }, { x0: -Infinity, x1: Infinity, y0: 5, y1: Infinity, region: 1 }]);
    const one = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: seed.filter((c) => c[1] < 0), stations: [lay.stations[2]] }, { robots: 2, split: true });
    expect(one.jobs).toBeNull();
    expect(one.split).toBe('no (a split needs two stations or more, not 1)');
    // A second station beside the first's supply: no line parts their pads.
    const [s1] = lay.stations, near = { id: 'S9', supply: [s1.supply[0] - 1, s1.supply[1], s1.supply[2]] as Vec3 };
    const pads = lay.seed.filter((c) => c[0] < 0);
    const close = prepareMulti({ pitch_mm: 101.6, gravity: true, target, seed: pads, stations: [s1, near] }, { robots: 2, split: true });
    expect(close.jobs).toBeNull();
    expect(close.split).toBe('no (the structure\'s 10 × 10 columns leave no regions 2 wide that clear the pads)');
  });

  it('gives a region whose worker thread throws, crashes or exits a failed status and why; the others complete and the plan and report name it', async () => {
    // 10³ with one robot per station: S1 plans, S2–S4 fail each its own way on the threads of
    // failing-worker-entry.mjs (two of them, so the pool also replaces the threads that died).
    const entry = new URL('./failing-worker-entry.mjs', import.meta.url);
    const p = await planMultiOnWorkers(cubeSpec(10), { robots: 4, stations: 4, split: true, maxMs: 60_000 }, 2, entry);
    const byStation = new Map(p.report.regions!.map((g) => [g.station, g]));
    const threw = byStation.get('S2')!.reason;
    expect(threw).toMatch(/^its worker thread threw: target cell \[\d+,\d+,\d+\] is listed twice$/);
    expect(byStation.get('S1')).toMatchObject({ status: 'complete', placed: 250, reason: '' });
    expect(byStation.get('S2')).toMatchObject({ status: 'failed', placed: 0 });
    expect(byStation.get('S3')).toMatchObject({ status: 'failed', placed: 0, reason: 'its worker thread crashed: test crash of region 2' });
    expect(byStation.get('S4')).toMatchObject({ status: 'failed', placed: 0, reason: 'its worker thread exited with code 3' });
    expect(p.report.status).toBe('failed');
    expect(p.report.reason).toBe(`region of station S2: ${threw}`);
    expect(p.report.split).toBe(`4 regions; region S2 failed (${threw})`);
    expect(p.header.stats).toMatchObject({ status: 'failed', reason: p.report.reason, split: p.report.split });
    // The plan is S1's region built and nothing else: valid but for the cells never filled (rule 6).
    const d = planDocOf(p.header, p.log);
    const problems = verifyPlan(d).problems;
    expect(problems.length).toBeGreaterThan(0);
    expect(problems.every((q) => q.rule === 6)).toBe(true);
    expect(d.motions.filter((m) => m.type === 'place').length).toBe(250);
    expect(new Set(d.motions.map((m) => m.robot))).toEqual(new Set(['R1']));
  });

  it('plans small builds whole by default and says why in the report', () => {
    const p = planMulti(cubeSpec(4), { robots: 16, stations: 4, maxMs: 30_000 });
    expect(p.report.split).toBe('no (by default only with 2 to 4 stations, 8000 voxels and 4 robots per station or more)');
    expect(p.report.regions).toBeUndefined();
  });
});
