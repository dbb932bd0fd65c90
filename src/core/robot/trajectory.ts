import type { Vec3 } from '../lattice/faces.ts';
import { type RobotDescription, SERVO_COUNT, S_BACK_KEY, S_FRONT_KEY, S_MOUNT_KEY, parseRobot } from './description.ts';
import { IK_KNEE_X, IK_KNEE_Y, IK_SIZE, IK_THETA1, IkStatus, ikStatusMessage, solveLeg } from './kinematics.ts';
import { localToWorld, poseOrient, type Pose } from './pose.ts';
import { MOTION_TYPES, PRIMITIVES, REACH, type LocalCell, type MotionType } from './primitives.ts';

/**
 * Trajectories: every primitive of the table as a program of phases over the robot's state, sampled into
 * servo-angle keyframes for all nine servos.
 *
 * Geometry (docs/robot.md): the robot is planar in its sagittal plane, the (a, c) plane of the pose's local
 * frame (a = heading, c = normal, origin at the back voxel's centre, mm). Both legs hang from one hip
 * axis. A turn yaws the whole robot about the gripped pivot foot's normal: the pivot foot's key, locked in
 * its face, is turned by its servo, so the robot turns round the key (the "rotation of a gripped foot"
 * choice); the key is then re-homed to its lock angle once the other foot grips. Pick and place with a
 * side reach cell yaw the same way by ±45° about the back foot.
 *
 * State vector (Float64Array, mm and degrees): sole positions and foot directions (the direction from
 * ankle to sole; −90° = pointing down the c axis), hip position, body up axis, the three keys and the yaw.
 */
export const Q_BA = 0, Q_BC = 1, Q_BD = 2, Q_FA = 3, Q_FC = 4, Q_FD = 5, Q_HA = 6, Q_HC = 7, Q_UP = 8;
export const Q_KB = 9, Q_KF = 10, Q_KM = 11, Q_YAW = 12, Q_SIZE = 13;

/** Keyframe layout: time (s) then the nine servo angles (degrees), KEYFRAME_STRIDE numbers per keyframe. */
export const KEYFRAME_STRIDE = 1 + SERVO_COUNT;

interface Phase {
  /** Share of the primitive's duration. */
  readonly weight: number;
  /** State at the end of the phase. */
  readonly end: Float64Array;
  /** Sole lifted along (arcA, arcC) by arc_mm · 4s(1 − s): the paper's parabola y = −x² + Px, scaled. */
  readonly arcFoot: -1 | 0 | 1;
  readonly arc_mm: number;
  readonly arcA: number;
  readonly arcC: number;
  /** The carried voxel is on the mount during this phase and is part of the collision geometry. */
  readonly carried: boolean;
}

/** Options of a primitive: which foot (grip/ungrip), which reach cell (pick/place), whether a voxel is carried. */
export interface MotionOptions {
  /** grip/ungrip: the foot whose key turns. Default 'front'. */
  foot?: 'back' | 'front';
  /** pick/place: index into REACH. Default 0 (ahead, on plane). */
  reach?: number;
  /** A voxel is on the mount during a move (keeps the mount key locked). Default false. */
  carrying?: boolean;
}

/** A primitive compiled for one robot: the phases over the state; reuse it to sample many times. */
export interface Program {
  readonly type: MotionType;
  readonly duration_s: number;
  /** Seconds per unit of phase weight. */
  readonly secondsPerWeight: number;
  /** 0: yaw about the back sole's normal, 1: about the front sole's. */
  readonly pivot: 0 | 1;
  readonly start: Float64Array;
  readonly phases: readonly Phase[];
  /** The local cell of a pick/place target, else null. */
  readonly target: LocalCell | null;
}

const cosd = (d: number) => Math.cos(d * Math.PI / 180);
const sind = (d: number) => Math.sin(d * Math.PI / 180);

/** Direction (degrees) of a local unit vector in the (a, c) plane. */
const dirOf = (a: number, c: number) => Math.atan2(c, a) * 180 / Math.PI;

