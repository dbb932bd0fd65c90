import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { DEFAULT_ROBOT } from '../../src/core/robot/description.ts';
import {
  MAX_MOTION_CHARS, MNEMONIC, MotionStringError, decodeKeyframeChunk, decodeKeyframes, decodeMotion, encodeKeyframes, encodeMotion,
  nominalDuration_s, reachIndex, type Motion,
} from '../../src/core/robot/motion-string.ts';
import { MOTION_TYPES, REACH } from '../../src/core/robot/primitives.ts';
import { KEYFRAME_STRIDE, motionKeyframes } from '../../src/core/robot/trajectory.ts';
import { VARIANTS } from './helpers.ts';

const CHARSET = /^[A-Za-z0-9_.,:;+=-]+$/;

const motion: fc.Arbitrary<Motion> = fc.constantFrom(...MOTION_TYPES).chain((type): fc.Arbitrary<Motion> => {
  const duration_ms = fc.integer({ min: 1, max: 3_600_000 });
  if (type === 'grip' || type === 'ungrip') return fc.record({ type: fc.constant(type), duration_ms, foot: fc.constantFrom('back' as const, 'front' as const) });
  if (type === 'pick' || type === 'place') return fc.record({ type: fc.constant(type), duration_ms, reach: fc.integer({ min: 0, max: REACH.length - 1 }) });
  return fc.record({ type: fc.constant(type), duration_ms, carrying: fc.constant(true) }, { requiredKeys: ['type', 'duration_ms'] });
});

describe('motion strings', () => {
  it('round-trip every motion losslessly, within the radio charset and length, starting with the mnemonic', () => {
    fc.assert(fc.property(motion, (m) => {
      const s = encodeMotion(m);
      expect(s).toMatch(CHARSET);
      expect(s.length).toBeLessThanOrEqual(MAX_MOTION_CHARS);
      expect(s.startsWith(`${MNEMONIC[m.type]}:`)).toBe(true);
      expect(decodeMotion(s)).toEqual(m);
      expect(encodeMotion(decodeMotion(s))).toBe(s);
    }), { numRuns: 1000 });
  });

  it('encode a step forward of 10 s as SF:d=10000 and a place ahead above plane carrying as PL:d=9500,r=3', () => {
    expect(encodeMotion({ type: 'step_forward', duration_ms: 10000 })).toBe('SF:d=10000');
    expect(encodeMotion({ type: 'place', duration_ms: 9500, reach: 3 })).toBe('PL:d=9500,r=3');
    expect(encodeMotion({ type: 'grip', duration_ms: 2000, foot: 'back' })).toBe('GR:d=2000,f=B');
  });

  it('find the reach index of a target cell from a pose, or -1 out of reach', () => {
    const pose = { back: { cell: [0, 0, 0] as [number, number, number], face: '+z' as const }, front: { cell: [1, 0, 0] as [number, number, number], face: '+z' as const } };
    expect(reachIndex(pose, [2, 0, 0])).toBe(0);
    expect(reachIndex(pose, [1, 1, 1])).toBe(4);
    expect(reachIndex(pose, [3, 0, 0])).toBe(-1);
  });

  it('give every motion type a distinct mnemonic', () => {
    expect(new Set(Object.values(MNEMONIC)).size).toBe(MOTION_TYPES.length);
  });

  it('reject malformed strings with one line saying what is wrong', () => {
    const bad: [string, RegExp][] = [
      ['XX:d=1', /unknown motion mnemonic "XX"/],
      ['SF', /no ':'/],
      ['SF:d=10 000', /contains " "/],
      ['SF:d=10*5', /contains "\*"/],
      ['SF:d=01', /whole decimal number/],
      ['SF:d=0', /duration_ms must be a whole number from 1/],
      ['SF:x=1', /unknown field "x"/],
      ['SF:d=1,d=2', /field d appears twice/],
      ['SF:c=1,d=5', /canonical field order/],
      ['SF:d=5,f=B', /step_forward takes no foot/],
      ['GR:d=5', /grip needs a foot/],
      ['PL:d=5,r=6', /reach must be 0..5/],
      ['PK:d=5', /pick needs a reach cell/],
      ['SF:d=5,c=0', /c must be 1/],
      ['SF:d', /not key=value/],
      [`SF:d=${'1'.repeat(240)}`, /more than 240/],
    ];
    for (const [s, re] of bad) {
      expect(() => decodeMotion(s), s).toThrow(MotionStringError);
      expect(() => decodeMotion(s), s).toThrow(re);
    }
  });

  it('give the nominal duration of each primitive from the timing table (Table II: about 10 s a motion)', () => {
    for (const t of MOTION_TYPES) expect(nominalDuration_s(t)).toBe(DEFAULT_ROBOT.durations_s[t]);
    expect(nominalDuration_s('step_forward')).toBe(10);
    expect(nominalDuration_s('step_forward', { ...DEFAULT_ROBOT, durations_s: { ...DEFAULT_ROBOT.durations_s, step_forward: 9.5 } })).toBe(9.5);
  });
});

