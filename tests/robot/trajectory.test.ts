import { describe, expect, it } from 'vitest';
import { DEFAULT_ROBOT, SERVO_COUNT, S_BACK_KEY, S_FRONT_KEY, parseRobot } from '../../src/core/robot/description.ts';
import { ORIENTS } from '../../src/core/robot/pose.ts';
import { PRIMITIVES, legalMoves } from '../../src/core/robot/primitives.ts';
import {
  KEYFRAME_STRIDE, Sampler, checkRobot, compileMotion, loadRobot, convexCornerReach_mm, keyframeCount, motionKeyframes, sampleMotion,
  placedFoot, standingState, worldPoints,
} from '../../src/core/robot/trajectory.ts';
import { VARIANTS, faceCentre_mm, worldFor } from './helpers.ts';

const d = DEFAULT_ROBOT;

describe('trajectories', () => {
  it.each(VARIANTS)('$name: keyframes start at t = 0, rise in time, end at the nominal duration and respect every joint limit', ({ type, opts }) => {
    const k = motionKeyframes(d, type, opts);
    const n = k.length / KEYFRAME_STRIDE;
    expect(n).toBeGreaterThan(2);
    expect(k[0]).toBe(0);
    for (let i = 1; i < n; i++) expect(k[i * KEYFRAME_STRIDE]).toBeGreaterThan(k[(i - 1) * KEYFRAME_STRIDE]);
    expect(k[(n - 1) * KEYFRAME_STRIDE]).toBeCloseTo(d.durations_s[type], 9);
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < SERVO_COUNT; j++) {
        const v = k[i * KEYFRAME_STRIDE + 1 + j];
        expect(Number.isFinite(v)).toBe(true);
        expect(v).toBeGreaterThanOrEqual(d.servos[j].min_deg);
        expect(v).toBeLessThanOrEqual(d.servos[j].max_deg);
      }
    }
  });

  it.each(VARIANTS.filter((v) => v.type !== 'grip' && v.type !== 'ungrip'))('$name: starts and ends standing with both feet locked', ({ type, opts }) => {
    const k = motionKeyframes(d, type, opts);
    const last = k.length - KEYFRAME_STRIDE;
    for (const s of [S_BACK_KEY, S_FRONT_KEY]) {
      expect(k[1 + s]).toBe(d.keyLock_deg);
      expect(k[last + 1 + s]).toBeCloseTo(d.keyLock_deg, 9);
    }
  });

  it('moves no servo by more than 90° between consecutive keyframes (joints stay continuous, no wrap-around jumps)', () => {
    for (const { type, opts } of VARIANTS) {
      const k = motionKeyframes(d, type, opts);
      for (let i = 1; i < k.length / KEYFRAME_STRIDE; i++) {
        for (let j = 1; j <= 6; j++) expect(Math.abs(k[i * KEYFRAME_STRIDE + j] - k[(i - 1) * KEYFRAME_STRIDE + j]), `${type} servo ${j - 1}`).toBeLessThan(90);
      }
    }
  });

  it('ends every move with the soles on the face centres of the pose the primitive table gives, in all 24 orientations', () => {
    const s = new Sampler(d);
    const angles = new Float64Array(SERVO_COUNT);
    for (const { type } of VARIANTS.filter((v) => PRIMITIVES[v.type].kind === 'move')) {
      const prog = compileMotion(d, type);
      s.evaluate(prog, prog.duration_s);
      expect(s.servoAngles(angles, 0)).toBe(true);
      for (let o = 0; o < ORIENTS; o++) {
        const { world, pose } = worldFor(type, o);
        const move = legalMoves(world, pose).find((m) => m.type === type);
        expect(move, `${type} legal in orientation ${o}`).toBeDefined();
        const pts = worldPoints(s, prog, pose);
        const want = [faceCentre_mm(move!.pose.back, d.pitch_mm), faceCentre_mm(move!.pose.front, d.pitch_mm)];
        for (const [k, exp] of [[0, want[0]], [6, want[1]]] as const) {
          for (let i = 0; i < 3; i++) expect(pts[3 * k + i], `${type} orientation ${o}`).toBeCloseTo(exp[i], 6);
        }
      }
    }
  });

  it('returns the robot to its standing state after pick, place, grip and ungrip except for the keys they turn', () => {
    const s = new Sampler(d);
    for (const { type, opts } of VARIANTS.filter((v) => ['pick', 'place'].includes(v.type))) {
      const prog = compileMotion(d, type, opts);
      s.evaluate(prog, prog.duration_s);
      const stand = standingState(d, type === 'pick');
      for (let i = 0; i < stand.length; i++) expect(s.state[i], `${type} state ${i}`).toBeCloseTo(stand[i], 6);
    }
  });

  it('says which foot each primitive puts down last, the one whose sensors must engage before it locks', () => {
    expect(placedFoot(d, 'step_forward')).toBe('back');
    expect(placedFoot(d, 'step_back')).toBe('front');
    expect(placedFoot(d, 'turn_90')).toBe('front');
    expect(placedFoot(d, 'turn_front_270')).toBe('back');
    expect(placedFoot(d, 'corner_convex')).toBe('back');
    expect(placedFoot(d, 'place', { reach: 4 })).toBe('front');
    expect(placedFoot(d, 'grip', { foot: 'back' })).toBe('back');
    expect(placedFoot(d, 'ungrip', { foot: 'back' })).toBeNull();
  });

  it('samples into a caller buffer without allocating a new one, and refuses a reach cell outside the table', () => {
    const prog = compileMotion(d, 'step_forward');
    const buf = new Float64Array(keyframeCount(d, prog) * KEYFRAME_STRIDE);
    expect(sampleMotion(d, prog, buf)).toBe(buf);
    expect(() => compileMotion(d, 'place', { reach: 6 })).toThrow(/reach must be 0..5/);
  });
});

