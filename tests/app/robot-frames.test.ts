import { describe, expect, it } from 'vitest';
import { RobotFrames, footCentre } from '../../src/app/sim/robot-frames.ts';
import { Replay, type ReplayPlan, type RobotMoment } from '../../src/app/sim/replay.ts';
import { planForRequest } from '../../src/app/sim/planner.ts';
import { DEFAULT_ROBOT } from '../../src/core/robot/description.ts';
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';

const plate = shapeFromSpec('plate:3x2');
const plan = planForRequest({
  structure: { pitch_mm: 101.6, voxels: plate.voxels, seed: plate.seed ?? [], stations: plate.stations ?? [] },
  robots: 1, stations: 1, layout: 'design', sequence: 'manhattan', gravity: true, timing: {}, geometry: { a1_mm: 72, a2_mm: 60 },
}, { progress: () => {} }) as ReplayPlan;

const near = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('RobotFrames', () => {
  it('ends every move with both soles on the face centres of the motion end pose (turns and corners included)', () => {
    const frames = new RobotFrames(DEFAULT_ROBOT, plan);
    const replay = new Replay(plan);
    let checked = 0;
    for (const m of plan.motions) {
      if (!m.pose) continue;
      const [moment] = replay.robotsAt(m.t0 + 1e-6);
      const end: RobotMoment = { ...moment, u: 1 };
      const f = frames.frame(end);
      expect(f.failure).toBe('');
      expect(near(f.points[0], footCentre(m.pose.back))).toBeLessThan(0.02);
      expect(near(f.points[6], footCentre(m.pose.front))).toBeLessThan(0.02);
      checked++;
    }
    expect(checked).toBeGreaterThan(5);
  });

  it('gives servo angles within every joint limit while standing and mid-motion', () => {
    const frames = new RobotFrames(DEFAULT_ROBOT, plan);
    const replay = new Replay(plan);
    for (let t = 0; t <= replay.makespan; t += 3.7) {
      const [moment] = replay.robotsAt(t);
      const f = frames.frame(moment);
      expect(f.failure).toBe('');
      DEFAULT_ROBOT.servos.forEach((s, i) => {
        expect(f.angles[i]).toBeGreaterThanOrEqual(s.min_deg - 1e-6);
        expect(f.angles[i]).toBeLessThanOrEqual(s.max_deg + 1e-6);
      });
    }
  });

  it('carries the voxel from the pick to the place', () => {
    const frames = new RobotFrames(DEFAULT_ROBOT, plan);
    const replay = new Replay(plan);
    const pick = plan.motions.find((m) => m.type === 'pick')!;
    const place = plan.motions.find((m) => m.type === 'place')!;
    expect(frames.frame(replay.robotsAt(pick.t0 + 0.01)[0]).carrying).toBe(false);
    expect(frames.frame(replay.robotsAt((pick.t1 + place.t0) / 2)[0]).carrying).toBe(true);
    expect(frames.frame(replay.robotsAt(place.t1 + 0.01)[0]).carrying).toBe(false);
  });
});
