import { describe, expect, it } from 'vitest';
import { Replay, utilisation, type ReplayPlan } from '../../src/app/sim/replay.ts';
import { cellKey } from '../../src/app/doc/document.ts';

// The example plan of contracts/plan.md: pick, turn 180°, place.
const example = (): ReplayPlan => ({
  seed: [[0, 0, 0], [1, 0, 0], [2, 0, 0]], target: [[3, 0, 0]],
  stations: [{ id: 'S1', supply: [-1, 0, 0] }],
  robots: [{ id: 'R1', start: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [0, 0, 0], face: '+z' } } }],
  motions: [
    { robot: 'R1', t0: 0, t1: 10, type: 'pick', station: 'S1' },
    { robot: 'R1', t0: 10, t1: 20, type: 'turn_180', pose: { back: { cell: [1, 0, 0], face: '+z' }, front: { cell: [2, 0, 0], face: '+z' } } },
    { robot: 'R1', t0: 20, t1: 30, type: 'place', cell: [3, 0, 0] },
  ],
});

describe('Replay', () => {
  it('puts the robot at its start pose before anything happens and counts no steps', () => {
    const r = new Replay(example());
    const [m] = r.robotsAt(0);
    expect(m.motion?.type).toBe('pick');
    expect(m.step).toBe(0);
    expect(m.from.front.cell).toEqual([0, 0, 0]);
  });

  it('interpolates a move between the previous pose and the motion pose', () => {
    const [m] = new Replay(example()).robotsAt(15);
    expect(m.motion?.type).toBe('turn_180');
    expect(m.u).toBeCloseTo(0.5);
    expect(m.from.front.cell).toEqual([0, 0, 0]);
    expect(m.to.front.cell).toEqual([2, 0, 0]);
    expect(m.carrying).toBe(true);
  });

  it('shows a voxel placed only once its place motion has ended, also when time goes back', () => {
    const r = new Replay(example());
    expect(r.placedAt(29.9).size).toBe(0);
    expect([...r.placedAt(30)]).toEqual([cellKey(3, 0, 0)]);
    expect(r.placedAt(5).size).toBe(0);
    const [end] = r.robotsAt(30);
    expect(end).toMatchObject({ motion: null, step: 3, carrying: false });
    expect(end.to.front.cell).toEqual([2, 0, 0]);
  });

  it('reports the makespan, the sequence and the event times', () => {
    const r = new Replay(example());
    expect(r.makespan).toBe(30);
    expect(r.sequence).toEqual([[3, 0, 0]]);
    expect(r.eventTimes()).toEqual([0, 10, 20, 30]);
    expect(r.sequenceIndex().get(cellKey(3, 0, 0))).toBe(0);
  });

  it('treats a gap between motions as a wait at the last pose', () => {
    const p = example();
    p.motions[2] = { ...p.motions[2], t0: 25, t1: 35 };
    const [m] = new Replay(p).robotsAt(22);
    expect(m.motion).toBeNull();
    expect(m.carrying).toBe(true);
    expect(utilisation(p)[0]).toMatchObject({ busy_s: 30, wait_s: 5, motions: 3 });
  });

});
