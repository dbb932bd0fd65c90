/**
 * Faces and directions of the cubic lattice. A face is named by its outward normal.
 * Face ids 0..5 are used in packed data: +x -x +y -y +z -z (opposite of id f is f ^ 1).
 */
export type Face = '+x' | '-x' | '+y' | '-y' | '+z' | '-z';
export type Vec3 = [number, number, number];

export const FACES: readonly Face[] = ['+x', '-x', '+y', '-y', '+z', '-z'];

/** Unit vector of each face id, flattened: FACE_DIR[3*f + axis]. */
export const FACE_DIR: Int8Array = Int8Array.from([1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1]);

export function faceId(face: Face): number {
  const id = FACES.indexOf(face);
  if (id < 0) throw new Error(`unknown face ${JSON.stringify(face)}: expected one of ${FACES.join(' ')}`);
  return id;
}

export function isFace(value: unknown): value is Face {
  return typeof value === 'string' && (FACES as readonly string[]).includes(value);
}

export function faceVec(f: number): Vec3 {
  return [FACE_DIR[3 * f], FACE_DIR[3 * f + 1], FACE_DIR[3 * f + 2]];
}

/** The face id whose normal is the unit vector v, or -1 when v is not an axis unit vector. */
export function faceOfVec(x: number, y: number, z: number): number {
  for (let f = 0; f < 6; f++) {
    if (FACE_DIR[3 * f] === x && FACE_DIR[3 * f + 1] === y && FACE_DIR[3 * f + 2] === z) return f;
  }
  return -1;
}

export const oppositeFace = (f: number): number => f ^ 1;
