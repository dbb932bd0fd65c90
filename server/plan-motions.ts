/**
 * The part of a plan file (contracts/plan.md) the bridge executes: each robot's motions in time order,
 * turned into motion strings. A minimal schema of its own until src/core/plan's verifier and types
 * land; then parse with those and keep only `toMotionString` and the per-robot grouping.
 */
import { z } from 'zod';
import { MOTION, ROBOT_ID } from '../src/core/protocol/radio.ts';

const Cell = z.tuple([z.number().int(), z.number().int(), z.number().int()]);
const Foot = z.object({ cell: Cell, face: z.enum(['+x', '-x', '+y', '-y', '+z', '-z']) });

export const PlanMotion = z.object({
  robot: z.string().regex(ROBOT_ID, 'robot id: 1-8 letters, digits or _, starting with a letter or digit'),
  type: z.string().regex(/^[A-Za-z][A-Za-z0-9_]{0,31}$/, 'motion type: a name of letters, digits and _'),
  t0: z.number().finite().min(0),
  t1: z.number().finite().min(0),
  pose: z.object({ back: Foot, front: Foot }).optional(),
  cell: Cell.optional(),
  station: z.string().regex(/^[A-Za-z0-9_]{1,16}$/).optional(),
});
export type PlanMotion = z.infer<typeof PlanMotion>;

const PlanFile = z.object({
  format: z.literal('latticework/plan'),
  version: z.literal(1),
  motions: z.array(PlanMotion).max(1_000_000),
});

/** A motion ready to send: the plan motion, its index among its robot's motions, its motion string. */
export interface RunMotion {
  robot: string;
  index: number;
  t0: number;
  t1: number;
  motion: string;
}

/**
 * Stand-in for src/core/robot/motion-string.ts `encodeMotion`: the type as mnemonic, then the data the
 * robot needs as `:`-separated fields (target cell, station, end pose), all within the motion alphabet.
 */
export function toMotionString(m: PlanMotion): string {
  const parts: string[] = [m.type];
  if (m.cell) parts.push(m.cell.join(','));
  if (m.station) parts.push(m.station);
  if (m.pose) parts.push(`${m.pose.back.cell.join(',')},${m.pose.back.face}`, `${m.pose.front.cell.join(',')},${m.pose.front.face}`);
  return parts.join(':');
}

/** Result of reading a plan: each robot's motions sorted by t0, or a one-line reason. */
export type PlanRead = { ok: true; robots: Map<string, RunMotion[]> } | { ok: false, message: string };

/** Parses a plan file's motions for execution. Never throws. */
export function readPlanMotions(plan: unknown): PlanRead {
  const r = PlanFile.safeParse(plan);
  if (!r.success) {
    const issue = r.error.issues[0];
    return { ok: false, message: `plan ${issue?.path.join('.') || 'file'}: ${issue?.message ?? 'invalid'}` };
  }
  const robots = new Map<string, RunMotion[]>();
  for (const m of r.data.motions) {
    if (m.t1 < m.t0) return { ok: false, message: `plan motion of ${m.robot} at t0=${m.t0} ends before it starts (t1=${m.t1})` };
    const motion = toMotionString(m);
    if (!MOTION.test(motion)) return { ok: false, message: `plan motion of ${m.robot} at t0=${m.t0} does not fit in a motion string (${motion.length} chars)` };
    const list = robots.get(m.robot) ?? [];
    list.push({ robot: m.robot, index: 0, t0: m.t0, t1: m.t1, motion });
    robots.set(m.robot, list);
  }
  for (const [robot, list] of robots) {
    list.sort((a, b) => a.t0 - b.t0);
    for (let i = 0; i < list.length; i++) {
      list[i].index = i;
      if (i > 0 && list[i].t0 < list[i - 1].t1) return { ok: false, message: `plan motions ${i - 1} and ${i} of ${robot} overlap in time` };
    }
  }
  return { ok: true, robots };
}