/** Builds a program phase by phase; positions in pitch units (converted to mm), angles in degrees. */
class Builder {
  readonly phases: Phase[] = [];
  readonly start: Float64Array;
  private cur: Float64Array;
  private carried: boolean;

  constructor(readonly d: RobotDescription, carrying: boolean) {
    this.start = standingState(d, carrying);
    this.cur = this.start.slice();
    this.carried = carrying;
  }

  private push(set: (s: Float64Array) => void, weight: number, arc?: { foot: 0 | 1; mm: number; a: number; c: number }): this {
    const end = this.cur.slice();
    set(end);
    this.phases.push({ weight, end, arcFoot: arc ? arc.foot : -1, arc_mm: arc ? arc.mm : 0, arcA: arc ? arc.a : 0, arcC: arc ? arc.c : 0, carried: this.carried });
    this.cur = end;
    return this;
  }

  /** Turns keys (degrees; undefined = unchanged). Grip changes take half the time of a move. */
  keys(kb?: number, kf?: number, km?: number): this {
    return this.push((s) => {
      if (kb !== undefined) s[Q_KB] = kb;
      if (kf !== undefined) s[Q_KF] = kf;
      if (km !== undefined) s[Q_KM] = km;
    }, 0.5);
  }

  /** Moves soles ([a, c] pitch, foot direction deg), the hip ([a, c] pitch) and the body's up axis together. */
  move(m: { back?: [number, number, number]; front?: [number, number, number]; hip?: [number, number]; up?: number; yaw?: number;
    kb?: number; kf?: number; arc?: { foot: 0 | 1; pitch?: number; a?: number; c?: number } }, weight = 1): this {
    const P = this.d.pitch_mm;
    const arc = m.arc ? { foot: m.arc.foot, mm: m.arc.pitch !== undefined ? m.arc.pitch * P : this.d.clearance_mm, a: m.arc.a ?? 0, c: m.arc.c ?? 1 } : undefined;
    return this.push((s) => {
      if (m.back) { s[Q_BA] = m.back[0] * P; s[Q_BC] = m.back[1] * P; s[Q_BD] = m.back[2]; }
      if (m.front) { s[Q_FA] = m.front[0] * P; s[Q_FC] = m.front[1] * P; s[Q_FD] = m.front[2]; }
      if (m.hip) { s[Q_HA] = m.hip[0] * P; s[Q_HC] = m.hip[1] * P; }
      if (m.up !== undefined) s[Q_UP] = m.up;
      if (m.yaw !== undefined) s[Q_YAW] = m.yaw;
      if (m.kb !== undefined) s[Q_KB] = m.kb;
      if (m.kf !== undefined) s[Q_KF] = m.kf;
    }, weight, arc);
  }

  /**
   * Ends standing on the given feet of the table (local cells and normals in the (a, c) plane): the hip and
   * body settle, and the foot `moving` (the only one still in the air) swings onto its face.
   */
  standOn(back: { cell: LocalCell; normal: LocalCell }, front: { cell: LocalCell; normal: LocalCell }, moving: 'back' | 'front', arc?: { foot: 0 | 1; pitch?: number }): this {
    const P = this.d.pitch_mm, h = this.d.hipHeight_mm / P;
    const sole = (f: typeof back) => [f.cell[0] + f.normal[0] / 2, f.cell[2] + f.normal[2] / 2];
    const [ba, bc] = sole(back), [fa, fc] = sole(front);
    const n = back.normal;
    const footDir = dirOf(-n[0], -n[2]);
    return this.move({
      back: moving === 'front' ? undefined : [ba, bc, footDir],
      front: moving === 'back' ? undefined : [fa, fc, footDir],
      hip: [(ba + fa) / 2 + n[0] * h, (bc + fc) / 2 + n[2] * h], up: dirOf(n[0], n[2]), arc,
    });
  }

  /** Moves every state variable but the mount key back to an earlier state (retracing a path). */
  to(state: Float64Array, weight = 1): this {
    return this.push((s) => { const km = s[Q_KM]; s.set(state); s[Q_KM] = km; }, weight);
  }

