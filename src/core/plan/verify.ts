/**
 * Plan verifier: checks a plan file against the validity rules 1–6 of contracts/plan.md with its own
 * occupancy replay. It deliberately imports nothing of the planner (no move table, no A*): a plan is
 * judged only by what the contract says, so a planner bug cannot hide itself. Of the robot it takes only
 * the geometry the contract refers to: which cells a pick or place sweeps (robot/primitives.ts REACH).
 *
 * Reading of the rules used here (the contract's words made precise):
 * - "within one cell" is Chebyshev distance ≤ 1;
 * - a foot's body cell is the gripped voxel + the gripped face's normal;
 * - a placed voxel fills (blocks) its cell from the start (t0) of its place, but holds a foot and counts
 *   as structure only from its end (t1);
 * - a move's feet may land at any moment of it, so its end pose must hold from the move's t0 on, and a
 *   place touches only voxels that are there at its t0;
 * - a foot moves from face centre to face centre (cell + normal / 2), at most 2.25 pitches;
 * - "the cell in front of" the front foot's voxel is its body cell;
 * - during a motion a robot fills the body cells of both its start and end poses; between motions
 *   those of its current pose; from t = 0 on and after its last motion, forever;
 * - a station supply cell holds a part, so no body may fill it and no pick or place sweep through it;
 * - a pick or place sweeps the cells REACH[k].clear of the reach cell it acts on, from the robot's pose
 *   (`sweptCells`) for its whole time [t0, t1): none may hold a voxel at t0 (one still being placed
 *   counts), none may be filled by another robot's body or sweep meanwhile, and no voxel may be placed
 *   into one meanwhile. A pose that is not flat, or a cell allowed by the contract's "within one cell"
 *   that is none of the six reach cells, sweeps nothing known, so nothing is checked for it;
 * - intervals that only touch (one ends at t, the other starts at t) do not overlap.
 * Problems that break no numbered rule but make the plan ill-formed (unknown robot, unknown motion type,
 * a moving motion without `pose`, t1 < t0, a robot's motions overlapping in time, wrong stats) are
 * reported as rule 0.
 */
import { sweptCells } from '../robot/primitives.ts';
import type { Cell, Motion, PlanDoc, PlanHead, PlanStats, Pose } from './planfile.ts';
import { describe } from '../schema-issue.ts';

export interface Problem {
  /** Contract rule 1–6, or 0 for an ill-formed plan. */
  rule: number;
  /** Index into `plan.motions`, or null for the start or end state. */
  motionIndex: number | null;
  message: string;
}
export interface VerifyResult {
  ok: boolean;
  problems: Problem[];
  /** Problems found in all: those listed (without the closing "not listed" line) and those left out. */
  total: number;
}
export interface VerifyOptions {
  /** Stop listing after this many problems (a final rule-0 line says how many were left out). Default 10 000. */
  maxProblems?: number;
}

/**
 * The motion types that move the robot (each must carry `pose`), written out here rather than taken from
 * the planner's primitive table so that the verifier judges plans independently.
 */
const MOVING_TYPES: ReadonlySet<string> = new Set([
  'step_forward', 'step_back', 'turn_90', 'turn_180', 'turn_270', 'turn_front_90', 'turn_front_270',
  'step_up', 'step_down', 'corner_concave', 'corner_convex',
]);
/** The motion types that leave the robot where it is (no `pose` needed). */
const STANDING_TYPES: ReadonlySet<string> = new Set(['pick', 'place', 'grip', 'ungrip', 'wait']);

