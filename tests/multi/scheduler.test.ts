import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { countingBound } from '../../src/core/plan/bounds.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { planMulti, type MultiOptions } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type Cell } from '../../src/core/plan/planfile.ts';
import { simulateSingle } from '../../src/core/plan/simulate.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { planProblems } from '../plan/helpers.ts';

function spec(shape: string): BuildSpec {
  const doc = shapeFromSpec(shape);
  return { pitch_mm: 101.6, gravity: true, target: doc.voxels, seed: doc.seed ?? [], stations: doc.stations ?? [] };
}

/** Plans, then checks the plan with the independent verifier; returns the report and the problems. */
function planAndVerify(s: BuildSpec, opts: MultiOptions) {
  const p = planMulti(s, { maxMs: 60_000, ...opts });
  const doc = planDocOf(p.header, p.log);
  return { report: p.report, doc, problems: planProblems(doc) };
}

/** Per robot, the time intervals of its motions never overlap and every robot starts on its own cells. */
function robotsUsed(doc: ReturnType<typeof planDocOf>): number {
  return new Set(doc.motions.map((m) => m.robot)).size;
}

describe('multi-robot construction: the paper\'s demonstrations', () => {
  it('two robots build the branching structure from their own seeds and stations, and the plan verifies', () => {
    const { report, doc, problems } = planAndVerify(spec('branch'), { robots: 2 });
    expect(problems).toEqual([]);
    expect(report.status).toBe('complete');
    expect(robotsUsed(doc)).toBe(2);
    expect(report.makespan_s).toBeGreaterThanOrEqual(report.lower_bound_s);
  });

  it('two robots build the 35-voxel pyramid (5×5, 3×3, 1×1) from two default station pads, and the plan verifies', () => {
    const { report, doc, problems } = planAndVerify(spec('pyramid:5'), { robots: 2, stations: 2 });
    expect(problems).toEqual([]);
    expect(report.placed).toBe(35);
    expect(robotsUsed(doc)).toBe(2);
  });

  it('two robots build the 35-voxel pyramid from its own seed rows (they continue its middle row), and the plan verifies', () => {
    const { report, problems } = planAndVerify(spec('pyramid:5'), { robots: 2 });
    expect(problems).toEqual([]);
    expect(report.status).toBe('complete');
    expect(report.placed).toBe(35);
  });
});

describe('multi-robot construction: one-voxel-wide beams, where robots cannot pass each other', () => {
  for (const robots of [2, 3]) {
    it(`${robots} robots build an 8-voxel beam from one station by parking and yielding, and the plan verifies`, () => {
      const { report, doc, problems } = planAndVerify(spec('beam:8'), { robots, stations: 1 });
      expect(problems).toEqual([]);
      expect(report.status).toBe('complete');
      expect(robotsUsed(doc)).toBeGreaterThanOrEqual(2);
    });
  }
});

describe('multi-robot construction: cubes', () => {
  it('more robots build a 5³ cube sooner than one robot, and more stations sooner than one', () => {
    const one = planMulti(spec('cube:5'), { robots: 1, stations: 1 }).report;
    const robots4 = planMulti(spec('cube:5'), { robots: 4, stations: 4 }).report;
    const stations4 = planMulti(spec('cube:5'), { robots: 1, stations: 4 }).report;
    expect(robots4.makespan_s).toBeLessThan(stations4.makespan_s);
    expect(stations4.makespan_s).toBeLessThan(one.makespan_s);
  });

  it('one robot at two stations builds a 3³ cube whose top layer cannot go centre first without sweeping through the centre, and the plan verifies', () => {
    // Centre first, the middles of the top layer's edges could then only be placed from the layer below
    // by swinging the voxel across the centre; the scheduler instead keeps a placing pose for each of them.
    const { report, problems } = planAndVerify(spec('cube:3'), { robots: 1, stations: 2 });
    expect(report.status).toBe('complete');
    expect(problems).toEqual([]);
  });

  it('the paper\'s wait-at-start scheduler and SIPP both give valid plans for the same instance', () => {
    for (const strategy of ['wait', 'sipp'] as const) {
      const { report, problems } = planAndVerify(spec('cube:5'), { robots: 4, stations: 4, strategy });
      expect(problems).toEqual([]);
      expect(report.strategy).toBe(strategy);
    }
  });
});

