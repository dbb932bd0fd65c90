/**
 * Lower bound on build time (DESIGN §2.7): every voxel needs a pick, a walk to a pose that can place it,
 * the place, and (unless it is a robot's last) a walk back to a station; R robots share the walking and
 * S stations share the picks.
 *
 * The walks are measured in a relaxation of the real problem whose optimum is cheap: the robot moves by
 * the primitive table (robot/primitives.ts) in the "may" world, where a cell counts as able to hold a
 * voxel when it ever can (seed ∪ target) and as able to be empty when it ever can (everything but the
 * seed, the table below z = 0 and the supply cells). Every move a real plan makes at any moment needs
 * voxels that exist then (a subset of seed ∪ target) and empty cells that are empty then, so it is an
 * edge of the may-world graph too: may-world distances never exceed real ones. A pose can pick or
 * place when the cell is one of its REACH cells; the cells a pick/place sweeps are not required empty
 * (the multi-robot scheduler does not require them yet, and the bound must hold for its plans).
 *
 * Two breadth-first searches over flat pose ids give, for every pose q, out(q) = fewest moves from a pose that can pick
 * (from any station) to q, and back(q) = fewest moves from q to a pose that can pick (over reversed
 * edges, since not every move reverses: turn_180 has no twin). For target voxel v, over the poses q that
 * can place v:
 *
 *   round(v) = min_q out(q) + back(q),   last(v) = min_q out(q),   saving(v) = round(v) − last(v).
 *
 * With move time c_m (the quickest move), pick c_p, place c_d (seconds), N voxels, robot r's start
 * distance s_r = back(start_r) (0 when the starts are not given) and k the number of robots that place
 * anything (unknown, so every k is tried):
 *
 *   T ≥ min_k (N·(c_p + c_d) + c_m·(Σ_v round(v) − [k largest saving(v)] + [k smallest s_r])) / k   (work)
 *   T ≥ c_m·(min_r s_r + max_v last(v)) + c_p + c_d                                                    (trip)
 *   T ≥ c_m·min_r s_r + ⌈N/S⌉·c_p + c_m·min_v last(v) + c_d                                             (station)
 *
 * (work: each robot's motions are its own, so the busiest robot has at least the average of the
 * robots that work; a robot's last voxel needs no walk back; its first walk starts from its start pose.
 * station: the busiest of the S stations that have a pose to pick from serves ⌈N/S⌉ picks one after
 * another.) The bound holds for every plan made of the primitive table's motions with these durations,
 * which is what the planners emit; the plan contract's verifier is looser (any foot move up to 2.25
 * pitches, reach anywhere within one cell), so a hand-written plan could undercut it.
 *
 * The column bound (`column_s`, with gravity) is the same three terms from searches that also leave out
 * (a) every move that no complete plan makes (`Columns`: a foot over a cell the robot's body fills in
 * the same column, target cells between), (b) pick poses from which no placing pose can be reached
 * (every pick is followed by a place, plan rule 6) and (c) placing poses whose body fills a cell under
 * the voxel in its column, target cells between (`Columns.placesOver`). Every move of a complete valid
 * plan is still an edge, every pick pose it uses still a source and every placing pose still counted,
 * so the argument above holds word for word; it is never below bound_s (the larger is taken).
 * docs/planning.md has the proofs.
 */
import { BLOCKED, Occupancy, VOXEL } from '../robot/occupancy.ts';
import { ORIENTS } from '../robot/pose.ts';
import { MAY_EMPTY, MAY_VOXEL, MOVE_COUNT, MoveTable, REACH, ReachTable, poseToId } from '../robot/primitives.ts';
import type { Cell, Pose } from './planfile.ts';

export interface BoundInput {
  target: readonly Cell[];
  /** Voxels there before the build (never removed). */
  seed: readonly Cell[];
  supplies: readonly Cell[];
  gravity: boolean;
  robots: number;
  /**
   * Where the robots start (one flat pose each, on the seed). When absent, each robot's first walk to a
   * station counts as 0 moves (still a lower bound).
   */
  starts?: readonly Pose[];
  /** Seconds: the quickest move, a pick, a place. */
  moveS: number; pickS: number; placeS: number;
  /** Called with every FLOOD_BATCH poses the searches expand (a progress heartbeat: at 100³ they take minutes); it must be cheap. */
  onExpanded?: (poses: number) => void;
}