  /** Changes the start state before any phase (a grip starts from an open key). */
  startWith(index: number, value: number): this {
    this.start[index] = value; this.cur[index] = value;
    return this;
  }

  /** Sets whether the carried voxel is on the mount from the next phase on. */
  carry(on: boolean): this { this.carried = on; return this; }

  state(): Float64Array { return this.cur; }
}

/** The state of a robot standing on a flat pose: soles on the face centres of local voxels (0,0,0), (1,0,0). */
export function standingState(d: RobotDescription, carrying = false): Float64Array {
  const P = d.pitch_mm, s = new Float64Array(Q_SIZE);
  s[Q_BA] = 0; s[Q_BC] = P / 2; s[Q_BD] = -90;
  s[Q_FA] = P; s[Q_FC] = P / 2; s[Q_FD] = -90;
  s[Q_HA] = P / 2; s[Q_HC] = P / 2 + d.hipHeight_mm; s[Q_UP] = 90;
  s[Q_KB] = d.keyLock_deg; s[Q_KF] = d.keyLock_deg; s[Q_KM] = carrying ? d.keyLock_deg : d.keyOpen_deg;
  s[Q_YAW] = 0;
  return s;
}

/**
 * Compiles a primitive into a program for a robot. The moves follow the table's feet (their geometry is
 * asserted against PRIMITIVES by the tests); intermediate waypoints are chosen here, in pitch units.
 * Throws for a reach index outside REACH.
 */
