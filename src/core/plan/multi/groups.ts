import type { Vec3 } from '../../lattice/faces.ts';

/**
 * Build groups for multi-robot construction after the paper's algorithm 2 (III.E): layer by layer
 * (z up), and within a layer by rank; every voxel of group g is placed before any voxel of group g + 1
 * starts, while the voxels of one group may be built in parallel.
 *
 * Ranks within a layer:
 * - layers above the bottom one: a distance field to the layer's closest edge (4-neighbour BFS inward
 *   from the cells that lack an in-layer neighbour), centre first, as in the paper;
 * - the bottom layer (z = min z of the target): robots walk on the seed and on what is already built, so
 *   it can only grow outwards from the seed. Here the rank is the BFS distance from the cells touching the
 *   seed (the paper's rule cannot hold there: its centre would be unreachable). A part of the layer that
 *   touches no seed starts from its cell nearest the seed.
 * Returns one group number per target cell (same order), numbered 0, 1, 2… without gaps.
 */
export function buildGroups(target: readonly Vec3[], seed: readonly Vec3[]): Int32Array {
  const key = (x: number, y: number, z: number) => `${x},${y},${z}`;
  const index = new Map<string, number>();
  target.forEach((c, i) => index.set(key(c[0], c[1], c[2]), i));
  const seedSet = new Set(seed.map((c) => key(c[0], c[1], c[2])));
  const layers = new Map<number, number[]>();
  target.forEach((c, i) => { const l = layers.get(c[2]); if (l) l.push(i); else layers.set(c[2], [i]); });
  const zs = [...layers.keys()].sort((a, b) => a - b);
  const N4 = [[1, 0], [-1, 0], [0, 1], [0, -1]];
  const bfs = (sources: number[]): Int32Array => {
    const dist = new Int32Array(target.length).fill(-1);
    const queue = [...sources];
    for (const s of sources) dist[s] = 0;
    for (let q = 0; q < queue.length; q++) {
      const i = queue[q], [x, y, z] = target[i];
      for (const [dx, dy] of N4) {
        const j = index.get(key(x + dx, y + dy, z));
        if (j !== undefined && dist[j] < 0) { dist[j] = dist[i] + 1; queue.push(j); }
      }
    }
    return dist;
  };
  const groups = new Int32Array(target.length);
  let base = 0;
  zs.forEach((z, li) => {
    const members = layers.get(z)!;
    let dist: Int32Array;
    if (li === 0) {
      const touches = (i: number) => {
        const [x, y, cz] = target[i];
        for (const [dx, dy, dz] of [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]) {
          if (seedSet.has(key(x + dx, y + dy, cz + dz))) return true;
        }
        return false;
      };
      let sources = members.filter(touches);
      dist = bfs(sources);
      // Parts not reached from the seed: start each at its cell nearest to the seed (or the first cell).
      for (;;) {
        const left = members.filter((i) => dist[i] < 0);
        if (left.length === 0) break;
        const far = (i: number) => Math.min(Infinity, ...seed.map((s) => Math.abs(s[0] - target[i][0]) + Math.abs(s[1] - target[i][1]) + Math.abs(s[2] - target[i][2])));
        left.sort((a, b) => far(a) - far(b) || a - b);
        const maxd = Math.max(0, ...members.map((i) => dist[i]));
        sources = [left[0]];
        const d2 = bfs(sources);
        for (const i of left) if (d2[i] >= 0) dist[i] = maxd + 1 + d2[i];
      }
    } else {
      const edge = members.filter((i) => {
        const [x, y] = target[i];
        return N4.some(([dx, dy]) => !index.has(key(x + dx, y + dy, z)));
      });
      const d = bfs(edge);
      const maxd = Math.max(0, ...members.map((i) => d[i]));
      dist = new Int32Array(target.length).fill(-1);
      for (const i of members) dist[i] = d[i] < 0 ? 0 : maxd - d[i];
    }
    const ranks = [...new Set(members.map((i) => dist[i]))].sort((a, b) => a - b);
    const rankIndex = new Map(ranks.map((r, k) => [r, k]));
    for (const i of members) groups[i] = base + rankIndex.get(dist[i])!;
    base += ranks.length;
  });
  return groups;
}
