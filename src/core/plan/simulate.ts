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
import { DEFAULT_ROBOT } from '../robot/description.ts';
import { EMPTY, Occupancy, VOXEL } from '../robot/occupancy.ts';
import { HEADING, ORIENTS, type Pose } from '../robot/pose.ts';
import { MOVE_TYPES, MoveTable, ReachTable, idToPose, poseToId, type MotionType } from '../robot/primitives.ts';
import { PoseField, PoseSearch } from './astar.ts';
import { checkBuildability, fmtCells as fmt, type BuildProblem } from './buildability.ts';
import { lowerBound } from './bounds.ts';
import { ArgKind, DEFAULT_PITCH_MM, MotionLog, PLAN_FORMAT, PLAN_VERSION, type PlanHeader } from './planfile.ts';
import { sequenceOf, type SequenceName } from './sequence.ts';
import { manhattan, type BuildSpec } from './spec.ts';

// Imported constants as module locals: under tsx every read of an import is a getter call (profiled).
const VOX = VOXEL, EMP = EMPTY, NO = ORIENTS, HEAD = HEADING;

/** Face id of +z (lattice/faces.ts order +x -x +y -y +z -z). */
const UP_FACE = 4;

/**
 * Seconds for a motion type that no timing table names (the paper's Table II: about 10 s a motion).
 * The single-robot planner's defaults are the robot description's `durations_s` (robot/description.ts).
 */
export const DEFAULT_MOTION_S = 10;
/** Seconds per primitive; missing types take the robot description's duration. */
export type TimingTable = Partial<Record<MotionType, number>>;

export interface SimOptions {
  /** Build order (sequence.ts; default 'manhattan', algorithm 1). */
  sequence?: SequenceName;
  timing?: TimingTable;
  /** A* expansion limit per path (default 2 000 000). */
  maxExpansions?: number;
  /**
   * Within a layer, try the voxels whose pose to place from is farthest from the station first (the
   * robot retreats towards the way out instead of walling it up). Default: the sequence's own order,
   * and when that dead-ends the build is planned again with this on (reported as `farthest_first`).
   */
  farthestFirst?: boolean;
  /** Wall-clock budget in ms (default: none); when it runs out the result has status 'limit'. */
  maxMs?: number;
  /** Start pose; default: a pose on the seed that can pick from the first station. */
  start?: Pose;
  /** Wall-clock reader for the report's planning time (ms); default Date.now. */
  now?: () => number;
}

/** The paper's Table II columns plus path and bound figures. Times in seconds unless named. */
export interface SimReport {
  voxels: number;
  /** Voxels placed (less than `voxels` only when the status is not 'ok'). */
  placed: number;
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
  /** A* expansions only (walks to a station, returns to another pick pose); walks read off the pose fields count none. */
  expansions: number;
  deferrals: number;
  /** Placements that had to break the keep-reachable rule (see the loop in simulateSingle). */
  forced: number;
  /** True when the sequence's own order dead-ended and the plan was made farthest-first (SimOptions). */
  farthest_first: boolean;
  /** Returns to the station that needed A* (the station pose S could no longer be reached, after a forced placement). */
  return_searches: number;
  lower_bound_s: number;
  ratio_to_lower_bound: number;
  /** The column bound (bounds.ts, Bound.column_s; never below lower_bound_s) and the makespan over it. */
  lower_bound_column_s: number;
  ratio_to_column_bound: number;
  planning_ms: number;
  /** The build order used: the one asked for, or algorithm 1 when the stepped or pyramid order dead-ended (said so). */
  sequence: string;
}

export interface SimResult {
  /** 'limit': the time budget ran out; the motions so far are in `log` (the build is incomplete). */
  status: 'ok' | 'unbuildable' | 'limit';
  problems: BuildProblem[];
  /** The plan without its motions; `log` holds them (planDocOf / writePlanStream). */
  header: PlanHeader;
  log: MotionLog;
  report: SimReport;
}


/**
 * Plans and simulates the build with one robot. Runs the static buildability check first; an
 * unbuildable structure returns status 'unbuildable' with every offending cell, never throws for it.
 * Throws RangeError for malformed input (duplicate cells, a target cell on the seed, no station).
 */
