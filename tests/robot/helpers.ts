import { FACE_DIR, FACES, type Vec3 } from '../../src/core/lattice/faces.ts';
import { Occupancy } from '../../src/core/robot/occupancy.ts';
import { localToWorld, makePose, type Foot, type Pose } from '../../src/core/robot/pose.ts';
import { PRIMITIVES, REACH, type MotionType } from '../../src/core/robot/primitives.ts';
import type { MotionOptions } from '../../src/core/robot/trajectory.ts';

/** Every motion with every option it takes: pick/place once per reach cell. */
export interface Variant { type: MotionType; opts: MotionOptions; name: string }
export const VARIANTS: Variant[] = (Object.keys(PRIMITIVES) as MotionType[]).flatMap((type): Variant[] =>
  type === 'pick' || type === 'place'
    ? REACH.map((r, reach) => ({ type, opts: { reach }, name: `${type} ${r.plane} plane ${r.side}` }))
    : type === 'grip' || type === 'ungrip'
      ? (['back', 'front'] as const).map((foot) => ({ type, opts: { foot }, name: `${type} ${foot}` }))
      : [{ type, opts: {}, name: type }]);

/** Face centre of a foot, mm. */
export function faceCentre_mm(f: Foot, pitch: number): Vec3 {
  const id = FACES.indexOf(f.face);
  return [0, 1, 2].map((i) => (f.cell[i] + FACE_DIR[3 * id + i] / 2) * pitch) as Vec3;
}

/** The world (no gravity, so any orientation works) in which exactly a move's preconditions hold around a pose at the origin. */
export function worldFor(type: MotionType, orient: number, extraVoxels: Vec3[] = []): { world: Occupancy; pose: Pose } {
  const pose = makePose([0, 0, 0], orient);
  const spec = PRIMITIVES[type];
  const cells = [pose.back.cell, pose.front.cell, ...spec.voxels.map((c) => localToWorld(orient, c[0], c[1], c[2])), ...extraVoxels];
  return { world: Occupancy.around(cells, { extra: 2 }), pose };
}