const NORMAL: Record<string, Cell> = {
  '+x': [1, 0, 0], '-x': [-1, 0, 0], '+y': [0, 1, 0], '-y': [0, -1, 0], '+z': [0, 0, 1], '-z': [0, 0, -1],
};
const K = 1 << 17, OFF = 1 << 16;
/** Exact integer key of a cell (coordinates within ±65 535). */
const key = (x: number, y: number, z: number): number => ((x + OFF) * K + (y + OFF)) * K + (z + OFF);
const keyOf = (c: Cell): number => key(c[0], c[1], c[2]);
const cellOfKey = (k: number): Cell => [Math.floor(k / (K * K)) - OFF, (Math.floor(k / K) % K) - OFF, (k % K) - OFF];
const fmt = (c: Cell): string => `[${c[0]},${c[1]},${c[2]}]`;
const cheb = (a: Cell, b: Cell): number => Math.max(Math.abs(a[0] - b[0]), Math.abs(a[1] - b[1]), Math.abs(a[2] - b[2]));
const bodyOf = (cell: Cell, face: string): Cell => {
  const n = NORMAL[face];
  return [cell[0] + n[0], cell[1] + n[1], cell[2] + n[2]];
};
/** Distance in pitches between the gripped face centres of two feet. */
function footTravel(a: { cell: Cell; face: string }, b: { cell: Cell; face: string }): number {
  const na = NORMAL[a.face], nb = NORMAL[b.face];
  const dx = b.cell[0] + nb[0] / 2 - a.cell[0] - na[0] / 2;
  const dy = b.cell[1] + nb[1] / 2 - a.cell[1] - na[1] / 2;
  const dz = b.cell[2] + nb[2] / 2 - a.cell[2] - na[2] / 2;
  return Math.sqrt(dx * dx + dy * dy + dz * dz);
}
/** Tolerance for the 2.25-pitch foot travel limit (floating point on exact half-integers). */
const TRAVEL_LIMIT = 2.25 + 1e-9;
const bodyKeys = (pose: Pose): [number, number] =>
  [keyOf(bodyOf(pose.back.cell, pose.back.face)), keyOf(bodyOf(pose.front.cell, pose.front.face))];
const samePose = (a: Pose, b: Pose): boolean =>
  a.back.face === b.back.face && a.front.face === b.front.face && cheb(a.back.cell, b.back.cell) === 0 && cheb(a.front.cell, b.front.cell) === 0;

interface RobotState {
  id: string; index: number; pose: Pose; body: [number, number]; prevBody: [number, number];
  /** End of the robot's latest motion (s). */
  busyUntil: number;
  /** End of the robot's latest pose-changing motion (s); the cells of the pose before it stay filled until then. */
  movedUntil: number;
  carrying: boolean;
  /** The body cells the robot fills now: cell key → [time it came to fill it, index of that motion or -1]. */
  open: Map<number, [number, number]>;
}

/** What the verifier needs of a plan before its motions. */
type VerifierHead = Pick<PlanHead, 'gravity' | 'seed' | 'target' | 'stations' | 'robots'>;

/** What fills a cell in the rule-2/5 record of fills: a robot's body, or the carried voxel of its pick or place. */
const BODY = 0, PICK_SWEEP = 1, PLACE_SWEEP = 2;
const FILL = 5; // per fill: start, end, robot, motion (-1: start pose), kind
const sweepName = (kind: number): string => (kind === PICK_SWEEP ? 'pick' : 'place');

/**
 * The replay order the verifier needs: by start time `t0`, ties in file order. True when motion
 * (t0, index) comes after (prevT0, prevIndex). Files need not be in this order (a multi-robot plan is
 * written in planning order); readers restore it (`verifyPlan` sorts, the CLI reorders while streaming).
 */
export const replaysAfter = (prevT0: number, prevIndex: number, t0: number, index: number): boolean =>
  t0 > prevT0 || (t0 === prevT0 && index > prevIndex);

/**
 * Incremental plan verifier: `new PlanVerifier(head)`, then `motion(m, i)` for every motion in replay
 * order (`replaysAfter`), then `finish(stats)` for the problems. Its memory grows with the cells of the
 * plan (seed, target, voxels, body cells), not with the number of motions or problems: with several
 * robots the rule-2 check keeps, per body cell, only the fills that can still meet another, and at most
 * 2 × `maxProblems` collisions before it trims them to the earliest.
 * Assumes values of the plan file's shape (the zod schema of planfile.ts); never throws on a bad plan,
 * only on motions given out of replay order (a caller bug, `RangeError`).
 */