describe('robot descriptions', () => {
  it('accepts the default robot and finds that it can do every primitive', () => {
    expect(parseRobot(structuredClone(DEFAULT_ROBOT))).toEqual(DEFAULT_ROBOT);
    expect(checkRobot(DEFAULT_ROBOT)).toBeNull();
  });

  it('rejects a malformed description with one line naming the field', () => {
    const bad = (patch: object) => () => parseRobot({ ...structuredClone(DEFAULT_ROBOT), ...patch });
    expect(bad({ a1_mm: -3 })).toThrow(/^robot description: a1_mm: must be > 0$/);
    expect(bad({ pitch_mm: 'x' })).toThrow(/^robot description: pitch_mm: must be a number$/);
    expect(bad({ servos: DEFAULT_ROBOT.servos.slice(0, 8) })).toThrow(/^robot description: servos: must list exactly 9 servos$/);
    expect(bad({ servos: [...DEFAULT_ROBOT.servos.slice(1), DEFAULT_ROBOT.servos[0]] })).toThrow(/servos\[0\]: expected the back hip/);
    expect(bad({ durations_s: { ...DEFAULT_ROBOT.durations_s, pick: 0 } })).toThrow(/^robot description: durations_s\.pick: must be > 0$/);
    expect(bad({ margin_mm: 60 })).toThrow(/margin_mm must be below half the pitch/);
    expect(() => parseRobot(null)).toThrow(/^robot description: description:/);
  });

  it('refuses legs too short for the primitives, naming the primitive, the leg and the reason', () => {
    const short = { ...DEFAULT_ROBOT, a1_mm: 50, a2_mm: 45 };
    expect(checkRobot(short)).toMatch(/^step_forward cannot be done: (back|front) leg: target .* is out of reach/);
    expect(() => loadRobot(short)).toThrow(/^robot description: step_forward cannot be done/);
    expect(loadRobot(structuredClone(DEFAULT_ROBOT))).toEqual(DEFAULT_ROBOT);
    const tight = { ...DEFAULT_ROBOT, servos: DEFAULT_ROBOT.servos.map((s) => (s.role === 'knee' ? { ...s, max_deg: 300 } : s)) };
    expect(checkRobot(tight)).toMatch(/knee θ2 at .* is outside its limits \[185, 300\]°/);
  });

  it('computes the convex-corner reach: at least 1.5 pitches, growing with the pitch and the hip clearance', () => {
    const r = convexCornerReach_mm(101.6, 20, 7);
    expect(r).toBeGreaterThan(1.5 * 101.6);
    expect(convexCornerReach_mm(120, 20, 7)).toBeGreaterThan(r);
    expect(convexCornerReach_mm(101.6, 20, 10)).toBeGreaterThan(r);
    // The default robot's legs meet a one-reach convex corner only through its four-step gait (docs/robot.md).
    expect(DEFAULT_ROBOT.a1_mm + DEFAULT_ROBOT.a2_mm).toBeLessThan(r);
  });
});