/** Poses a search expands between two `onExpanded` calls (a power of two: the check is a mask). */
export const FLOOD_BATCH = 1 << 14;

export interface Bound {
  /** Lower bound on the makespan (s): the largest of the three terms. */
  bound_s: number;
  /** The column bound (s): the same terms without the moves no complete plan makes (module comment); never below bound_s. */
  column_s: number;
  work_s: number; trip_s: number; station_s: number;
  /** Σ_v round(v): moves. */
  sum_round: number;
  /** max_v last(v): moves. */
  max_last: number;
  /** Target cells that no pose reachable from a station can place, even in the may world (no plan can build them; left out of the sums). */
  unreachable: number;
  /**
   * Target indices that no complete plan can place (so no planner can finish the build): no pose that
   * can place them is reached by the searches of the column bound with gravity (the column rule, the
   * usable pick poses, no placing over the robot's own body), of the plain bound without. A superset of
   * the `unreachable` cells.
   */
  unplaceable: number[];
  /** Poses the search out of the stations reached (its size; the search back is about as large). */
  poses: number;
}

/**
 * The counting bound (s): every voxel needs a pick and a place by some robot, one motion at a time, and a
 * station serves one pick at a time. Far below `lowerBound` (no walking) but free: the multi-robot
 * planner reports it for a run that ran out of time, where the pose searches would overshoot the budget
 * (2 minutes at 100³). Infinity for 0 robots or 0 stations (callers have at least one of each).
 */
export function countingBound(voxels: number, robots: number, stations: number, pickS: number, placeS: number): number {
  return Math.max((voxels * (pickS + placeS)) / robots, Math.ceil(voxels / stations) * pickS);
}

/** Search distances are stored as moves + 1, so that a fresh (zeroed) array means "not reached" without a fill. */
const UNSEEN = 0;
// Imported constants as module locals: under tsx every read of an import is a getter call (profiled in simulate.ts).
const NO = ORIENTS;

/**
 * The bound above; all zeros for an empty target. Throws RangeError for robots < 1 or no station.
 * Malformed specs (seed and target overlapping, cells below the table) are not rejected here: the
 * seed wins a shared cell and the planners report such specs themselves. Time and memory are linear in
 * the padded box around seed, target and supplies (24 poses a cell, 12 bytes a pose: 54 MB at 50³);
 * with gravity the column bound's three more searches about double the time (50³: 3.0 s of CPU).
 */
export function lowerBound(inp: BoundInput): Bound {
  if (inp.robots < 1 || inp.supplies.length === 0) throw new RangeError('lower bound needs at least one robot and one station');
  const n = inp.target.length;
  if (n === 0) return { bound_s: 0, column_s: 0, work_s: 0, trip_s: 0, station_s: 0, sum_round: 0, max_last: 0, unreachable: 0, unplaceable: [], poses: 0 };

  const m = maySearches(inp, inp.onExpanded);
  const { occ, stations, back, poses } = m;
  const plain = walks(m);
  const placed = n - plain.unreachable;
  if (placed === 0) {
    return { bound_s: 0, column_s: 0, work_s: 0, trip_s: 0, station_s: 0, sum_round: 0, max_last: 0, unreachable: plain.unreachable, unplaceable: plain.unplaceable, poses };
  }

  const { moveS: cm, pickS: cp, placeS: cd } = inp;
  /** The three terms from the walks and the searches back (for the start walks). */
  const terms = (w: Walks, backDist: Int32Array): { work: number; trip: number; station: number } => {
    // Start walks of the robots that can reach a station at all (the others can place nothing).
    let starts: number[];
    if (inp.starts) {
      starts = [];
      for (const p of inp.starts) {
        const id = poseToId(occ, p);
        if (id >= 0 && backDist[id] !== UNSEEN) starts.push(backDist[id] - 1);
      }
      if (starts.length === 0) starts = [0]; // no robot can work: no plan exists, any bound holds
    } else starts = new Array<number>(inp.robots).fill(0);
    starts.sort((a, b) => a - b);
    const base = placed * (cp + cd) + cm * w.sumRound;
    let work = Infinity, saved = 0, walked = 0;
    // The column searches may place fewer cells than the plain ones (then no plan exists): k only up to those.
    for (let k = 1; k <= Math.min(inp.robots, starts.length, w.savings.length); k++) {
      saved += w.savings[k - 1]; walked += starts[k - 1];
      work = Math.min(work, (base - cm * saved + cm * walked) / k);
    }
    const trip = cm * (starts[0] + w.maxLast) + cp + cd;
    const station = cm * starts[0] + Math.ceil(placed / Math.max(1, stations)) * cp + cm * w.minLast + cd;
    return { work, trip, station };
  };
  const { work, trip, station } = terms(plain, back);
  const bound = Math.max(work, trip, station);
  // The column bound: the same terms without the moves and placements no complete plan makes (Columns).
  let column = bound, unplaceable = plain.unplaceable;
  if (inp.gravity) {
    columnSearches(m, inp.onExpanded);
    const w = walks(m);
    const t = terms(w, m.back);
    column = Math.max(bound, t.work, t.trip, t.station);
    unplaceable = w.unplaceable;
  }
  return { bound_s: bound, column_s: column, work_s: work, trip_s: trip, station_s: station, sum_round: plain.sumRound, max_last: plain.maxLast, unreachable: plain.unreachable, unplaceable, poses };
}

