import { describe, expect, it } from 'vitest';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti, type MultiOptions } from '../../src/core/plan/multi/plan.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { samePose } from '../../src/core/robot/pose.ts';
import { planProblems } from '../plan/helpers.ts';

const cubeSpec = (n: number): BuildSpec => ({ pitch_mm: 101.6, gravity: true, target: shapeFromSpec(`cube:${n}`).voxels, seed: [], stations: [] });

/** A plan, the robots that move in it, and everything wrong with it. */
function plan(spec: BuildSpec, opts: MultiOptions) {
  const p = planMulti(spec, opts);
  const doc = planDocOf(p.header, p.log);
  return { ...p, doc, movers: new Set(doc.motions.map((m) => m.robot)), problems: planProblems(doc) };
}

describe('multi-robot builds with many more robots than can work', () => {
  it('a 3³ cube with 1 024 robots at one station completes and verifies, with every robot in the plan and only a few of them building', () => {
    const p = plan(cubeSpec(3), { robots: 1024, maxMs: 60_000 });
    expect(p.report.reason).toBe('');
    expect(p.report.status).toBe('complete');
    expect(p.problems).toEqual([]);
    expect(p.header.robots.length).toBe(1024);
    expect(p.robots.length).toBe(1024);
    expect(p.report.active_robots).toBeGreaterThanOrEqual(1);
    expect(p.report.active_robots).toBeLessThan(27);
    expect(p.movers.size).toBeLessThanOrEqual(p.report.active_robots);
  });

  it('robots that do not build never move: they have no motions and end at their start poses', () => {
    const p = plan(cubeSpec(3), { robots: 256, maxMs: 60_000 });
    expect(p.report.status).toBe('complete');
    expect(p.problems).toEqual([]);
    const idle = p.header.robots.filter((r) => !p.movers.has(r.id));
    expect(idle.length).toBe(256 - p.movers.size);
    expect(idle.length).toBeGreaterThan(200);
    const end = new Map(p.robots.map((r) => [r.id, r]));
    for (const r of idle) {
      expect(samePose(end.get(r.id)!.pose, r.start)).toBe(true);
      expect(end.get(r.id)!.carrying).toBe(false);
    }
  });

  it('the planning work does not grow with the robots that cannot work: 64 and 1 024 robots on a 3³ cube make the same searches and the same schedule', () => {
    // The builders are the robots nearest the station, which stand in the same places on any pad
    // long enough for them; the others are left out of the scheduler's world.
    const a = plan(cubeSpec(3), { robots: 64, maxMs: 60_000 });
    const b = plan(cubeSpec(3), { robots: 1024, maxMs: 60_000 });
    expect(b.report.active_robots).toBe(a.report.active_robots);
    expect([b.report.searches, b.report.expansions, b.report.makespan_s]).toEqual([a.report.searches, a.report.expansions, a.report.makespan_s]);
    expect(b.doc.motions.length).toBe(a.doc.motions.length);
    expect(b.problems).toEqual([]);
  });

  it('more robots than can work do not lengthen the build: a 5³ cube with 64 robots at one station is no longer than with the robots that build in it', () => {
    const many = plan(cubeSpec(5), { robots: 64, maxMs: 60_000 });
    const few = plan(cubeSpec(5), { robots: many.report.active_robots, maxMs: 60_000 });
    expect(many.report.status).toBe('complete');
    expect(many.problems).toEqual([]);
    expect(few.report.active_robots).toBe(few.report.robots);
    expect(many.report.makespan_s).toBeLessThanOrEqual(few.report.makespan_s);
  });

  it('a split build with many robots at each station builds each region with its own few, and the merged plan verifies', () => {
    const p = plan(cubeSpec(8), { robots: 64, stations: 2, split: true, maxMs: 60_000 });
    expect(p.report.reason).toBe('');
    expect(p.report.split).toBe('2 regions');
    expect(p.problems).toEqual([]);
    expect(p.report.active_robots).toBeLessThan(64);
    expect(p.report.regions!.every((g) => g.robots === 32)).toBe(true);
    expect(p.movers.size).toBeLessThanOrEqual(p.report.active_robots);
  });
});
