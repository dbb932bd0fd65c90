import { spawnSync } from 'node:child_process';
import { describe, expect, it } from 'vitest';
import { legFk } from '../../src/core/robot/kinematics.ts';

const ik = (...args: string[]) => spawnSync(process.execPath, ['bin/latticework.js', 'ik', ...args], { encoding: 'utf8' });

describe('latticework ik', () => {
  it('prints the joint angles and positions as JSON whose ankle is the target', () => {
    const r = ik('--a1', '72', '--a2', '60', '--x', '50', '--y', '-60');
    expect(r.status).toBe(0);
    const out = JSON.parse(r.stdout);
    expect(Object.keys(out)).toEqual(['theta1_deg', 'theta2_deg', 'theta3_deg', 'hip_mm', 'knee_mm', 'ankle_mm']);
    expect(out.hip_mm).toEqual([0, 0]);
    expect(out.ankle_mm[0]).toBeCloseTo(50, 9);
    expect(out.ankle_mm[1]).toBeCloseTo(-60, 9);
    const [x, y] = legFk(72, 60, out.theta1_deg, out.theta2_deg);
    expect(x).toBeCloseTo(50, 9);
    expect(y).toBeCloseTo(-60, 9);
    expect((out.theta1_deg + out.theta2_deg + out.theta3_deg) % 360).toBeCloseTo(180, 9);
  });

  it('exits 1 with one line on stderr for an unreachable target', () => {
    const r = ik('--a1', '72', '--a2', '60', '--x', '500', '--y', '0');
    expect(r.status).toBe(1);
    expect(r.stdout).toBe('');
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(r.stderr).toMatch(/out of reach: 500 mm from the hip, more than a1 \+ a2 = 132 mm/);
  });

  it('exits 2 on a missing or non-numeric flag', () => {
    expect(ik('--a1', '72', '--a2', '60', '--x', '1').status).toBe(2);
    const r = ik('--a1', '72', '--a2', '60', '--x', 'abc', '--y', '0');
    expect(r.status).toBe(2);
    expect(r.stderr).toBe('latticework: ik: --x must be a number of mm from -1000000000 to 1000000000, got "abc"\n');
    expect(ik('--a1', '0', '--a2', '60', '--x', '1', '--y', '1').status).toBe(2);
  });
});