/** The may world of a build and the bound's two searches over it (lowerBound; bench/walk.bench.ts reads the optimal trips from them). */
export interface MaySearches {
  occ: Occupancy;
  /** MAY_VOXEL / MAY_EMPTY bits per cell of `occ`. */
  may: Uint8Array;
  table: MoveTable; geo: ReachTable;
  /** Pose ids that can pick from some station; `stations` how many stations have one. */
  pick: number[]; stations: number;
  /** The target's cell indices in `occ`. */
  tIdx: number[];
  /** Per pose id, fewest moves + 1 from a pick pose (`out`) and to one (`back`); 0 = not reached. */
  out: Int32Array; back: Int32Array;
  /** The column rule the searches kept to (columnSearches); absent for the plain bound's. */
  rule?: Columns;
  /** Poses the search out reached. */
  poses: number;
  /** Scratch the searches used (a pose queue, a move buffer), free for reuse. */
  queue: Int32Array; buf: Int32Array;
}

/** The may world of a build without its searches (maySearches, growthUnplaceable). */
type MayWorld = Omit<MaySearches, 'out' | 'back' | 'poses'>;

/**
 * Builds the may world (module comment): the cells (seed cells MAY_VOXEL, target cells MAY_VOXEL |
 * MAY_EMPTY, or only MAY_EMPTY with `unbuilt`, for growthUnplaceable; blocked cells neither; the rest
 * MAY_EMPTY), the move and reach tables, the pick poses and the scratch.
 */
function mayWorld(inp: Pick<BoundInput, 'target' | 'seed' | 'supplies' | 'gravity'>, unbuilt = false): MayWorld {
  const occ = Occupancy.around([...inp.seed, ...inp.target], { gravity: inp.gravity, blocked: inp.supplies });
  const may = new Uint8Array(occ.cells.length);
  for (let i = 0; i < may.length; i++) may[i] = occ.cells[i] === VOXEL ? MAY_VOXEL : occ.cells[i] === BLOCKED ? 0 : MAY_EMPTY;
  const tIdx = inp.target.map((c) => occ.index(c[0], c[1], c[2]));
  for (const i of tIdx) if (may[i] & MAY_VOXEL) may[i] = unbuilt ? MAY_EMPTY : MAY_VOXEL | MAY_EMPTY;
  for (const c of inp.seed) may[occ.index(c[0], c[1], c[2])] = MAY_VOXEL;

  const table = new MoveTable(occ), geo = new ReachTable(occ);
  const buf = new Int32Array(ORIENTS * Math.max(REACH.length, MOVE_COUNT));
  const pick: number[] = [];
  let stations = 0;
  for (const s of inp.supplies) {
    const k = geo.posesMayReachInto(may, occ.index(s[0], s[1], s[2]), buf);
    if (k > 0) stations++;
    for (let i = 0; i < k; i++) pick.push(buf[i]);
  }
  return { occ, may, table, geo, pick, stations, tIdx, queue: new Int32Array(may.length * ORIENTS), buf };
}