export class PlanVerifier {
  private readonly maxProblems: number;
  private readonly problems: Problem[] = [];
  private dropped = 0;
  private readonly gravity: boolean;
  /**
   * Every filled cell → the time from which its voxel is there to hold a foot or touch a place (seed:
   * −∞; placed: the place's t1). A cell is filled (blocked) from its place's t0, when it enters this map.
   */
  private readonly voxels = new Map<number, number>();
  private readonly target = new Set<number>();
  private readonly stations = new Map<string, { supply: Cell; busyUntil: number }>();
  private readonly supplyKeys = new Set<number>();
  private readonly robots = new Map<string, RobotState>();
  private readonly robotIds: string[];
  private readonly multi: boolean;
  /**
   * Ended fills still needed for the checks between robots (rule 2 for bodies, 5 for sweeps): cell → flat
   * [start, end, robot, motion (-1: start), kind (BODY, PICK_SWEEP, PLACE_SWEEP)].
   */
  private readonly fills = new Map<number, number[]>();
  /** How many robots' bodies fill each cell now (several robots only). */
  private readonly openCount = new Map<number, number>();
  /** Problems between robots (rule 2, or 5 for a sweep), reported at the end by time, then motion, then cell. */
  private readonly shared: { rule: number; t: number; mi: number; k: number; message: string }[] = [];
  private makespan = 0;
  private count = 0;
  private lastT0 = -Infinity;
  private lastIndex = -Infinity;

  constructor(private readonly head: VerifierHead, opts: VerifyOptions = {}) {
    this.maxProblems = opts.maxProblems ?? 10_000;
    this.gravity = head.gravity;
    for (const c of head.seed) {
      if (this.gravity && c[2] < 0) this.report(0, null, `seed voxel ${fmt(c)} is below the ground`);
      this.voxels.set(keyOf(c), -Infinity);
    }
    for (const c of head.target) {
      const k = keyOf(c);
      if (this.target.has(k)) this.report(0, null, `target cell ${fmt(c)} is listed twice`);
      if (this.voxels.has(k)) this.report(0, null, `target cell ${fmt(c)} is already a seed voxel`);
      if (this.gravity && c[2] < 0) this.report(0, null, `target cell ${fmt(c)} is below the ground`);
      this.target.add(k);
    }
    for (const s of head.stations) {
      if (this.stations.has(s.id)) this.report(0, null, `station id ${s.id} is used twice`);
      const k = keyOf(s.supply);
      if (this.voxels.has(k) || this.target.has(k)) this.report(0, null, `station ${s.id} supply cell ${fmt(s.supply)} is a voxel or target cell`);
      this.stations.set(s.id, { supply: s.supply, busyUntil: -Infinity });
      this.supplyKeys.add(k);
    }
    this.multi = head.robots.length > 1;
    this.robotIds = head.robots.map((r) => r.id);
    head.robots.forEach((r, ri) => {
      if (this.robots.has(r.id)) this.report(0, null, `robot id ${r.id} is used twice`);
      this.checkStanding(r.id, r.start, null, 0);
      const body = bodyKeys(r.start);
      const state: RobotState = { id: r.id, index: ri, pose: r.start, body, prevBody: body, busyUntil: 0, movedUntil: 0, carrying: false, open: new Map() };
      for (const k of body) if (!state.open.has(k)) this.openFill(state, k, 0, -1);
      this.robots.set(r.id, state);
    });
  }

  private report(rule: number, motionIndex: number | null, message: string): void {
    if (this.problems.length < this.maxProblems) this.problems.push({ rule, motionIndex, message }); else this.dropped++;
  }

  /** A voxel holds (a foot, a place touching it) at time t. */
  private holds(k: number, t: number): boolean { return (this.voxels.get(k) ?? Infinity) <= t; }