export function compileMotion(d: RobotDescription, type: MotionType, opts: MotionOptions = {}): Program {
  const b = new Builder(d, type === 'place' || (type !== 'pick' && opts.carrying === true));
  const L = d.keyLock_deg, O = d.keyOpen_deg;
  const spec = PRIMITIVES[type];
  const clr = d.clearance_mm / d.pitch_mm;
  const hip0 = 0.5 + d.hipHeight_mm / d.pitch_mm; // standing hip height (pitch) above the back voxel's centre
  let pivot: 0 | 1 = 0;
  let target: LocalCell | null = null;
  switch (type) {
    case 'step_forward':
      b.keys(undefined, O).move({ front: [2, 0.5, -90], hip: [1, hip0], arc: { foot: 1 } }).keys(undefined, L)
        .keys(O).standOn(spec.back!, spec.front!, 'back', { foot: 0 }).keys(L);
      break;
    case 'step_back':
      b.keys(O).move({ back: [-1, 0.5, -90], hip: [0, hip0], arc: { foot: 0 } }).keys(L)
        .keys(undefined, O).standOn(spec.back!, spec.front!, 'front', { foot: 1 }).keys(undefined, L);
      break;
    case 'turn_90': case 'turn_180': case 'turn_270': {
      const yaw = type === 'turn_90' ? 90 : type === 'turn_180' ? 180 : -90;
      b.keys(undefined, O).move({ front: [1, 0.5 + clr, -90] }, 0.5).move({ yaw, kb: L - yaw }, 1.5)
        .move({ front: [1, 0.5, -90] }, 0.5).keys(undefined, L).keys(L);
      break;
    }
    case 'turn_front_90': case 'turn_front_270': {
      pivot = 1;
      const yaw = type === 'turn_front_90' ? 90 : -90;
      b.keys(O).move({ back: [0, 0.5 + clr, -90] }, 0.5).move({ yaw, kf: L - yaw }, 1.5)
        .move({ back: [0, 0.5, -90] }, 0.5).keys(L).keys(undefined, L);
      break;
    }
    case 'step_up':
      // Front onto the near raised voxel; back onto that voxel's side face (a wall foothold), front onto the
      // far raised voxel, back up beside it. A one-pitch reach can never straddle the step's edge directly.
      b.keys(undefined, O).move({ front: [2, 1.5, -90], hip: [1.1, 1.2], arc: { foot: 1, pitch: 0.6 } }).keys(undefined, L)
        .keys(O).move({ back: [0.8, 0.8, -30], hip: [1.3, 1.3], up: 100, arc: { foot: 0 } }).move({ back: [1.5, 1, 0], hip: [1.4, 1.7], up: 110 }).keys(L)
        .keys(undefined, O).move({ front: [3, 1.5, -90], hip: [2, 1.8], up: 100, arc: { foot: 1 } }).keys(undefined, L)
        .keys(O).move({ back: [1.35, 1.75, -90], hip: [2.4, 1.95], up: 90 })
        .standOn(spec.back!, spec.front!, 'back').keys(L);
      break;
    case 'step_down':
      // Front onto the far side face of its own voxel, back onto that voxel's top, front down onto the near
      // lower voxel, then onto the far one, back down after it.
      overEdge(b, L, O)
        .keys(undefined, O).move({ front: [1.9, 0.05, -135], hip: [1.7, 0.6] }, 0.5).move({ front: [2, -0.5, -90], up: 90 }, 0.75).keys(undefined, L)
        .keys(undefined, O).move({ front: [3, -0.5, -90], hip: [2.1, 0.45], arc: { foot: 1 } }).keys(undefined, L)
        .keys(O).standOn(spec.back!, spec.front!, 'back', { foot: 0, pitch: 0.6 }).keys(L);
      break;
    case 'corner_concave':
      // Front foot onto the wall's lower voxel (its −a face), back foot onto the front voxel's top, front foot
      // up the wall onto the upper voxel, back foot onto the lower one; the body turns 90°.
      b.keys(undefined, O).move({ front: [1.25, 1, 0], hip: [0.65, 1.2], up: 110, arc: { foot: 1, pitch: 0.3 } })
        .move({ front: [1.5, 1, 0] }, 0.5).keys(undefined, L)
        .keys(O).move({ back: [0.5, 0.62, -90], hip: [1.05, 0.9], up: 120 }).move({ back: [1, 0.5, -90], hip: [1.2, 0.8] }).keys(L)
        .keys(undefined, O).move({ front: [1.5, 2, 0], hip: [0.9, 1.5], up: 140, arc: { foot: 1, a: -1, c: 0 } }).keys(undefined, L)
        .keys(O).move({ back: [1.25, 1, 0], up: 160, arc: { foot: 0, a: -0.7, c: 0.7 } })
        .standOn(spec.back!, spec.front!, 'back').keys(L);
      break;
    case 'corner_convex':
      // Front foot onto the far side face of its own voxel, back foot onto that voxel's top, front foot down
      // the side onto the lower voxel's face, back foot round the edge onto the face the front foot left.
      overEdge(b, L, O)
        .keys(undefined, O).move({ front: [1.5, -1, -180], hip: [1.75, 0.1], up: 45, arc: { foot: 1, a: 1, c: 0 } }).keys(undefined, L)
        .keys(O).move({ back: [1.75, 0.85, -135], hip: [1.85, -0.2], up: 20 })
        .move({ back: [1.6, 0, -180], hip: [2.14, -0.45], up: 0 }, 0.75)
        .standOn(spec.back!, spec.front!, 'back').keys(L);
      break;
    case 'pick': case 'place': {
      const r = opts.reach ?? 0;
      if (!Number.isInteger(r) || r < 0 || r >= REACH.length) throw new RangeError(`reach must be 0..${REACH.length - 1}, got ${r}`);
      const reach = REACH[r];
      target = reach.cell;
      compileReach(b, d, reach, type === 'pick');
      break;
    }
    case 'grip': case 'ungrip': {
      const q = (opts.foot ?? 'front') === 'back' ? Q_KB : Q_KF;
      b.startWith(q, type === 'grip' ? O : L);
      if (q === Q_KB) b.keys(type === 'grip' ? L : O); else b.keys(undefined, type === 'grip' ? L : O);
      break;
    }
  }
  const total = b.phases.reduce((s, p) => s + p.weight, 0);
  return { type, duration_s: d.durations_s[type], secondsPerWeight: d.durations_s[type] / total, pivot, start: b.start, phases: b.phases, target };
}

