import { z } from 'zod';
import { firstIssue } from '../schema-issue.ts';
import { MOTION_TYPES, type MotionType } from './primitives.ts';

/**
 * The robot as data: geometry, servos, limits and timing. Everything the kinematics, trajectories,
 * collision check and motion strings need comes from here, so another robot is another description.
 * docs/robot.md explains every default and which ones the paper leaves open.
 */

/** What a servo does. Hip/knee/ankle are the planar leg joints (paper convention, see kinematics.ts). */
export type ServoRole = 'hip' | 'knee' | 'ankle' | 'key';
/** Which member a servo belongs to. */
export type ServoPart = 'back' | 'front' | 'mount';

export interface ServoSpec {
  readonly name: string;
  readonly role: ServoRole;
  readonly part: ServoPart;
  /** Joint limits, degrees in the paper convention (keys: degrees of key rotation relative to the foot). */
  readonly min_deg: number;
  readonly max_deg: number;
}

export interface RobotDescription {
  readonly name: string;
  /** Lattice pitch, mm (voxel centre to voxel centre). */
  readonly pitch_mm: number;
  /** Hip → knee link, mm. */
  readonly a1_mm: number;
  /** Knee → ankle link, mm. */
  readonly a2_mm: number;
  /** Ankle axis → sole (the gripping face), along the foot's normal, mm. */
  readonly foot_mm: number;
  /** Standing: height of the (common) hip axis above the gripped faces, mm. */
  readonly hipHeight_mm: number;
  /** Peak lift of a swinging sole above the straight line between its start and end (parabola apex), mm. */
  readonly clearance_mm: number;
  /** Placement mount: distance from the front ankle axis to the gripped face of the carried voxel, mm. */
  readonly mount_mm: number;
  /** Clearance every leg point keeps from any cell it may not enter, mm (legs are modelled as segments). */
  readonly margin_mm: number;
  /** Key angle that locks a foot (its key turned under the face's beams), degrees. */
  readonly keyLock_deg: number;
  /** Key angle that releases a foot, degrees. */
  readonly keyOpen_deg: number;
  /** The nine servos in keyframe order. */
  readonly servos: readonly ServoSpec[];
  /** Nominal duration of each primitive, seconds (Table II: 9.5–10.5 s per motion). */
  readonly durations_s: Readonly<Record<MotionType, number>>;
  /** Keyframes sampled per phase of a primitive (a phase is one grip change or one foot or body move). */
  readonly keyframesPerPhase: number;
}

/** Keyframe servo order; index constants used by trajectories and motion strings. */
export const SERVO_COUNT = 9;
export const S_BACK_HIP = 0, S_BACK_KNEE = 1, S_BACK_ANKLE = 2, S_FRONT_HIP = 3, S_FRONT_KNEE = 4, S_FRONT_ANKLE = 5;
export const S_BACK_KEY = 6, S_FRONT_KEY = 7, S_MOUNT_KEY = 8;

const servo = (name: string, role: ServoRole, part: ServoPart, min_deg: number, max_deg: number): ServoSpec => ({ name, role, part, min_deg, max_deg });

const DEFAULT_DURATIONS: Record<MotionType, number> = {
  step_forward: 10, step_back: 10, turn_90: 10, turn_180: 10, turn_270: 10, turn_front_90: 10, turn_front_270: 10,
  step_up: 10, step_down: 10, corner_concave: 10, corner_convex: 10, pick: 10, place: 10, grip: 2, ungrip: 2,
};

/**
 * The default robot. Pitch and the nine-servo count follow the paper; link lengths, offsets and limits are
 * chosen here (the paper gives none) so that every primitive of the table is reachable, collision-free and
 * fits the one-voxel-wide body envelope. The key servos turn through ±135° because turning is done by
 * rotating a gripped foot about its key (docs/robot.md).
 */
