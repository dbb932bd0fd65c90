import { faceId, type Vec3 } from '../../lattice/faces.ts';
import { Occupancy } from '../../robot/occupancy.ts';
import { makePose, orientOf, type Pose } from '../../robot/pose.ts';
import { poseProblem } from '../../robot/primitives.ts';
import type { RobotStart, Station } from '../planfile.ts';

/** Seed voxels, stations and robot start poses for a multi-robot build. */
export interface MultiLayout { seed: Vec3[]; stations: Station[]; robots: RobotStart[] }

/** Sides a default station pad goes on, in order: −x, +x, −y, +y (outward direction, sideways direction). */
const SIDES: readonly { d: Vec3; e: Vec3 }[] = [
  { d: [-1, 0, 0], e: [0, 1, 0] }, { d: [1, 0, 0], e: [0, -1, 0] },
  { d: [0, -1, 0], e: [-1, 0, 0] }, { d: [0, 1, 0], e: [1, 0, 0] },
];
export const MAX_DEFAULT_STATIONS = SIDES.length;

/**
 * The default layout: one pickup station on each of the first `stations` sides of the structure
 * (−x, +x, −y, +y), each on a seed "pad" of voxels on the bottom layer's plane, three wide, running
 * outwards from the middle of that side. The robots are dealt round-robin to the pads and start on their
 * pad's −e row, facing the structure, so the middle row and the station's side stay free for traffic.
 * The supply cell is beside the pad's end at the structure, on its +e side, where robots pass anyway;
 * the start poses, which are also the parking endpoints, are further out. A pad holding m robots is
 * 2m + 3 long. With `gravity` the pads lie on the table (z = 0) even when the structure's lowest
 * layer is above it: a pad in the air cannot be, and the buildability check then names the layer with
 * nothing below it instead of a plan being made on it.
 * Throws a RangeError for 0 or more than 4 stations, or 0 robots.
 */
export function defaultLayout(target: readonly Vec3[], stations: number, robots: number, gravity = false): MultiLayout {
  if (!Number.isInteger(stations) || stations < 1 || stations > SIDES.length) {
    throw new RangeError(`default layout has 1 to ${SIDES.length} stations, got ${stations}; give explicit station cells for more`);
  }
  if (!Number.isInteger(robots) || robots < 1) throw new RangeError(`need at least one robot, got ${robots}`);
  if (target.length === 0) throw new RangeError('the structure is empty');
  let z0 = Infinity;
  for (const c of target) z0 = Math.min(z0, c[2]);
  const bottom = target.filter((c) => c[2] === z0);
  const taken = new Set(target.map((c) => c.join(',')));
  const seed: Vec3[] = [], out: Station[] = [], starts: RobotStart[] = [];
  const perPad = (s: number) => Math.floor(robots / stations) + (s < robots % stations ? 1 : 0);
  const add = (a: Vec3, d: Vec3, k: number): Vec3 => [a[0] + k * d[0], a[1] + k * d[1], a[2] + k * d[2]];
  for (let s = 0; s < stations; s++) {
    const { d, e } = SIDES[s];
    // Contact: the bottom cell furthest along d (ties: nearest the middle of that side), then one step out.
    const along = (c: Vec3) => c[0] * d[0] + c[1] * d[1];
    const across = (c: Vec3) => c[0] * e[0] + c[1] * e[1];
    const far = Math.max(...bottom.map(along));
    const edge = bottom.filter((c) => along(c) === far);
    const mid = (Math.min(...edge.map(across)) + Math.max(...edge.map(across))) / 2;
    edge.sort((a, b) => Math.abs(across(a) - mid) - Math.abs(across(b) - mid) || across(a) - across(b));
    const c0 = add(edge[0], d, 1);
    if (gravity) c0[2] = 0;
    const m = perPad(s), len = 2 * m + 3;
    for (let i = 0; i < len; i++) {
      for (let j = -1; j <= 1; j++) {
        const c = add(add(c0, d, i), e, j);
        if (!taken.has(c.join(','))) { seed.push(c); taken.add(c.join(',')); }
      }
    }
    // The supply sits beside the pad's end at the structure, so a robot picks on its way in and out
    // (beside the far end, every voxel cost the pad's length twice in walking); further out only when
    // the structure itself takes that cell.
    let i = 0;
    while (i < len - 1 && taken.has(add(add(c0, d, i), e, 2).join(','))) i++;
    const supply = add(add(c0, d, i), e, 2);
    taken.add(supply.join(','));
    out.push({ id: `S${s + 1}`, supply });
    const heading = faceId(vecFace([-d[0], -d[1], -d[2]]));
    const orient = orientOf(faceId('+z'), heading);
    for (let k = 0; k < m; k++) {
      const back = add(add(c0, d, len - 1 - 2 * k), e, -1);
      starts.push({ id: '', start: makePose(back, orient) });
    }
  }
  // Robot ids in pad order R1, R2, …
  starts.forEach((r, i) => { r.id = `R${i + 1}`; });
  return { seed, stations: out, robots: starts };
}

