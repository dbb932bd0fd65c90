import { FACE_DIR, FACES, faceId, faceOfVec, type Face, type Vec3 } from '../lattice/faces.ts';

/** One foot: the voxel it grips and the face (outward normal) of that voxel it grips. */
export interface Foot { cell: Vec3; face: Face }
/** A robot pose: its two feet, as in the plan file. The front foot carries the placement mount. */
export interface Pose { back: Foot; front: Foot }

/**
 * Orientations of a standing pose: 6 normals × 4 headings = 24, numbered `orient = normal * 4 + k`.
 * HEADING[orient] is the face id of the heading h (back → front); the four headings of a normal are
 * in counter-clockwise order about it (k + 1 is h turned 90° left: n × h).
 */
export const ORIENTS = 24;
export const HEADING: Uint8Array = (() => {
  const out = new Uint8Array(ORIENTS);
  for (let n = 0; n < 6; n++) {
    // first heading: the first face perpendicular to n in FACES order; then rotate left about n.
    let h = [0, 1, 2, 3, 4, 5].find((f) => (f >> 1) !== (n >> 1))!;
    for (let k = 0; k < 4; k++) {
      out[n * 4 + k] = h;
      const [ax, ay, az] = [FACE_DIR[3 * n], FACE_DIR[3 * n + 1], FACE_DIR[3 * n + 2]];
      const [bx, by, bz] = [FACE_DIR[3 * h], FACE_DIR[3 * h + 1], FACE_DIR[3 * h + 2]];
      h = faceOfVec(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx);
    }
  }
  return out;
})();

/** The orientation id of a normal and heading (face ids), or -1 when they are not perpendicular. */
export function orientOf(normal: number, heading: number): number {
  for (let k = 0; k < 4; k++) if (HEADING[normal * 4 + k] === heading) return normal * 4 + k;
  return -1;
}

/** The normal face id of an orientation. */
export const normalOf = (orient: number): number => orient >> 2;

/**
 * World delta of a local offset (a along the heading, b to the left, c along the normal) for an orientation.
 * Writes into `out`.
 */
export function localToWorld(orient: number, a: number, b: number, c: number, out: Vec3 = [0, 0, 0]): Vec3 {
  const n = orient >> 2, h = HEADING[orient], l = HEADING[(orient & ~3) | ((orient + 1) & 3)];
  // `| 0` folds -0 into 0 so that results compare equal to literal cells.
  for (let i = 0; i < 3; i++) out[i] = (a * FACE_DIR[3 * h + i] + b * FACE_DIR[3 * l + i] + c * FACE_DIR[3 * n + i]) | 0;
  return out;
}

/**
 * Checks that a pose stands flat: both feet grip the same face of two face-adjacent voxels and the
 * heading (front − back) is perpendicular to that face. Returns the orientation, or a reason string.
 */
export function poseOrient(pose: Pose): number | string {
  if (pose.back.face !== pose.front.face) return `feet grip different faces (${pose.back.face}, ${pose.front.face})`;
  const d: Vec3 = [0, 1, 2].map((i) => pose.front.cell[i] - pose.back.cell[i]) as Vec3;
  const h = faceOfVec(d[0], d[1], d[2]);
  if (h < 0) return `feet are not on face-adjacent voxels (front − back = [${d.join(',')}])`;
  const o = orientOf(faceId(pose.back.face), h);
  if (o < 0) return `heading ${FACES[h]} is not perpendicular to the gripped face ${pose.back.face}`;
  return o;
}

/** A flat pose from its back cell and orientation. */
export function makePose(back: Vec3, orient: number): Pose {
  const face = FACES[orient >> 2];
  const h = HEADING[orient];
  const front: Vec3 = [back[0] + FACE_DIR[3 * h], back[1] + FACE_DIR[3 * h + 1], back[2] + FACE_DIR[3 * h + 2]];
  return { back: { cell: [back[0], back[1], back[2]], face }, front: { cell: front, face } };
}

/** The cell in front of a gripped face, which the robot's body fills. */
export function bodyCell(foot: Foot): Vec3 {
  const f = faceId(foot.face);
  return [foot.cell[0] + FACE_DIR[3 * f], foot.cell[1] + FACE_DIR[3 * f + 1], foot.cell[2] + FACE_DIR[3 * f + 2]];
}

/** The cells the robot's body fills in a pose: in front of the back foot, then of the front foot. */
export function bodyCells(pose: Pose): [Vec3, Vec3] {
  return [bodyCell(pose.back), bodyCell(pose.front)];
}

export function samePose(p: Pose, q: Pose): boolean {
  const eq = (a: Vec3, b: Vec3) => a[0] === b[0] && a[1] === b[1] && a[2] === b[2];
  return p.back.face === q.back.face && p.front.face === q.front.face && eq(p.back.cell, q.back.cell) && eq(p.front.cell, q.front.cell);
}
