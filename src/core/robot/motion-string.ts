import { DEFAULT_ROBOT, SERVO_COUNT, type RobotDescription } from './description.ts';
import type { Vec3 } from '../lattice/faces.ts';
import type { Pose } from './pose.ts';
import { MOTION_TYPES, REACH, reachCells, type MotionType } from './primitives.ts';
import { KEYFRAME_STRIDE } from './trajectory.ts';

/**
 * Motion strings: the compact ASCII form of a primitive, and of its keyframes, sent over the radio.
 * docs/motion-strings.md is the specification (grammar, limits, examples); this file implements it.
 *
 * - Characters: only [A-Za-z0-9_.,:;+=-] (no space, '*', '$' or newline: the radio framing uses them).
 * - At most MAX_MOTION_CHARS characters per string; every string starts with a mnemonic.
 * - Encoding is canonical, so decode(encode(m)) deep-equals m and encode(decode(s)) === s for valid s.
 */

/** Longest string a radio line may carry. */
export const MAX_MOTION_CHARS = 240;

/** Mnemonic of each motion type (two or three characters, upper case, unique). */
export const MNEMONIC: Readonly<Record<MotionType, string>> = {
  step_forward: 'SF', step_back: 'SB', turn_90: 'T9', turn_180: 'T18', turn_270: 'T27',
  turn_front_90: 'F9', turn_front_270: 'F27', step_up: 'SU', step_down: 'SD',
  corner_concave: 'CC', corner_convex: 'CX', pick: 'PK', place: 'PL', grip: 'GR', ungrip: 'UG',
};
const TYPE_OF = new Map<string, MotionType>(MOTION_TYPES.map((t) => [MNEMONIC[t], t]));

/** One primitive as sent to a robot. */
export interface Motion {
  type: MotionType;
  /** Duration in whole milliseconds, 1 ≤ duration_ms ≤ MAX_DURATION_MS. */
  duration_ms: number;
  /** grip/ungrip only: whose key turns. */
  foot?: 'back' | 'front';
  /** pick/place only: index into REACH (0 ahead on plane … 5 right above plane). */
  reach?: number;
  /** Moves only: a voxel is on the mount (its key stays locked). */
  carrying?: boolean;
}

/** Longest duration a motion string may carry (one hour). */
export const MAX_DURATION_MS = 3_600_000;

/** A malformed motion string or motion; the message is one line saying what and where. */
export class MotionStringError extends Error {}

const ALLOWED = /^[A-Za-z0-9_.,:;+=-]*$/;
const INT = /^-?(0|[1-9][0-9]*)$/;

/** The nominal duration (seconds) of a primitive in a robot's timing table (default: the default robot). */
export function nominalDuration_s(type: MotionType, d: RobotDescription = DEFAULT_ROBOT): number {
  return d.durations_s[type];
}

/**
 * The reach index (the `r` field) of a pick/place target cell from a standing pose: its index in REACH, or
 * -1 when the cell is not within reach. Throws when the pose is not standing.
 */
export function reachIndex(pose: Pose, cell: Vec3): number {
  return reachCells(pose).findIndex((c) => c[0] === cell[0] && c[1] === cell[1] && c[2] === cell[2]);
}

/** Encodes a motion as `MN:d=<ms>[,f=B|F][,r=<0..5>][,c=1]`. Throws MotionStringError for an invalid motion. */
export function encodeMotion(m: Motion): string {
  checkMotion(m);
  let s = `${MNEMONIC[m.type]}:d=${m.duration_ms}`;
  if (m.foot !== undefined) s += `,f=${m.foot === 'back' ? 'B' : 'F'}`;
  if (m.reach !== undefined) s += `,r=${m.reach}`;
  if (m.carrying === true) s += ',c=1';
  return s;
}