/** Builds the may world (module comment) and runs the searches out of and back to the pick poses. */
export function maySearches(inp: Pick<BoundInput, 'target' | 'seed' | 'supplies' | 'gravity'>, onExpanded?: (poses: number) => void): MaySearches {
  const w = mayWorld(inp);
  const { may, table, geo, pick, queue, buf } = w;
  const out = new Int32Array(queue.length), back = new Int32Array(queue.length);
  const poses = flood(pick, out, queue, buf, may, table, geo, false, undefined, onExpanded);
  flood(pick, back, queue, buf, may, table, geo, true, undefined, onExpanded);
  return { ...w, out, back, poses };
}

/** growthUnplaceable's marks on a pose: reached by a robot walking from its start; reached after a pick. */
const WALKED = 1, PICKED = 2;

/**
 * The growth rule (buildability.ts, docs/planning.md "Buildability"): the target indices, in target
 * order, that no plan can place because no robot can ever get to a pose that places them, with a voxel
 * counted only once it can be placed. The search runs in the may world with every target cell unbuilt
 * and grows it: a target cell in reach of a pose reached after a pick becomes one that may hold a
 * voxel, and the reached poses whose moves read it are expanded again (MoveTable.touching), until
 * nothing more grows. With `starts`, the robots walk from there (a pose marked WALKED), and a pick pose
 * they reach is where a robot may pick (PICKED from there on); without, every pick pose is (the rule
 * for a design whose robots are not placed yet).
 *
 * Every move of a real plan needs voxels that are there at that moment, that is seed cells and cells
 * placed before, and empty cells that are empty then; every place follows a pick by the same robot. By
 * induction over the plan's motions (all robots' in time order) every pose a robot stands in is marked
 * WALKED, every pose after its first pick PICKED, and every cell it places has grown, so a cell that
 * never grows is placed by no plan from these starts (any order, any number of robots). It names a
 * piece of the design that no robot's pad touches (robots walk only on voxels) and a lattice of one-wide
 * rods whose posts stand one voxel high, where every pose on a wall needs a voxel over a post (the
 * corner moves need two voxels of wall), so that nothing above the posts can ever be reached
 * (tests/fixtures/vox/ff1.vox: 1 553 of its 1 728 cells). Weaker in what it leaves out (no column
 * rule, no sweeps, a placement need not touch the structure), so it is a proof, not a plan. Every
 * target index when `starts` is given and none lies in the box. Linear in the box, plus one
 * re-expansion of the reached poses round each grown cell; `stop`, asked every FLOOD_BATCH poses
 * expanded (a planner's time budget), ends it early: null, nothing decided.
 */
export function growthUnplaceable(inp: Pick<BoundInput, 'target' | 'seed' | 'supplies' | 'gravity'>, starts?: readonly Pose[], stop?: () => boolean): number[] | null {
  const n = inp.target.length;
  if (n === 0) return [];
  const { occ, may, tIdx, table, geo, buf } = mayWorld(inp, true);
  const targetAt = new Int32Array(may.length).fill(-1);
  tIdx.forEach((c, t) => { targetAt[c] = t; });
  const grown = new Uint8Array(n), reached = new Uint8Array(may.length * NO);
  const touchFrom = new Int32Array(table.touchCount), touchMoves = new Uint16Array(table.touchCount), touchStands = new Uint8Array(table.touchCount);
  const supplyIdx = inp.supplies.map((s) => occ.index(s[0], s[1], s[2]));
  const reachToBack = geo.reachToBack, NR = REACH.length;
  // A stack of poses to expand: a pose each time its marks grow, and again when a cell its moves read grows.
  let stack = new Int32Array(1024), top = 0;
  const push = (id: number): void => {
    if (top === stack.length) { const s = new Int32Array(2 * top); s.set(stack); stack = s; }
    stack[top++] = id;
  };
  let changed = false;
  const mark = (id: number, marks: number): void => {
    if ((reached[id] | marks) === reached[id]) return;
    reached[id] |= marks; push(id); changed = true;
  };
  if (starts) for (const p of starts) { const id = poseToId(occ, p); if (id >= 0) mark(id, WALKED); }
  let left = n, expanded = 0;
  do {
    changed = false;
    // Pick poses as the world stands now (a pad's pose may need a grown voxel), where a robot can be.
    for (const s of supplyIdx) {
      const k = geo.posesMayReachInto(may, s, buf);
      for (let i = 0; i < k; i++) if (!starts || reached[buf[i]] & WALKED) mark(buf[i], WALKED | PICKED);
    }
    while (top > 0 && left > 0) {
      if ((++expanded & (FLOOD_BATCH - 1)) === 0 && stop?.()) return null;
      const u = stack[--top], marks = reached[u];
      if (marks & PICKED) {
        const o = u % NO, back = (u - o) / NO;
        for (let k = 0; k < NR; k++) {
          const c = back - reachToBack[o * NR + k];
          const t = c >= 0 && c < may.length ? targetAt[c] : -1;
          if (t < 0 || grown[t]) continue;
          grown[t] = 1; left--; may[c] |= MAY_VOXEL; changed = true;
          const m = table.touching(c, may.length, touchFrom, touchMoves, touchStands);
          for (let i = 0; i < m; i++) if (reached[touchFrom[i]]) push(touchFrom[i]);
        }
      }
      const k = table.expandMay(may, u, buf);
      for (let i = 0; i < k; i++) mark(buf[i], marks);
    }
  } while (changed && left > 0);
  const never: number[] = [];
  for (let t = 0; t < n; t++) if (!grown[t]) never.push(t);
  return never;
}