export function simulateSingle(spec: BuildSpec, opts: SimOptions = {}): SimResult {
  const res = named(simulateOrdered(spec, opts));
  if ((opts.sequence !== 'stepped' && opts.sequence !== 'pyramid') || !deadEnded(res)) return res;
  // The stepped front can leave the last voxels by the seed where one robot cannot get at them (a thin
  // wall's top corner, say: its simulator window is one rank), and the pyramid's rings, risen from one
  // pad, the voxels beyond them: algorithm 1 then, said in the report.
  const again = simulateOrdered(spec, { ...opts, sequence: 'manhattan', maxMs: opts.maxMs === undefined ? undefined : Math.max(0, opts.maxMs - res.report.planning_ms) });
  again.report.planning_ms += res.report.planning_ms;
  again.report.sequence = `manhattan (the ${opts.sequence} order dead-ended)`;
  return again.status === 'ok' ? named(again) : res;
}

/** The plan file's stats name the build order and the lower bound, as the report does (a loaded plan says how it was made). */
function named(res: SimResult): SimResult {
  res.header.stats = { ...res.header.stats, lower_bound_s: res.report.lower_bound_s, sequence: res.report.sequence };
  return res;
}

/** Unbuildable for want of a reachable pose (a dead end of the order), not by the static rules. */
const deadEnded = (r: SimResult): boolean => r.status === 'unbuildable' && r.problems.some((p) => p.rule === 'unreachable' || p.rule === 'no-place-pose');

function simulateOrdered(spec: BuildSpec, opts: SimOptions): SimResult {
  const first = simulateOnce(spec, opts);
  if (!deadEnded(first) || opts.farthestFirst !== undefined) return first;
  const again = simulateOnce(spec, { ...opts, farthestFirst: true, maxMs: opts.maxMs === undefined ? undefined : Math.max(0, opts.maxMs - first.report.planning_ms) });
  again.report.planning_ms += first.report.planning_ms;
  return again.status === 'ok' ? again : first;
}

