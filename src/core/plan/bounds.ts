/**
 * Lower bound on build time (DESIGN §2.7, ANCHORS "Lower bound"). For voxel v, d(v) is a lower bound
 * on the moves from its nearest station to a pose that can place it: the front foot starts within
 * Manhattan distance 2 of the supply cell (a reach cell) and ends within 2 of v, and no move shifts a
 * foot by more than 3, so d(v) = ⌈max(0, |v − supply|₁ − 4) / 3⌉. With R robots, S stations, move
 * time c_m, pick time c_p and place time c_d (seconds):
 *
 *   T ≥ max( (Σ_v [2·d(v)·c_m + c_p + c_d] − c_m · Σ of the R largest d(v)) / R,  ⌈N/S⌉·c_p + c_m·min d + c_d ).
 */
import type { Cell } from './planfile.ts';
import { manhattan } from './spec.ts';

export interface BoundInput {
  target: readonly Cell[];
  supplies: readonly Cell[];
  robots: number;
  /** Seconds: the quickest move, a pick, a place. */
  moveS: number; pickS: number; placeS: number;
}

export interface Bound {
  /** Lower bound on the makespan (s). */
  bound_s: number;
  /** Σ d(v), moves. */
  sum_d: number;
  max_d: number;
}

/** The bound above; 0 for an empty target. Throws for robots < 1 or no station. */
export function lowerBound(inp: BoundInput): Bound {
  if (inp.robots < 1 || inp.supplies.length === 0) throw new RangeError('lower bound needs at least one robot and one station');
  const n = inp.target.length;
  if (n === 0) return { bound_s: 0, sum_d: 0, max_d: 0 };
  const d = new Float64Array(n);
  let sum = 0, min = Infinity;
  for (let i = 0; i < n; i++) {
    let m = Infinity;
    for (const s of inp.supplies) m = Math.min(m, manhattan(inp.target[i], s));
    d[i] = Math.ceil(Math.max(0, m - 4) / 3);
    sum += d[i]; min = Math.min(min, d[i]);
  }
  d.sort();
  let largest = 0;
  for (let k = 0; k < Math.min(inp.robots, n); k++) largest += d[n - 1 - k];
  const travel = (2 * sum * inp.moveS + n * (inp.pickS + inp.placeS) - inp.moveS * largest) / inp.robots;
  const picks = Math.ceil(n / inp.supplies.length) * inp.pickS + inp.moveS * min + inp.placeS;
  return { bound_s: Math.max(travel, picks), sum_d: sum, max_d: d[n - 1] };
}
