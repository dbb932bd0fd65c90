import { describe, expect, it } from 'vitest';
import { lowerBound } from '../../src/core/plan/bounds.ts';
import { planDocOf, parsePlan, writePlan, writePlanStream } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import { SEQUENCES, type SequenceName } from '../../src/core/plan/sequence.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import type { Cell } from '../../src/core/plan/planfile.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import { SEED, box, key, planProblems, spec } from './helpers.ts';
import { MoveTable, REACH, poseToId } from '../../src/core/robot/primitives.ts';
import { PoseSearch } from '../../src/core/plan/astar.ts';
import { Occupancy, BLOCKED, VOXEL } from '../../src/core/robot/occupancy.ts';
import type { Pose } from '../../src/core/robot/pose.ts';
import { localToWorld, poseOrient } from '../../src/core/robot/pose.ts';

const enclosure = box(3, 3, 3, (x, y) => x === 0 || y === 0 || x === 2 || y === 2);

/** Plans, verifies, and returns the result; fails the test with the verifier's lines. */
function planAndVerify(target: Cell[], sequence: SequenceName = 'manhattan', gravity = true) {
  const r = simulateSingle(spec(target, gravity), { sequence });
  expect(r.problems).toEqual([]);
  const doc = planDocOf(r.header, r.log);
  expect(planProblems(doc)).toEqual([]);
  return { r, doc };
}

