import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { parsePlan, type PlanDoc } from '../../src/core/plan/planfile.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';

const example = (): PlanDoc => parsePlan(readFileSync('tests/fixtures/plan-contract-example.json', 'utf8'));
const rulesAt = (plan: PlanDoc): string[] => verifyPlan(plan).problems.map((p) => `${p.rule}@${p.motionIndex}`);
/**
 * The example placing [2,1,0] instead: from [1,0,0]→[2,0,0] facing +x that is the reach cell left on
 * plane, and the voxel swings in over [1,1,1] and [2,1,1]. With `r2Back`, a robot R2 on the row of
 * voxels [1,1..3,0], its back foot on [1,r2Back,0] and its front foot one cell towards y = 0.
 */
function sidePlace(r2Back?: number): PlanDoc {
  const p = example();
  p.target = [[2, 1, 0]];
  p.motions[2].cell = [2, 1, 0];
  if (r2Back !== undefined) {
    p.seed.push([1, 1, 0], [1, 2, 0], [1, 3, 0]);
    p.robots.push({ id: 'R2', start: { back: { cell: [1, r2Back, 0], face: '+z' }, front: { cell: [1, r2Back - 1, 0], face: '+z' } } });
  }
  return p;
}

describe('verifyPlan', () => {
  it('accepts the contract example plan', () => {
    expect(verifyPlan(example())).toEqual({ ok: true, problems: [], total: 0 });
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
    expect(rulesAt(p)).toEqual(['4@1']);
  });

  it('reports rule 4 when a robot places while carrying nothing', () => {
    const p = example();
    p.motions.shift();
    p.stats.motions = 2;
    expect(rulesAt(p)).toEqual(['4@1']);
  });

  it('reports rule 4 when a station serves two picks at overlapping times, and accepts them one after the other', () => {
    const p = example();
    p.seed.push([-1, 1, 0], [-1, 2, 0]);
    p.target.push([-2, 1, 0]);
    p.robots.push({ id: 'R2', start: { back: { cell: [-1, 2, 0], face: '+z' }, front: { cell: [-1, 1, 0], face: '+z' } } });
    p.motions.splice(1, 0, { robot: 'R2', t0: 5, t1: 15, type: 'pick', station: 'S1' });
    p.motions.push({ robot: 'R2', t0: 15, t1: 25, type: 'place', cell: [-2, 1, 0] });
    p.stats.motions = 5;
    // Both pick the supply ahead of them, so their carried voxels also pass [-1,0,1] together (rule 5).
    expect(rulesAt(p)).toEqual(['4@1', '5@1']);
    expect(verifyPlan(p).problems[1].message).toBe("R2's pick and R1's pick sweep the cell [-1,0,1] at the same time (from 5 s)");
    Object.assign(p.motions[1], { t0: 10, t1: 20 });
    Object.assign(p.motions[4], { t0: 20, t1: 30 });
    expect(rulesAt(p)).toEqual([]);
  });

  it('reports rule 5 for a place touching nothing', () => {
    const p = example();
    p.target = [[3, 0, 1]];
    p.motions[2].cell = [3, 0, 1];
    expect(rulesAt(p)).toEqual(['5@2']);
  });

  it('reports rule 5 for a place two cells from both the front foot\'s voxel and the cell in front of it', () => {
    const p = example();
    p.target = [[4, 0, 0]];
    p.motions[2].cell = [4, 0, 0];
    expect(rulesAt(p)).toEqual(['5@2']);
  });

  it('reports rule 5 for an under-hang with gravity and accepts it without gravity', () => {
    const p = example();
    // Above plane ahead, [3,0,1] sweeps no cell, so the voxel over it at [3,0,2] breaks only the under-hang rule.
    p.seed.push([3, 0, 0], [3, 0, 2]);
    p.target = [[3, 0, 1]];
    p.motions[2].cell = [3, 0, 1];
    expect(rulesAt(p)).toEqual(['5@2']);
    expect(verifyPlan(p).problems[0].message).toMatch(/under-hang/);
    p.gravity = false;
    expect(rulesAt(p)).toEqual([]);
  });

  it('reports rule 5 for a place into a cell a robot body fills', () => {
    const p = example();
    p.target = [[2, 0, 1]];
    p.motions[2].cell = [2, 0, 1];
    expect(rulesAt(p)).toContain('5@2');
  });

  it('accepts a place into a cell another robot has left, while that robot does a motion that does not move it', () => {
    const p = example();
    p.seed.push([0, 1, 0], [0, 2, 0]);
    p.target.push([0, 0, 1]);
    p.robots.push({ id: 'R2', start: { back: { cell: [0, 2, 0], face: '+z' }, front: { cell: [0, 1, 0], face: '+z' } } });
    // R1's turn_180 leaves [0,0,1] at 20 s; R2 fills it during R1's place (20..30 s).
    p.motions.push({ robot: 'R2', t0: 10, t1: 15, type: 'pick', station: 'S1' }, { robot: 'R2', t0: 22, t1: 25, type: 'place', cell: [0, 0, 1] });
    p.stats.motions = 5;
    expect(rulesAt(p)).toEqual([]);
    p.motions[4].t0 = 17;
    expect(rulesAt(p)).toEqual(['5@4']);
  });

  it('reports rule 5 for a place whose carried voxel sweeps through a voxel, naming that cell', () => {
    const p = sidePlace();
    expect(rulesAt(p)).toEqual([]);
    p.seed.push([1, 1, 1]);
    expect(rulesAt(p)).toEqual(['5@2']);
    expect(verifyPlan(p).problems[0].message).toBe('R1 places [2,1,0], sweeping the carried voxel through [1,1,1], which a voxel fills');
  });

  it('reports rule 5 for a pick whose carried voxel sweeps through a voxel', () => {
    const p = example();
    p.seed.push([-1, 0, 1]);
    expect(rulesAt(p)).toEqual(['5@0']);
    expect(verifyPlan(p).problems[0].message).toMatch(/^R1 picks from \[-1,0,0\], sweeping the carried voxel through \[-1,0,1\]/);
  });

  it('reports rule 5 for a place whose carried voxel sweeps through another robot\'s body, and accepts it once that robot has left', () => {
    const p = sidePlace(2); // R2's front body cell is [1,1,1], which the place sweeps.
    expect(rulesAt(p)).toEqual(['5@2']);
    expect(verifyPlan(p).problems[0].message).toBe("R1's place sweeps the cell [1,1,1] while R2's body fills it (from 20 s)");
    // R2 steps back out of [1,1,1] just as the place starts: fine; a second later: not.
    p.motions.push({ robot: 'R2', t0: 10, t1: 20, type: 'step_back', pose: { back: { cell: [1, 3, 0], face: '+z' }, front: { cell: [1, 2, 0], face: '+z' } } });
    p.stats.motions = 4;
    expect(rulesAt(p)).toEqual([]);
    Object.assign(p.motions[3], { t0: 11, t1: 21 });
    expect(rulesAt(p)).toEqual(['5@2']);
  });

  it('reports rule 5 for a robot stepping into a cell that another robot\'s place is sweeping', () => {
    const p = sidePlace(3);
    p.motions.push({ robot: 'R2', t0: 25, t1: 35, type: 'step_forward', pose: { back: { cell: [1, 2, 0], face: '+z' }, front: { cell: [1, 1, 0], face: '+z' } } });
    p.stats = { motions: 4, makespan_s: 35 };
    expect(rulesAt(p)).toEqual(['5@3']);
    expect(verifyPlan(p).problems[0].message).toBe("R1's place sweeps the cell [1,1,1] while R2's body fills it (from 25 s)");
    Object.assign(p.motions[3], { t0: 30, t1: 40 });
    p.stats.makespan_s = 40;
    expect(rulesAt(p)).toEqual([]);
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

  it('reports rule 0 for a motion that moves the robot without a pose, and does not take it as standing still', () => {
    const p = example();
    delete p.motions[1].pose;
    // R1 stays on [0,0,0], so the place is out of reach as well.
    expect(rulesAt(p)).toEqual(['0@1', '5@2']);
  });

  it('reports rule 0 for an unknown motion type, and accepts grip, ungrip and wait without a pose', () => {
    const p = example();
    p.motions[1].type = 'teleport';
    expect(rulesAt(p)).toEqual(['0@1']);
    p.motions[1].type = 'turn_180';
    p.motions.push({ robot: 'R1', t0: 30, t1: 31, type: 'ungrip' }, { robot: 'R1', t0: 31, t1: 32, type: 'wait' },
      { robot: 'R1', t0: 32, t1: 33, type: 'grip' });
    p.stats = { motions: 6, makespan_s: 33 };
    expect(rulesAt(p)).toEqual([]);
  });

  it('reports rule 0 for a pick whose pose would move the robot', () => {
    const p = example();
    p.motions[0].pose = { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } };
    expect(rulesAt(p)).toEqual(['0@0']);
  });

  it('reports each robot that fills a shared cell, also a third one entering after the first has left', () => {
    const p: PlanDoc = {
      format: 'latticework/plan', version: 1, pitch_mm: 101.6, gravity: true,
      seed: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0], [2, 1, 0], [2, 2, 0]], target: [], stations: [],
      robots: [
        { id: 'R1', start: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } },
        { id: 'R2', start: { back: { cell: [4, 0, 0], face: '+z' }, front: { cell: [3, 0, 0], face: '+z' } } },
        { id: 'R3', start: { back: { cell: [2, 2, 0], face: '+z' }, front: { cell: [2, 1, 0], face: '+z' } } }],
      motions: [
        // R2 comes into [2,0,1], R1's body cell; R1 leaves it at 30 s; R3 comes into it while R2 is still there.
        { robot: 'R2', t0: 10, t1: 20, type: 'step_forward', pose: { back: { cell: [3, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } },
        { robot: 'R1', t0: 20, t1: 30, type: 'step_back', pose: { back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+z' } } },
        { robot: 'R3', t0: 40, t1: 50, type: 'step_forward', pose: { back: { cell: [2, 1, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } }],
      stats: { motions: 3, makespan_s: 50 },
    };
    expect(rulesAt(p)).toEqual(['2@0', '2@2']);
    expect(verifyPlan(p).problems[1].message).toMatch(/^R3 and R2 fill the cell \[2,0,1\]/);
    // R3 coming in before R1 has left meets both of them.
    Object.assign(p.motions[2], { t0: 25, t1: 35 });
    p.stats.makespan_s = 35;
    expect(rulesAt(p)).toEqual(['2@0', '2@2', '2@2']);
  });
});

describe('verifyPlan timing of placed voxels (rule 1 and 5)', () => {
  /** R1 places [3,0,0] during 20..30 s; R2 stands on [5,0,0] and [4,0,0], facing it; `extra` adds R2's motions. */
  const arriving = (extra: PlanDoc['motions']): PlanDoc => parsePlan({
    format: 'latticework/plan', version: 1, pitch_mm: 101.6, gravity: true,
    seed: [[0, 0, 0], [1, 0, 0], [2, 0, 0], [4, 0, 0], [5, 0, 0]], target: [[3, 0, 0]], stations: [{ id: 'S1', supply: [-1, 0, 0] }],
    robots: [{ id: 'R1', start: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [0, 0, 0], face: '+z' } } },
      { id: 'R2', start: { back: { cell: [5, 0, 0], face: '+z' }, front: { cell: [4, 0, 0], face: '+z' } } }],
    motions: [{ robot: 'R1', t0: 0, t1: 10, type: 'pick', station: 'S1' },
      { robot: 'R1', t0: 10, t1: 20, type: 'turn_180', pose: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } },
      { robot: 'R1', t0: 20, t1: 30, type: 'place', cell: [3, 0, 0] }, ...extra],
    stats: { motions: 3 + extra.length, makespan_s: Math.max(30, ...extra.map((m) => m.t1)) },
  });
  const stepOnto = (t0: number): PlanDoc['motions'][number] => ({ robot: 'R2', t0, t1: t0 + 1, type: 'step_forward',
    pose: { back: { cell: [4, 0, 0], face: '+z' }, front: { cell: [3, 0, 0], face: '+z' } } });

  it('reports rule 1 when a foot steps onto a voxel that is still being placed, and accepts it once the place has ended', () => {
    // Its front body then also fills [3,0,1], which the place sweeps until 30 s (rule 5).
    expect(rulesAt(arriving([stepOnto(21)]))).toEqual(['1@3', '5@3']);
    expect(verifyPlan(arriving([stepOnto(21)])).problems[0].message).toMatch(/still being placed until 30 s/);
    expect(rulesAt(arriving([stepOnto(29)]))).toEqual(['1@3', '5@3']);
    expect(rulesAt(arriving([stepOnto(30)]))).toEqual([]);
  });

  it('reports rule 1 when a foot grips a face that a voxel still being placed already covers', () => {
    const p = arriving([{ robot: 'R2', t0: 21, t1: 22, type: 'turn_90',
      pose: { back: { cell: [5, 0, 0], face: '+z' }, front: { cell: [4, 0, 0], face: '-x' } } }]);
    expect(rulesAt(p)).toEqual(['1@3']);
    expect(verifyPlan(p).problems[0].message).toMatch(/covered by the voxel \[3,0,0\]/);
  });

  it('reports rule 5 for a place that touches only a voxel still being placed, and accepts it once that place has ended', () => {
    const p = arriving([]);
    p.seed.push([4, 1, 0], [5, 1, 0]);
    p.seed = p.seed.filter((c) => c[1] !== 0 || c[0] < 4);
    p.target.push([3, 0, 1]);
    p.stations.push({ id: 'S2', supply: [5, 2, 0] });
    p.robots[1].start = { back: { cell: [5, 1, 0], face: '+z' }, front: { cell: [4, 1, 0], face: '+z' } };
    p.motions.push({ robot: 'R2', t0: 0, t1: 10, type: 'pick', station: 'S2' }, { robot: 'R2', t0: 25, t1: 35, type: 'place', cell: [3, 0, 1] });
    p.stats = { motions: 5, makespan_s: 35 };
    // [3,0,1] is also the cell R1's place sweeps until 30 s.
    expect(verifyPlan(p).problems.map((q) => `${q.rule}@${q.motionIndex} ${q.message}`)).toEqual([
      '5@4 R2 places [3,0,1], touching neither the structure nor the ground (only voxels still being placed)',
      "5@4 R2 places [3,0,1], a cell that R1's place sweeps until 30 s"]);
    Object.assign(p.motions[4], { t0: 30, t1: 40 });
    p.stats.makespan_s = 40;
    expect(rulesAt(p)).toEqual([]);
  });
});