/**
 * Replaces the searches of `m` (built with gravity) by the column bound's (module comment): the pick poses
 * kept are those with a way to some placing pose (every pick is followed by a place, plan rule 6), and
 * no search makes a move the column rule leaves out (`Columns`). `m.out`, `m.back` and `m.pick` are
 * overwritten and `m.rule` set, with which the walks and `boundTrip` also leave out placing poses over
 * the robot's own body (`Columns.placesOver`). The placing poses that decide which picks are kept are
 * all of them: more sources only weaken the bound.
 */
export function columnSearches(m: MaySearches, onExpanded?: (poses: number) => void): void {
  const { occ, may, table, geo, tIdx, out, back, queue, buf } = m;
  const cols = new Columns(tIdx, geo, occ.nx * occ.ny, may.length);
  // The placing poses, listed once each in `back` (free until its own search below).
  let placing = 0;
  out.fill(UNSEEN);
  for (const c of tIdx) {
    const k = geo.posesMayReachInto(may, c, buf);
    for (let i = 0; i < k; i++) if (out[buf[i]] === UNSEEN) { out[buf[i]] = 1; back[placing++] = buf[i]; }
  }
  out.fill(UNSEEN);
  flood(back.subarray(0, placing), out, queue, buf, may, table, geo, true, cols, onExpanded);
  m.pick = m.pick.filter((p) => out[p] !== UNSEEN);
  out.fill(UNSEEN); back.fill(UNSEEN);
  flood(m.pick, out, queue, buf, may, table, geo, false, cols, onExpanded);
  flood(m.pick, back, queue, buf, may, table, geo, true, cols, onExpanded);
  m.rule = cols;
}

/**
 * The bound's optimal round trip for target index t (the column bound's after columnSearches) (an index into the `target` maySearches was
 * given): the pose ids from a pick pose to the placing pose with the least out + back and on to a pick
 * pose, each step one move of the may world; for a voxel whose placing poses have no way back (it can
 * only be a robot's last) the way out alone. `way.length − 1` is round(v) as the bound sums it; `way[place]`
 * the placing pose. Null when no pose reachable from a station places it. For reading where the bound is
 * loose (bench/walk.bench.ts).
 */
export function boundTrip(m: MaySearches, t: number): { way: Int32Array; place: number } | null {
  const { may, table, geo, out, back, buf, rule } = m;
  const best = bestPlacing(m.tIdx[t], out, back, geo, may.length, rule, new Float64Array(4));
  const q = best[3] >= 0 ? best[3] : best[2];
  if (q < 0) return null;
  const way: number[] = [q];
  // Back along the search out (predecessors one move nearer a pick pose), then on along the search back.
  for (let v = q; out[v] > 1;) {
    const k = table.predecessorsMay(may, v, buf);
    let u = -1;
    for (let i = 0; i < k && u < 0; i++) if (out[buf[i]] === out[v] - 1 && (!rule || rule.allows(buf[i], v))) u = buf[i];
    way.push(u); v = u;
  }
  way.reverse();
  const place = way.length - 1;
  if (back[q] !== UNSEEN) {
    for (let u = q; back[u] > 1;) {
      const k = table.expandMay(may, u, buf);
      let v = -1;
      for (let i = 0; i < k && v < 0; i++) if (back[buf[i]] === back[u] - 1 && (!rule || rule.allows(u, buf[i]))) v = buf[i];
      way.push(v); u = v;
    }
  }
  return { way: Int32Array.from(way), place };
}