export const DEFAULT_ROBOT: RobotDescription = {
  name: 'latticework default inchworm',
  pitch_mm: 101.6,
  a1_mm: 72,
  a2_mm: 60,
  foot_mm: 20,
  hipHeight_mm: 65,
  clearance_mm: 15,
  mount_mm: 15,
  margin_mm: 2,
  keyLock_deg: 45,
  keyOpen_deg: 0,
  servos: [
    servo('back hip θ1', 'hip', 'back', -45, 160),
    servo('back knee θ2', 'knee', 'back', 185, 355),
    servo('back ankle θ3', 'ankle', 'back', 10, 355),
    servo('front hip θ1', 'hip', 'front', -45, 160),
    servo('front knee θ2', 'knee', 'front', 185, 355),
    servo('front ankle θ3', 'ankle', 'front', 10, 355),
    servo('back foot key', 'key', 'back', -135, 135),
    servo('front foot key', 'key', 'front', -135, 135),
    servo('mount key', 'key', 'mount', -45, 90),
  ],
  durations_s: DEFAULT_DURATIONS,
  keyframesPerPhase: 6,
};

// Messages name no field: parseRobot prefixes the issue's path.
const number = () => z.number({ error: 'must be a number' }).finite('must be finite');
const positive = () => number().positive('must be > 0');
const nonNegative = () => number().nonnegative('must be ≥ 0');
const angle = () => number().min(-360, 'must be ≥ -360°').max(360, 'must be ≤ 360°');

const servoSchema = z.object({
  name: z.string().min(1, 'must not be empty'),
  role: z.enum(['hip', 'knee', 'ankle', 'key']),
  part: z.enum(['back', 'front', 'mount']),
  min_deg: angle(),
  max_deg: angle(),
}).refine((s) => s.min_deg < s.max_deg, { error: 'min_deg must be below max_deg' });

const SERVO_LAYOUT: readonly [ServoRole, ServoPart][] = [
  ['hip', 'back'], ['knee', 'back'], ['ankle', 'back'], ['hip', 'front'], ['knee', 'front'], ['ankle', 'front'],
  ['key', 'back'], ['key', 'front'], ['key', 'mount'],
];

const schema = z.object({
  name: z.string(),
  pitch_mm: positive(),
  a1_mm: positive(),
  a2_mm: positive(),
  foot_mm: positive(),
  hipHeight_mm: nonNegative(),
  clearance_mm: positive(),
  mount_mm: nonNegative(),
  margin_mm: nonNegative(),
  keyLock_deg: angle(),
  keyOpen_deg: angle(),
  servos: z.array(servoSchema).length(SERVO_COUNT, `must list exactly ${SERVO_COUNT} servos`),
  durations_s: z.object(Object.fromEntries(MOTION_TYPES.map((t) => [t, positive()])) as Record<MotionType, z.ZodNumber>),
  keyframesPerPhase: z.number().int('must be a whole number').min(1, 'must be ≥ 1').max(100, 'must be ≤ 100'),
});

/**
 * Checks the shape and ranges of a description (not yet whether it can do its primitives: see
 * `checkRobot` in trajectory.ts). Returns the description, or throws an Error with one line naming the
 * first offending field.
 */
export function parseRobot(value: unknown): RobotDescription {
  const r = schema.safeParse(value);
  if (!r.success) {
    throw new Error(`robot description: ${firstIssue(r.error, [], 'description')}`);
  }
  const d = r.data as RobotDescription;
  d.servos.forEach((s, i) => {
    const [role, part] = SERVO_LAYOUT[i];
    if (s.role !== role || s.part !== part) throw new Error(`robot description: servos[${i}]: expected the ${part} ${role}, got the ${s.part} ${s.role}`);
  });
  if (d.margin_mm * 2 >= d.pitch_mm) throw new Error('robot description: margin_mm must be below half the pitch');
  if (d.keyLock_deg === d.keyOpen_deg) throw new Error('robot description: keyLock_deg and keyOpen_deg must differ');
  return d;
}
