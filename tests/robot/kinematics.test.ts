import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  IK_SIZE, IK_THETA1, IK_THETA2, IK_THETA3, IkError, IkStatus, footTilt, legFk, legIk, solveLeg, wrap360,
} from '../../src/core/robot/kinematics.ts';

/** A target inside the annulus |a1 − a2| < r < a1 + a2 (shrunk by 1e-6 of the span so it is strictly reachable). */
const reachable = fc.record({
  a1: fc.double({ min: 10, max: 300, noNaN: true }),
  a2: fc.double({ min: 10, max: 300, noNaN: true }),
  u: fc.double({ min: 1e-6, max: 1 - 1e-6, noNaN: true }),
  phi: fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }),
  tilt: fc.double({ min: -170, max: 170, noNaN: true }),
}).map(({ a1, a2, u, phi, tilt }) => {
  const lo = Math.abs(a1 - a2), hi = a1 + a2;
  const r = Math.max(lo + (hi - lo) * u, 1e-3);
  return { a1, a2, x: r * Math.cos(phi), y: r * Math.sin(phi), tilt };
});

describe('leg inverse kinematics (eqs. 2–4)', () => {
  it('puts the ankle back on the target through forward kinematics within 1e-9 mm across the workspace', () => {
    fc.assert(fc.property(reachable, ({ a1, a2, x, y, tilt }) => {
      const leg = legIk(a1, a2, x, y, tilt);
      const [fx, fy] = legFk(a1, a2, leg.theta1_deg, leg.theta2_deg);
      expect(Math.hypot(fx - x, fy - y)).toBeLessThan(1e-9);
      expect(Math.hypot(leg.ankle_mm[0] - x, leg.ankle_mm[1] - y)).toBeLessThan(1e-9);
      // Both links keep their lengths.
      expect(Math.hypot(...leg.knee_mm)).toBeCloseTo(a1, 9);
      expect(Math.hypot(x - leg.knee_mm[0], y - leg.knee_mm[1])).toBeCloseTo(a2, 9);
    }), { numRuns: 2000 });
  });

  it('keeps the foot normal to the travel plane: θ3 = 540° − θ1 − θ2 (mod 360°) and the foot tilt is what was asked', () => {
    fc.assert(fc.property(reachable, ({ a1, a2, x, y, tilt }) => {
      const flat = legIk(a1, a2, x, y);
      expect(wrap360(flat.theta1_deg + flat.theta2_deg + flat.theta3_deg - 540 + 1e-9)).toBeLessThan(1e-6);
      const tilted = legIk(a1, a2, x, y, tilt);
      expect(footTilt(tilted.theta1_deg, tilted.theta2_deg, tilted.theta3_deg)).toBeCloseTo(tilt, 9);
    }), { numRuns: 500 });
  });

  it('agrees with the law of cosines for the knee and bends it outwards (θ2 in the paper convention in [180°, 360°])', () => {
    fc.assert(fc.property(reachable, ({ a1, a2, x, y }) => {
      const leg = legIk(a1, a2, x, y);
      const cos = (x * x + y * y - a1 * a1 - a2 * a2) / (2 * a1 * a2);
      expect(Math.cos((leg.theta2_deg - 180) * Math.PI / 180)).toBeCloseTo(cos, 9);
      expect(leg.theta2_deg).toBeGreaterThanOrEqual(180);
      expect(leg.theta2_deg).toBeLessThanOrEqual(360);
    }), { numRuns: 500 });
  });

  it('reads 180/180/180 for a straight leg hanging straight down', () => {
    const leg = legIk(60, 40, 0, -100);
    expect(leg.theta1_deg).toBeCloseTo(180, 9);
    expect(leg.theta2_deg).toBeCloseTo(180, 6);
    expect(leg.theta3_deg).toBeCloseTo(180, 6);
  });

  it('fails cleanly beyond full extension, naming the knee and the reach', () => {
    expect(() => legIk(72, 60, 200, 0)).toThrow(IkError);
    expect(() => legIk(72, 60, 200, 0)).toThrow(/out of reach: 200 mm from the hip, more than a1 \+ a2 = 132 mm/);
    expect(() => legIk(72, 60, 0, -5)).toThrow(/inside the minimum radius: 5 mm .* \|a1 − a2\| = 12 mm/);
    expect(() => legIk(50, 50, 0, 0)).toThrow(/at the hip axis/);
    expect(() => legIk(-1, 50, 10, 10)).toThrow(/must be positive/);
    expect(() => legIk(50, 50, NaN, 10)).toThrow(/finite/);
  });

  it('never writes NaN: an unreachable target returns a status and leaves the output untouched', () => {
    fc.assert(fc.property(fc.double({ min: 1, max: 100, noNaN: true }), fc.double({ min: 1, max: 100, noNaN: true }),
      fc.double({ min: 1.0001, max: 50, noNaN: true }), fc.double({ min: -Math.PI, max: Math.PI, noNaN: true }), (a1, a2, k, phi) => {
        const out = new Float64Array(IK_SIZE).fill(7);
        const r = (a1 + a2) * k;
        expect(solveLeg(a1, a2, r * Math.cos(phi), r * Math.sin(phi), 0, out)).toBe(IkStatus.OUT_OF_REACH);
        expect(Array.from(out)).toEqual(new Array(IK_SIZE).fill(7));
      }), { numRuns: 300 });
  });

  it('solves targets exactly at full extension and at the fold without NaN', () => {
    const out = new Float64Array(IK_SIZE);
    expect(solveLeg(72, 60, 132, 0, 0, out)).toBe(IkStatus.OK);
    expect(out[IK_THETA2]).toBeCloseTo(180, 9);
    expect(solveLeg(72, 60, 0, -12, 0, out)).toBe(IkStatus.OK);
    expect(out[IK_THETA2]).toBeCloseTo(360, 6);
    for (const i of [IK_THETA1, IK_THETA2, IK_THETA3]) expect(Number.isFinite(out[i])).toBe(true);
  });
});
