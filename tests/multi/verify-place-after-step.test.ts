import { describe, expect, it } from 'vitest';
import { parsePlan } from '../../src/core/plan/planfile.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';

// Found by the 10³ cube with 8 robots: R1 steps off a cell and then places; while it places, R2 places a
// voxel into the cell R1 left. A place does not move the robot, so R1 fills only its current cells then.
const plan = {
  format: 'latticework/plan', version: 1, pitch_mm: 101.6, gravity: true,
  seed: [[-2, 0, 0], [-1, 0, 0], [0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]],
  target: [[0, 0, 1], [3, 0, 1]],
  stations: [{ id: 'S1', supply: [2, 1, 0] }, { id: 'S2', supply: [-1, -1, 0] }],
  robots: [
    { id: 'R1', start: { back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+z' } } },
    { id: 'R2', start: { back: { cell: [-2, 0, 0], face: '+z' }, front: { cell: [-1, 0, 0], face: '+z' } } },
  ],
  motions: [
    { robot: 'R1', t0: 0, t1: 10, type: 'pick', station: 'S1' },
    { robot: 'R2', t0: 0, t1: 10, type: 'pick', station: 'S2' },
    { robot: 'R1', t0: 10, t1: 20, type: 'step_forward', pose: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } },
    { robot: 'R1', t0: 20, t1: 30, type: 'place', cell: [3, 0, 1] },
    { robot: 'R2', t0: 20, t1: 30, type: 'place', cell: [0, 0, 1] },
  ],
  stats: { makespan_s: 30, motions: 5 },
};

describe('verifier, rule 5 with several robots', () => {
  it('accepts a place into a cell another robot left at that moment, while that robot places from where it now stands', () => {
    expect(verifyPlan(parsePlan(plan)).problems.map(formatProblem)).toEqual([]);
  });

  it('still refuses a place into a cell another robot leaves only after the place starts', () => {
    const late = structuredClone(plan);
    late.motions[4] = { ...late.motions[4], t0: 15, t1: 25 };
    expect(verifyPlan(parsePlan(late)).problems.map(formatProblem).join('\n')).toMatch(/R2 places \[0,0,1\], a cell that R1's body fills/);
  });
});
