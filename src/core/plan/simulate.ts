/**
 * Single-robot build simulation: for every voxel of the build sequence the robot walks to a station,
 * picks a part, walks to a pose from which the voxel can be placed, and places it. Paths are A* over
 * poses on the structure as it stands at that moment. The result is a plan (contracts/plan.md) with
 * packed, timed motions and a report with the columns of the paper's Table II.
 *
 * Adaptation of the sequences: the order from sequence.ts is a priority list. When its next voxel
 * cannot be placed yet (no pose to place it from exists, or the robot cannot reach one), the voxel is
 * deferred and the next one tried; deferred voxels are retried first after every placement. A voxel is
 * never placed over a target cell still waiting below it. The report counts deferrals. When no
 * remaining voxel can be placed, the build is unbuildable and those cells are named.
 */
import { FACE_DIR } from '../lattice/faces.ts';
import { EMPTY, Occupancy, VOXEL } from '../robot/occupancy.ts';
import { HEADING, ORIENTS, localToWorld, type Pose } from '../robot/pose.ts';
import { MOVE_TYPES, MoveTable, REACH, idToPose, poseToId, type MotionType } from '../robot/primitives.ts';
import { PoseFlood, PoseSearch } from './astar.ts';
import { checkBuildability, fmtCells as fmt, type BuildProblem } from './buildability.ts';
import { lowerBound } from './bounds.ts';
import { ArgKind, DEFAULT_PITCH_MM, MotionLog, PLAN_FORMAT, PLAN_VERSION, type PlanHeader } from './planfile.ts';
import { sequenceManhattan, sequenceRanks } from './sequence.ts';
import { manhattan, type BuildSpec } from './spec.ts';

// Imported constants as module locals: under tsx every read of an import is a getter call (profiled).
const VOX = VOXEL, EMP = EMPTY, NO = ORIENTS, NR = REACH.length;

/** Face id of +z (lattice/faces.ts order +x -x +y -y +z -z). */
const UP_FACE = 4;

/** Seconds per motion when the timing table does not say (the paper's Table II: about 10 s). */
export const DEFAULT_MOTION_S = 10;
/** Seconds per primitive; missing types take DEFAULT_MOTION_S. */
export type TimingTable = Partial<Record<MotionType, number>>;

export interface SimOptions {
  sequence?: 'manhattan' | 'rank';
  timing?: TimingTable;
  /** A* expansion limit per path (default 2 000 000). */
  maxExpansions?: number;
  /** Start pose; default: a pose on the seed that can pick from the first station. */
  start?: Pose;
  /** Wall-clock reader for the report's planning time (ms); default Date.now. */
  now?: () => number;
}

/** The paper's Table II columns plus path and bound figures. Times in seconds unless named. */
export interface SimReport {
  voxels: number;
  motion_types: number;
  total_motions: number;
  avg_motion_s: number;
  build_time_min: number;
  time_per_voxel_min: number;
  makespan_s: number;
  motions_by_type: Record<string, number>;
  paths: number;
  path_motions_mean: number;
  path_motions_max: number;
  expansions: number;
  deferrals: number;
  /** Placements that had to break the keep-reachable rule (see the loop in simulateSingle). */
  forced: number;
  lower_bound_s: number;
  ratio_to_lower_bound: number;
  planning_ms: number;
  sequence: string;
}

export interface SimResult {
  status: 'ok' | 'unbuildable';
  problems: BuildProblem[];
  /** The plan without its motions; `log` holds them (planDocOf / writePlanStream). */
  header: PlanHeader;
  log: MotionLog;
  report: SimReport;
}

/**
 * Where a pose can stand and act, compiled for one occupancy box: for each orientation the index
 * deltas of the front voxel and both body cells, and for each (orientation, reach cell) the delta from
 * the reach cell back to the back voxel.
 */
class PoseGeometry {
  readonly front = new Int32Array(ORIENTS);
  readonly normal = new Int32Array(ORIENTS);
  readonly reachToBack = new Int32Array(ORIENTS * REACH.length);
  constructor(occ: Occupancy) {
    const nx = occ.nx, nxy = occ.nx * occ.ny;
    const d = (v: readonly number[]) => v[0] + nx * v[1] + nxy * v[2];
    for (let o = 0; o < ORIENTS; o++) {
      const h = HEADING[o], n = o >> 2;
      this.front[o] = d([FACE_DIR[3 * h], FACE_DIR[3 * h + 1], FACE_DIR[3 * h + 2]]);
      this.normal[o] = d([FACE_DIR[3 * n], FACE_DIR[3 * n + 1], FACE_DIR[3 * n + 2]]);
      REACH.forEach((r, k) => { this.reachToBack[o * REACH.length + k] = -d(localToWorld(o, r.cell[0], r.cell[1], r.cell[2])); });
    }
  }