/**
 * The reached poses that place target cell c, scanned once (boundTrip and walks): into `best` go
 * [last, round, pose of last, pose of round] with last = min out(q) and round = min out(q) + back(q) in
 * moves (Infinity, and pose −1, when none). Every reached pose may stand (the searches start from
 * standing poses and keep to them), so the reach offsets alone find them (REACH order, as
 * posesMayReachInto); with `cols`, not the poses that place over their own body.
 */
function bestPlacing(c: number, out: Int32Array, back: Int32Array, geo: ReachTable, cells: number, cols: Columns | undefined, best: Float64Array): Float64Array {
  let last = Infinity, round = Infinity, qLast = -1, qRound = -1;
  const reachToBack = geo.reachToBack, nr = reachToBack.length, NR = REACH.length;
  for (let i = 0; i < nr; i++) {
    const b = c + reachToBack[i];
    if (b < 0 || b >= cells) continue;
    const q = b * NO + ((i / NR) | 0);
    if (out[q] === UNSEEN || cols?.placesOver(q, c)) continue;
    const dq = out[q] - 1, bq = back[q] - 1;
    if (dq < last) { last = dq; qLast = q; }
    if (bq >= 0 && dq + bq < round) { round = dq + bq; qRound = q; }
  }
  best[0] = last; best[1] = round; best[2] = qLast; best[3] = qRound;
  return best;
}

/** Per-voxel walks of a bound: Σ round, the savings (largest first), the longest and shortest last trip. */
interface Walks { sumRound: number; savings: number[]; maxLast: number; minLast: number; unreachable: number; unplaceable: number[] }

/**
 * round(v) and last(v) of every target index v in moves, as the bound sums them (bestPlacing over the
 * searches of `m`: the column bound's after columnSearches): last(v) −1 for a cell that no reached pose
 * places; round(v) = last(v) for one whose placing poses have no way back (it can only be a robot's
 * last). Every complete plan's walk from a pick to v's place and on to the next pick is at least
 * round(v) moves, its walk from a pick to v's place at least last(v) (the exact search's heuristic).
 */
export function voxelTrips(m: MaySearches): { round: Int32Array; last: Int32Array } {
  const n = m.tIdx.length, round = new Int32Array(n), last = new Int32Array(n);
  const best = new Float64Array(4);
  for (let t = 0; t < n; t++) {
    bestPlacing(m.tIdx[t], m.out, m.back, m.geo, m.may.length, m.rule, best);
    last[t] = best[0] === Infinity ? -1 : best[0];
    round[t] = best[0] === Infinity ? -1 : best[1] === Infinity ? best[0] : best[1];
  }
  return { round, last };
}

/** The per-voxel trips of `m` (voxelTrips) summed. */
function walks(m: MaySearches): Walks {
  const { round, last } = voxelTrips(m);
  let sumRound = 0, maxLast = 0, minLast = Infinity, unreachable = 0;
  const savings: number[] = [], unplaceable: number[] = [];
  for (let t = 0; t < round.length; t++) {
    if (last[t] < 0) { unreachable++; unplaceable.push(t); continue; }
    sumRound += round[t]; savings.push(round[t] - last[t]);
    maxLast = Math.max(maxLast, last[t]); minLast = Math.min(minLast, last[t]);
  }
  savings.sort((a, b) => b - a);
  return { sumRound, savings, maxLast, minLast, unreachable, unplaceable };
}

