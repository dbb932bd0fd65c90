import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { FACES, type Vec3 } from '../../src/core/lattice/faces.ts';
import { DEFAULT_ROBOT } from '../../src/core/robot/description.ts';
import { allowedCells, motionCollision, motionSweep, reachApproach } from '../../src/core/robot/collision.ts';
import { Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { ORIENTS, bodyCells, localToWorld, makePose, type Pose } from '../../src/core/robot/pose.ts';
import { MOVE_TYPES, PRIMITIVES, REACH, legalMoves, poseProblem } from '../../src/core/robot/primitives.ts';
import { VARIANTS, worldFor } from './helpers.ts';

const d = DEFAULT_ROBOT;
const key = (c: readonly number[]) => c.join(',');

describe('collision sweep of the primitive table', () => {
  it.each(VARIANTS)('$name: sweeps only the cells the table requires empty plus the robot\'s own body cells, in all 24 orientations', ({ type, opts }) => {
    const sweep = motionSweep(d, type, opts);
    expect(sweep.legs.length).toBeGreaterThan(0);
    for (let o = 0; o < ORIENTS; o++) {
      const { world, pose } = worldFor(type, o);
      const w = (c: readonly number[]) => key(localToWorld(o, c[0], c[1], c[2]));
      const allowed = new Set([...bodyCells(pose).map(key), ...PRIMITIVES[type].empty.map(w)]);
      const spec = PRIMITIVES[type];
      if (spec.kind === 'move') {
        const move = legalMoves(world, pose).find((m) => m.type === type);
        expect(move, `${type} is legal in orientation ${o}`).toBeDefined();
        for (const c of bodyCells(move!.pose)) allowed.add(key(c));
      } else if (spec.kind !== 'grip') {
        for (const c of reachApproach(opts.reach ?? 0)) allowed.add(w(c));
      }
      for (const c of sweep.legs) expect(allowed.has(w(c)), `${type} leg in ${w(c)} (orientation ${o})`).toBe(true);
      const target = opts.reach !== undefined ? w(REACH[opts.reach].cell) : '';
      for (const c of sweep.voxel) expect(allowed.has(w(c)) || w(c) === target, `${type} voxel in ${w(c)} (orientation ${o})`).toBe(true);
      expect(motionCollision(d, world, pose, type, opts)).toBeNull();
    }
  });

  it('finds every legal move of random worlds collision-free, whatever the orientation', () => {
    const cell = fc.tuple(fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 4 }), fc.integer({ min: 0, max: 3 }));
    fc.assert(fc.property(fc.uniqueArray(cell, { minLength: 6, maxLength: 45, selector: key }), (cells) => {
      const world = Occupancy.around(cells as Vec3[]);
      for (const c of cells) {
        for (let o = 0; o < ORIENTS; o++) {
          const pose = makePose(c as Vec3, o);
          if (poseProblem(world, pose) !== null) continue;
          for (const m of legalMoves(world, pose)) {
            expect(motionCollision(d, world, pose, m.type), `${m.type} from ${JSON.stringify(pose)}`).toBeNull();
          }
        }
      }
    }), { numRuns: 60 });
  });

  it('lists exactly the moving primitives plus pick, place and the key turns as sweepable', () => {
    expect(VARIANTS.filter((v) => PRIMITIVES[v.type].kind === 'move').map((v) => v.type)).toEqual([...MOVE_TYPES]);
  });
});

describe('motionCollision', () => {
  const beam: Vec3[] = [[0, 0, 0], [1, 0, 0], [2, 0, 0]];
  const on = (extra: Vec3[] = []) => Occupancy.around([...beam, ...extra], { gravity: true });
  const pose: Pose = { back: { cell: [0, 0, 0], face: '+z' }, front: { cell: [1, 0, 0], face: '+z' } };

  it('reports the first blocked cell a leg would pass through, as one line', () => {
    // A voxel hanging over the front body cell's neighbour: step forward needs (2,0,1) clear.
    expect(motionCollision(d, on([[2, 0, 1]]), pose, 'step_forward')).toBe('step_forward: a leg would pass through cell [2,0,1], which is not empty');
    expect(motionCollision(d, on(), pose, 'step_forward')).toBeNull();
  });

  it('needs the cell above an on-plane place target clear, since the voxel is lowered in from there', () => {
    expect(motionCollision(d, Occupancy.around([[0, 0, 0], [1, 0, 0]], { gravity: true }), pose, 'place', { reach: 0 })).toBeNull();
    const world = Occupancy.around([[0, 0, 0], [1, 0, 0], [2, 0, 1]], { gravity: true });
    expect(motionCollision(d, world, pose, 'place', { reach: 0 })).toMatch(/cell \[2,0,1\]/);
  });

  it('needs the diagonal cell beside the back body cell clear for a side reach (the swing crosses a cell corner)', () => {
    expect(reachApproach(1)).toContainEqual([0, 1, 1]);
    const world = Occupancy.around([[0, 0, 0], [1, 0, 0], [0, 1, 0]], { gravity: true, include: [[0, 1, 1]] });
    expect(motionCollision(d, world, pose, 'place', { reach: 1 })).toBeNull();
    world.set(0, 1, 1, VOXEL);
    expect(motionCollision(d, world, pose, 'place', { reach: 1 })).toMatch(/a leg would pass through cell \[0,1,1\]/);
  });

  it('treats the build table as solid and refuses a pose that is not standing', () => {
    expect(allowedCells('step_forward').legs.has('2,0,1')).toBe(true);
    expect(() => motionCollision(d, on(), { back: pose.back, front: { cell: [2, 0, 0], face: FACES[4] } }, 'step_forward')).toThrow(/not a standing pose/);
  });
});
