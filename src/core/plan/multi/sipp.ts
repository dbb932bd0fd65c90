import { IdHeap } from '../heap.ts';
import type { ReservationTable } from './reservation.ts';

/**
 * What a space-time search needs to know about robots and the world: states are integer ids (for the
 * inchworm, packed pose ids), and each state fills a few cells of the reservation table.
 */
export interface SpaceTimeWorld {
  /** Writes the cells a robot standing in `state` fills into `out`; returns how many (at most 8). */
  cells(state: number, out: Int32Array): number;
  /**
   * Writes the states one motion leads to from `state` (on the structure as it stands now), each motion's
   * duration in seconds and a motion type code; returns how many (at most 64).
   */
  expand(state: number, outStates: Int32Array, outDurS: Float64Array, outTypes: Int32Array): number;
}

/** Where a search must end and what the robot then does there. */
export interface SpaceTimeGoal {
  isGoal(state: number): boolean;
  /**
   * Admissible lower bound, in seconds, on the travel time from `state` to any goal state; Infinity when
   * no goal can be reached from it (the search then never enters it).
   */
  h(state: number): number;
  /**
   * Called once at the start of each search with its start state, before any `h` (lets a lazy heuristic
   * work out the start's value exactly and answer the others from what that explored).
   */
  prepare?(start: number): void;
  /** Duration of the action at the goal (pick or place), seconds. */
  actionS: number;
  /** The goal states, when the caller knows them: lets a search give up at once when all are held for ever. */
  goals?: ArrayLike<number>;
  /**
   * Earliest time ≥ `t` at which the action may start at goal `state`, given resources other than the
   * robot's own cells (a station's queue, a cell that must stay empty once a voxel is placed, a rank that
   * must be complete); Infinity when never.
   */
  earliestAction(state: number, t: number): number;
  /**
   * A lower bound on `earliestAction` at any goal state for a search that starts at `t0` (e.g. the
   * earliest a station is free), when known: while a robot must wait for it anyway, every way that
   * arrives in time is as good, and the search need not expand every state it could visit meanwhile.
   * Changes the search's order (see `plan`), so which of several equally early ways it takes.
   */
  actionBound?(t0: number): number;
  /**
   * Seconds charged for ending at goal `state` on top of the action's end (what the robot's next leg will
   * cost from there, at least 0); the search then minimises action end + this. Absent: 0.
   */
  afterS?(state: number): number;
}

export interface SearchLimits {
  /** Most node expansions per search before it gives up with status 'limit'. */
  maxExpansions: number;
  /** Latest wall-clock time (ms, as from `now`) before it gives up with status 'limit'. */
  deadlineMs: number;
  /** Clock in ms; defaults to performance.now. */
  now?: () => number;
}

export interface TimedStep { state: number; type: number; t0: number; t1: number }

export interface SpaceTimeResult {
  status: 'found' | 'no_path' | 'limit';
  /** Motions from the start state to the goal, with start and end times in seconds. */
  steps: TimedStep[];
  /** Goal state reached (the start state when no motion is needed); -1 unless found. */
  goal: number;
  /** Time the action at the goal starts, seconds. */
  actionT0: number;
  expansions: number;
}

const MAX_CELLS = 8, MAX_SUCC = 64;
/** Safe intervals per state beyond which later ones are ignored. */
const MAX_INTERVALS = 64;

/**
 * Safe-interval path planning (Phillips & Likhachev 2011) for one robot against a reservation table.
 *
 * A node is (state, safe interval of that state); its g is the earliest arrival time in that interval, so
 * waiting is folded into the edges and never expanded step by step. The robot's own reservations (owner
 * `self`) are ignored. The goal is reached when the action can start and the robot can then stay at the
 * goal forever (its safe interval there ends at Infinity): the token-passing rule that an endpoint lies on
 * no other robot's path, which keeps parked robots out of everyone's way.
 *
 * With `waitAnywhere` false the robot never waits on the way (space-time A* without waiting); the paper's
 * scheme, "wait until a path is cleared", is `planWaitingAtStart`, which retries from later start times.
 */
