import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { DEFAULT_ROBOT, SERVO_COUNT } from '../../src/core/robot/description.ts';
import { motionCollision } from '../../src/core/robot/collision.ts';
import { Occupancy } from '../../src/core/robot/occupancy.ts';
import { samePose, type Pose } from '../../src/core/robot/pose.ts';
import { legalMoves, type MotionType } from '../../src/core/robot/primitives.ts';
import { Sampler, compileMotion, worldPoints } from '../../src/core/robot/trajectory.ts';
import { faceCentre_mm } from './helpers.ts';

const d = DEFAULT_ROBOT;

/** Shortest list of moves from a pose to one satisfying `goal` (breadth first over legalMoves). */
function path(world: Occupancy, start: Pose, goal: (p: Pose) => boolean): { type: MotionType; from: Pose; to: Pose }[] {
  const key = (p: Pose) => JSON.stringify(p);
  const prev = new Map<string, { type: MotionType; from: Pose; to: Pose } | null>([[key(start), null]]);
  const queue = [start];
  while (queue.length) {
    const p = queue.shift()!;
    if (goal(p)) {
      const out = [];
      for (let s = prev.get(key(p)); s; s = prev.get(key(s.from))) out.unshift(s);
      return out;
    }
    for (const m of legalMoves(world, p)) {
      if (prev.has(key(m.pose))) continue;
      prev.set(key(m.pose), { type: m.type, from: p, to: m.pose });
      queue.push(m.pose);
    }
  }
  throw new Error('no path');
}

describe('walking the lattice', () => {
  it('climbs a tower by its side and over its top with trajectories that land on every pose of the path, collision-free', () => {
    const cells: Vec3[] = [[0, 0, 0], [1, 0, 0]];
    for (let z = 0; z < 4; z++) for (let x = 2; x < 4; x++) cells.push([x, 0, z]);
    cells.push([4, 0, 0], [5, 0, 0], [6, 0, 0]);
    const world = Occupancy.around(cells, { gravity: true });
    const start: Pose = { back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+z' } };
    // Up the near wall, across the top, down the far wall onto the ground beyond.
    const steps = path(world, start, (p) => p.back.face === '+z' && p.back.cell[2] === 0 && p.back.cell[0] >= 4);
    const types = new Set(steps.map((s) => s.type));
    expect(types.has('corner_concave')).toBe(true);
    expect(types.has('corner_convex')).toBe(true);
    const sampler = new Sampler(d), angles = new Float64Array(SERVO_COUNT);
    for (const s of steps) {
      expect(motionCollision(d, world, s.from, s.type), `${s.type} from ${JSON.stringify(s.from)}`).toBeNull();
      const prog = compileMotion(d, s.type);
      sampler.evaluate(prog, prog.duration_s);
      expect(sampler.servoAngles(angles, 0)).toBe(true);
      const pts = worldPoints(sampler, prog, s.from);
      const want = [faceCentre_mm(s.to.back, d.pitch_mm), faceCentre_mm(s.to.front, d.pitch_mm)];
      for (let i = 0; i < 3; i++) {
        expect(pts[i]).toBeCloseTo(want[0][i], 6);
        expect(pts[18 + i]).toBeCloseTo(want[1][i], 6);
      }
    }
    expect(samePose(steps[0].from, start)).toBe(true);
  });
});