/**
 * The opening of step_down and corner_convex: the front foot wraps over the edge just ahead onto the far
 * side face of its own voxel, then the back foot steps onto that voxel's top. The knee of the front leg
 * bends over the edge, so the reach never has to straddle it.
 */
function overEdge(b: Builder, L: number, O: number): Builder {
  return b.keys(undefined, O).move({ front: [1.75, 0.85, -135], hip: [1.0, 1.0], up: 80 })
    .move({ front: [1.5, 0, -180], hip: [1.1, 0.95] }, 0.75).keys(undefined, L)
    .keys(O).move({ back: [1, 0.5, -90], hip: [1.6, 0.8], up: 70, arc: { foot: 0 } }).keys(L);
}

/**
 * Pick/place: ungrip and lift the front foot, yaw about the back foot towards a side cell (±45°), swing the
 * mount (which points along the front foot's toe) over the cell or level with it, lower the voxel in
 * (on plane, from the cell above) or push it in (above plane, from the body cell side), turn the mount
 * key, and retrace the way in.
 */
function compileReach(b: Builder, d: RobotDescription, reach: (typeof REACH)[number], picking: boolean): void {
  const L = d.keyLock_deg, O = d.keyOpen_deg, P = d.pitch_mm;
  const clr = d.clearance_mm / P, f = d.foot_mm / P;
  const arm = (d.mount_mm + P / 2) / P; // ankle axis → carried voxel centre, pitch
  const side = reach.side === 'ahead' ? 0 : reach.side === 'left' ? 45 : -45;
  const dist = reach.side === 'ahead' ? 2 : Math.SQRT2; // target centre from the back voxel's axis, pitch
  // The carried voxel's stowed place (ahead of the standing front foot) is not swept: the table reserves
  // no cell for it (docs/robot.md). It is checked from the approach on.
  b.carry(false);
  b.keys(undefined, O).move({ front: [1, 0.5 + clr, -90] }, 0.5);
  const way: Float64Array[] = [b.state()];
  if (side !== 0) {
    // Draw the front ankle back over the body before yawing, so the voxel stays inside the front body cell.
    way.push(b.move({ front: [0.75, 0.6, -90] }).state());
    b.carry(!picking);
    way.push(b.move({ yaw: side, kb: L - side }).state());
  }
  b.carry(!picking);
  // Reach forward low first: a leg folded level with the hip raises its knee out of the body cells.
  way.push(b.move({ front: [1.3, 0.65, -100], hip: [0.6, 0.85] }).state());
  if (reach.plane === 'on') {
    // Voxel centre just above the cell with the toe (mount) pointing down, then lowered into it.
    way.push(b.move({ front: [dist - f, 0.35 + arm, -180], hip: [dist - 1, 1] }).state());
    b.move({ front: [dist - f, arm, -180] }, 0.75);
  } else {
    // Voxel level with the cell and short of it, then pushed in from the body cell's side.
    way.push(b.move({ front: [dist - arm - (side === 0 ? 0.25 : 0.1), 1 - f, -90], hip: side === 0 ? [0.4, 0.8] : [0.3, 0.72] }).state());
    b.move({ front: [dist - arm, 1 - f, -90] }, 0.75);
  }
  b.carry(true).keys(undefined, undefined, picking ? L : O).carry(picking);
  for (let i = way.length - 1; i >= 0; i--) {
    if (i === (side !== 0 ? 1 : 0)) b.carry(false);
    b.to(way[i]);
  }
  b.move({ front: [1, 0.5, -90] }, 0.5).keys(undefined, L);
}

