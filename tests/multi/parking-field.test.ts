import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { defaultLayout } from '../../src/core/plan/multi/layout.ts';
import { scheduleMulti } from '../../src/core/plan/multi/scheduler.ts';
import { planDocOf } from '../../src/core/plan/planfile.ts';
import { sequenceRanks } from '../../src/core/plan/sequence.ts';
import { planProblems } from '../plan/helpers.ts';

/** A W × W × H slab on default pads, scheduled with static access checks of at most `accessBudget` poses. */
function slab(W: number, H: number, robots: number, accessBudget: number) {
  const target: Vec3[] = [];
  for (let z = 0; z < H; z++) for (let y = 0; y < W; y++) for (let x = 0; x < W; x++) target.push([x, y, z]);
  const lay = defaultLayout(target, 4, robots);
  const groups = sequenceRanks({ target, seed: lay.seed, pickup: lay.stations[0].supply, gravity: true }).rank!;
  // The deadline (and the test's timeout) only a safety net: the 20 × 20 × 4 slab's 5 s of CPU took over
  // 60 s of wall time beside the other multi-robot tests at load 10–13.
  return scheduleMulti({ target, seed: lay.seed, stations: lay.stations, robots: lay.robots, gravity: true, groups, accessBudget, maxMs: 300_000 });
}

describe('multi-robot access rules when the structure outgrows the reachability checks\' budget', () => {
  // The top of a 20 × 20 slab holds 1 600 standing poses: with a budget of 600 a flood over it that
  // finds no way ends "unknown", as the floods over a 50³ cube's 10 000-pose top did. Counting that as
  // "a way exists" let placements cut the robots on the top off from the pads (this one deadlocked at
  // 1 123 of 1 600 voxels); the way-to-parking field refuses them.
  it('a 20 × 20 × 4 slab with 16 robots completes and verifies although no flood over its top can finish', () => {
    const res = slab(20, 4, 16, 600);
    expect(res.reason).toBe('');
    expect(res.status).toBe('complete');
    expect(planProblems(planDocOf(res.header, res.log))).toEqual([]);
  }, 300_000);
});