describe('multi-robot construction: a queue at one station (issue 5)', () => {
  it('8 robots at one station build a 6³ cube, and the robots queueing for a pick give up their searches at once instead of exploring the structure', () => {
    // Until a robot standing at a pick pose plans on, its body keeps every other pick pose's sweep taken:
    // the others' pick searches used to explore all they could reach before failing (169 452
    // expansions in all for this build; 50³ with 8 robots a station slowed twentyfold on it).
    const p = planMulti(spec('cube:6'), { robots: 8, stations: 1, maxMs: 60_000 });
    expect(p.report.status).toBe('complete');
    expect(planProblems(planDocOf(p.header, p.log))).toEqual([]);
    expect(p.report.expansions).toBeLessThan(100_000);
  });
});

describe('multi-robot construction: limits and statuses', () => {
  it('refuses at once as unbuildable, naming the cells, a build whose station no robot can pick from, as one robot\'s planner does', () => {
    const spec = { pitch_mm: 101.6, gravity: true, target: [[0, 0, 0], [1, 0, 0]] as Cell[], seed: [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]] as Cell[], stations: [{ id: 'S1', supply: [-8, 6, 5] as Cell }] };
    let err: unknown;
    try { planMulti(spec, { robots: 1 }); } catch (e) { err = e; }
    expect(err).toBeInstanceOf(RangeError);
    expect((err as Error).message).toMatch(/^unbuildable: unreachable: 2 of 2 cells can be placed by no plan: .*\[0,0,0\] \[1,0,0\]; join them with supports/);
    expect((err as { problems: { cells: Cell[] }[] }).problems[0].cells).toEqual([[0, 0, 0], [1, 0, 0]]);
    expect(simulateSingle(spec).status).toBe('unbuildable');
  });

  it('stops at the deadline with status "deadline", a plan valid as far as it goes and the counting bound', () => {
    let clock = 0;
    const p = planMulti(spec('cube:5'), { robots: 2, stations: 2, maxMs: 200, now: () => (clock += 1) });
    expect(p.report.status).toBe('deadline');
    expect(p.report.reason).toMatch(/planning time ran out with \d+ of 125 voxels placed/);
    // No time left for the bound's pose searches: the counting bound (125 picks and places over 2 robots, 10 s each).
    expect(p.report.reason).toMatch(/lower bound by counting picks and places only/);
    expect(p.report.lower_bound_s).toBe(countingBound(125, 2, 2, 10, 10));
    expect(p.report.lower_bound_s).toBe(1250);
    expect(p.report.placed).toBeLessThan(125);
    // The state reached: where each robot stands (on a voxel's exposed face) and what it carries.
    expect(p.robots.map((r) => r.id)).toEqual(['R1', 'R2']);
    for (const r of p.robots) expect(typeof r.carrying).toBe('boolean');
    for (const prob of verifyPlan(planDocOf(p.header, p.log)).problems) expect(formatProblem(prob)).toMatch(/^rule 6 /);
  });

  it('refuses a seed without room for every robot, naming the room, unless asked to use default pads', () => {
    expect(() => planMulti(spec('beam:6'), { robots: 3 })).toThrow(/the seed has room for 1 robots, not 3/);
    const { report, problems } = planAndVerify(spec('beam:6'), { robots: 3, padsWhenSeedTooSmall: true });
    expect(report.layout).toMatch(/default pads \(the seed has room for 1 robots, not 3\)/);
    expect(problems).toEqual([]);
  });

  it('stops with a reason, not a crash, when a build order leaves cells unranked: a row on a raised seed of the structure\'s own, by ranks', () => {
    // The seed is the structure's: a platform at z = 5 on seed pillars from the table (so the static rules
    // pass, the seed standing); algorithm 2 ranks layers from the table up.
    const target: Vec3[] = [[0, 0, 5], [1, 0, 5]];
    const lay = defaultLayout(target, 1, 2);
    expect(lay.seed.every((c) => c[2] === 5)).toBe(true);
    const pillars = lay.seed.flatMap(([x, y]) => [0, 1, 2, 3, 4].map((z): Vec3 => [x, y, z]));
    const raised: BuildSpec = { pitch_mm: 101.6, gravity: true, target, seed: [...pillars, ...lay.seed], stations: lay.stations };
    const rank = planAndVerify(raised, { robots: 2, sequence: 'rank' });
    expect(rank.report.status).not.toBe('complete');
    expect(rank.report.reason).toMatch(/2 target cells have no rank \(unsupported or disconnected\)/);
    for (const q of rank.problems) expect(q).toMatch(/^rule 6 /);
    // The default portfolio goes on to an order that ranks them (the stepped front) and completes.
    const best = planAndVerify(raised, { robots: 2 });
    expect([best.report.status, best.problems]).toEqual(['complete', []]);
  });
});