  /** True when pose (back cell index, orient) stands on `cells`: both voxels there, both faces exposed. */
  stands(cells: Uint8Array, back: number, o: number): boolean {
    const f = back + this.front[o], n = this.normal[o];
    return cells[back] === VOX && cells[f] === VOX && cells[back + n] === EMP && cells[f + n] === EMP;
  }

  /** Pose ids standing on `cells` that can reach cell index `c`, appended to `out`; returns the count. */
  posesReaching(cells: Uint8Array, c: number, out: number[]): number {
    out.length = 0;
    for (let o = 0; o < NO; o++) for (let k = 0; k < NR; k++) {
      const back = c + this.reachToBack[o * NR + k];
      if (back >= 0 && back < cells.length && this.stands(cells, back, o)) out.push(back * NO + o);
    }
    return out.length;
  }
}

/**
 * Plans and simulates the build with one robot. Runs the static buildability check first; an
 * unbuildable structure returns status 'unbuildable' with every offending cell, never throws for it.
 * Throws RangeError for malformed input (duplicate cells, a target cell on the seed, no station).
 */
export function simulateSingle(spec: BuildSpec, opts: SimOptions = {}): SimResult {
  const now = opts.now ?? Date.now;
  const t0ms = now();
  if (spec.stations.length === 0) throw new RangeError('a build needs at least one station');
  const timing = (type: MotionType): number => opts.timing?.[type] ?? DEFAULT_MOTION_S;
  const supplies = spec.stations.map((s) => s.supply);
  const occ = Occupancy.around(spec.seed, { gravity: spec.gravity, blocked: supplies, include: spec.target });
  const cells = occ.cells;
  const log = new MotionLog({ ox: occ.ox, oy: occ.oy, oz: occ.oz, nx: occ.nx, ny: occ.ny, nz: occ.nz }, 4096);
  const header: PlanHeader = {
    format: PLAN_FORMAT, version: PLAN_VERSION, pitch_mm: spec.pitch_mm ?? DEFAULT_PITCH_MM, gravity: spec.gravity,
    seed: spec.seed, target: spec.target, stations: spec.stations, robots: [], stats: { makespan_s: 0, motions: 0 },
  };
  const seqName = opts.sequence ?? 'manhattan';
  const report: SimReport = {
    voxels: spec.target.length, motion_types: 0, total_motions: 0, avg_motion_s: 0, build_time_min: 0, time_per_voxel_min: 0,
    makespan_s: 0, motions_by_type: {}, paths: 0, path_motions_mean: 0, path_motions_max: 0, expansions: 0, deferrals: 0, forced: 0,
    lower_bound_s: 0, ratio_to_lower_bound: 0, planning_ms: 0, sequence: seqName,
  };
  const fail = (problems: BuildProblem[]): SimResult => {
    report.planning_ms = now() - t0ms;
    return { status: 'unbuildable', problems, header, log, report };
  };

  const stat = checkBuildability(spec);
  if (!stat.ok) return fail(stat.problems);
  const seqInput = { target: spec.target, seed: spec.seed, pickup: supplies[0], gravity: spec.gravity };
  const seq = seqName === 'rank' ? sequenceRanks(seqInput) : sequenceManhattan(seqInput);
  if (seq.status !== 'ok') {
    const stuck = Array.from(seq.stuck, (t) => spec.target[t]);
    return fail([{ rule: 'unsupported', cells: stuck, message: `the build sequence cannot order ${stuck.length} cells (nothing built to start them from)` }]);
  }

  const table = new MoveTable(occ);
  const search = new PoseSearch(table);
  const geo = new PoseGeometry(occ);
  const supplyIdx = supplies.map((s) => occ.index(s[0], s[1], s[2]));
  const goals: number[] = [];

  // Start pose: given, or a seed pose that can pick from the first station, or any seed pose; upright
  // (gripping +z faces) first, since a robot on the side of a one-voxel-high row can never turn.
  let pose = -1;
  const upright = (id: number): boolean => (id % ORIENTS) >> 2 === UP_FACE;
  if (opts.start) pose = poseToId(occ, opts.start);
  else {
    geo.posesReaching(cells, supplyIdx[0], goals);
    for (const c of spec.seed) for (let o = 0; o < ORIENTS; o++) {
      const b = occ.index(c[0], c[1], c[2]);
      if (geo.stands(cells, b, o)) goals.push(b * ORIENTS + o);
    }
    pose = goals.find(upright) ?? goals[0] ?? -1;
  }
  if (pose < 0 || !geo.stands(cells, Math.floor(pose / ORIENTS), pose % ORIENTS)) {
    return fail([{ rule: 'no-place-pose', cells: spec.seed.slice(), message: 'the robot has no pose to stand on the seed (it needs two face-adjacent seed voxels with a free face)' }]);
  }
  const startPose = idToPose(occ, pose);
  header.robots = [{ id: 'R1', start: startPose }];

  const poseArg = (id: number): number => {
    const o = id % ORIENTS;
    return ((id - o) / ORIENTS) * 36 + (o >> 2) * 6 + HEADING[o];
  };
  const typeIds = MOVE_TYPES.map((t) => log.typeId(t));
  const pickType = log.typeId('pick'), placeType = log.typeId('place');
  const moveTime = MOVE_TYPES.map((t) => timing(t));
  let t = 0, pathSum = 0;
  const walk = (goalCell: number, list: number[]): boolean => {
    const r = search.search({ cells, start: pose, goals: list, goalCell, maxExpansions: opts.maxExpansions });
    report.expansions += r.expansions;
    if (r.status !== 'found') return false;
    for (let i = 0; i < r.moves.length; i++) {
      const m = r.moves[i];
      log.push(0, typeIds[m], t, moveTime[m], ArgKind.Pose, poseArg(r.poses[i]));
      t += moveTime[m];
    }
    pose = r.goal === -1 ? pose : r.goal;
    report.paths++; pathSum += r.moves.length;
    report.path_motions_max = Math.max(report.path_motions_max, r.moves.length);
    return true;
  };
  const reaches = (c: number): boolean => {
    const o = pose % ORIENTS, b = (pose - o) / ORIENTS;
    for (let k = 0; k < REACH.length; k++) if (b === c + geo.reachToBack[o * REACH.length + k]) return true;
    return false;
  };

  const nxy = occ.nx * occ.ny;
  const tIdx = spec.target.map((c) => occ.index(c[0], c[1], c[2]));
  const pendingTarget = new Uint8Array(cells.length);
  for (const i of tIdx) pendingTarget[i] = 1;
  const placeable = (c: number, z: number): boolean => {
    if (cells[c] !== EMPTY) return false;
    if (spec.gravity && (cells[c + nxy] === VOXEL || pendingTarget[c - nxy] === 1)) return false;
    if (spec.gravity && z === 0) return true;
    return cells[c + 1] === VOXEL || cells[c - 1] === VOXEL || cells[c + occ.nx] === VOXEL || cells[c - occ.nx] === VOXEL ||
      cells[c + nxy] === VOXEL || cells[c - nxy] === VOXEL;
  };

  // The loop. Per placement: walk to the station and pick; flood the poses reachable from there (A);
  // take the first candidate (deferred ones first, then the sequence) that can be placed now from a
  // pose in A and whose placement keeps every pending voxel of the layer that had a reachable pose still
  // reachable (flood B after a tentative placement): a nearest-first order would otherwise wall the
  // robot in, e.g. cover the cell over the first voxel next to the seed, the only way onto the structure.
  // When every candidate breaks that rule, the first placeable one is taken anyway ("forced").
  const floodA = new PoseFlood(table), floodB = new PoseFlood(table);
  const pending = Array.from(seq.order);
  const done = new Uint8Array(spec.target.length);
  let head = 0;
  const deferred: number[] = [];
  const candidates: number[] = [];
  const place: number[] = [];
  const anyIn = (list: readonly number[], f: PoseFlood): boolean => { for (const id of list) if (f.has(id)) return true; return false; };
  let carrying = false;
  let stuck: number[] | null = null;
  for (let placedCount = 0; placedCount < pending.length; placedCount++) {
    while (head < pending.length && done[pending[head]]) head++;
    const next = deferred.length > 0 ? deferred[0] : pending[head];
    let s = 0;
    for (let k = 1; k < supplies.length; k++) if (manhattan(supplies[k], spec.target[next]) < manhattan(supplies[s], spec.target[next])) s = k;
    if (!carrying) {
      if (!reaches(supplyIdx[s])) {
        const pickGoals: number[] = [];
        geo.posesReaching(cells, supplyIdx[s], pickGoals);
        if (!walk(supplyIdx[s], pickGoals)) { stuck = remainingOf(pending, done); break; }
      }
      log.push(0, pickType, t, timing('pick'), ArgKind.Station, s);
      t += timing('pick'); carrying = true;
    }
    floodA.flood(cells, pose);
    // Candidates in priority order; the layer's pending voxels reachable now must stay reachable.
    candidates.length = 0;
    for (const d of deferred) candidates.push(d);
    for (let k = head; k < pending.length && candidates.length < deferred.length + pending.length; k++) if (!done[pending[k]] && !deferred.includes(pending[k])) candidates.push(pending[k]);
    const layerNow = seq.layer[candidates[0]];
    const guarded: number[] = [];
    for (const tgt of candidates) {
      if (seq.layer[tgt] !== layerNow) break;
      geo.posesReaching(cells, tIdx[tgt], place);
      if (anyIn(place, floodA)) guarded.push(tgt);
    }
    let chosen = -1, forced = -1;
    for (const tgt of candidates) {
      const c = tIdx[tgt];
      if (!placeable(c, spec.target[tgt][2])) continue;
      geo.posesReaching(cells, c, place);
      if (!anyIn(place, floodA)) continue;
      if (forced < 0) forced = tgt;
      cells[c] = VOXEL;
      floodB.flood(cells, pose);
      let safe = true;
      for (const r of guarded) {
        if (r === tgt) continue;
        geo.posesReaching(cells, tIdx[r], goals);
        if (!anyIn(goals, floodB)) { safe = false; break; }
      }
      cells[c] = EMPTY;
      if (safe) { chosen = tgt; break; }
      if (seq.layer[tgt] !== layerNow) break;
    }
    if (chosen < 0) { chosen = forced; if (chosen >= 0) report.forced++; }
    if (chosen < 0) { stuck = remainingOf(pending, done); break; }
    if (chosen !== next) report.deferrals++;
    for (const tgt of candidates) { if (tgt === chosen) break; if (!deferred.includes(tgt)) deferred.push(tgt); }
    const di = deferred.indexOf(chosen);
    if (di >= 0) deferred.splice(di, 1);
    const c = tIdx[chosen];
    geo.posesReaching(cells, c, place);
    const reachableGoals = place.filter((id) => floodA.has(id));
    if (!reaches(c) && !walk(c, reachableGoals)) { stuck = remainingOf(pending, done); break; }
    log.push(0, placeType, t, timing('place'), ArgKind.Cell, c);
    t += timing('place'); carrying = false;
    cells[c] = VOXEL; pendingTarget[c] = 0; done[chosen] = 1;
  }
  if (stuck) {
    const cellsOf = stuck.map((k) => spec.target[k]);
    const noPose = cellsOf.filter((_, k) => geo.posesReaching(cells, tIdx[stuck![k]], goals) === 0);
    const problems: BuildProblem[] = [];
    if (noPose.length) problems.push({ rule: 'no-place-pose', cells: noPose, message: `${noPose.length} cells have no pose to place them from once the rest is built: ${fmt(noPose)}` });
    const rest = cellsOf.filter((c) => !noPose.includes(c));
    if (rest.length) problems.push({ rule: 'unreachable', cells: rest, message: `the robot cannot reach a pose to place ${rest.length} cells: ${fmt(rest)}` });
    return fail(problems);
  }
  if (carrying) throw new Error('internal: the robot ends carrying a voxel');

  // Report.
  const n = log.length;
  const byType: Record<string, number> = {};
  for (let i = 0; i < n; i++) { const name = log.types[log.type[i]]; byType[name] = (byType[name] ?? 0) + 1; }
  const bound = lowerBound({
    target: spec.target, supplies, robots: 1,
    moveS: Math.min(...moveTime), pickS: timing('pick'), placeS: timing('place'),
  });
  Object.assign(report, {
    motion_types: Object.keys(byType).length, total_motions: n, avg_motion_s: n ? t / n : 0,
    build_time_min: t / 60, time_per_voxel_min: spec.target.length ? t / 60 / spec.target.length : 0, makespan_s: t,
    motions_by_type: byType, path_motions_mean: report.paths ? pathSum / report.paths : 0,
    lower_bound_s: bound.bound_s, ratio_to_lower_bound: bound.bound_s > 0 ? t / bound.bound_s : 1,
  });
  header.stats = { makespan_s: t, motions: n };
  report.planning_ms = now() - t0ms;
  return { status: 'ok', problems: [], header, log, report };
}

/** Target indices not yet done, in sequence order. */
function remainingOf(pending: readonly number[], done: Uint8Array): number[] {
  return pending.filter((t) => !done[t]);
}

