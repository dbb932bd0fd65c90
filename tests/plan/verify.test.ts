import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { parsePlan, type PlanDoc } from '../../src/core/plan/planfile.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';

const example = (): PlanDoc => parsePlan(readFileSync('tests/fixtures/plan-contract-example.json', 'utf8'));
const rulesAt = (plan: PlanDoc): string[] => verifyPlan(plan).problems.map((p) => `${p.rule}@${p.motionIndex}`);

describe('verifyPlan', () => {
  it('accepts the contract example plan', () => {
    expect(verifyPlan(example())).toEqual({ ok: true, problems: [] });
  });

  it('reports rule 1 when a foot grips a voxel that is not there', () => {
    const p = example();
    p.motions[1].pose!.front.cell = [2, 1, 0];
    expect(rulesAt(p)).toContain('1@1');
  });

  it('reports rule 1 when a foot grips a face covered by another voxel', () => {
    const p = example();
    p.seed.push([2, 0, 1]);
    expect(rulesAt(p)).toContain('1@1');
  });

  it('reports rule 2 when a body fills a station supply cell', () => {
    const p = example();
    p.stations[0].supply = [2, 0, 1];
    expect(rulesAt(p)).toContain('2@1');
  });

  it('reports rule 2 at the motion where two robots come to fill the same cell', () => {
    const p = example();
    p.seed.push([2, 1, 0], [2, 2, 0]);
    p.robots.push({ id: 'R2', start: { back: { cell: [2, 2, 0], face: '+z' }, front: { cell: [2, 1, 0], face: '+z' } } });
    p.motions.splice(2, 0, { robot: 'R2', t0: 12, t1: 22, type: 'step_forward',
      pose: { back: { cell: [2, 1, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } });
    p.stats.motions = 4;
    expect(rulesAt(p)).toEqual(['2@2']);
  });

  it('accepts a robot entering a cell the moment another leaves it, and not a moment earlier', () => {
    const p = example();
    p.seed.push([0, 1, 0], [0, 2, 0]);
    p.robots.push({ id: 'R2', start: { back: { cell: [0, 2, 0], face: '+z' }, front: { cell: [0, 1, 0], face: '+z' } } });
    // R1's turn_180 (t 10..20) leaves the cell [0,0,1]; R2 then steps onto [0,0,0], whose body cell it is.
    p.motions.push({ robot: 'R2', t0: 20, t1: 30, type: 'step_forward',
      pose: { back: { cell: [0, 1, 0], face: '+z' }, front: { cell: [0, 0, 0], face: '+z' } } });
    p.stats.motions = 4;
    expect(verifyPlan(p).ok).toBe(true);
    p.motions[3].t0 = 15; p.motions[3].t1 = 25;
    expect(rulesAt(p)).toEqual(['2@3']);
  });

  it('reports rule 3 when a foot moves more than 2.25 pitches', () => {
    const p = example();
    p.seed.push([0, 3, 0]);
    p.motions[1].pose!.front.cell = [0, 3, 0];
    expect(rulesAt(p)).toContain('3@1');
  });

  it('reports rule 4 when the station is out of reach', () => {
    const p = example();
    p.stations[0].supply = [-3, 0, 0];
    expect(rulesAt(p)).toEqual(['4@0']);
  });

  it('reports rule 4 when a robot picks while carrying a voxel', () => {
    const p = example();
    p.motions.splice(1, 0, { robot: 'R1', t0: 10, t1: 10, type: 'pick', station: 'S1' });
    p.stats.motions = 4;
    expect(rulesAt(p)).toContain('4@1');
  });

  it('reports rule 5 for a place touching nothing', () => {
    const p = example();
    p.target = [[3, 0, 1]];
    p.motions[2].cell = [3, 0, 1];
    expect(rulesAt(p)).toEqual(['5@2']);
  });

  it('reports rule 5 for an under-hang with gravity and accepts it without gravity', () => {
    const p = example();
    p.seed.push([3, 0, 1]);
    expect(rulesAt(p)).toEqual(['5@2']);
    p.gravity = false;
    expect(rulesAt(p)).toEqual([]);
  });

  it('reports rule 5 for a place into a cell a robot body fills', () => {
    const p = example();
    p.target = [[2, 0, 1]];
    p.motions[2].cell = [2, 0, 1];
    expect(rulesAt(p)).toContain('5@2');
  });

  it('reports rule 6 when a target cell is never filled and a voxel is still carried', () => {
    const p = example();
    p.motions.pop();
    p.stats = { makespan_s: 20, motions: 2 };
    expect(rulesAt(p)).toEqual(['6@null', '6@null']);
  });

  it('reports rule 6 for a placed cell that is not in the target', () => {
    const p = example();
    p.target = [[3, 1, 0]];
    expect(rulesAt(p)).toContain('6@2');
  });

  it('reports rule 0 when one robot\'s motions overlap in time or the stats are wrong', () => {
    const p = example();
    p.motions[1].t0 = 5;
    p.stats.makespan_s = 31;
    expect(rulesAt(p)).toEqual(['0@1', '0@null']);
  });
});
