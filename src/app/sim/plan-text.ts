import type { Vec3 } from '../../core/lattice/faces.ts';
import { parsePlan, PlanFileError, type PlanDoc } from '../../core/plan/planfile.ts';
import { invalidPlanLine, verifyPlan } from '../../core/plan/verify.ts';
import type { ReplayPlan } from './replay.ts';

/**
 * A plan as the app holds it: what the replay reads, its statistics, and which target cells are sacrificial
 * supports (`supports`, an extra field of the plan file that the app writes when it plans a design with
 * supports; contracts/plan.md allows added fields).
 */
export type LoadedPlan = ReplayPlan & { stats: Record<string, unknown>; pitch_mm?: number; supports?: Vec3[] };

/**
 * Reads a plan file the user picked: the contract's schema (src/core/plan/planfile.ts) and then the
 * verifier, so that the replay only ever sees a plan it can show. A message instead of an exception for
 * anything malformed or invalid.
 */
export function parsePlanText(text: string): { ok: true; value: LoadedPlan } | { ok: false; error: string } {
  let plan: PlanDoc;
  try { plan = parsePlan(text); } catch (e) {
    if (e instanceof PlanFileError) return { ok: false, error: e.message };
    throw e;
  }
  const verdict = verifyPlan(plan);
  if (!verdict.ok) return { ok: false, error: invalidPlanLine(verdict) };
  const supports = supportsProblem(plan);
  if (supports) return { ok: false, error: supports };
  return { ok: true, value: plan as LoadedPlan };
}

/** Why a plan's `supports` field is not a list of its target cells, or null (absent, or every one is a target cell). */
function supportsProblem(plan: PlanDoc): string | null {
  const supports = plan.supports;
  if (supports === undefined) return null;
  if (!Array.isArray(supports)) return 'plan supports: expected a list of target cells';
  const targets = new Set(plan.target.map((c) => c.join(',')));
  for (let i = 0; i < supports.length; i++) {
    const c = supports[i] as unknown;
    if (!Array.isArray(c) || c.length !== 3 || !c.every(Number.isInteger)) return `plan supports[${i}]: expected a cell [x, y, z]`;
    if (!targets.has(c.join(','))) return `plan supports[${i}]: cell [${c.join(',')}] is not one of the target cells`;
  }
  return null;
}
