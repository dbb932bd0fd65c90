/**
 * Closed-form kinematics of the planar two-link leg (paper eqs. 2–4, Fig. 11).
 *
 * Leg frame (mm): origin at the hip axis; +y is the body's up axis; +x points from this leg's side of the
 * body towards the other leg (so the back leg's +x is the heading and the front leg's is against it).
 * Both legs are thus solved by one formula, and both knees bend outwards, away from the other leg.
 *
 * Two angle conventions appear:
 * - standard (radians, internal): θ1 = direction of link a1 from +x, θ2 = turn from link a1 to link a2,
 *   θ3 = turn from link a2 to the foot, all counter-clockwise; eq. 3's branch θ2 ∈ [0, π].
 * - paper (degrees, what servos, files and the CLI use): every joint angle is measured counter-clockwise
 *   from the member before the joint, pointing back through it, to the member after it; for the hip the
 *   member before is the body, i.e. the up axis. A straight leg hanging straight down reads 180/180/180,
 *   and a foot normal to the travel plane satisfies eq. 4, θ3 = 540° − θ1 − θ2. In formulas:
 *   θ1p = wrap(θ1 − 90°) into [−90°, 270°), θ2p = 180° + θ2 ∈ [180°, 360°], θ3p = wrap(540° + tilt − θ1p − θ2p)
 *   into [0°, 360°). The windows keep every joint continuous over the primitives' motions.
 * `tilt_deg` is the foot's rotation away from pointing straight down (−y), counter-clockwise; 0 is the
 * paper's case. Corner transitions use ±90° while the foot moves onto a face of another orientation.
 */

const DEG = 180 / Math.PI;
const RAD = Math.PI / 180;

/** Result of an IK solve; anything but OK leaves the output untouched. */
export const IkStatus = { OK: 0, OUT_OF_REACH: 1, INSIDE_MIN_RADIUS: 2, AT_HIP: 3, BAD_INPUT: 4 } as const;
export type IkStatus = (typeof IkStatus)[keyof typeof IkStatus];

/** Offsets in the IK output buffer (degrees in the paper convention, mm in the leg frame). */
export const IK_THETA1 = 0, IK_THETA2 = 1, IK_THETA3 = 2, IK_KNEE_X = 3, IK_KNEE_Y = 4, IK_SIZE = 5;

/** Tolerance (mm) by which a target may lie beyond full extension or inside the fold and still be solved. */
export const REACH_TOL_MM = 1e-9;

/** Largest link length or target coordinate (mm) solved; beyond it squares lose all precision or overflow. */
export const MAX_LEG_MM = 1e9;

/** Largest foot tilt (degrees either way) solved: a tilt beyond a half turn names an angle within it. */
export const MAX_TILT_DEG = 180;

/** Lowest hip angle (degrees, paper convention): θ1 lives in [HIP_WINDOW_DEG, HIP_WINDOW_DEG + 360). */
export const HIP_WINDOW_DEG = -90;

/** Wraps an angle in degrees into [0, 360). */
export function wrap360(deg: number): number {
  const w = deg % 360;
  return w < 0 ? (w + 360 === 360 ? 0 : w + 360) : w;
}

/**
 * Solves the leg for an ankle target (x_mm, y_mm) relative to the hip, writing θ1..θ3 (paper convention,
 * degrees) and the knee position (mm) into `out` at `offset`. No allocation. Returns a status instead of
 * producing NaN: OUT_OF_REACH beyond a1 + a2, INSIDE_MIN_RADIUS nearer than |a1 − a2|, AT_HIP when the
 * target is the hip itself (θ1 undetermined), BAD_INPUT for non-finite numbers, links ≤ 0, any length or
 * coordinate over MAX_LEG_MM, or a tilt beyond ±MAX_TILT_DEG (which would otherwise wrap silently).
 */