  /** Rule 1 (and 2 for supply cells) for a pose standing on the structure from time t on. */
  private checkStanding(r: string, pose: Pose, at: number | null, t: number): void {
    for (const which of ['back', 'front'] as const) {
      const f = pose[which];
      if (!NORMAL[f.face]) { this.report(0, at, `${r} ${which} foot has no valid face`); continue; }
      const b = bodyOf(f.cell, f.face);
      const since = this.voxels.get(keyOf(f.cell));
      if (since === undefined) this.report(1, at, `${r} ${which} foot grips ${fmt(f.cell)} ${f.face} but no voxel is there`);
      else if (since > t) this.report(1, at, `${r} ${which} foot grips ${fmt(f.cell)} ${f.face} from ${t} s, but that voxel is still being placed until ${since} s`);
      else if (this.voxels.has(keyOf(b))) this.report(1, at, `${r} ${which} foot grips ${fmt(f.cell)} ${f.face}, a face covered by the voxel ${fmt(b)}`);
      else if (this.gravity && b[2] < 0) this.report(1, at, `${r} ${which} foot grips ${fmt(f.cell)} ${f.face}, a face against the ground`);
      if (this.supplyKeys.has(keyOf(b))) this.report(2, at, `${r} ${which} foot's body fills the station supply cell ${fmt(b)}`);
    }
  }

  /** Robot r comes to fill cell k at `start` (s) with motion `mi` (-1: its start pose). */
  private openFill(r: RobotState, k: number, start: number, mi: number): void {
    r.open.set(k, [start, mi]);
    if (this.multi) this.openCount.set(k, (this.openCount.get(k) ?? 0) + 1);
  }

  /**
   * Ends robot r's fill of cell k at `end` (s). With several robots, rule 2: the fill is checked against the
   * other robots' ended fills of k (settleFill), so each pair is checked when the second of the two ends.
   */
  private closeFill(r: RobotState, k: number, end: number): void {
    const [start, mi] = r.open.get(k)!;
    r.open.delete(k);
    if (!this.multi) return;
    const stillOpen = this.openCount.get(k)! - 1;
    if (stillOpen === 0) this.openCount.delete(k); else this.openCount.set(k, stillOpen);
    this.settleFill(k, start, end, r.index, mi, BODY, stillOpen > 0);
  }

  /**
   * Records an ended fill of cell k (a body's, or a sweep's, which ends as it is replayed) after checking
   * it against the other robots' ended fills of k: two bodies break rule 2, a sweep and anything rule 5.
   * While no body fills k (`open` false), the fills of k that ended by the current replay time can meet no
   * later fill and are dropped, which keeps this per-cell state from growing with the number of motions.
   */
  private settleFill(k: number, start: number, end: number, robot: number, mi: number, kind: number, open: boolean): void {
    let a = this.fills.get(k);
    if (!a) this.fills.set(k, (a = []));
    let kept = 0;
    for (let o = 0; o < a.length; o += FILL) {
      if (a[o + 2] !== robot && a[o] < end && start < a[o + 1]) {
        // Reported at the later of the two fills by (start, motion); on a tie, at the one ending now.
        const newLater = start > a[o] || (start === a[o] && mi >= a[o + 3]);
        const [t, at] = newLater ? [start, mi] : [a[o], a[o + 3]];
        const [later, lk, earlier, ek] = newLater ? [robot, kind, a[o + 2], a[o + 4]] : [a[o + 2], a[o + 4], robot, kind];
        this.shared.push({ rule: lk === BODY && ek === BODY ? 2 : 5, t, mi: at, k, message: this.clash(later, lk, earlier, ek, k, t) });
        if (this.shared.length >= 2 * this.maxProblems) this.trimShared();
      }
      if (open || a[o + 1] > this.lastT0) {
        for (let j = 0; j < FILL; j++) a[kept + j] = a[o + j];
        kept += FILL;
      }
    }
    a.length = kept;
    a.push(start, end, robot, mi, kind);
  }