/** Reusable per-robot scratch for sampling; one per thread of use. */
export class Sampler {
  readonly state = new Float64Array(Q_SIZE);
  private readonly ik = new Float64Array(IK_SIZE * 2);
  /** Sagittal points (a, c) mm, as pairs: back sole, back ankle, back knee, hip, front knee, front ankle, front sole, carried voxel. */
  readonly points = new Float64Array(16);
  /** The last failure as one line, when servoAngles returned false. */
  failure = '';
  private readonly min_deg: Float64Array;
  private readonly max_deg: Float64Array;

  constructor(readonly d: RobotDescription) {
    this.min_deg = Float64Array.from(d.servos, (s) => s.min_deg - 1e-9);
    this.max_deg = Float64Array.from(d.servos, (s) => s.max_deg + 1e-9);
  }

  /** Evaluates the state of a program at time t_s (clamped to [0, duration]) into `this.state`; returns the phase index. */
  evaluate(prog: Program, t_s: number): number {
    const phases = prog.phases;
    let u = Math.max(0, t_s) / prog.secondsPerWeight; // in weight units
    let i = 0;
    while (i < phases.length - 1 && u > phases[i].weight) { u -= phases[i].weight; i++; }
    const ph = phases[i];
    const prev = i === 0 ? prog.start : phases[i - 1].end;
    const tau = Math.min(1, u / ph.weight);
    const s = (1 - Math.cos(Math.PI * tau)) / 2;
    const st = this.state;
    for (let k = 0; k < Q_SIZE; k++) st[k] = prev[k] + (ph.end[k] - prev[k]) * s;
    if (ph.arcFoot >= 0) {
      const lift = ph.arc_mm * 4 * s * (1 - s);
      const o = ph.arcFoot === 0 ? Q_BA : Q_FA;
      st[o] += ph.arcA * lift;
      st[o + 1] += ph.arcC * lift;
    }
    return i;
  }

  /**
   * Solves both legs for the current state and writes the nine servo angles (degrees) into out[offset..].
   * Returns false (and sets `failure`) when a leg cannot reach or a joint limit is exceeded. No allocation.
   */
  servoAngles(out: Float64Array, offset: number): boolean {
    const d = this.d, st = this.state, ik = this.ik, pts = this.points;
    const u = st[Q_UP], ua = cosd(u), uc = sind(u); // body up axis
    const fa = uc, fc = -ua; // body forward = up turned −90°
    const ha = st[Q_HA], hc = st[Q_HC];
    pts[6] = ha; pts[7] = hc;
    for (let leg = 0; leg < 2; leg++) {
      const o = leg === 0 ? Q_BA : Q_FA;
      const dir = st[o + 2];
      const sa = st[o], sc = st[o + 1];
      const ka = sa - d.foot_mm * cosd(dir), kc = sc - d.foot_mm * sind(dir); // ankle
      const ra = ka - ha, rc = kc - hc;
      const xb = ra * fa + rc * fc, yb = ra * ua + rc * uc;
      const x = leg === 0 ? xb : -xb;
      const dirBody = dir - u + 90;
      let tilt = leg === 0 ? dirBody + 90 : 270 - dirBody;
      tilt = ((tilt % 360) + 540) % 360 - 180;
      const status = solveLeg(d.a1_mm, d.a2_mm, x, yb, tilt, ik, leg * IK_SIZE);
      if (status !== IkStatus.OK) {
        this.failure = `${leg === 0 ? 'back' : 'front'} leg: ${ikStatusMessage(status, d.a1_mm, d.a2_mm, x, yb)}`;
        return false;
      }
      // Knee back into the sagittal plane.
      const kx = leg === 0 ? ik[leg * IK_SIZE + IK_KNEE_X] : -ik[leg * IK_SIZE + IK_KNEE_X], ky = ik[leg * IK_SIZE + IK_KNEE_Y];
      // Back leg: sole 0, ankle 2, knee 4; front leg mirrored: knee 8, ankle 10, sole 12.
      const sole = leg === 0 ? 0 : 12, ankle = leg === 0 ? 2 : 10, knee = leg === 0 ? 4 : 8;
      pts[sole] = sa; pts[sole + 1] = sc; pts[ankle] = ka; pts[ankle + 1] = kc;
      pts[knee] = ha + kx * fa + ky * ua; pts[knee + 1] = hc + kx * fc + ky * uc;
      for (let j = 0; j < 3; j++) out[offset + leg * 3 + j] = ik[leg * IK_SIZE + IK_THETA1 + j];
    }
    out[offset + S_BACK_KEY] = st[Q_KB];
    out[offset + S_FRONT_KEY] = st[Q_KF];
    out[offset + S_MOUNT_KEY] = st[Q_KM];
    const toe = st[Q_FD] + 90, arm = d.mount_mm + d.pitch_mm / 2;
    pts[14] = pts[10] + arm * cosd(toe); pts[15] = pts[11] + arm * sind(toe);
    for (let i = 0; i < SERVO_COUNT; i++) {
      const v = out[offset + i];
      if (v < this.min_deg[i] || v > this.max_deg[i]) {
        const s = d.servos[i];
        this.failure = `${s.name} at ${v.toFixed(2)}° is outside its limits [${s.min_deg}, ${s.max_deg}]°`;
        return false;
      }
    }
    return true;
  }
}

