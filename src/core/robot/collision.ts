import { type RobotDescription } from './description.ts';
import { EMPTY, type Occupancy } from './occupancy.ts';
import { localToWorld, poseOrient, type Pose } from './pose.ts';
import { PRIMITIVES, REACH, type LocalCell, type MotionType } from './primitives.ts';
import { compileMotion, Q_BA, Q_FA, Q_YAW, Sampler, type MotionOptions, type Program } from './trajectory.ts';

/**
 * Collision check of a primitive's trajectory against the lattice: which cells the legs and the carried
 * voxel pass through, in the pose's local frame, and whether a world lets them.
 *
 * The legs are modelled as segments (sole → ankle → knee → hip for each leg) that must keep `margin_mm`
 * from every cell they may not enter; the carried voxel by its centre (its cube is not swept: see
 * docs/robot.md). Each sole's last margin is skipped, since a foot touches the face it grips.
 */

/** Time samples per phase and the spacing of points along a segment (mm) used for sweeping. */
export const SWEEP_SAMPLES_PER_PHASE = 48;
export const SWEEP_STEP_MM = 3;

/** Local cells a primitive's trajectory passes through, as sorted lists of [a, b, c]. */
export interface Sweep {
  /** Cells entered by a leg segment or the hip (within the margin). */
  readonly legs: readonly LocalCell[];
  /** Cells entered by the carried voxel's centre while it is on the mount. */
  readonly voxel: readonly LocalCell[];
}

const key = (a: number, b: number, c: number) => `${a},${b},${c}`;

// Swept cells are packed as integers while sampling (no string per point): each local coordinate in
// [-PACK_OFF, PACK_OFF) (primitives reach at most 4 cells from the back voxel).
const PACK_OFF = 16, PACK_N = 2 * PACK_OFF;
const pack = (a: number, b: number, c: number) => ((a + PACK_OFF) * PACK_N + (b + PACK_OFF)) * PACK_N + (c + PACK_OFF);
const unpack = (k: number): LocalCell => [Math.floor(k / (PACK_N * PACK_N)) - PACK_OFF, (Math.floor(k / PACK_N) % PACK_N) - PACK_OFF, (k % PACK_N) - PACK_OFF];

/** Adds to `into` every cell within `m` (pitch units) of the point (a, b, c) (pitch units). */
function addCells(into: Set<number>, a: number, b: number, c: number, m: number): void {
  const lim = 0.5 - m;
  const ia = Math.round(a), ib = Math.round(b), ic = Math.round(c);
  const fa = a - ia, fb = b - ib, fc = c - ic;
  const a0 = fa < -lim ? ia - 1 : ia, a1 = fa > lim ? ia + 1 : ia;
  const b0 = fb < -lim ? ib - 1 : ib, b1 = fb > lim ? ib + 1 : ib;
  const c0 = fc < -lim ? ic - 1 : ic, c1 = fc > lim ? ic + 1 : ic;
  for (let x = a0; x <= a1; x++) for (let y = b0; y <= b1; y++) for (let z = c0; z <= c1; z++) into.add(pack(x, y, z));
}

/**
 * Sweeps a compiled program: samples it SWEEP_SAMPLES_PER_PHASE times per phase and records the local cells
 * its segments and carried voxel enter. Throws when the trajectory is unreachable (see Sampler).
 */
export function sweepProgram(d: RobotDescription, prog: Program, sampler = new Sampler(d)): Sweep {
  const P = d.pitch_mm, m = d.margin_mm / P, step = SWEEP_STEP_MM;
  const legs = new Set<number>(), voxel = new Set<number>();
  const angles = new Float64Array(9);
  const pts = sampler.points, st = sampler.state;
  // Segments as point-index pairs into `points` (pairs of a, c): sole→ankle, ankle→knee, knee→hip per leg.
  const SEGS = [0, 1, 1, 2, 2, 3, 6, 5, 5, 4, 4, 3];
  const n = SWEEP_SAMPLES_PER_PHASE * prog.phases.length;
  for (let i = 0; i <= n; i++) {
    const ph = sampler.evaluate(prog, (prog.duration_s * i) / n);
    if (!sampler.servoAngles(angles, 0)) throw new Error(`${prog.type}: ${sampler.failure}`);
    const yaw = st[Q_YAW] * Math.PI / 180, cy = Math.cos(yaw), sy = Math.sin(yaw);
    const pivotA = st[prog.pivot === 0 ? Q_BA : Q_FA];
    const put = (set: Set<number>, a: number, c: number) => {
      const r = a - pivotA;
      addCells(set, (pivotA + r * cy) / P, (r * sy) / P, c / P, m);
    };
    for (let s = 0; s < SEGS.length; s += 2) {
      const p = SEGS[s] * 2, q = SEGS[s + 1] * 2;
      const len = Math.hypot(pts[q] - pts[p], pts[q + 1] - pts[p + 1]);
      // A sole (points 0 and 6) is where the foot touches its face: stop short of it by the margin.
      const skip = s === 0 || s === 6 ? (d.margin_mm + 0.5) / Math.max(len, 1e-9) : 0;
      const k = Math.max(1, Math.ceil(len / step));
      for (let j = 0; j <= k; j++) {
        const t = skip + (1 - skip) * (j / k);
        put(legs, pts[p] + (pts[q] - pts[p]) * t, pts[p + 1] + (pts[q + 1] - pts[p + 1]) * t);
      }
    }
    if (prog.phases[ph].carried) put(voxel, pts[14], pts[15]);
  }
  const sorted = (s: Set<number>) => [...s].sort((x, y) => x - y).map(unpack);
  return { legs: sorted(legs), voxel: sorted(voxel) };
}