  /** The message for two robots' fills (kinds BODY, PICK_SWEEP, PLACE_SWEEP) of cell k meeting from time t. */
  private clash(a: number, ak: number, b: number, bk: number, k: number, t: number): string {
    const ids = this.robotIds, cell = fmt(cellOfKey(k));
    if (ak === BODY && bk === BODY) return `${ids[a]} and ${ids[b]} fill the cell ${cell} at the same time (from ${t} s)`;
    if (ak !== BODY && bk !== BODY) return `${ids[a]}'s ${sweepName(ak)} and ${ids[b]}'s ${sweepName(bk)} sweep the cell ${cell} at the same time (from ${t} s)`;
    const [sw, sk, body] = ak === BODY ? [b, bk, a] : [a, ak, b];
    return `${ids[sw]}'s ${sweepName(sk)} sweeps the cell ${cell} while ${ids[body]}'s body fills it (from ${t} s)`;
  }

  /**
   * Rule 5 for the cells a pick or place of robot r from its pose into `cell` sweeps (sweptCells) over
   * [t0, t1): a voxel or a station's part there, or (several robots) another robot's body or sweep
   * meanwhile, which settleFill finds now or when that body's fill ends.
   */
  private checkSweep(r: RobotState, kind: number, cell: Cell, t0: number, t1: number, i: number): void {
    const what = `${r.id} ${kind === PICK_SWEEP ? 'picks from' : 'places'} ${fmt(cell)}`;
    for (const w of sweptCells(r.pose, cell) ?? []) {
      const k = keyOf(w);
      if (this.voxels.has(k)) this.report(5, i, `${what}, sweeping the carried voxel through ${fmt(w)}, which a voxel fills`);
      if (this.supplyKeys.has(k)) this.report(5, i, `${what}, sweeping the carried voxel through the station supply cell ${fmt(w)}`);
      if (this.multi) this.settleFill(k, t0, t1, r.index, i, kind, this.openCount.has(k));
    }
  }

  /**
   * Keeps the earliest `maxProblems` rule-2 conflicts between robots (no more can be listed) and counts
   * the rest as not listed, so a plan full of collisions does not fill memory.
   */
  private trimShared(): void {
    this.shared.sort((p, q) => p.t - q.t || p.mi - q.mi || p.k - q.k);
    if (this.shared.length <= this.maxProblems) return;
    this.dropped += this.shared.length - this.maxProblems;
    this.shared.length = this.maxProblems;
  }