/** Decodes a motion string (exact inverse of encodeMotion); throws MotionStringError naming the problem. */
export function decodeMotion(s: string): Motion {
  if (typeof s !== 'string') throw new MotionStringError('motion string must be a string');
  checkChars(s);
  const colon = s.indexOf(':');
  if (colon < 0) throw new MotionStringError(`motion string ${JSON.stringify(s)} has no ':' after its mnemonic`);
  const mn = s.slice(0, colon);
  const type = TYPE_OF.get(mn);
  if (!type) throw new MotionStringError(`unknown motion mnemonic ${JSON.stringify(mn)}`);
  const m: Motion = { type, duration_ms: 0 };
  const seen = new Set<string>();
  for (const field of s.slice(colon + 1).split(',')) {
    const eq = field.indexOf('=');
    if (eq <= 0) throw new MotionStringError(`field ${JSON.stringify(field)} is not key=value`);
    const k = field.slice(0, eq), v = field.slice(eq + 1);
    if (seen.has(k)) throw new MotionStringError(`field ${k} appears twice`);
    seen.add(k);
    switch (k) {
      case 'd': m.duration_ms = parseInt10(v, 'd'); break;
      case 'f':
        if (v !== 'B' && v !== 'F') throw new MotionStringError(`f must be B or F, got ${JSON.stringify(v)}`);
        m.foot = v === 'B' ? 'back' : 'front'; break;
      case 'r': m.reach = parseInt10(v, 'r'); break;
      case 'c':
        if (v !== '1') throw new MotionStringError(`c must be 1 when present, got ${JSON.stringify(v)}`);
        m.carrying = true; break;
      default: throw new MotionStringError(`unknown field ${JSON.stringify(k)}`);
    }
  }
  if (!seen.has('d')) throw new MotionStringError('motion string has no duration field d');
  checkMotion(m);
  if (encodeMotion(m) !== s) throw new MotionStringError(`motion string ${JSON.stringify(s)} is not in canonical field order d,f,r,c`);
  return m;
}

function checkMotion(m: Motion): void {
  if (!MOTION_TYPES.includes(m.type)) throw new MotionStringError(`unknown motion type ${JSON.stringify(m.type)}`);
  if (!Number.isInteger(m.duration_ms) || m.duration_ms < 1 || m.duration_ms > MAX_DURATION_MS) {
    throw new MotionStringError(`duration_ms must be a whole number from 1 to ${MAX_DURATION_MS}, got ${m.duration_ms}`);
  }
  const grip = m.type === 'grip' || m.type === 'ungrip', reach = m.type === 'pick' || m.type === 'place';
  if ((m.foot !== undefined) !== grip) throw new MotionStringError(grip ? `${m.type} needs a foot (f=B or f=F)` : `${m.type} takes no foot`);
  if (reach !== (m.reach !== undefined)) throw new MotionStringError(reach ? `${m.type} needs a reach cell (r=0..${REACH.length - 1})` : `${m.type} takes no reach cell`);
  if (m.reach !== undefined && (!Number.isInteger(m.reach) || m.reach < 0 || m.reach >= REACH.length)) {
    throw new MotionStringError(`reach must be 0..${REACH.length - 1}, got ${m.reach}`);
  }
  if (m.carrying !== undefined && (m.carrying !== true || grip || reach)) {
    throw new MotionStringError('carrying is only given (as true) on moves');
  }
}

function checkChars(s: string): void {
  if (s.length > MAX_MOTION_CHARS) throw new MotionStringError(`motion string is ${s.length} characters, more than ${MAX_MOTION_CHARS}`);
  if (!ALLOWED.test(s)) {
    const bad = [...s].find((c) => !/[A-Za-z0-9_.,:;+=-]/.test(c))!;
    throw new MotionStringError(`motion string contains ${JSON.stringify(bad)}, outside [A-Za-z0-9_.,:;+=-]`);
  }
}

function parseInt10(v: string, what: string): number {
  if (!INT.test(v) || v.length > 10) throw new MotionStringError(`${what} must be a whole decimal number, got ${JSON.stringify(v)}`);
  return Number(v);
}

/**
 * Keyframe chunks: `K<MN>:<first>:<t>,<a1>,…,<a9>;<t>,…` with t in whole milliseconds and angles in whole
 * centidegrees (0.01°), `first` the index of the chunk's first keyframe. Keyframes are quantised to that
 * grid: decodeKeyframes(encodeKeyframes(k)) returns k rounded to ms and 0.01°, and re-encoding that is
 * identical. Each chunk holds as many keyframes as fit in MAX_MOTION_CHARS.
 */