describe('simulateSingle', () => {
  it.each([
    ['a beam of 6', box(6, 1, 1)], ['a 3×3 plate', box(3, 3, 1)], ['a 3×3×3 enclosure', enclosure], ['a 4×4×4 cube', box(4, 4, 4)],
    ['stairs', box(3, 2, 3, (x, _y, z) => z <= x)],
  ])('plans %s with every sequence into plans the verifier accepts', (_name, target) => {
    for (const seq of SEQUENCES) {
      const { r, doc } = planAndVerify(target, seq);
      expect(doc.motions.filter((m) => m.type === 'place').map((m) => key(m.cell!)).sort()).toEqual(target.map(key).sort());
      expect(r.report.total_motions).toBe(doc.motions.length);
    }
  });

  it('builds a 3×3×3 enclosure by algorithm 1, and says so in the report and the plan file, where the stepped order leaves its top corner by the seed out of one robot\'s reach', () => {
    const { r, doc } = planAndVerify(enclosure, 'stepped');
    expect(r.report.sequence).toBe('manhattan (the stepped order dead-ended)');
    expect(doc.stats.sequence).toBe(r.report.sequence);
    expect(doc.stats.lower_bound_s).toBe(r.report.lower_bound_s);
    expect(planAndVerify(box(4, 4, 4), 'stepped').doc.stats.sequence).toBe('stepped');
  });

  it('builds a 6³ cube by algorithm 1, and says so, where the pyramid\'s rings, risen around its centre from one seed row, leave cells no single robot can place from', () => {
    const { r, doc } = planAndVerify(box(6, 6, 6), 'pyramid');
    expect(r.report.sequence).toBe('manhattan (the pyramid order dead-ended)');
    expect(doc.stats.sequence).toBe(r.report.sequence);
  });

  it('walks a 10³ cube with one robot in fewer motions on the stepped front than layer by layer', () => {
    const target = box(10, 10, 10);
    const seed: Cell[] = [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]];
    const motions = (sequence: SequenceName) => {
      const r = simulateSingle({ pitch_mm: 101.6, gravity: true, target, seed, stations: [{ id: 'S1', supply: [-4, 0, 0] }] }, { sequence });
      expect(r.report.sequence).toBe(sequence);
      expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
      return r.report.total_motions;
    };
    expect(motions('stepped')).toBeLessThan(0.95 * motions('manhattan'));
  }, 60_000);

  it('plans without gravity (layers by face distance from the seed) into a valid zero-g plan', () => {
    const { doc } = planAndVerify(box(3, 3, 2), 'manhattan', false);
    expect(doc.gravity).toBe(false);
  });

  it('reports the Table II columns consistently with the motions', () => {
    const { r, doc } = planAndVerify(box(3, 3, 1));
    const rep = r.report;
    const total = doc.motions.reduce((s, m) => s + (m.t1 - m.t0), 0);
    expect(rep.makespan_s).toBe(doc.stats.makespan_s);
    expect(rep.build_time_min).toBeCloseTo(total / 60, 9);
    expect(rep.avg_motion_s).toBeCloseTo(total / doc.motions.length, 9);
    expect(rep.time_per_voxel_min).toBeCloseTo(total / 60 / 9, 9);
    expect(rep.motion_types).toBe(new Set(doc.motions.map((m) => m.type)).size);
    expect(rep.motions_by_type.pick).toBe(9);
    expect(rep.ratio_to_lower_bound).toBeGreaterThanOrEqual(1);
    expect(rep.lower_bound_column_s).toBeGreaterThanOrEqual(rep.lower_bound_s);
    expect(rep.ratio_to_column_bound).toBeCloseTo(rep.makespan_s / rep.lower_bound_column_s, 9);
    expect(rep.ratio_to_column_bound).toBeGreaterThanOrEqual(1);
  });

  it('takes durations from the timing table', () => {
    const slow = simulateSingle(spec(box(4, 1, 1)), { timing: { pick: 30, place: 20 } });
    const plain = simulateSingle(spec(box(4, 1, 1)));
    // Longer motions must not make robots or stations overlap in time: both plans verify.
    for (const r of [slow, plain]) expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    expect(slow.report.total_motions).toBe(plain.report.total_motions);
    expect(slow.report.makespan_s - plain.report.makespan_s).toBe(4 * 20 + 4 * 10);
  });

  it('names a floating voxel and an under-hang as unbuildable', () => {
    const r = simulateSingle(spec([...box(3, 1, 1), [1, 3, 1]]));
    expect(r.status).toBe('unbuildable');
    expect(r.problems.flatMap((p) => p.cells.map(key))).toEqual(['1,3,1']);
  });

  it('stops as stuck, not unbuildable, naming the cells left, where its orders dead-end', () => {
    // A wall one thick, three wide and four high at the seed's end: built bottom-up, the robot places
    // the third layer's first voxel and finds no way back; the may world of the reach and start rules
    // has ways up its sides, so this is no proof.
    const target = box(3, 1, 4);
    const r = simulateSingle(spec(target));
    expect(r.status).toBe('stuck');
    expect(r.report.placed).toBeLessThan(12);
    expect(r.problems.map((p) => p.rule).every((rule) => rule === 'unreachable' || rule === 'no-place-pose')).toBe(true);
    expect(r.problems.flatMap((p) => p.cells.map(key))).toContain('2,0,3');
    expect(verifyPlan(planDocOf(r.header, r.log)).problems.every((p) => p.rule === 6)).toBe(true);
  });

  it('calls a build unbuildable by the reach rule when no pose can ever pick from its station', () => {
    const r = simulateSingle({ ...spec(box(3, 1, 1)), stations: [{ id: 'S1', supply: [-8, 6, 5] }] });
    expect(r.status).toBe('unbuildable');
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['unreachable', ['0,0,0', '1,0,0', '2,0,0']]]);
  });

  it.each(['pyramid:7', 'pyramid:8'])('builds %s from one default pad, where layer by layer the ring\'s last voxel walls in the way up, by placing the layer above first', (shape) => {
    const doc = shapeFromSpec(shape);
    const { seed, stations } = defaultLayout(doc.voxels, 1, 1);
    const r = simulateSingle({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed, stations });
    expect(r.status).toBe('ok');
    expect(r.report.lookahead).toBe(true);
    expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    // Without lookahead (and without backtracking) every order dead-ends.
    for (const farthestFirst of [false, true]) {
      expect(simulateSingle({ pitch_mm: 101.6, gravity: true, target: doc.voxels, seed, stations }, { lookahead: false, farthestFirst, backtrack: false }).status).toBe('stuck');
    }
  });

  it('keeps the plan of the order that got furthest, as out of time, when the budget runs out in a later order', () => {
    const doc = shapeFromSpec('pyramid:9');
    const s = { pitch_mm: 101.6, gravity: true, target: doc.voxels, ...defaultLayout(doc.voxels, 1, 1) };
    // A clock that advances 1 ms a reading: the budget counts readings, so every run is the same.
    const clock = (): (() => number) => { let t = 0; return () => t++; };
    const first = simulateSingle(s, { lookahead: false, farthestFirst: false, backtrack: false, maxMs: 1e9, now: clock() });
    expect(first.status).toBe('stuck');
    // The first order fits the budget; the next runs out a few readings in.
    const r = simulateSingle(s, { maxMs: first.report.planning_ms + 5, now: clock() });
    expect(r.status).toBe('limit');
    expect(r.report.placed).toBe(first.report.placed);
    const doc2 = planDocOf(r.header, r.log);
    expect(doc2.motions.filter((m) => m.type === 'place')).toHaveLength(first.report.placed);
    expect(verifyPlan(doc2).problems.every((p) => p.rule === 6)).toBe(true);
  });

  it('streams the same plan it materializes', async () => {
    const { r } = planAndVerify(enclosure);
    let text = '';
    await writePlanStream(r.header, r.log, (c) => { text += c; }, 256);
    expect(parsePlan(text)).toEqual(parsePlan(writePlan(planDocOf(r.header, r.log))));
  });

  it('places and picks only where the sweep cells of the reach (REACH[k].clear) are empty', () => {
    const { doc } = planAndVerify(box(3, 3, 2));
    const filled = new Set([...doc.seed, ...doc.stations.map((st) => st.supply)].map(key));
    let pose = doc.robots[0].start;
    const ok = (cell: Cell): boolean => {
      const o = poseOrient(pose) as number;
      return REACH.some((r) => {
        const d = localToWorld(o, ...r.cell), b = pose.back.cell;
        if (key([b[0] + d[0], b[1] + d[1], b[2] + d[2]]) !== key(cell)) return false;
        return r.clear.every((c) => { const e = localToWorld(o, ...c); return !filled.has(key([b[0] + e[0], b[1] + e[1], b[2] + e[2]])); });
      });
    };
    for (const m of doc.motions) {
      if (m.pose) pose = m.pose;
      if (m.type === 'pick') expect(ok(doc.stations[0].supply)).toBe(true);
      if (m.type === 'place') { expect(ok(m.cell!)).toBe(true); filled.add(key(m.cell!)); }
    }
  });

  it('stops with status limit when the time budget runs out', () => {
    let clock = 0;
    const r = simulateSingle(spec(box(4, 4, 1)), { maxMs: 5, now: () => (clock += 1) });
    expect(r.status).toBe('limit');
    expect(r.report.placed).toBeGreaterThan(0);
    expect(r.report.placed).toBeLessThan(16);
    // The partial plan holds exactly the voxels the report says, and breaks only rule 6 (cells never filled).
    const doc = planDocOf(r.header, r.log);
    expect(doc.motions.filter((m) => m.type === 'place')).toHaveLength(r.report.placed);
    const problems = verifyPlan(doc).problems;
    expect(problems).toHaveLength(16 - r.report.placed);
    expect(problems.every((p) => p.rule === 6)).toBe(true);
  });

  it('walks back from every placement to the station pose along a shortest path (checked by its own BFS)', () => {
    const target = box(4, 4, 2);
    const { r, doc } = planAndVerify(target);
    expect(r.report.return_searches).toBe(0);
    const occ = Occupancy.around([...doc.seed, ...target], { gravity: true, blocked: doc.stations.map((st) => st.supply) });
    for (const c of target) occ.set(c[0], c[1], c[2], 0);
    for (const st of doc.stations) occ.set(st.supply[0], st.supply[1], st.supply[2], BLOCKED);
    const search = new PoseSearch(new MoveTable(occ));
    let pose: Pose = doc.robots[0].start, placedAt: Pose | null = null, walked = 0, checked = 0;
    for (const m of doc.motions) {
      if (m.type === 'place') { occ.set(m.cell![0], m.cell![1], m.cell![2], VOXEL); placedAt = pose; walked = 0; }
      else if (m.type === 'pick') {
        if (placedAt) { expect(walked).toBe(search.reachable(occ.cells, poseToId(occ, placedAt), [poseToId(occ, pose)])); checked++; }
        placedAt = null;
      } else if (m.pose) { pose = m.pose; walked++; }
    }
    expect(checked).toBe(target.length - 1);
  });

  it('is deterministic', () => {
    const a = simulateSingle(spec(box(3, 3, 2)));
    const b = simulateSingle(spec(box(3, 3, 2)));
    expect(planDocOf(a.header, a.log)).toEqual(planDocOf(b.header, b.log));
  });
});