  /**
   * Replays motion `i` of the file (`m` of the plan file's motion shape). Motions must come in replay
   * order (`replaysAfter`); one out of order throws a `RangeError`.
   */
  motion(m: Motion, i: number): void {
    if (!replaysAfter(this.lastT0, this.lastIndex, m.t0, i)) {
      throw new RangeError(`motion ${i} (t0 = ${m.t0} s) comes after motion ${this.lastIndex} (t0 = ${this.lastT0} s) in replay order`);
    }
    this.lastT0 = m.t0; this.lastIndex = i; this.count++;
    if (m.t1 > this.makespan) this.makespan = m.t1;
    const r = this.robots.get(m.robot);
    if (!r) { this.report(0, i, `motion names the unknown robot ${describe(m.robot)}`); return; }
    if (m.t1 < m.t0) this.report(0, i, `${r.id} ${m.type} ends (t1 = ${m.t1}) before it starts (t0 = ${m.t0})`);
    if (m.t0 < r.busyUntil) this.report(0, i, `${r.id} ${m.type} starts at ${m.t0} s, before its previous motion ends at ${r.busyUntil} s`);
    const moving = MOVING_TYPES.has(m.type);
    if (!moving && !STANDING_TYPES.has(m.type)) {
      this.report(0, i, `${r.id} motion has the unknown type ${describe(m.type)}`);
    } else if (moving && !m.pose) {
      this.report(0, i, `${r.id} ${m.type} moves the robot but carries no pose`);
    } else if (!moving && m.pose && !samePose(m.pose, r.pose)) {
      this.report(0, i, `${r.id} ${m.type} does not move the robot, but its pose differs from the robot's pose`);
    }
    const front = r.pose.front.cell;
    const frontBody = bodyOf(front, r.pose.front.face);
    const inReach = (c: Cell): boolean => cheb(c, front) <= 1 || cheb(c, frontBody) <= 1;
    // A motion without a pose (pick, place, grip) does not move the robot: while it lasts the robot fills
    // only its current cells, not those it left with its previous move.
    if (!m.pose) r.prevBody = r.body;

    if (m.type === 'pick') {
      const s = m.station === undefined ? undefined : this.stations.get(m.station);
      if (!s) this.report(4, i, `${r.id} picks from the unknown station ${describe(m.station)}`);
      else {
        if (!inReach(s.supply)) this.report(4, i, `${r.id} picks from ${m.station} at ${fmt(s.supply)}, out of reach of its front foot on ${fmt(front)}`);
        if (m.t0 < s.busyUntil) this.report(4, i, `${r.id} picks from ${m.station} while it serves another pick (until ${s.busyUntil} s)`);
        s.busyUntil = Math.max(s.busyUntil, m.t1);
        this.checkSweep(r, PICK_SWEEP, s.supply, m.t0, m.t1, i);
      }
      if (r.carrying) this.report(4, i, `${r.id} picks a second voxel while carrying one`);
      r.carrying = true;
    } else if (m.type === 'place') {
      const c = m.cell;
      if (!c) { this.report(0, i, `${r.id} place names no cell`); return; }
      const k = keyOf(c);
      if (!r.carrying) this.report(4, i, `${r.id} places ${fmt(c)} without carrying a voxel`);
      if (!this.target.has(k)) this.report(6, i, `${r.id} places ${fmt(c)}, which is not a target cell`);
      if (this.voxels.has(k)) this.report(5, i, `${r.id} places ${fmt(c)}, which is already filled`);
      if (!inReach(c)) this.report(5, i, `${r.id} places ${fmt(c)}, out of reach of its front foot on ${fmt(front)}`);
      let touching = this.gravity && c[2] === 0, arriving = false;
      for (const n of Object.values(NORMAL)) {
        const nk = key(c[0] + n[0], c[1] + n[1], c[2] + n[2]);
        if (this.holds(nk, m.t0)) touching = true; else if (this.voxels.has(nk)) arriving = true;
      }
      if (!touching) {
        this.report(5, i, `${r.id} places ${fmt(c)}, touching neither the structure nor the ground${arriving ? ' (only voxels still being placed)' : ''}`);
      }
      if (this.gravity && c[2] < 0) this.report(5, i, `${r.id} places ${fmt(c)} below the ground`);
      if (this.gravity && this.voxels.has(key(c[0], c[1], c[2] + 1))) this.report(5, i, `${r.id} places ${fmt(c)} under the voxel above it (an under-hang)`);
      if (this.supplyKeys.has(k)) this.report(5, i, `${r.id} places ${fmt(c)} into a station supply cell`);
      for (const q of this.robots.values()) {
        const filled = q.movedUntil > m.t0 ? [...q.body, ...q.prevBody] : q.body;
        if (filled.includes(k)) this.report(5, i, `${r.id} places ${fmt(c)}, a cell that ${q.id}'s body fills`);
      }
      const fills = this.fills.get(k) ?? [];
      for (let o = 0; o < fills.length; o += FILL) {
        if (fills[o + 4] !== BODY && fills[o + 2] !== r.index && fills[o + 1] > m.t0) {
          this.report(5, i, `${r.id} places ${fmt(c)}, a cell that ${this.robotIds[fills[o + 2]]}'s ${sweepName(fills[o + 4])} sweeps until ${fills[o + 1]} s`);
        }
      }
      this.checkSweep(r, PLACE_SWEEP, c, m.t0, m.t1, i);
      this.voxels.set(k, m.t1);
      r.carrying = false;
    } else if (m.pose && (moving || !STANDING_TYPES.has(m.type))) {
      const p = m.pose;
      for (const which of ['back', 'front'] as const) {
        const d = footTravel(r.pose[which], p[which]);
        if (!(d <= TRAVEL_LIMIT)) this.report(3, i, `${r.id} ${m.type} moves its ${which} foot ${d.toFixed(3)} pitches (more than 2.25)`);
      }
      this.checkStanding(r.id, p, i, m.t0);
      const body = bodyKeys(p);
      for (const kk of body) if (!r.open.has(kk)) this.openFill(r, kk, m.t0, i);
      for (const kk of [...r.open.keys()]) if (!body.includes(kk)) this.closeFill(r, kk, m.t1);
      r.prevBody = r.body; r.body = body; r.pose = p;
      r.movedUntil = Math.max(r.movedUntil, m.t1);
    }
    r.busyUntil = Math.max(r.busyUntil, m.t1);
  }

