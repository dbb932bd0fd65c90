/**
 * The part of a plan file (contracts/plan.md) the bridge executes: each robot's motions in time order,
 * each turned into the motion string its radio line carries (src/core/robot/motion-string.ts).
 *
 * The plan is read with the core's plan-file schema and must pass the verifier (robots never execute a
 * plan that collides or breaks a rule of the contract). To encode a pick or place the robot needs the index
 * of the reach cell it uses, so each robot's pose is followed from its start through its moves. A plan
 * may add `foot: "back" | "front"` to grip/ungrip motions (manual sequences; planners never emit them).
 */
import { describe } from '../src/core/schema-issue.ts';
import { PlanFileError, parsePlan, type PlanDoc, type Pose } from '../src/core/plan/planfile.ts';
import { invalidPlanLine, verifyPlan } from '../src/core/plan/verify.ts';
import { encodeMotion, MotionStringError, type Motion } from '../src/core/robot/motion-string.ts';
import { isMotionType, PRIMITIVES, reachCells } from '../src/core/robot/primitives.ts';
import { planIdentity } from '../src/core/protocol/plan-id.ts';

/** Most motions one run accepts (a bound on memory for a plan sent over the WebSocket). */
export const MAX_RUN_MOTIONS = 1_000_000;

/**
 * One robot's motions in time order, packed in flat arrays (plain data): the check thread hands them to
 * the bridge's event loop by transfer, with no per-motion object or string to copy or collect (for an
 * 8 MiB plan that was 50 000 strings and objects, tens of ms of the loop's time).
 */
export interface RobotMotions {
  robot: string;
  /** Start and end of each motion, s from the plan's start; both ascending (a robot's motions do not overlap). */
  t0: Float64Array;
  t1: Float64Array;
  /** The motion strings' ASCII bytes, end to end; motion i is bytes [ends[i-1] (0 for i = 0), ends[i]). */
  text: Uint8Array;
  ends: Uint32Array;
}

/**
 * Result of reading a plan: each robot's motions sorted by t0 and the plan's identity (planIdentity,
 * reported in the run's status), or a one-line reason.
 */
export type PlanRead = { ok: true; robots: Map<string, RobotMotions>; plan: string } | { ok: false; message: string };

const ascii = new TextDecoder();

/** The motion string of motion `i` of `m` (0 ≤ i < m.ends.length). */
export function motionAt(m: RobotMotions, i: number): string {
  return ascii.decode(m.text.subarray(i === 0 ? 0 : m.ends[i - 1], m.ends[i]));
}

/** Packs one robot's motions (motion strings are ASCII: docs/protocol.md 1.2). */
function pack(robot: string, motions: { t0: number; t1: number; motion: string }[]): RobotMotions {
  const ends = new Uint32Array(motions.length);
  let bytes = 0;
  motions.forEach((m, i) => { bytes += m.motion.length; ends[i] = bytes; });
  const text = new Uint8Array(bytes);
  const encoder = new TextEncoder();
  motions.forEach((m, i) => { encoder.encodeInto(m.motion, text.subarray(i === 0 ? 0 : ends[i - 1])); });
  return { robot, t0: Float64Array.from(motions, (m) => m.t0), t1: Float64Array.from(motions, (m) => m.t1), text, ends };
}

const sameCell = (a: readonly number[], b: readonly number[]) => a[0] === b[0] && a[1] === b[1] && a[2] === b[2];

/** Parses a plan file's motions for execution. Never throws. */
export function readPlanMotions(input: unknown): PlanRead {
  let plan: PlanDoc;
  try { plan = parsePlan(input); } catch (e) {
    return { ok: false, message: e instanceof PlanFileError ? e.message : `plan file: ${(e as Error).message}` };
  }
  if (plan.motions.length > MAX_RUN_MOTIONS) return { ok: false, message: `plan has ${plan.motions.length} motions, more than ${MAX_RUN_MOTIONS} per run` };
  const verdict = verifyPlan(plan);
  if (!verdict.ok) return { ok: false, message: invalidPlanLine(verdict) };
  const pose = new Map<string, Pose>(plan.robots.map((r) => [r.id, r.start]));
  const carrying = new Map<string, boolean>();
  const supply = new Map(plan.stations.map((s) => [s.id, s.supply]));
  const order = plan.motions.map((m, i) => ({ m, i })).sort((a, b) => a.m.t0 - b.m.t0 || a.i - b.i);
  const robots = new Map<string, { t0: number; t1: number; motion: string }[]>();
  for (const { m, i } of order) {
    const where = `plan motions[${i}] (${m.robot} at t0=${m.t0})`;
    if (m.t1 < m.t0) return { ok: false, message: `${where} ends before it starts (t1=${m.t1})` };
    if (!isMotionType(m.type)) return { ok: false, message: `${where}: unknown motion type ${describe(m.type)}` };
    const at = pose.get(m.robot);
    if (!at) return { ok: false, message: `${where}: robot ${describe(m.robot)} is not among the plan's robots` };
    const motion: Motion = { type: m.type, duration_ms: Math.max(1, Math.round((m.t1 - m.t0) * 1000)) };
    const kind = PRIMITIVES[m.type].kind;
    if (kind === 'pick' || kind === 'place') {
      const cell = kind === 'pick' ? supply.get(m.station ?? '') : m.cell;
      if (!cell) return { ok: false, message: `${where}: ${kind === 'pick' ? `unknown station ${describe(m.station)}` : 'place without a cell'}` };
      const reach = reachCells(at).findIndex((c) => sameCell(c, cell));
      if (reach < 0) return { ok: false, message: `${where}: [${cell.join(',')}] is out of the robot's reach` };
      motion.reach = reach;
      carrying.set(m.robot, kind === 'pick');
    } else if (kind === 'grip') {
      const foot = (m as { foot?: unknown }).foot;
      if (foot !== 'back' && foot !== 'front') return { ok: false, message: `${where}: ${m.type} needs "foot": "back" or "front"` };
      motion.foot = foot;
    } else {
      if (!m.pose) return { ok: false, message: `${where}: ${m.type} has no end pose` };
      if (carrying.get(m.robot)) motion.carrying = true;
      pose.set(m.robot, m.pose);
    }
    let text: string;
    try { text = encodeMotion(motion); } catch (e) {
      return { ok: false, message: `${where}: ${e instanceof MotionStringError ? e.message : String(e)}` };
    }
    const list = robots.get(m.robot) ?? [];
    if (list.length > 0 && m.t0 < list[list.length - 1].t1) return { ok: false, message: `${where} overlaps the robot's previous motion` };
    list.push({ t0: m.t0, t1: m.t1, motion: text });
    robots.set(m.robot, list);
  }
  return { ok: true, robots: new Map([...robots].map(([robot, list]) => [robot, pack(robot, list)])), plan: planIdentity(plan) };
}