/**
 * Multi-source breadth-first search over the may world: dist[id] − 1 = fewest moves from a source pose
 * (`reverse` false) or to one (true, over predecessors); with `cols`, without the moves the column rule
 * leaves out. A move from a pose that may stand ends in one that may stand (its new feet and body cells
 * are among its required voxels and empty cells or the old ones: tests/robot/primitives.test.ts), so
 * only predecessors are checked. Returns the poses reached. `onExpanded` hears of every FLOOD_BATCH poses expanded.
 */
function flood(sources: ArrayLike<number>, dist: Int32Array, queue: Int32Array, buf: Int32Array,
  may: Uint8Array, table: MoveTable, geo: ReachTable, reverse: boolean, cols?: Columns, onExpanded?: (poses: number) => void): number {
  let head = 0, tail = 0;
  for (let i = 0; i < sources.length; i++) { const s = sources[i]; if (dist[s] === UNSEEN) { dist[s] = 1; queue[tail++] = s; } }
  while (head < tail) {
    if ((head & (FLOOD_BATCH - 1)) === 0 && head > 0) onExpanded?.(FLOOD_BATCH);
    const u = queue[head++], du = dist[u] + 1;
    const k = reverse ? table.predecessorsMay(may, u, buf) : table.expandMay(may, u, buf);
    for (let i = 0; i < k; i++) {
      const v = buf[i];
      if (dist[v] !== UNSEEN) continue;
      if (reverse) { const o = v % NO; if (!geo.mayStand(may, (v - o) / NO, o)) continue; }
      if (cols && !(reverse ? cols.allows(v, u) : cols.allows(u, v))) continue;
      dist[v] = du; queue[tail++] = v;
    }
  }
  return tail;
}

/**
 * The column rule of the column bound (docs/planning.md): with gravity, a move from pose u to pose v is
 * left out when a body cell of u or v is a target cell with a foot cell of u or v above it in the same
 * column and only target cells between. The robot fills both poses' body cells for the whole move, so
 * nothing is placed there before the move ends, while the feet's voxels are there by then: the target
 * cell under the lowest voxel above the body cell would be placed under a voxel already there (plan
 * rule 5), or never, so no complete plan makes such a move.
 */
class Columns {
  /** Per cell: how many target cells run upwards from it, itself included (0 when it is none). */
  private readonly run: Uint16Array;
  private readonly feet = new Int32Array(4);
  private readonly bodies = new Int32Array(4);
  constructor(targetCells: readonly number[], private readonly geo: ReachTable, private readonly nxy: number, cells: number) {
    this.run = new Uint16Array(cells);
    const sorted = targetCells.slice().sort((a, b) => b - a); // top down, so the cell above is done first
    for (const c of sorted) this.run[c] = 1 + (c + nxy < cells ? this.run[c + nxy] : 0);
  }

  /** Whether the move from pose id u to pose id v passes the rule (reused buffers: this is per edge). */
  allows(u: number, v: number): boolean {
    const g = this.geo, feet = this.feet, bodies = this.bodies, ou = u % NO, ov = v % NO, bu = (u - ou) / NO, bv = (v - ov) / NO;
    feet[0] = bu; feet[1] = bu + g.front[ou]; feet[2] = bv; feet[3] = bv + g.front[ov];
    for (let i = 0; i < 4; i++) bodies[i] = feet[i] + g.normal[i < 2 ? ou : ov];
    for (let i = 0; i < 4; i++) {
      const x = bodies[i];
      if (this.run[x] === 0) continue;
      for (let j = 0; j < 4; j++) if (this.under(x, feet[j])) return false;
    }
    return true;
  }

  /**
   * Whether pose id q would place into cell c over its own body: a body cell of q is a target cell under
   * c in c's column, with only target cells from it up to c. No complete plan places so (the body cell,
   * empty while it stands there, or a target cell above it, would end up under a voxel: the column
   * rule's proof).
   */
  placesOver(q: number, c: number): boolean {
    const g = this.geo, o = q % NO, b = (q - o) / NO, n = g.normal[o];
    // The two body cells, without an array: this runs for every placing pose of every target cell.
    return this.under(b + n, c) || this.under(b + g.front[o] + n, c);
  }

  /** Whether cell c lies above body cell x in its column with only target cells from x up to c (c excluded). */
  private under(x: number, c: number): boolean {
    const d = c - x, run = this.run[x];
    return run > 0 && d > 0 && d % this.nxy === 0 && d / this.nxy <= run;
  }
}