export class SippPlanner {
  private readonly heap = new IdHeap();
  private nPose = new Int32Array(1024);
  private nIv = new Int32Array(1024);
  private nG = new Float64Array(1024);
  private nDep = new Float64Array(1024);
  private nParent = new Int32Array(1024);
  private nType = new Int32Array(1024);
  /** 1 for a terminal node: a goal node's copy whose g is the end of its action (its parent is the goal node). */
  private nTerminal = new Uint8Array(1024);
  private nCount = 0;
  // Per state, valid for the current search when stateMeta[2 · state] === gen: its first slot (safe
  // interval i of the state is slot first + i) at 2 · state + 1, −1 when it has none. One array, so a
  // lookup is one cache miss (states are spread over the box's millions of pose ids). Grown to the
  // largest state seen.
  private stateMeta = new Int32Array(2048);
  private gen = 0;
  // Per slot (state, safe interval): its interval in ivStore (2 × slot), the best node reaching it, whether
  // closed; at a state's first slot also its interval count and its heuristic. Slots are allocated in
  // order, so what a search touches lies together.
  private ivStore = new Float64Array(4096);
  private slotBest = new Int32Array(2048);
  private slotClosed = new Uint8Array(2048);
  private slotIvs = new Uint8Array(2048);
  private slotH = new Float64Array(2048);
  private slots = 0;
  private ivCount = 0;
  private goal: SpaceTimeGoal | null = null;
  private readonly cellBuf = new Int32Array(MAX_CELLS);
  private readonly succ = new Int32Array(MAX_SUCC);
  private readonly succDur = new Float64Array(MAX_SUCC);
  private readonly succType = new Int32Array(MAX_SUCC);
  private ivOut = new Float64Array(64);
  private ivScratch = new Float64Array(64);

  constructor(private readonly world: SpaceTimeWorld, private readonly table: ReservationTable) {}

  /**
   * Safe intervals of `state` for robot `self` after time `from`, as (start, end) pairs in `ivStore`
   * from 2 × the returned slot; their count is left in `ivCount`, and when there are any, the state's
   * heuristic (for the current goal) in `slotH` at the returned slot. Memoized per search in flat
   * per-state and per-slot arrays, so a search allocates nothing per state.
   */
  intervals(state: number, from: number, self: number): number {
    if (2 * state >= this.stateMeta.length) this.growStates(state);
    const meta = this.stateMeta;
    if (meta[2 * state] === this.gen) {
      const first = meta[2 * state + 1];
      this.ivCount = first < 0 ? 0 : this.slotIvs[first];
      return first;
    }
    meta[2 * state] = this.gen;
    const n = this.world.cells(state, this.cellBuf);
    let total = 1;
    for (let i = 0; i < n; i++) total += this.table.count(this.cellBuf[i]);
    if (2 * total > this.ivOut.length) {
      this.ivOut = new Float64Array(4 * total);
      this.ivScratch = new Float64Array(4 * total);
    }
    const k = Math.min(MAX_INTERVALS, this.table.freeIntervals(this.cellBuf, n, from, self, this.ivOut, this.ivScratch));
    this.ivCount = k;
    // A state with no safe interval is never entered, so its heuristic is not needed.
    if (k === 0) { meta[2 * state + 1] = -1; return -1; }
    const first = this.slots;
    if (first + k > this.slotBest.length) this.growSlots(first + k);
    const out = this.ivOut, store = this.ivStore;
    for (let i = 0; i < k; i++) {
      store[2 * (first + i)] = out[2 * i]; store[2 * (first + i) + 1] = out[2 * i + 1];
      this.slotBest[first + i] = -1; this.slotClosed[first + i] = 0;
    }
    this.slots += k;
    meta[2 * state + 1] = first;
    this.slotIvs[first] = k;
    this.slotH[first] = this.goal ? this.goal.h(state) : 0;
    return first;
  }

  /**
   * True when some goal state is free of everyone but `self` from some time on, for ever, and its action
   * can start in that last interval no earlier than `arrive` (a lower bound on any arrival). Otherwise no
   * search can succeed: a goal node needs that interval, and earliestAction(t) is Infinity for every
   * t ≥ t' when it is at t'. At 50³ with 8 robots at one station, a robot standing at a pick pose, its
   * pick committed, held off every other pick pose's sweep until it planned on, and each of the others'
   * pick searches explored the whole structure (about 9 000 states) before failing.
   */
  private someGoalUsable(goal: SpaceTimeGoal, goals: ArrayLike<number>, t0: number, arrive: number, self: number): boolean {
    for (let g = 0; g < goals.length; g++) {
      const o = this.intervals(goals[g], t0, self), k = this.ivCount;
      if (k === 0 || this.ivStore[2 * (o + k) - 1] !== Infinity) continue;
      if (goal.earliestAction(goals[g], Math.max(arrive, this.ivStore[2 * (o + k) - 2])) < Infinity) return true;
    }
    return false;
  }