export function encodeKeyframes(type: MotionType, frames: Float64Array, count = frames.length / KEYFRAME_STRIDE): string[] {
  if (!Number.isInteger(count) || count < 1 || count * KEYFRAME_STRIDE > frames.length) {
    throw new MotionStringError(`keyframes must be whole rows of ${KEYFRAME_STRIDE} numbers, got ${frames.length} numbers for ${count} rows`);
  }
  const out: string[] = [];
  let head = '', body = '';
  for (let i = 0; i < count; i++) {
    const row = frameText(frames, i);
    if (body && head.length + body.length + 1 + row.length > MAX_MOTION_CHARS) { out.push(head + body); body = ''; }
    if (!body) { head = `K${MNEMONIC[type]}:${i}:`; body = row; } else body += `;${row}`;
    if (head.length + body.length > MAX_MOTION_CHARS) throw new MotionStringError(`keyframe ${i} does not fit in ${MAX_MOTION_CHARS} characters`);
  }
  out.push(head + body);
  return out;
}

function frameText(frames: Float64Array, i: number): string {
  const o = i * KEYFRAME_STRIDE;
  const parts: string[] = [];
  for (let j = 0; j < KEYFRAME_STRIDE; j++) {
    const v = frames[o + j];
    if (!Number.isFinite(v)) throw new MotionStringError(`keyframe ${i} has a non-finite value at column ${j}`);
    const q = Math.round(v * (j === 0 ? 1000 : 100));
    if (j === 0 && (q < 0 || q > MAX_DURATION_MS)) throw new MotionStringError(`keyframe ${i} time ${v} s is outside 0..${MAX_DURATION_MS / 1000} s`);
    if (j > 0 && Math.abs(q) > 72000) throw new MotionStringError(`keyframe ${i} angle ${v}° is outside ±720°`);
    parts.push(String(q === 0 ? 0 : q));
  }
  return parts.join(',');
}

/** Decoded keyframe chunk(s): the motion type, the index of the first keyframe, and the rows. */
export interface KeyframeChunk { type: MotionType; first: number; frames: Float64Array }

/** Decodes one keyframe chunk; throws MotionStringError naming the problem. */
export function decodeKeyframeChunk(s: string): KeyframeChunk {
  if (typeof s !== 'string') throw new MotionStringError('keyframe string must be a string');
  checkChars(s);
  const parts = s.split(':');
  if (parts.length !== 3 || !parts[0].startsWith('K')) throw new MotionStringError('keyframe string must be K<MN>:<first>:<frames>');
  const type = TYPE_OF.get(parts[0].slice(1));
  if (!type) throw new MotionStringError(`unknown motion mnemonic ${JSON.stringify(parts[0].slice(1))}`);
  const first = parseInt10(parts[1], 'first keyframe index');
  const rows = parts[2].split(';');
  const frames = new Float64Array(rows.length * KEYFRAME_STRIDE);
  rows.forEach((row, i) => {
    const nums = row.split(',');
    if (nums.length !== KEYFRAME_STRIDE) throw new MotionStringError(`keyframe ${first + i} has ${nums.length} numbers, expected ${KEYFRAME_STRIDE} (time and ${SERVO_COUNT} angles)`);
    nums.forEach((n, j) => {
      const q = parseInt10(n, j === 0 ? `keyframe ${first + i} time` : `keyframe ${first + i} angle ${j}`);
      frames[i * KEYFRAME_STRIDE + j] = j === 0 ? q / 1000 : q / 100;
    });
  });
  const chunk = { type, first, frames };
  const again = encodeKeyframes(type, frames);
  if (again.length !== 1 || again[0] !== `K${MNEMONIC[type]}:0:${parts[2]}`) throw new MotionStringError('keyframe string is not canonical (leading zeros, -0 or a "+" sign)');
  return chunk;
}

/** Reassembles the chunks of one motion, in order; throws when they are of different motions or not contiguous. */
export function decodeKeyframes(chunks: readonly string[]): { type: MotionType; frames: Float64Array } {
  if (chunks.length === 0) throw new MotionStringError('no keyframe strings');
  const parts = chunks.map(decodeKeyframeChunk);
  let next = 0;
  for (const p of parts) {
    if (p.type !== parts[0].type) throw new MotionStringError(`keyframe strings mix ${parts[0].type} and ${p.type}`);
    if (p.first !== next) throw new MotionStringError(`keyframe chunk starts at ${p.first}, expected ${next}`);
    next += p.frames.length / KEYFRAME_STRIDE;
  }
  const frames = new Float64Array(next * KEYFRAME_STRIDE);
  let o = 0;
  for (const p of parts) { frames.set(p.frames, o); o += p.frames.length; }
  return { type: parts[0].type, frames };
}