/**
 * Where a build's robots start, for one robot and several (planMulti, and `plan` for one robot): with
 * `stations` (a count) or a spec that lists no stations, `stations ?? 1` default pads (`defaultLayout`);
 * else the spec's own seed and stations with the robots placed on that seed (`placeRobots`), or, when it
 * has no room for every robot and `padsWhenSeedTooSmall`, as many default pads as the spec has
 * stations. `layout` says which: 'structure seed', 'default pads' or 'default pads (why)'. Throws a
 * RangeError for a seed without that room (unless `padsWhenSeedTooSmall`), for pads for more than 4
 * stations, and as `defaultLayout` does.
 */
export function chooseLayout(spec: { target: readonly Vec3[]; seed: Vec3[]; stations: Station[]; gravity: boolean }, robots: number, stations: number | undefined,
  padsWhenSeedTooSmall: boolean): MultiLayout & { layout: string } {
  if (stations !== undefined || spec.stations.length === 0) {
    return { ...defaultLayout(spec.target, stations ?? 1, robots, spec.gravity), layout: 'default pads' };
  }
  const placed = placeRobots(spec.seed, spec.target, spec.stations, robots, spec.gravity);
  if (typeof placed !== 'string') return { seed: spec.seed, stations: spec.stations, robots: placed, layout: 'structure seed' };
  if (!padsWhenSeedTooSmall) throw new RangeError(`${placed}; use default station pads (--stations N) for room for every robot`);
  // The structure's own seed is too small (the default three-voxel rows hold one robot each): lay out as
  // many default pads as it has stations, each with room for its robots; pads go on four sides, and
  // fewer stations than it lists would be a different build.
  if (spec.stations.length > MAX_DEFAULT_STATIONS) {
    throw new RangeError(`${placed}, and default station pads go on at most ${MAX_DEFAULT_STATIONS} sides, not the structure's ${spec.stations.length} stations; give a seed with room for ${robots} robots`);
  }
  return { ...defaultLayout(spec.target, spec.stations.length, robots, spec.gravity), layout: `default pads (${placed})` };
}

function vecFace(v: Vec3): '+x' | '-x' | '+y' | '-y' | '+z' | '-z' {
  const names = ['x', 'y', 'z'] as const;
  const a = v.findIndex((x) => x !== 0);
  return `${v[a] > 0 ? '+' : '-'}${names[a]}` as '+x';
}

/**
 * Start poses for `robots` robots on a given seed: flat poses on the seed's top faces (+z), with
 * pairwise disjoint body cells, nearest to the stations first (deterministic order). Returns a reason
 * string when the seed has room for fewer robots.
 */
export function placeRobots(seed: readonly Vec3[], target: readonly Vec3[], stations: readonly Station[], robots: number, gravity: boolean): RobotStart[] | string {
  const occ = Occupancy.around(seed, { gravity, blocked: stations.map((s) => s.supply), include: target });
  const cands: { pose: Pose; cost: number }[] = [];
  const up = faceId('+z');
  for (const c of seed) {
    for (const h of [0, 1, 2, 3]) {
      const pose = makePose(c, orientOf(up, h));
      if (poseProblem(occ, pose)) continue;
      const f = pose.front.cell;
      const cost = Math.min(Infinity, ...stations.map((s) => Math.abs(s.supply[0] - f[0]) + Math.abs(s.supply[1] - f[1]) + Math.abs(s.supply[2] - f[2])));
      cands.push({ pose, cost });
    }
  }
  cands.sort((a, b) => a.cost - b.cost);
  const used = new Set<string>();
  const out: RobotStart[] = [];
  for (const { pose } of cands) {
    if (out.length === robots) break;
    const cells = [pose.back.cell, pose.front.cell].map((c) => [c[0], c[1], c[2] + 1].join(','));
    // Keep one free cell between robots so each can turn away from its neighbour.
    if (cells.some((k) => used.has(k))) continue;
    for (const c of [pose.back.cell, pose.front.cell]) {
      for (const [dx, dy] of [[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]]) used.add([c[0] + dx, c[1] + dy, c[2] + 1].join(','));
    }
    out.push({ id: `R${out.length + 1}`, start: pose });
  }
  if (out.length < robots) return `the seed has room for ${out.length} robots, not ${robots}`;
  return out;
}