/**
 * The local cells a primitive may sweep: the body cells of its start pose, the table's empty cells and
 * new body cells; for pick/place also the reach cell and, on plane, the cell above it (the voxel is
 * lowered in from there). The carried voxel may also enter the reach cell itself.
 */
export function allowedCells(type: MotionType, opts: MotionOptions = {}): { legs: Set<string>; voxel: Set<string> } {
  const spec = PRIMITIVES[type];
  const legs = new Set<string>([key(0, 0, 1), key(1, 0, 1)]);
  for (const c of spec.empty) legs.add(key(c[0], c[1], c[2]));
  for (const f of [spec.back, spec.front]) if (f) legs.add(key(f.cell[0] + f.normal[0], f.cell[1] + f.normal[1], f.cell[2] + f.normal[2]));
  const voxel = new Set(legs);
  if (spec.kind === 'pick' || spec.kind === 'place') {
    for (const c of reachApproach(opts.reach ?? 0)) legs.add(key(c[0], c[1], c[2]));
    const t = REACH[opts.reach ?? 0].cell;
    for (const s of legs) voxel.add(s);
    voxel.add(key(t[0], t[1], t[2]));
  }
  return { legs, voxel };
}

/**
 * The local cells a pick/place from reach cell `reach` sweeps with its legs besides the body cells:
 * REACH[reach].clear, and for a side cell above plane the cell itself: the front ankle, pushing the voxel
 * in along the diagonal, passes the cell's inner vertical edge (docs/robot.md: a known limitation, which makes
 * a pick from such a supply cell collide).
 */
export function reachApproach(reach: number): LocalCell[] {
  const r = REACH[reach];
  return r.plane === 'above' && r.side !== 'ahead' ? [r.cell, ...r.clear] : r.clear.slice();
}

const sweepCache = new WeakMap<RobotDescription, Map<string, Sweep>>();

/** The sweep of a primitive for a robot, computed once per description and options. */
export function motionSweep(d: RobotDescription, type: MotionType, opts: MotionOptions = {}): Sweep {
  let m = sweepCache.get(d);
  if (!m) { m = new Map(); sweepCache.set(d, m); }
  const k = `${type}/${opts.reach ?? 0}/${opts.foot ?? 'front'}/${opts.carrying === true}`;
  let s = m.get(k);
  if (!s) { s = sweepProgram(d, compileMotion(d, type, opts)); m.set(k, s); }
  return s;
}

/**
 * Checks a primitive from a standing pose against a world: every cell its legs or carried voxel sweep
 * must be EMPTY (a pick may take the voxel out of its supply cell, a place put it into its reach cell).
 * Returns null when clear, else one line naming the first blocked world cell. Throws when the pose is
 * not flat.
 */
export function motionCollision(d: RobotDescription, world: Occupancy, pose: Pose, type: MotionType, opts: MotionOptions = {}): string | null {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') throw new Error(`not a standing pose: ${orient}`);
  const sweep = motionSweep(d, type, opts);
  const [x, y, z] = pose.back.cell;
  const w: [number, number, number] = [0, 0, 0];
  const t = type === 'pick' || type === 'place' ? REACH[opts.reach ?? 0].cell : null;
  for (const [what, cells] of [['a leg', sweep.legs], ['the carried voxel', sweep.voxel]] as const) {
    for (const c of cells) {
      if (what !== 'a leg' && t && c[0] === t[0] && c[1] === t[1] && c[2] === t[2]) continue;
      localToWorld(orient, c[0], c[1], c[2], w);
      const cx = x + w[0], cy = y + w[1], cz = z + w[2];
      if (world.get(cx, cy, cz) !== EMPTY) return `${type}: ${what} would pass through cell [${cx},${cy},${cz}], which is not empty`;
    }
  }
  return null;
}
