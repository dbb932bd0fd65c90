import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { BlockMinima, REPLAY_BLOCK, ReplayReorder } from '../../src/core/plan/replay-order.ts';
import { PlanVerifier } from '../../src/core/plan/verify.ts';

/** Runs both passes over start times given in file order; returns the emitted file indices and the peak held. */
function reorder(t0s: readonly number[]): { order: number[]; peak: number } {
  const minima = new BlockMinima();
  for (const t of t0s) minima.add(t);
  const order: number[] = [];
  const r = new ReplayReorder<{ t0: number }>(minima.suffix(), (_m, i) => { order.push(i); });
  t0s.forEach((t0, i) => r.push({ t0 }, i));
  r.end();
  return { order, peak: r.peakHeld };
}
const byReplayOrder = (t0s: readonly number[]) => (a: number, b: number): number => t0s[a] - t0s[b] || a - b;

describe('replay order of motions read in file order', () => {
  it('emits every motion once, by start time and ties in file order, whatever the file order', () => {
    fc.assert(fc.property(
      fc.array(fc.integer({ min: 0, max: 50 }), { minLength: 0, maxLength: 3 * REPLAY_BLOCK + 17 }),
      (t0s) => {
        const { order } = reorder(t0s);
        expect(order).toEqual(t0s.map((_, i) => i).sort(byReplayOrder(t0s)));
      },
    ), { numRuns: 25 });
  });

  it('holds at most one block of a file already in time order, and a planning window of a file that lags behind', () => {
    const sorted = Array.from({ length: 5 * REPLAY_BLOCK }, (_, i) => Math.floor(i / 3));
    expect(reorder(sorted).peak).toBeLessThanOrEqual(REPLAY_BLOCK);
    // Two robots planned in turns of 1,000 motions each: robot B's turn starts 500 s before robot A's ends.
    const lagging = Array.from({ length: 8 * REPLAY_BLOCK }, (_, i) => {
      const turn = Math.floor(i / 1000), k = i % 1000;
      return turn * 500 + k;
    });
    const { order, peak } = reorder(lagging);
    expect(order).toEqual(lagging.map((_, i) => i).sort(byReplayOrder(lagging)));
    expect(peak).toBeLessThan(3 * REPLAY_BLOCK);
  });

  it('refuses a motion given to the verifier out of replay order', () => {
    const v = new PlanVerifier({ gravity: true, seed: [], target: [], stations: [], robots: [] });
    v.motion({ robot: 'R1', t0: 10, t1: 20, type: 'wait' }, 1);
    expect(() => v.motion({ robot: 'R1', t0: 5, t1: 6, type: 'wait' }, 0)).toThrow(RangeError);
    expect(() => v.motion({ robot: 'R1', t0: 10, t1: 11, type: 'wait' }, 0)).toThrow(RangeError);
    expect(() => v.motion({ robot: 'R1', t0: 10, t1: 11, type: 'wait' }, 2)).not.toThrow();
  });
});
