import type { Face, Vec3 } from '../../core/lattice/faces.ts';
import { cellKey } from '../doc/document.ts';

/** The parts of a plan file (contracts/plan.md) that a replay reads; a PlanDoc satisfies it. */
export interface ReplayFoot { cell: Vec3; face: Face }
export interface ReplayPose { back: ReplayFoot; front: ReplayFoot }
export interface ReplayMotion { robot: string; t0: number; t1: number; type: string; pose?: ReplayPose; station?: string; cell?: Vec3 }
export interface ReplayPlan {
  seed: Vec3[]; target: Vec3[];
  stations: { id: string; supply: Vec3 }[];
  robots: { id: string; start: ReplayPose }[];
  motions: ReplayMotion[];
}

/** One robot at one moment. During a motion, `from`/`to` and `u` (0..1) say how far it has got. */
export interface RobotMoment {
  id: string;
  from: ReplayPose; to: ReplayPose; u: number;
  /** The motion under way, or null while idle/waiting; `index` is its position in plan.motions. */
  motion: ReplayMotion | null; index: number;
  /** Count of this robot's motions finished (its step number). */
  step: number;
  carrying: boolean;
}

/**
 * One robot's motions in the order it makes them (by t0, then plan order: the order the bridge sends
 * them in, so a reported motion index is a position here), with its pose and load after each.
 */
export interface RobotTrack {
  id: string;
  start: ReplayPose;
  /** `index` is the motion's position in plan.motions. */
  motions: { m: ReplayMotion; index: number }[];
  poseAfter: ReplayPose[];
  carryAfter: boolean[];
}

/** Every robot's track, in plan.robots order. O(M log M). */
export function robotTracks(plan: ReplayPlan): RobotTrack[] {
  return plan.robots.map((r) => {
    const motions = plan.motions.map((m, index) => ({ m, index })).filter(({ m }) => m.robot === r.id);
    motions.sort((a, b) => a.m.t0 - b.m.t0 || a.index - b.index);
    const poseAfter: ReplayPose[] = [], carryAfter: boolean[] = [];
    let pose = r.start, carry = false;
    for (const { m } of motions) {
      if (m.pose) pose = m.pose;
      if (m.type === 'pick') carry = true;
      if (m.type === 'place') carry = false;
      poseAfter.push(pose); carryAfter.push(carry);
    }
    return { id: r.id, start: r.start, motions, poseAfter, carryAfter };
  });
}

/**
 * The robot once `done` of its motions are finished: standing at the end pose of the last of them when
 * `u` is null (or every motion is done), else with motion `done` under way, `u` (0..1) of the way through.
 * `done` beyond the track counts as all of it.
 */
export function trackMoment(r: RobotTrack, done: number, u: number | null): RobotMoment {
  const k = Math.max(0, Math.min(done, r.motions.length));
  const before = k > 0 ? r.poseAfter[k - 1] : r.start;
  const carried = k > 0 && r.carryAfter[k - 1];
  if (u === null || k === r.motions.length) return { id: r.id, from: before, to: before, u: 1, motion: null, index: -1, step: k, carrying: carried };
  const { m, index } = r.motions[k];
  // The carried voxel leaves the mount when the place ends, so it is shown until then.
  return { id: r.id, from: before, to: m.pose ?? before, u, motion: m, index, step: k, carrying: carried || (m.type === 'pick' && u >= 0.5) };
}

/**
 * Answers "what is where at time t" for a plan, for every robot at once. Built once per plan in
 * O(M log M); each query is a binary search per robot plus the placed-voxel set, which is updated
 * incrementally when time moves forward and rebuilt when it moves back.
 */
export class Replay {
  readonly makespan: number;
  /** Target cells in placement order (by place end time); index = build sequence number. */
  readonly sequence: Vec3[];
  private placeT1: number[];
  readonly tracks: RobotTrack[];
  private placed = new Set<number>();
  private placedUpTo = 0;

  constructor(readonly plan: ReplayPlan) {
    this.makespan = plan.motions.reduce((t, m) => Math.max(t, m.t1), 0);
    const places = plan.motions.map((m, index) => ({ m, index })).filter(({ m }) => m.type === 'place' && m.cell);
    places.sort((a, b) => a.m.t1 - b.m.t1 || a.index - b.index);
    this.sequence = places.map(({ m }) => m.cell as Vec3);
    this.placeT1 = places.map(({ m }) => m.t1);
    this.tracks = robotTracks(plan);
  }

  /** Build sequence number of each target cell key (for colouring by order). */
  sequenceIndex(): Map<number, number> {
    return new Map(this.sequence.map((c, i) => [cellKey(c[0], c[1], c[2]), i]));
  }

  /** Keys of the target voxels placed by time t (a place counts once it has ended). Reused between calls. */
  placedAt(t: number): Set<number> {
    if (this.placedUpTo > 0 && this.placeT1[this.placedUpTo - 1] > t) { this.placed.clear(); this.placedUpTo = 0; }
    while (this.placedUpTo < this.sequence.length && this.placeT1[this.placedUpTo] <= t) {
      const c = this.sequence[this.placedUpTo++];
      this.placed.add(cellKey(c[0], c[1], c[2]));
    }
    return this.placed;
  }

  robotsAt(t: number): RobotMoment[] {
    return this.tracks.map((r) => {
      // Last motion with t0 <= t.
      let lo = 0, hi = r.motions.length - 1, k = -1;
      while (lo <= hi) { const mid = (lo + hi) >> 1; if (r.motions[mid].m.t0 <= t) { k = mid; lo = mid + 1; } else hi = mid - 1; }
      if (k >= 0 && t < r.motions[k].m.t1) {
        const m = r.motions[k].m;
        return trackMoment(r, k, m.t1 > m.t0 ? (t - m.t0) / (m.t1 - m.t0) : 1);
      }
      return trackMoment(r, k + 1, null);
    });
  }

  /** Sorted distinct motion start and end times, for stepping from one event to the next. */
  eventTimes(): number[] {
    const s = new Set<number>([0]);
    for (const m of this.plan.motions) { s.add(m.t0); s.add(m.t1); }
    return [...s].sort((a, b) => a - b);
  }
}

/** Per-robot busy time (s) and share of the makespan, and wait time (gaps between motions). */
export function utilisation(plan: ReplayPlan): { id: string; busy_s: number; wait_s: number; share: number; motions: number }[] {
  const makespan = plan.motions.reduce((t, m) => Math.max(t, m.t1), 0);
  return plan.robots.map((r) => {
    const ms = plan.motions.filter((m) => m.robot === r.id);
    const busy = ms.reduce((s, m) => s + (m.t1 - m.t0), 0);
    return { id: r.id, busy_s: busy, wait_s: makespan - busy, share: makespan > 0 ? busy / makespan : 0, motions: ms.length };
  });
}