/**
 * The foot a primitive puts down last: the last foot whose key turns from open to locked (its two tactile
 * sensors must engage before it locks, III.I), or null when no foot is put down (ungrip).
 */
export function placedFoot(d: RobotDescription, type: MotionType, opts: MotionOptions = {}): 'back' | 'front' | null {
  const prog = compileMotion(d, type, opts);
  let foot: 'back' | 'front' | null = null;
  let prev = prog.start;
  for (const ph of prog.phases) {
    if (prev[Q_KB] === d.keyOpen_deg && ph.end[Q_KB] === d.keyLock_deg) foot = 'back';
    if (prev[Q_KF] === d.keyOpen_deg && ph.end[Q_KF] === d.keyLock_deg) foot = 'front';
    prev = ph.end;
  }
  return foot;
}

/** Number of robot points `worldPoints` writes (x, y, z each). */
export const POINT_COUNT = 8;

/**
 * The robot's points in world mm for the state last evaluated and solved by `sampler` (evaluate, then
 * servoAngles), as the motion starts from standing `pose`: back sole, back ankle, back knee, hip, front
 * knee, front ankle, front sole, carried voxel centre (x, y, z each) into `out` (POINT_COUNT * 3 numbers).
 * Lattice cell [i, j, k] has its centre at (i, j, k) · pitch. For viewers and tests; throws when the pose
 * is not standing.
 */
export function worldPoints(sampler: Sampler, prog: Program, pose: Pose, out = new Float64Array(POINT_COUNT * 3)): Float64Array {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') throw new Error(`not a standing pose: ${orient}`);
  return orientedPoints(sampler, prog.pivot, orient, pose.back.cell, 1, out);
}

/**
 * `worldPoints` for an orientation and back cell given directly, in units of `unit` mm (the pitch gives
 * lattice units, 1 gives mm): the sagittal (a, c) points of the sampler yawed about the pivot sole and
 * mapped into the frame a = heading, b = left, c = normal with its origin at the back voxel's centre.
 */
export function orientedPoints(sampler: Sampler, pivot: 0 | 1, orient: number, backCell: Vec3, unit: number, out = new Float64Array(POINT_COUNT * 3)): Float64Array {
  const P = sampler.d.pitch_mm, st = sampler.state, pts = sampler.points;
  const A = localToWorld(orient, 1, 0, 0), B = localToWorld(orient, 0, 1, 0), C = localToWorld(orient, 0, 0, 1);
  const yaw = st[Q_YAW] * Math.PI / 180, cy = Math.cos(yaw), sy = Math.sin(yaw);
  const pivotA = st[pivot === 0 ? Q_BA : Q_FA];
  for (let k = 0; k < POINT_COUNT; k++) {
    const r = pts[2 * k] - pivotA;
    const a = pivotA + r * cy, b = r * sy, c = pts[2 * k + 1];
    for (let i = 0; i < 3; i++) out[3 * k + i] = (backCell[i] * P + a * A[i] + b * B[i] + c * C[i]) / unit;
  }
  return out;
}

