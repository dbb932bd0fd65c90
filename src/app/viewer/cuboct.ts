import * as THREE from 'three';

/**
 * A cuboctahedral voxel is 24 struts joining the midpoints of its cell's edges; every strut lies on
 * exactly one of the cell's six faces, four per face, as a square turned 45°. Drawing the voxel
 * face by face therefore lets a large structure draw only its exposed faces while a small one draws
 * all six, with one instanced geometry: the four struts of the +x face of a unit cell at the origin.
 */
export function faceStrutGeometry(radius = 0.035): THREE.BufferGeometry {
  const corners = [
    new THREE.Vector3(0.5, 0.5, 0), new THREE.Vector3(0.5, 0, 0.5),
    new THREE.Vector3(0.5, -0.5, 0), new THREE.Vector3(0.5, 0, -0.5),
  ];
  const positions: number[] = [], normals: number[] = [], index: number[] = [];
  const sides = 4;
  for (let s = 0; s < 4; s++) {
    const a = corners[s], b = corners[(s + 1) % 4];
    const axis = new THREE.Vector3().subVectors(b, a).normalize();
    const u = new THREE.Vector3(1, 0, 0).cross(axis).normalize();
    const v = new THREE.Vector3().crossVectors(axis, u).normalize();
    const base = positions.length / 3;
    for (const end of [a, b]) {
      for (let k = 0; k < sides; k++) {
        const ang = (k / sides) * Math.PI * 2 + Math.PI / 4;
        const n = new THREE.Vector3().addScaledVector(u, Math.cos(ang)).addScaledVector(v, Math.sin(ang));
        const p = end.clone().addScaledVector(n, radius);
        positions.push(p.x, p.y, p.z); normals.push(n.x, n.y, n.z);
      }
    }
    for (let k = 0; k < sides; k++) {
      const k1 = (k + 1) % sides;
      index.push(base + k, base + sides + k, base + k1, base + k1, base + sides + k, base + sides + k1);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  g.setAttribute('normal', new THREE.Float32BufferAttribute(normals, 3));
  g.setIndex(index);
  return g;
}

/** Rotation taking the +x face to face id f (+x -x +y -y +z -z). */
export const FACE_ROTATIONS: THREE.Quaternion[] = [
  [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1],
].map(([x, y, z]) => new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(1, 0, 0), new THREE.Vector3(x, y, z)));