export function solveLeg(a1_mm: number, a2_mm: number, x_mm: number, y_mm: number, tilt_deg: number,
  out: Float64Array, offset = 0): IkStatus {
  if (!(a1_mm > 0) || !(a2_mm > 0) || !Number.isFinite(a1_mm) || !Number.isFinite(a2_mm) ||
    !Number.isFinite(x_mm) || !Number.isFinite(y_mm) || !(Math.abs(tilt_deg) <= MAX_TILT_DEG) ||
    a1_mm > MAX_LEG_MM || a2_mm > MAX_LEG_MM || Math.abs(x_mm) > MAX_LEG_MM || Math.abs(y_mm) > MAX_LEG_MM) return IkStatus.BAD_INPUT;
  const r = Math.sqrt(x_mm * x_mm + y_mm * y_mm); // not Math.hypot: several times slower in V8
  const sum = a1_mm + a2_mm, diff = Math.abs(a1_mm - a2_mm);
  if (r > sum + REACH_TOL_MM) return IkStatus.OUT_OF_REACH;
  if (r < diff - REACH_TOL_MM) return IkStatus.INSIDE_MIN_RADIUS;
  if (r < REACH_TOL_MM) return IkStatus.AT_HIP;
  // Eq. 3 as 2·atan2(√num, √den), with each square difference factored for accuracy near the limits.
  const num = Math.max(0, (sum - r) * (sum + r));
  const den = Math.max(0, (r - diff) * (r + diff));
  const t2 = 2 * Math.atan2(Math.sqrt(num), Math.sqrt(den));
  // Eq. 2.
  const t1 = Math.atan2(y_mm, x_mm) - Math.atan2(a2_mm * Math.sin(t2), a1_mm + a2_mm * Math.cos(t2));
  const t1p = HIP_WINDOW_DEG + wrap360(t1 * DEG - 90 - HIP_WINDOW_DEG);
  const t2p = 180 + t2 * DEG;
  out[offset + IK_THETA1] = t1p;
  out[offset + IK_THETA2] = t2p;
  // Eq. 4, generalised by the foot tilt.
  out[offset + IK_THETA3] = wrap360(540 + tilt_deg - t1p - t2p);
  out[offset + IK_KNEE_X] = a1_mm * Math.cos(t1);
  out[offset + IK_KNEE_Y] = a1_mm * Math.sin(t1);
  return IkStatus.OK;
}

/** One line saying why a target failed, naming the joint (for errors shown to people). */
export function ikStatusMessage(status: IkStatus, a1_mm: number, a2_mm: number, x_mm: number, y_mm: number): string {
  const r = Math.hypot(x_mm, y_mm);
  const at = `target (${fmt(x_mm)}, ${fmt(y_mm)}) mm`;
  switch (status) {
    case IkStatus.OK: return 'ok';
    case IkStatus.OUT_OF_REACH:
      return `${at} is out of reach: ${fmt(r)} mm from the hip, more than a1 + a2 = ${fmt(a1_mm + a2_mm)} mm (θ2 would need a straighter knee than straight)`;
    case IkStatus.INSIDE_MIN_RADIUS:
      return `${at} is inside the minimum radius: ${fmt(r)} mm from the hip, less than |a1 − a2| = ${fmt(Math.abs(a1_mm - a2_mm))} mm (θ2 would need to fold past 180°)`;
    case IkStatus.AT_HIP: return `${at} is at the hip axis, where θ1 is undetermined`;
    case IkStatus.BAD_INPUT:
      return `bad leg input: links a1 = ${a1_mm}, a2 = ${a2_mm} must be positive and the target (${x_mm}, ${y_mm}) finite, all at most ${MAX_LEG_MM} mm, and the foot tilt within ±${MAX_TILT_DEG}°`;
  }
}

function fmt(v: number): string { return Number.isFinite(v) ? String(Math.round(v * 1000) / 1000) : String(v); }

/** A solved leg, as plain data (the CLI's output). */
export interface LegPose {
  theta1_deg: number; theta2_deg: number; theta3_deg: number;
  hip_mm: [number, number]; knee_mm: [number, number]; ankle_mm: [number, number];
}

/** An unreachable or invalid leg target; the message says which joint and why. */
export class IkError extends Error {
  constructor(message: string, readonly status: IkStatus) { super(message); }
}

/** Allocating convenience over `solveLeg` that throws IkError with one clear line. */
export function legIk(a1_mm: number, a2_mm: number, x_mm: number, y_mm: number, tilt_deg = 0): LegPose {
  const out = new Float64Array(IK_SIZE);
  const status = solveLeg(a1_mm, a2_mm, x_mm, y_mm, tilt_deg, out);
  if (status !== IkStatus.OK) throw new IkError(ikStatusMessage(status, a1_mm, a2_mm, x_mm, y_mm), status);
  const ankle = legFk(a1_mm, a2_mm, out[IK_THETA1], out[IK_THETA2]);
  return {
    theta1_deg: out[IK_THETA1], theta2_deg: out[IK_THETA2], theta3_deg: out[IK_THETA3],
    hip_mm: [0, 0], knee_mm: [out[IK_KNEE_X], out[IK_KNEE_Y]], ankle_mm: ankle,
  };
}

/** Forward kinematics: the ankle (mm, leg frame) for hip and knee angles in the paper convention. */
export function legFk(a1_mm: number, a2_mm: number, theta1_deg: number, theta2_deg: number): [number, number] {
  const t1 = (theta1_deg + 90) * RAD;
  const t12 = t1 + (theta2_deg - 180) * RAD;
  return [a1_mm * Math.cos(t1) + a2_mm * Math.cos(t12), a1_mm * Math.sin(t1) + a2_mm * Math.sin(t12)];
}

/** The foot's tilt (degrees, 0 = normal to the travel plane) for paper-convention angles; eq. 4 inverted. */
export function footTilt(theta1_deg: number, theta2_deg: number, theta3_deg: number): number {
  const t = wrap360(theta1_deg + theta2_deg + theta3_deg - 540);
  return t > 180 ? t - 360 : t;
}