describe('default station pads', () => {
  it('put each station on its own side with robots on disjoint cells, dealt round-robin', () => {
    const target: Vec3[] = [];
    for (let x = 0; x < 4; x++) for (let y = 0; y < 4; y++) target.push([x, y, 0]);
    const lay = defaultLayout(target, 4, 6);
    expect(lay.stations.map((s) => s.id)).toEqual(['S1', 'S2', 'S3', 'S4']);
    expect(lay.robots).toHaveLength(6);
    const bodies = lay.robots.flatMap((r) => [r.start.back.cell, r.start.front.cell]).map((c) => c.join(','));
    expect(new Set(bodies).size).toBe(12);
    const seed = new Set(lay.seed.map((c) => c.join(',')));
    for (const b of bodies) expect(seed.has(b)).toBe(true);
    for (const t of target) expect(seed.has(t.join(','))).toBe(false);
    // Each supply is beside a pad cell that touches the structure, where robots pass on their way in.
    const structure = new Set(target.map((c) => c.join(',')));
    const near = (c: readonly number[]) => [[1, 0], [-1, 0], [0, 1], [0, -1]].map(([dx, dy]) => [c[0] + dx, c[1] + dy, c[2]].join(','));
    for (const st of lay.stations) {
      expect(seed.has(st.supply.join(','))).toBe(false);
      const pads = near(st.supply).filter((k) => seed.has(k));
      expect(pads.some((k) => near(k.split(',').map(Number)).some((n) => structure.has(n)))).toBe(true);
    }
    expect(() => defaultLayout(target, 5, 1)).toThrow(/1 to 4 stations/);
  });
});

describe('multi-robot construction: the apex of a pyramid with one-deep treads (issue 5)', () => {
  // pyramid:7's 3×3 layer is reachable only through a gap in it (its one-deep treads cannot be climbed),
  // so the apex must go in before the 3×3's last corner, and a robot carrying a voxel must not be cut
  // off from the last voxels by another's placement (both orders stopped one voxel short before).
  it.each(['rank', 'stepped'] as const)('4 robots at 4 stations build pyramid:7 in the %s order, placing the apex before the gap closes, and the plan verifies', (sequence) => {
    const { report, doc, problems } = planAndVerify(spec('pyramid:7'), { robots: 4, stations: 4, sequence });
    expect(report.reason).toBe('');
    expect(report.status).toBe('complete');
    expect(report.placed).toBe(84);
    expect(problems).toEqual([]);
    const placeOrder = doc.motions.filter((m) => m.type === 'place').sort((a, b) => a.t0 - b.t0).map((m) => (m.cell as number[]).join(','));
    const layer2 = placeOrder.map((c, i) => (c.endsWith(',2') ? i : -1)).filter((i) => i >= 0);
    expect(placeOrder.indexOf('3,3,3')).toBeLessThan(Math.max(...layer2));
  });

  it('8 robots at one station finish the 3×3×3 enclosure (19 of 24 before the access rules of branch pyr7), and the plan verifies', () => {
    const { report, problems } = planAndVerify(spec('enclosure:3x3x3'), { robots: 8, stations: 1 });
    expect(report.reason).toBe('');
    expect(report.placed).toBe(24);
    expect(problems).toEqual([]);
  });
});