function simulateOnce(spec: BuildSpec, opts: SimOptions): SimResult {
  const now = opts.now ?? Date.now;
  const t0ms = now();
  if (spec.stations.length === 0) throw new RangeError('a build needs at least one station');
  const timing = (type: MotionType): number => opts.timing?.[type] ?? DEFAULT_ROBOT.durations_s[type] ?? DEFAULT_MOTION_S;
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
    voxels: spec.target.length, placed: 0, motion_types: 0, total_motions: 0, avg_motion_s: 0, build_time_min: 0, time_per_voxel_min: 0,
    makespan_s: 0, motions_by_type: {}, paths: 0, path_motions_mean: 0, path_motions_max: 0, expansions: 0, deferrals: 0, forced: 0, return_searches: 0, farthest_first: opts.farthestFirst ?? false,
    lower_bound_s: 0, ratio_to_lower_bound: 0, lower_bound_column_s: 0, ratio_to_column_bound: 0, planning_ms: 0, sequence: seqName,
  };
  const fail = (problems: BuildProblem[]): SimResult => {
    report.planning_ms = now() - t0ms;
    return { status: 'unbuildable', problems, header, log, report };
  };

  const stat = checkBuildability(spec);
  if (!stat.ok) return fail(stat.problems);
  const seqInput = { target: spec.target, seed: spec.seed, pickup: supplies[0], gravity: spec.gravity };
  const seq = sequenceOf(seqName, seqInput);
  if (seq.status !== 'ok') {
    const stuck = Array.from(seq.stuck, (t) => spec.target[t]);
    return fail([{ rule: 'unsupported', cells: stuck, message: `the build sequence cannot order ${stuck.length} cells (nothing built to start them from)` }]);
  }

  const table = new MoveTable(occ);
  const search = new PoseSearch(table);
  const geo = new ReachTable(occ);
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
    const o = id % NO;
    return ((id - o) / NO) * 36 + (o >> 2) * 6 + HEAD[o];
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

  const nxy = occ.nx * occ.ny;
  const tIdx = spec.target.map((c) => occ.index(c[0], c[1], c[2]));
  const pendingTarget = new Uint8Array(cells.length);
  for (const i of tIdx) pendingTarget[i] = 1;
  const placeable = (c: number, z: number): boolean => {
    if (cells[c] !== EMP) return false;
    if (spec.gravity && (cells[c + nxy] === VOX || pendingTarget[c - nxy] === 1)) return false;
    if (spec.gravity && z === 0) return true;
    return cells[c + 1] === VOX || cells[c - 1] === VOX || cells[c + occ.nx] === VOX || cells[c - occ.nx] === VOX ||
      cells[c + nxy] === VOX || cells[c - nxy] === VOX;
  };

  // The loop. The robot works from one pick pose S per station. Per voxel, standing at S with a part:
  // - the field: exact BFS distances from S to every pose reachable now (A), kept up to date per cell;
  // - candidates: deferred voxels first, then the sequence, within the current layer;
  // - a candidate c is safe when placing it cuts nothing off: after a tentative placement (the field
  //   updated to B), every pose of A that still stands must stay reachable, and every pending voxel near c
  //   (Chebyshev ≤ 3, where c can take away a pose to place from) that had a pose in A keeps one in B.
  //   A nearest-first order would otherwise wall the robot in, e.g. cover the cell over the first voxel
  //   next to the seed, the only way onto the structure. When no candidate is safe, the first placeable
  //   one is taken anyway and counted as forced; a rejected candidate's update is undone;
  // - walk to c along A's shortest path, place c, and walk back along a shortest path to S, read off a
  //   second field of distances towards S; B is then the next voxel's A.
  const field = new PoseField(table), home = new PoseField(table, true);
  const pending = Array.from(seq.order);
  const done = new Uint8Array(spec.target.length);
  const isDeferred = new Uint8Array(spec.target.length);
  const targetAt = new Int32Array(cells.length).fill(-1);
  tIdx.forEach((c, k) => { targetAt[c] = k; });
  let head = 0;
  const deferred: number[] = [];
  const candidates: number[] = [];
  const place: number[] = [];
  const nearby: number[] = [];
  const anyIn = (list: readonly number[]): boolean => { for (const id of list) if (field.has(id)) return true; return false; };
  const reached = (id: number): boolean => field.has(id), reachedBefore = (id: number): boolean => field.hadBefore(id);
  let backMoves = new Uint8Array(256), backPoses = new Int32Array(256);
  const logMoves = (moves: ArrayLike<number>, poses: ArrayLike<number>): void => {
    for (let i = 0; i < moves.length; i++) {
      const m = moves[i];
      log.push(0, typeIds[m], t, moveTime[m], ArgKind.Pose, poseArg(poses[i]));
      t += moveTime[m];
    }
    if (poses.length > 0) pose = poses[poses.length - 1];
    report.paths++; pathSum += moves.length;
    report.path_motions_max = Math.max(report.path_motions_max, moves.length);
  };
  /** Chebyshev radius around a placed cell within which a pose to place from can lose a body cell. */
  const R = 3;
  /** After a tentative placement of c: true when the field lost a pose other than those whose body cell is c. */
  const cutOff = (c: number): boolean => {
    for (let i = 0; i < field.changes; i++) {
      const id = field.changedAt(i);
      if (field.has(id) || !field.hadBefore(id)) continue;
      const o = id % NO, b = (id - o) / NO;
      if (b + geo.normal[o] !== c && b + geo.front[o] + geo.normal[o] !== c) return true;
    }
    return false;
  };
  let carrying = false;
  let stuck: number[] | null = null;
  let S = -1, station = -1;
  let outOfTime = false;
  for (let placedCount = 0; placedCount < pending.length; placedCount++) {
    report.placed = placedCount;
    if (opts.maxMs !== undefined && now() - t0ms > opts.maxMs) { outOfTime = true; break; }
    while (head < pending.length && done[pending[head]]) head++;
    const next = deferred.length > 0 ? deferred[0] : pending[head];
    // The station nearest the next voxel that the robot can reach (another station's seed may not be
    // joined to the structure yet).
    const byDistance = supplies.map((_, k) => k).sort((a, b) => manhattan(supplies[a], spec.target[next]) - manhattan(supplies[b], spec.target[next]) || a - b);
    let s = byDistance[0];
    if (s !== station || pose !== S) {
      let reached = false;
      for (const k of byDistance) {
        if (k === station && pose === S) { s = k; reached = true; break; }
        const pickGoals: number[] = [];
        geo.posesReaching(cells, supplyIdx[k], pickGoals);
        if (pickGoals.includes(pose) || walk(supplyIdx[k], pickGoals)) { s = k; reached = true; break; }
      }
      if (!reached) { stuck = remainingOf(pending, done); break; }
      S = pose; station = s;
    }
    if (!carrying) {
      log.push(0, pickType, t, timing('pick'), ArgKind.Station, s);
      t += timing('pick'); carrying = true;
    }
    if (field.start !== S) { field.reset(cells, S); home.reset(cells, S); }
    // Candidates: the deferred, then the sequence, all in the layer of the first; listed as far as
    // they are tried (a layer of a large cube has thousands, and the first is nearly always taken).
    candidates.length = 0;
    const layerNow = seq.layer[next];
    for (const d of deferred) candidates.push(d);
    let scan = head;
    const more = (): boolean => {
      for (; scan < pending.length; scan++) {
        const tgt = pending[scan];
        if (seq.layer[tgt] !== layerNow) { scan = pending.length; break; }
        if (!done[tgt] && !isDeferred[tgt]) { candidates.push(tgt); scan++; return true; }
      }
      return false;
    };
    if (opts.farthestFirst) {
      while (more());
      const far = new Map<number, number>();
      for (const tgt of candidates) { geo.posesReaching(cells, tIdx[tgt], place); const p = field.nearest(place); far.set(tgt, p < 0 ? -1 : field.distance(p)); }
      candidates.sort((a, b) => far.get(b)! - far.get(a)!);
    }
    let chosen = -1, forced = -1, weak = -1;
    let guarded: number[] | null = null;
    for (let ci = 0; ci < candidates.length || more(); ci++) {
      const tgt = candidates[ci];
      const c = tIdx[tgt];
      if (!placeable(c, spec.target[tgt][2])) continue;
      geo.posesReaching(cells, c, place);
      if (!anyIn(place)) continue;
      if (forced < 0) forced = tgt;
      // Pending voxels near c that have a reachable pose to place from now.
      nearby.length = 0;
      const cx = c % occ.nx, cy = Math.floor(c / occ.nx) % occ.ny, cz = Math.floor(c / nxy);
      for (let dz = -R; dz <= R; dz++) for (let dy = -R; dy <= R; dy++) for (let dx = -R; dx <= R; dx++) {
        const x = cx + dx, y = cy + dy, z = cz + dz;
        if (x < 0 || y < 0 || z < 0 || x >= occ.nx || y >= occ.ny || z >= occ.nz) continue;
        const r = targetAt[c + dx + occ.nx * dy + nxy * dz];
        if (r < 0 || r === tgt || done[r] || seq.layer[r] !== layerNow) continue;
        if (geo.someReaching(cells, tIdx[r], reached)) nearby.push(r);
      }
      cells[c] = VOX;
      field.update(cells, c, EMP);
      let safe = anyIn(place);
      const uncut = !cutOff(c);
      for (let k = 0; k < nearby.length && safe; k++) safe = geo.someReaching(cells, tIdx[nearby[k]], reached);
      // Some poses were cut off (a nook, say): still fine if no pending voxel of the layer loses its
      // last reachable pose to place from. Checked over the whole layer, so only when needed.
      if (safe && !uncut && weak < 0) {
        if (!guarded) {
          cells[c] = EMP;
          guarded = [];
          while (more());
          for (const r of candidates) if (geo.someReaching(cells, tIdx[r], reachedBefore)) guarded.push(r);
          cells[c] = VOX;
        }
        let keeps = true;
        for (const r of guarded) {
          if (r === tgt) continue;
          if (!geo.someReaching(cells, tIdx[r], reached)) { keeps = false; break; }
        }
        if (keeps) weak = tgt;
      }
      if (safe && uncut) { chosen = tgt; break; }
      cells[c] = EMP;
      field.undo();
    }
    if (chosen < 0 && weak >= 0) chosen = weak;
    if (chosen < 0) { chosen = forced; if (chosen >= 0) report.forced++; }
    if (chosen < 0) { stuck = remainingOf(pending, done); break; }
    if (chosen !== next) report.deferrals++;
    for (const tgt of candidates) {
      if (tgt === chosen) break;
      if (!isDeferred[tgt]) { isDeferred[tgt] = 1; deferred.push(tgt); }
    }
    if (isDeferred[chosen]) { isDeferred[chosen] = 0; deferred.splice(deferred.indexOf(chosen), 1); }
    const c = tIdx[chosen];
    if (cells[c] !== VOX) { cells[c] = VOX; field.update(cells, c, EMP); }
    home.update(cells, c, EMP);
    // The way out, on the structure before the placement (A); prefer a pose to place from that can
    // still get back to S after the placement.
    cells[c] = EMP;
    geo.posesReaching(cells, c, place);
    const both = place.filter((id) => field.hadBefore(id) && home.has(id));
    const out = field.path(cells, field.nearest(both.length ? both : place, true), true);
    cells[c] = VOX;
    if (out.moves.length > 0) logMoves(out.moves, out.poses);
    log.push(0, placeType, t, timing('place'), ArgKind.Cell, c);
    t += timing('place'); carrying = false;
    pendingTarget[c] = 0; done[chosen] = 1;
    if (placedCount === pending.length - 1) break;
    // The way back: down the distances to S as the structure now stands.
    if (home.has(pose)) {
      const d = home.distance(pose);
      if (d > backMoves.length) { backMoves = new Uint8Array(2 * d); backPoses = new Int32Array(2 * d); }
      const n = home.descend(cells, pose, backMoves, backPoses);
      logMoves(backMoves.subarray(0, n), backPoses.subarray(0, n));
    } else {
      // S cannot be reached from here any more (a forced placement): A* to another pose that can pick.
      report.return_searches++;
      const pickGoals: number[] = [];
      geo.posesReaching(cells, supplyIdx[station], pickGoals);
      if (!walk(supplyIdx[station], pickGoals)) { stuck = remainingOf(pending, done); break; }
      S = pose;
    }
  }
  if (outOfTime) {
    report.path_motions_mean = report.paths ? pathSum / report.paths : 0;
    report.planning_ms = now() - t0ms;
    header.stats = { makespan_s: t, motions: log.length };
    return { status: 'limit', problems: [], header, log, report };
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
  report.placed = spec.target.length;

  // Report.
  const bound = lowerBound({
    target: spec.target, seed: spec.seed, supplies, gravity: spec.gravity, robots: 1, starts: [startPose],
    moveS: Math.min(...moveTime), pickS: timing('pick'), placeS: timing('place'),
  });
  Object.assign(report, tableII(log, spec.target.length, bound.bound_s), {
    path_motions_mean: report.paths ? pathSum / report.paths : 0,
    lower_bound_column_s: bound.column_s, ratio_to_column_bound: bound.column_s > 0 ? t / bound.column_s : 1,
  });
  const n = log.length;
  header.stats = { makespan_s: t, motions: n };
  report.planning_ms = now() - t0ms;
  return { status: 'ok', problems: [], header, log, report };
}

