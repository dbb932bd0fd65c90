import { lowerBound } from '../../src/core/plan/bounds.ts';
import type { Cell, PlanDoc, Station } from '../../src/core/plan/planfile.ts';
import type { BuildSpec } from '../../src/core/plan/spec.ts';
import { formatProblem, verifyPlan } from '../../src/core/plan/verify.ts';
import { MOVE_TYPES } from '../../src/core/robot/primitives.ts';

/** Cells of a w × d × h box at the origin, filtered by `keep`. */
export function box(w: number, d: number, h: number, keep: (x: number, y: number, z: number) => boolean = () => true): Cell[] {
  const out: Cell[] = [];
  for (let z = 0; z < h; z++) for (let y = 0; y < d; y++) for (let x = 0; x < w; x++) if (keep(x, y, z)) out.push([x, y, z]);
  return out;
}

/** The paper's setup: a seed row of three on the table against [0,0,0] along −x, the station beyond it. */
export const SEED: Cell[] = [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]];
export const STATIONS: Station[] = [{ id: 'S1', supply: [-4, 0, 0] }];

export function spec(target: Cell[], gravity = true): BuildSpec {
  return { pitch_mm: 101.6, gravity, target, seed: SEED, stations: STATIONS };
}

export const key = (c: readonly number[]): string => c.join(',');

/**
 * The lower bound (plan/bounds.ts) of a plan at its own durations: the quickest move, pick and place it
 * contains, its robots' start poses, its seed, stations and gravity. The column bound, the tighter of
 * the two (never below bound_s), so that every plan the tests make checks both.
 */
export function planLowerBound(doc: PlanDoc): number {
  const quickest = (types: (t: string) => boolean): number => {
    // A loop, not Math.min(...d): a plan of 10⁵ motions would overflow the call stack.
    let least = Infinity;
    for (const m of doc.motions) if (types(m.type)) least = Math.min(least, m.t1 - m.t0);
    return least === Infinity ? 0 : least;
  };
  return lowerBound({
    target: doc.target, seed: doc.seed, supplies: doc.stations.map((s) => s.supply), gravity: doc.gravity,
    robots: doc.robots.length, starts: doc.robots.map((r) => r.start),
    moveS: quickest((t) => (MOVE_TYPES as readonly string[]).includes(t)), pickS: quickest((t) => t === 'pick'), placeS: quickest((t) => t === 'place'),
  }).column_s;
}

/**
 * Everything wrong with a plan, one line each: the verifier's problems and, for a plan that places its
 * whole target, a makespan below the lower bound (which would prove the bound wrong). Empty when valid.
 */
export function planProblems(doc: PlanDoc): string[] {
  const lines = verifyPlan(doc).problems.map(formatProblem);
  const complete = doc.motions.filter((m) => m.type === 'place').length === doc.target.length;
  if (lines.length === 0 && complete && doc.target.length > 0) {
    const b = planLowerBound(doc);
    // Written so that a NaN bound fails too.
    if (!(doc.stats.makespan_s >= b - 1e-6)) lines.push(`makespan ${doc.stats.makespan_s} s is below the lower bound ${b} s`);
  }
  return lines;
}