  /**
   * Ends the replay: the end-state rules (6), the rule-2 check between robots, and `stats` against the
   * motions replayed. Call once; the verifier is spent afterwards.
   */
  finish(stats: PlanStats): VerifyResult {
    for (const r of this.robots.values()) for (const k of [...r.open.keys()]) this.closeFill(r, k, Infinity);
    this.trimShared();
    for (const f of this.shared) this.report(f.rule, f.mi < 0 ? null : f.mi, f.message);
    for (const c of this.head.target) if (!this.voxels.has(keyOf(c))) this.report(6, null, `target cell ${fmt(c)} is never filled`);
    for (const r of this.robots.values()) if (r.carrying) this.report(6, null, `${r.id} still carries a voxel at the end`);
    if (stats.motions !== this.count) this.report(0, null, `stats.motions is ${stats.motions}, but ${this.count} motions are listed`);
    if (Math.abs(stats.makespan_s - this.makespan) > 1e-6) this.report(0, null, `stats.makespan_s is ${stats.makespan_s}, but the last motion ends at ${this.makespan} s`);
    const problems = this.problems, total = problems.length + this.dropped;
    if (this.dropped > 0) problems.push({ rule: 0, motionIndex: null, message: `${this.dropped} more problems not listed` });
    return { ok: problems.length === 0, problems, total };
  }
}

/**
 * Checks every rule of the contract and lists every problem found (up to `maxProblems`): the motions
 * sorted into replay order and fed to one `PlanVerifier`.
 * Assumes the document has the plan file's shape (use `parsePlan` first); never throws on a bad plan.
 */
export function verifyPlan(plan: PlanDoc, opts: VerifyOptions = {}): VerifyResult {
  const v = new PlanVerifier(plan, opts);
  const motions = plan.motions;
  const order = Array.from(motions.keys());
  let sorted = true;
  for (let i = 1; i < motions.length && sorted; i++) if (motions[i].t0 < motions[i - 1].t0) sorted = false;
  if (!sorted) order.sort((a, b) => motions[a].t0 - motions[b].t0 || a - b);
  for (const i of order) v.motion(motions[i], i);
  return v.finish(plan.stats);
}

/** One line per problem: `rule N at motion M: …` (or `at start/end`). */
export function formatProblem(p: Problem): string {
  return `rule ${p.rule} at ${p.motionIndex === null ? 'start or end' : `motion ${p.motionIndex}`}: ${p.message}`;
}

/** One line for a plan that failed: its first problem and how many more (for places that show one line). */
export function invalidPlanLine(r: VerifyResult): string {
  const more = r.total > 1 ? ` (and ${r.total - 1} more problem${r.total > 2 ? 's' : ''})` : '';
  return `plan is not valid: ${formatProblem(r.problems[0])}${more}`;
}