  /** True when robot `self` can stay in `state` over [t0, t1) without meeting anyone. */
  staysFree(self: number, state: number, t0: number, t1: number): boolean {
    const n = this.world.cells(state, this.cellBuf);
    for (let i = 0; i < n; i++) if (!this.table.isFree(this.cellBuf[i], t0, t1, self)) return false;
    return true;
  }

  /**
   * Plans robot `self` from `start` at time `t0` (it must be free there from t0 on) to `goal`.
   * Deterministic: ties go to the later arrival, then to the lower node id.
   */
  plan(self: number, start: number, t0: number, goal: SpaceTimeGoal, limits: SearchLimits, waitAnywhere = true): SpaceTimeResult {
    const now = limits.now ?? (() => performance.now());
    this.heap.clear();
    if (++this.gen === 0x7fffffff) { this.stateMeta.fill(0); this.gen = 1; }
    this.slots = 0; this.nCount = 0; this.goal = goal;
    goal.prepare?.(start);
    const fail = (status: 'no_path' | 'limit', expansions: number): SpaceTimeResult =>
      ({ status, steps: [], goal: -1, actionT0: NaN, expansions });

    const so = this.intervals(start, t0, self), sn = this.ivCount;
    // Any arrival is at least the heuristic's bound after t0.
    if (goal.goals && !this.someGoalUsable(goal, goal.goals, t0, t0 + (so >= 0 ? this.slotH[so] : 0), self)) return fail('no_path', 0);
    let si = -1;
    for (let i = 0; i < sn; i++) if (this.ivStore[2 * (so + i)] <= t0 && this.ivStore[2 * (so + i) + 1] > t0) { si = i; break; }
    if (si < 0 || this.slotH[so] === Infinity) return fail('no_path', 0);
    const root = this.addNode(start, si, t0, t0, -1, -1);
    this.slotBest[so + si] = root;
    // With an action bound, keys bound the terminal's key (action end, plus afterS ≥ 0) from below:
    // arrival + heuristic, or the bound when later, plus the action. Ties go to the state nearest the goal
    // (least h; for equal arrival + h that is the later arrival), so while the bound holds every key down
    // the search walks straight to the goal instead of expanding everything it could visit before the
    // station is free, and a terminal that starts its action at the bound ends it at once. Without one,
    // arrival + heuristic, ties to the later arrival (the same order for the keys that are not held down;
    // on place legs the bounded keys changed which of several equal ways was taken, and a 50 × 50 slab's
    // first schedule then deadlocked at the end of its first layer).
    const bounded = goal.actionBound !== undefined;
    const bound = bounded ? goal.actionBound!(t0) : -Infinity, actS = bounded ? goal.actionS : 0;
    const hStart = this.slotH[so];
    this.heap.push(root, Math.max(t0 + hStart, bound) + actS, bounded ? -hStart : t0);
    let expansions = 0;
    while (this.heap.size > 0) {
      const id = this.heap.pop();
      if (this.nTerminal[id]) return this.extract(this.nParent[id], this.nDep[id], expansions);
      const pose = this.nPose[id], iv = this.nIv[id];
      const io = this.intervals(pose, t0, self);
      const slot = io + iv;
      if (this.slotClosed[slot]) continue;
      this.slotClosed[slot] = 1;
      if (++expansions > limits.maxExpansions || ((expansions & 255) === 0 && now() > limits.deadlineMs)) {
        return fail('limit', expansions);
      }
      const ta = this.nG[id];
      const ivStart = this.ivStore[2 * slot], ivEnd = this.ivStore[2 * slot + 1];
      if (goal.isGoal(pose) && ivEnd === Infinity) {
        const tAct = goal.earliestAction(pose, Math.max(ta, ivStart));
        if (tAct < Infinity) {
          const term = this.addNode(pose, iv, tAct + goal.actionS, tAct, id, -1);
          this.nTerminal[term] = 1;
          this.heap.push(term, tAct + goal.actionS + (goal.afterS ? goal.afterS(pose) : 0), Infinity);
        }
      }
      const ns = this.world.expand(pose, this.succ, this.succDur, this.succType);
      for (let s = 0; s < ns; s++) {
        const next = this.succ[s], dur = this.succDur[s];
        const no = this.intervals(next, t0, self), nn = this.ivCount;
        if (nn === 0) continue;
        const h = this.slotH[no];
        if (h === Infinity) continue; // the goal cannot be reached from there at all
        for (let j = 0; j < nn; j++) {
          const bs = this.ivStore[2 * (no + j)], be = this.ivStore[2 * (no + j) + 1];
          // Depart at t: we stay in `pose` until t + dur and must already be free in `next` at t.
          const depart = Math.max(ta, bs);
          if (!waitAnywhere && depart > ta) continue;
          if (depart + dur > ivEnd) break; // later intervals only start later
          if (depart + dur >= be) continue;
          const arrive = depart + dur;
          const nslot = no + j;
          if (this.slotClosed[nslot]) continue;
          const prev = this.slotBest[nslot];
          if (prev >= 0 && this.nG[prev] <= arrive) continue;
          const child = this.addNode(next, j, arrive, depart, id, this.succType[s]);
          this.slotBest[nslot] = child;
          this.heap.push(child, Math.max(arrive + h, bound) + actS, bounded ? -h : arrive);
        }
      }
    }
    return fail('no_path', expansions);
  }