/** Number of keyframes `sampleMotion` writes for a program. */
export function keyframeCount(d: RobotDescription, prog: Program): number {
  return 1 + prog.phases.length * d.keyframesPerPhase;
}

/**
 * Samples a program into keyframes: keyframeCount rows of [t_s, nine angles_deg], evenly spaced in time
 * within each phase (phase ends included). Writes into `out` when it is large enough (reused buffers),
 * else allocates. Throws an Error naming the time, the servo and the reason when a keyframe is
 * unreachable or beyond a joint limit.
 */
export function sampleMotion(d: RobotDescription, prog: Program, out?: Float64Array, sampler = new Sampler(d)): Float64Array {
  const n = keyframeCount(d, prog);
  const buf = out && out.length >= n * KEYFRAME_STRIDE ? out : new Float64Array(n * KEYFRAME_STRIDE);
  let row = 0, t0 = 0;
  const write = (t: number) => {
    sampler.evaluate(prog, t);
    buf[row * KEYFRAME_STRIDE] = t;
    if (!sampler.servoAngles(buf, row * KEYFRAME_STRIDE + 1)) {
      throw new Error(`${prog.type} at t = ${t.toFixed(3)} s: ${sampler.failure}`);
    }
    row++;
  };
  write(0);
  const k = d.keyframesPerPhase;
  for (const ph of prog.phases) {
    const dt = ph.weight * prog.secondsPerWeight;
    for (let j = 1; j <= k; j++) write(j === k ? t0 + dt : t0 + (dt * j) / k);
    t0 += dt;
  }
  return buf;
}

/** Compiles and samples a primitive: the keyframes of one motion (see sampleMotion). */
export function motionKeyframes(d: RobotDescription, type: MotionType, opts: MotionOptions = {}): Float64Array {
  return sampleMotion(d, compileMotion(d, type, opts));
}

/**
 * Whether a description can do every primitive of the table: compiles and densely samples each one
 * (every reach cell for pick/place) and returns the first failure as one line, or null when all work.
 */
export function checkRobot(d: RobotDescription): string | null {
  const sampler = new Sampler(d);
  const scratch = new Float64Array(SERVO_COUNT);
  for (const type of MOTION_TYPES) {
    const variants: MotionOptions[] = type === 'pick' || type === 'place' ? REACH.map((_, reach) => ({ reach })) : [{}];
    for (const opts of variants) {
      const prog = compileMotion(d, type, opts);
      const steps = 20 * prog.phases.length;
      const T = prog.duration_s;
      for (let i = 0; i <= steps; i++) {
        sampler.evaluate(prog, (T * i) / steps);
        if (!sampler.servoAngles(scratch, 0)) {
          return `${type}${opts.reach !== undefined ? ` (reach ${opts.reach})` : ''} cannot be done: ${sampler.failure}`;
        }
      }
    }
  }
  return null;
}

/**
 * Parses a description (shape and ranges, see parseRobot) and refuses one that cannot do its own primitives
 * (checkRobot). Returns the description or throws an Error with one line.
 */
export function loadRobot(value: unknown): RobotDescription {
  const d = parseRobot(value);
  const problem = checkRobot(d);
  if (problem) throw new Error(`robot description: ${problem}`);
  return d;
}

/**
 * The least leg reach a1 + a2 (mm) a pitch needs for the convex corner, the longest reach (III.H): with the
 * front foot already on the far side's lower voxel and the back foot still on top, both ankles are 1.5
 * pitches from the edge (plus the foot offset) and the hip must stay clear of the edge by `hipClearance_mm`
 * on the diagonal; the hip is then at least this far from either ankle.
 */
export function convexCornerReach_mm(pitch_mm: number, foot_mm: number, hipClearance_mm: number): number {
  const t = hipClearance_mm;
  return Math.hypot(1.5 * pitch_mm + t, foot_mm - t);
}
