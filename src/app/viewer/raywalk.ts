import type { Vec3 } from '../../core/lattice/faces.ts';

/** What a ray through the lattice hits first. Cell c spans c-0.5..c+0.5 in lattice units. */
export type RayHit =
  | { kind: 'voxel'; cell: Vec3; normal: Vec3; t: number }
  /** The build table (the plane z = -0.5 under layer 0); `cell` is the layer-0 cell above the hit. */
  | { kind: 'table'; cell: Vec3; normal: Vec3; t: number };

/**
 * Walks a ray through the cells it crosses (Amanatides & Woo) and returns the first solid cell,
 * with the normal of the face the ray entered through, or the table when `table` is true and the ray
 * reaches z = -0.5 first (voxels sit at z ≥ 0 whenever the table is on). Only the box [lo - 1, hi + 1] is searched, so the cost is at most the
 * number of cells along the box diagonal — about a microsecond, against milliseconds for three's
 * per-instance raycast at 125k voxels. Returns null when the ray misses.
 */
export function walkRay(
  origin: Vec3, dir: Vec3, solid: (x: number, y: number, z: number) => boolean,
  lo: Vec3, hi: Vec3, table: boolean,
): RayHit | null {
  const bmin = [lo[0] - 1.5, lo[1] - 1.5, lo[2] - 1.5];
  const bmax = [hi[0] + 1.5, hi[1] + 1.5, hi[2] + 1.5];
  const onTable = (): RayHit | null => {
    if (!table || dir[2] >= 0 || origin[2] <= -0.5) return null;
    const t = (-0.5 - origin[2]) / dir[2];
    return { kind: 'table', cell: [Math.floor(origin[0] + dir[0] * t + 0.5), Math.floor(origin[1] + dir[1] * t + 0.5), 0], normal: [0, 0, 1], t };
  };
  // Clip to the search box (slab test).
  let t0 = 0, t1 = Infinity;
  for (let a = 0; a < 3; a++) {
    if (dir[a] === 0) {
      if (origin[a] < bmin[a] || origin[a] > bmax[a]) return onTable();
      continue;
    }
    let ta = (bmin[a] - origin[a]) / dir[a], tb = (bmax[a] - origin[a]) / dir[a];
    if (ta > tb) [ta, tb] = [tb, ta];
    t0 = Math.max(t0, ta); t1 = Math.min(t1, tb);
  }
  if (!(t0 <= t1)) return onTable();
  const eps = 1e-9;
  const p = [0, 1, 2].map((a) => origin[a] + dir[a] * (t0 + eps) + 0.5);
  const cell: Vec3 = [Math.floor(p[0]), Math.floor(p[1]), Math.floor(p[2])];
  const step = [Math.sign(dir[0]), Math.sign(dir[1]), Math.sign(dir[2])];
  const tMax = [0, 1, 2].map((a) => dir[a] === 0 ? Infinity
    : t0 + ((step[a] > 0 ? cell[a] + 1 - p[a] : p[a] - cell[a]) / Math.abs(dir[a])));
  const tDelta = [0, 1, 2].map((a) => dir[a] === 0 ? Infinity : 1 / Math.abs(dir[a]));
  // The face the ray entered the first cell through: the axis whose slab bound t0.
  let axis = 0;
  for (let a = 0; a < 3; a++) {
    if (dir[a] !== 0) {
      const ta = ((dir[a] > 0 ? bmin[a] : bmax[a]) - origin[a]) / dir[a];
      if (Math.abs(ta - t0) < 1e-7) axis = a;
    }
  }
  let t = t0;
  const maxSteps = Math.ceil((bmax[0] - bmin[0]) + (bmax[1] - bmin[1]) + (Math.min(bmax[2], 1e6) - Math.max(bmin[2], -1e6))) + 3;
  for (let i = 0; i < maxSteps && t <= t1; i++) {
    if (solid(cell[0], cell[1], cell[2])) {
      const normal: Vec3 = [0, 0, 0];
      normal[axis] = -step[axis] || 1;
      return { kind: 'voxel', cell: [cell[0], cell[1], cell[2]], normal, t };
    }
    axis = tMax[0] < tMax[1] ? (tMax[0] < tMax[2] ? 0 : 2) : (tMax[1] < tMax[2] ? 1 : 2);
    t = tMax[axis];
    cell[axis] += step[axis];
    tMax[axis] += tDelta[axis];
  }
  return onTable();
}