  private extract(goalNode: number, actionT0: number, expansions: number): SpaceTimeResult {
    const steps: TimedStep[] = [];
    for (let n = goalNode; this.nParent[n] >= 0; n = this.nParent[n]) {
      steps.push({ state: this.nPose[n], type: this.nType[n], t0: this.nDep[n], t1: this.nG[n] });
    }
    steps.reverse();
    return { status: 'found', steps, goal: this.nPose[goalNode], actionT0, expansions };
  }

  private addNode(pose: number, iv: number, g: number, dep: number, parent: number, type: number): number {
    if (this.nCount === this.nPose.length) this.growNodes();
    const id = this.nCount++;
    this.nPose[id] = pose; this.nIv[id] = iv; this.nG[id] = g; this.nDep[id] = dep;
    this.nParent[id] = parent; this.nType[id] = type; this.nTerminal[id] = 0;
    return id;
  }

  private growNodes(): void {
    const n = this.nPose.length * 2;
    const gi = (a: Int32Array) => { const b = new Int32Array(n); b.set(a); return b; };
    const gf = (a: Float64Array) => { const b = new Float64Array(n); b.set(a); return b; };
    this.nPose = gi(this.nPose); this.nIv = gi(this.nIv); this.nParent = gi(this.nParent); this.nType = gi(this.nType);
    this.nG = gf(this.nG); this.nDep = gf(this.nDep);
    const t = new Uint8Array(n); t.set(this.nTerminal); this.nTerminal = t;
  }

  private growStates(state: number): void {
    const m = new Int32Array(Math.max(2 * this.stateMeta.length, 2 * state + 2)); m.set(this.stateMeta); this.stateMeta = m;
  }

  private growSlots(need: number): void {
    const n = Math.max(2 * this.slotBest.length, need);
    const iv = new Float64Array(2 * n); iv.set(this.ivStore.subarray(0, 2 * this.slots)); this.ivStore = iv;
    const b = new Int32Array(n); b.set(this.slotBest.subarray(0, this.slots)); this.slotBest = b;
    const c = new Uint8Array(n); c.set(this.slotClosed.subarray(0, this.slots)); this.slotClosed = c;
    const v = new Uint8Array(n); v.set(this.slotIvs.subarray(0, this.slots)); this.slotIvs = v;
    const h = new Float64Array(n); h.set(this.slotH.subarray(0, this.slots)); this.slotH = h;
  }
}

/**
 * The paper's spatio-temporal scheduling (III.G): look for a path that needs no waiting on the way; when
 * none exists, wait `stepS` seconds at the start and look again, at most `maxDelays` times. The robot's
 * cells must stay free while it waits (else 'no_path').
 */
export function planWaitingAtStart(planner: SippPlanner, self: number, start: number, t0: number, goal: SpaceTimeGoal,
  limits: SearchLimits, stepS: number, maxDelays: number): SpaceTimeResult {
  let expansions = 0;
  for (let k = 0; k <= maxDelays; k++) {
    const t = t0 + k * stepS;
    const r = planner.plan(self, start, t, goal, { ...limits, maxExpansions: limits.maxExpansions - expansions }, false);
    expansions += r.expansions;
    if (r.status === 'found') {
      r.expansions = expansions;
      return r;
    }
    if (r.status === 'limit' || expansions >= limits.maxExpansions) return { ...r, status: 'limit', expansions };
    if (!planner.staysFree(self, start, t0, t + stepS)) return { ...r, expansions };
  }
  return { status: 'no_path', steps: [], goal: -1, actionT0: NaN, expansions };
}
