import { EMPTY, Occupancy, VOXEL } from '../../src/core/robot/occupancy.ts';
import { ORIENTS } from '../../src/core/robot/pose.ts';
import { MOVE_COUNT, MOVE_TYPES, MoveTable, REACH, ReachTable, idToPose, poseToId } from '../../src/core/robot/primitives.ts';
import type { Cell, Motion, PlanDoc, Pose, Station } from '../../src/core/plan/planfile.ts';

export interface ExactInput {
  target: Cell[]; seed: Cell[]; stations: Station[]; gravity: boolean; start: Pose;
  /** Visited-state limit (default 4 000 000). */
  maxStates?: number;
}

export interface ExactResult {
  status: 'optimal' | 'impossible' | 'limit';
  /** Fewest motions of any single-robot plan (picks and places included), when optimal. */
  motions: number;
  /** That plan, every motion 10 s (so the makespan is 10 × motions), when optimal. */
  plan: PlanDoc | null;
  states: number;
}

/**
 * The exact optimum of a tiny single-robot build, by breadth-first search over (pose, placed set,
 * carrying): moves by the primitive table on the structure as it stands, a pick from any pose that has a
 * supply cell in reach, a place of any unplaced target cell in reach that touches the structure or the
 * table and (with gravity) has no voxel above it. It allows at least what both planners do (it skips
 * the sweep check of REACH[k].clear, as the multi-robot scheduler does), so no planner's plan beats it,
 * and its optimal plan is returned for the verifier. Every motion counts one; the test timing is 10 s.
 */
export function optimalSingle(inp: ExactInput): ExactResult {
  const n = inp.target.length;
  if (n > 12) throw new RangeError('optimalSingle is for at most 12 target cells');
  const supplies = inp.stations.map((s) => s.supply);
  const occ = Occupancy.around(inp.seed, { gravity: inp.gravity, blocked: supplies, include: inp.target });
  const cells = occ.cells;
  const table = new MoveTable(occ), geo = new ReachTable(occ);
  const nPoses = cells.length * ORIENTS;
  const tIdx = inp.target.map((c) => occ.index(c[0], c[1], c[2]));
  const targetAt = new Map(tIdx.map((c, k) => [c, k]));
  const supplyAt = new Map(supplies.map((s, k) => [occ.index(s[0], s[1], s[2]), k]));
  const nxy = occ.nx * occ.ny;
  const full = (1 << n) - 1;
  let shown = 0;
  const show = (mask: number): void => {
    for (let k = 0; k < n; k++) if (((mask ^ shown) >> k) & 1) cells[tIdx[k]] = (mask >> k) & 1 ? VOXEL : EMPTY;
    shown = mask;
  };
  const placeable = (c: number, z: number): boolean => {
    if (inp.gravity && cells[c + nxy] === VOXEL) return false;
    if (inp.gravity && z === 0) return true;
    return [1, -1, occ.nx, -occ.nx, nxy, -nxy].some((d) => cells[c + d] === VOXEL);
  };
  const reach = (pose: number, k: number): number => {
    const o = pose % ORIENTS;
    return (pose - o) / ORIENTS - geo.reachToBack[o * REACH.length + k];
  };

  const start = poseToId(occ, inp.start);
  const stateOf = (pose: number, mask: number, carry: number): number => (mask * 2 + carry) * nPoses + pose;
  const parent = new Map<number, number>([[stateOf(start, 0, 0), -1]]);
  const queue = [stateOf(start, 0, 0)];
  const outTypes = new Uint8Array(MOVE_COUNT), outPoses = new Int32Array(MOVE_COUNT);
  const limit = inp.maxStates ?? 4_000_000;
  let goal = -1;
  for (let head = 0; head < queue.length && goal < 0; head++) {
    if (parent.size > limit) return { status: 'limit', motions: 0, plan: null, states: parent.size };
    const s = queue[head];
    const pose = s % nPoses, mc = (s - pose) / nPoses, carry = mc & 1, mask = mc >> 1;
    show(mask);
    const visit = (t: number): void => {
      if (parent.has(t)) return;
      parent.set(t, s); queue.push(t);
      if (t === stateOf(t % nPoses, full, 0)) goal = t;
    };
    const k = table.expand(cells, pose, outTypes, outPoses);
    for (let i = 0; i < k; i++) visit(stateOf(outPoses[i], mask, carry));
    for (let r = 0; r < REACH.length; r++) {
      const c = reach(pose, r);
      if (!carry && supplyAt.has(c)) visit(stateOf(pose, mask, 1));
      const t = targetAt.get(c);
      if (carry && t !== undefined && !((mask >> t) & 1) && placeable(c, inp.target[t][2])) visit(stateOf(pose, mask | (1 << t), 0));
    }
  }
  if (goal < 0) return { status: 'impossible', motions: 0, plan: null, states: parent.size };

  const chain: number[] = [];
  for (let s = goal; s >= 0; s = parent.get(s)!) chain.push(s);
  chain.reverse();
  const motions: Motion[] = [];
  for (let i = 1; i < chain.length; i++) {
    const a = chain[i - 1], b = chain[i];
    const pa = a % nPoses, pb = b % nPoses, ma = Math.floor(a / nPoses) >> 1, mb = Math.floor(b / nPoses) >> 1;
    const t0 = 10 * motions.length, robot = 'R1';
    if (pa !== pb) {
      show(ma);
      const k = table.expand(cells, pa, outTypes, outPoses);
      const j = Array.from(outPoses.subarray(0, k)).indexOf(pb);
      motions.push({ robot, t0, t1: t0 + 10, type: MOVE_TYPES[outTypes[j]], pose: idToPose(occ, pb) });
    } else if (ma !== mb) {
      motions.push({ robot, t0, t1: t0 + 10, type: 'place', cell: inp.target[Math.log2(mb ^ ma)] });
    } else {
      const r = REACH.findIndex((_, q) => supplyAt.has(reach(pa, q)));
      motions.push({ robot, t0, t1: t0 + 10, type: 'pick', station: inp.stations[supplyAt.get(reach(pa, r))!].id });
    }
  }
  const plan: PlanDoc = {
    format: 'latticework/plan', version: 1, pitch_mm: 101.6, gravity: inp.gravity,
    seed: inp.seed, target: inp.target, stations: inp.stations, robots: [{ id: 'R1', start: inp.start }],
    motions, stats: { makespan_s: 10 * motions.length, motions: motions.length },
  };
  return { status: 'optimal', motions: motions.length, plan, states: parent.size };
}

/** Every flat pose standing on the seed (both feet on seed voxels, both faces exposed), as plan poses. */
export function seedPoses(seed: Cell[], stations: Station[], gravity: boolean): Pose[] {
  const occ = Occupancy.around(seed, { gravity, blocked: stations.map((s) => s.supply) });
  const geo = new ReachTable(occ);
  const out: Pose[] = [];
  for (const c of seed) for (let o = 0; o < ORIENTS; o++) {
    if (geo.stands(occ.cells, occ.index(c[0], c[1], c[2]), o)) out.push(idToPose(occ, occ.index(c[0], c[1], c[2]) * ORIENTS + o));
  }
  return out;
}