describe('keyframe strings', () => {
  it.each(VARIANTS)('$name: chunks fit the radio, and decode to the keyframes rounded to 1 ms and 0.01°', ({ type, opts }) => {
    const k = motionKeyframes(DEFAULT_ROBOT, type, opts);
    const chunks = encodeKeyframes(type, k);
    for (const c of chunks) {
      expect(c).toMatch(CHARSET);
      expect(c.length).toBeLessThanOrEqual(MAX_MOTION_CHARS);
      expect(c.startsWith(`K${MNEMONIC[type]}:`)).toBe(true);
    }
    const back = decodeKeyframes(chunks);
    expect(back.type).toBe(type);
    expect(back.frames.length).toBe(k.length);
    for (let i = 0; i < k.length; i++) expect(Math.abs(back.frames[i] - k[i])).toBeLessThanOrEqual(i % KEYFRAME_STRIDE === 0 ? 0.0005 + 1e-12 : 0.005 + 1e-12);
    expect(encodeKeyframes(type, back.frames)).toEqual(chunks);
  });

  it('round-trip quantised keyframes exactly', () => {
    const row = fc.tuple(fc.integer({ min: 0, max: 3_600_000 }), ...Array.from({ length: 9 }, () => fc.integer({ min: -72000, max: 72000 })));
    fc.assert(fc.property(fc.constantFrom(...MOTION_TYPES), fc.array(row, { minLength: 1, maxLength: 40 }), (type, rows) => {
      const frames = Float64Array.from(rows.flatMap(([t, ...a]) => [t / 1000, ...a.map((v) => v / 100)]));
      const chunks = encodeKeyframes(type, frames);
      const back = decodeKeyframes(chunks);
      expect(Array.from(back.frames)).toEqual(Array.from(frames));
      expect(encodeKeyframes(type, back.frames)).toEqual(chunks);
    }), { numRuns: 300 });
  });

  it('reject chunks that are malformed, out of order or of different motions', () => {
    const k = motionKeyframes(DEFAULT_ROBOT, 'turn_90');
    const chunks = encodeKeyframes('turn_90', k);
    expect(chunks.length).toBeGreaterThan(1);
    expect(() => decodeKeyframes([chunks[1], chunks[0]])).toThrow(/chunk starts at \d+, expected 0/);
    expect(() => decodeKeyframes([chunks[0], encodeKeyframes('step_back', k)[1]])).toThrow(/mix turn_90 and step_back/);
    expect(() => decodeKeyframes([])).toThrow(/no keyframe strings/);
    expect(() => decodeKeyframeChunk('KSF:0:1,2,3')).toThrow(/has 3 numbers, expected 10/);
    expect(() => decodeKeyframeChunk('KSF:0:0,0,0,0,0,0,0,0,0,-0')).toThrow(/not canonical/);
    expect(() => decodeKeyframeChunk('SF:0:0')).toThrow(/K<MN>/);
    expect(() => encodeKeyframes('turn_90', new Float64Array(7))).toThrow(/whole rows of 10/);
    expect(() => encodeKeyframes('turn_90', new Float64Array(10).fill(NaN))).toThrow(/non-finite/);
  });
});
