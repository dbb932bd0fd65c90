import { describe, expect, it } from 'vitest';
import { planForRequest } from '../../src/app/sim/planner.ts';
import { PlanFailure, type PlanRequest } from '../../src/app/sim/worker-protocol.ts';
import { planProblems } from '../plan/helpers.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';
import type { PlanProgress } from '../../src/core/plan/progress.ts';

const request = (voxels: [number, number, number][], robots: number, stations = 1): PlanRequest => ({
  structure: { pitch_mm: 101.6, voxels, seed: [], stations: [] },
  robots, stations, layout: 'design', sequence: 'manhattan', gravity: true, timing: { step_forward: 8, pick: 12 }, geometry: { a1_mm: 60, a2_mm: 60 },
});
const noHooks = { progress: () => {} };

describe('planForRequest', () => {
  it('plans a 3-voxel beam with one robot into a plan the verifier accepts, with a lower bound', () => {
    const plan = planForRequest(request([[0, 0, 0], [1, 0, 0], [2, 0, 0]], 1), noHooks) as unknown as PlanDoc;
    expect(planProblems(plan)).toEqual([]);
    expect(plan.robots).toHaveLength(1);
    expect(plan.motions.filter((m) => m.type === 'place')).toHaveLength(3);
    expect(plan.stats.lower_bound_s).toBeGreaterThan(0);
    expect(plan.motions.find((m) => m.type === 'pick')!.t1 - plan.motions.find((m) => m.type === 'pick')!.t0).toBe(12);
  });

  it('refuses a design floating above the table with gravity as unbuildable, naming its layer, for one robot as for two', () => {
    for (const robots of [1, 2]) {
      let err: unknown;
      try { planForRequest(request([[0, 0, 3], [1, 0, 3]], robots), noHooks); } catch (e) { err = e; }
      expect(err).toBeInstanceOf(PlanFailure);
      const f = err as PlanFailure;
      expect([f.headline, f.problems.map((p) => [p.message, p.cells])]).toEqual(['the structure cannot be built',
        [['an unconnected area of 2 cells in layer 3 has nothing below: [0,0,3] [1,0,3]', [[0, 0, 3], [1, 0, 3]]]]]);
    }
  });

  it('refuses two towers apart for one robot at four stations at once, with the start rule\'s line naming the far tower\'s cells', () => {
    const towers: [number, number, number][] = [];
    for (const x0 of [0, 8]) for (let z = 0; z < 3; z++) for (let y = 0; y < 2; y++) for (let x = x0; x < x0 + 2; x++) towers.push([x, y, z]);
    let err: unknown;
    // Before the start rule the scheduler searched (144 searches) and stopped in a deadlock after 3 voxels.
    try { planForRequest(request(towers, 1, 4), noHooks); } catch (e) { err = e; }
    expect(err).toBeInstanceOf(PlanFailure);
    const f = err as PlanFailure;
    expect(f.headline).toBe('the structure cannot be built');
    expect(f.problems).toHaveLength(1);
    expect(f.problems[0].message).toMatch(/^12 of 24 cells can be placed by no plan: .*; join them with supports \(--supports, the app's Add supports\), add robots or put a station nearer$/);
    expect(f.problems[0].cells.every((c) => c[0] >= 8)).toBe(true);
  });

  it('schedules two robots on a 3×3 plate into a valid plan', () => {
    const plate = shapeFromSpec('plate:3x3').voxels;
    const plan = planForRequest(request(plate, 2, 1), noHooks) as unknown as PlanDoc;
    expect(planProblems(plan)).toEqual([]);
    expect(plan.robots).toHaveLength(2);
  });

  it('plans two robots in the build order asked for and names it, as plan --sequence does', () => {
    const cube = shapeFromSpec('cube:3').voxels;
    for (const sequence of ['stepped', 'rank', 'manhattan'] as const) {
      const plan = planForRequest({ ...request(cube, 2), sequence }, noHooks) as unknown as PlanDoc;
      expect(planProblems(plan)).toEqual([]);
      expect(plan.stats.sequence).toBe(sequence);
    }
  });

  it('picks the better of the stepped front and algorithm 2 for two robots when no order is asked for', () => {
    const { sequence: _, ...noOrder } = request(shapeFromSpec('cube:3').voxels, 2);
    const plan = planForRequest(noOrder, noHooks) as unknown as PlanDoc;
    expect(planProblems(plan)).toEqual([]);
    expect(['stepped', 'rank']).toContain(plan.stats.sequence);
    const other = planForRequest({ ...noOrder, sequence: plan.stats.sequence === 'stepped' ? 'rank' : 'stepped' }, noHooks) as unknown as PlanDoc;
    expect(plan.stats.makespan_s).toBeLessThanOrEqual(other.stats.makespan_s);
  });

  it("passes the core planners' progress on, from the first candidate to done at the total, with one robot and with several", () => {
    for (const robots of [1, 2]) {
      const seen: PlanProgress[] = [];
      const plan = planForRequest({ ...request(shapeFromSpec('cube:3').voxels, robots), sequence: undefined }, { progress: (p) => seen.push(p) }) as unknown as PlanDoc;
      expect(planProblems(plan)).toEqual([]);
      expect(seen[0]).toMatchObject({ phase: 'placing', done: 0, schedule: 1 });
      expect(seen.at(-1)).toMatchObject({ phase: 'done', done: seen.at(-1)!.total });
      // Two robots plan the portfolio (stepped and rank, one station): two candidates of 27 voxels.
      expect(seen[0].total).toBe(robots === 1 ? 27 : 54);
    }
  });

  it('names the order of a one-robot plan, algorithm 1 by default', () => {
    const beam: [number, number, number][] = [[0, 0, 0], [1, 0, 0], [2, 0, 0]];
    const { sequence: _, ...noOrder } = request(beam, 1);
    expect((planForRequest(noOrder, noHooks) as unknown as PlanDoc).stats.sequence).toBe('manhattan');
    const stepped = planForRequest({ ...noOrder, sequence: 'stepped' }, noHooks) as unknown as PlanDoc;
    expect(planProblems(stepped)).toEqual([]);
    expect(stepped.stats.sequence).toMatch(/^(stepped|manhattan \(the stepped order dead-ended\))$/);
  });

  it('throws a PlanFailure naming each problem and its cells for a structure that cannot be built, with one robot or several', () => {
    const floating: [number, number, number][] = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [1, 0, 2], [6, 0, 3]];
    for (const robots of [1, 2]) {
      let failure: unknown;
      try { planForRequest(request(floating, robots), noHooks); } catch (e) { failure = e; }
      expect(failure).toBeInstanceOf(PlanFailure);
      const f = failure as PlanFailure;
      expect(f.headline).toBe('the structure cannot be built');
      expect(f.problems.map((p) => p.cells)).toEqual([[[1, 0, 2]], [[6, 0, 3]]]);
      expect(f.message).toBe(`the structure cannot be built: ${f.problems.map((p) => p.message).join('; ')}`);
    }
    expect(() => planForRequest(request([], 1), noHooks)).toThrow('the design is empty');
  });

  it("plans more robots than the design's seed holds on the core's default pads, with either layout choice", () => {
    // A three-voxel seed row in line with a beam: room for one robot only.
    const voxels: [number, number, number][] = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]];
    const req = { ...request(voxels, 3), structure: { pitch_mm: 101.6, voxels, seed: [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]] as [number, number, number][], stations: [{ id: 'S1', supply: [-4, 0, 0] as [number, number, number] }] } };
    for (const layout of ['design', 'default'] as const) {
      const plan = planForRequest({ ...req, layout }, noHooks) as unknown as PlanDoc;
      expect(plan.robots).toHaveLength(3);
      expect(planProblems(plan)).toEqual([]);
    }
  });
});