/** The paper's Table II columns of a plan's motions, plus the lower bound ratio (times in seconds). */
export interface TableII {
  voxels: number; motion_types: number; total_motions: number; avg_motion_s: number;
  build_time_min: number; time_per_voxel_min: number; makespan_s: number; motions_by_type: Record<string, number>;
  lower_bound_s: number; ratio_to_lower_bound: number;
}

/**
 * Table II of a packed plan: build time is the makespan (last motion's end), the average motion time
 * is over the motions' own durations (waits excluded), so it also fits multi-robot plans.
 */
export function tableII(log: MotionLog, voxels: number, lowerBoundS: number): TableII {
  const n = log.length;
  const byType: Record<string, number> = {};
  let busy = 0, makespan = 0;
  for (let i = 0; i < n; i++) {
    const name = log.types[log.type[i]];
    byType[name] = (byType[name] ?? 0) + 1;
    busy += log.dur[i];
    makespan = Math.max(makespan, log.t1(i));
  }
  return {
    voxels, motion_types: Object.keys(byType).length, total_motions: n, avg_motion_s: n ? busy / n : 0,
    build_time_min: makespan / 60, time_per_voxel_min: voxels ? makespan / 60 / voxels : 0, makespan_s: makespan,
    motions_by_type: byType, lower_bound_s: lowerBoundS, ratio_to_lower_bound: lowerBoundS > 0 ? makespan / lowerBoundS : 1,
  };
}

/** Target indices not yet done, in sequence order. */
function remainingOf(pending: readonly number[], done: Uint8Array): number[] {
  return pending.filter((t) => !done[t]);
}