describe('lowerBound', () => {
  it('never exceeds the makespan of a plan, is what the report states, and drops with more robots and stations', () => {
    const target = box(4, 4, 2);
    const r = simulateSingle(spec(target));
    const input = { target, seed: SEED, supplies: [[-4, 0, 0]] as Cell[], gravity: true, moveS: 10, pickS: 10, placeS: 10 };
    const b1 = lowerBound({ ...input, robots: 1, starts: [r.header.robots[0].start] });
    expect(b1.bound_s).toBeLessThanOrEqual(r.report.makespan_s);
    expect(b1.bound_s).toBe(r.report.lower_bound_s);
    const b4 = lowerBound({ ...input, robots: 4 });
    expect(b4.bound_s).toBeLessThan(b1.bound_s);
    const s4 = lowerBound({ ...input, robots: 4, supplies: [[-4, 0, 0], [8, 0, 0], [0, 8, 0], [8, 8, 0]] });
    expect(s4.bound_s).toBeLessThanOrEqual(b4.bound_s);
  });
});

describe('the default layout for one robot and one station', () => {
  it('puts a seed pad against the structure\'s −x side with the supply beside its near end, and the single-robot plans verify', () => {
    const target = box(3, 5, 2);
    const { seed, stations } = defaultLayout(target, 1, 1);
    // A 3-wide pad along −x from the middle of the side, 5 long for one robot; the supply beside its first cells.
    expect(seed.map(key).sort()).toEqual(box(5, 3, 1).map(([x, y]) => key([-1 - x, 1 + y, 0])).sort());
    expect(stations).toEqual([{ id: 'S1', supply: [-1, 4, 0] }]);
    for (const sequence of SEQUENCES) {
      const r = simulateSingle({ pitch_mm: 101.6, gravity: true, target, seed, stations }, { sequence });
      expect(r.problems).toEqual([]);
      expect(planProblems(planDocOf(r.header, r.log))).toEqual([]);
    }
  });
});
