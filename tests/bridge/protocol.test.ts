// The shared protocol code (src/core/protocol): radio line codec and WebSocket message schemas.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import fc from 'fast-check';
import { crc8, decodeRadio, encodeRadio, footSeated, type RadioPacket } from '../../src/core/protocol/radio.ts';
import { parseClientMessage, parseServerMessage } from '../../src/core/protocol/messages.ts';
import { planIdentity } from '../../src/core/protocol/plan-id.ts';
import { realPlan } from './harness.ts';

const robot = fc.stringMatching(/^[A-Za-z0-9][A-Za-z0-9_]{0,7}$/);
const seq = fc.integer({ min: 1, max: 0xffff_ffff });
const sensors = fc.tuple(fc.boolean(), fc.boolean(), fc.boolean(), fc.boolean());
const packet: fc.Arbitrary<RadioPacket> = fc.oneof(
  fc.record({ t: fc.constant('M' as const), robot, seq, motion: fc.stringMatching(/^[A-Za-z][A-Za-z0-9_.,:;+\-=]{0,239}$/) }),
  fc.record({ t: fc.constantFrom('X' as const, 'R' as const, 'Q' as const), robot: fc.oneof(robot, fc.constant('_')) }),
  fc.record({ t: fc.constant('H' as const), robot, version: fc.nat(99), state: fc.constantFrom('READY' as const, 'BUSY' as const, 'STOPPED' as const), last: fc.nat() }),
  fc.record({ t: fc.constant('A' as const), robot, seq }),
  fc.record({ t: fc.constant('D' as const), robot, seq, foot: fc.constantFrom('B' as const, 'F' as const, '-' as const), sensors }),
  fc.record({ t: fc.constant('E' as const), robot, seq, code: fc.constantFrom('SEAT' as const, 'MOTION' as const, 'STOPPED' as const, 'BUSY' as const) }),
  fc.record({ t: fc.constant('S' as const), robot, n: fc.nat(), sensors }),
);

describe('radio lines', () => {
  it('use CRC-8/SMBUS, whose check value for "123456789" is F4', () => {
    expect(crc8('123456789')).toBe(0xf4);
    expect(encodeRadio({ t: 'A', robot: 'R1', seq: 7 })).toBe(`$A R1 7*${crc8('A R1 7').toString(16).toUpperCase().padStart(2, '0')}`);
  });

  it('decode to the packet they were encoded from', () => {
    fc.assert(fc.property(packet, (p) => {
      const d = decodeRadio(encodeRadio(p));
      expect(d).toEqual({ ok: true, packet: p });
    }));
  });

  it('are rejected when any single character is changed', () => {
    fc.assert(fc.property(packet, fc.nat(), fc.integer({ min: 1, max: 127 }), (p, at, delta) => {
      const line = encodeRadio(p);
      const i = at % line.length;
      const changed = line.slice(0, i) + String.fromCharCode(((line.charCodeAt(i) + delta) % 128) || 1) + line.slice(i + 1);
      if (changed !== line) expect(decodeRadio(changed).ok).toBe(false);
    }));
  });

  it('reject garbage with a one-line reason and never throw', () => {
    fc.assert(fc.property(fc.string({ maxLength: 400 }), (s) => {
      const d = decodeRadio(s);
      if (!d.ok) expect(d.error).not.toContain('\n');
    }));
    expect(decodeRadio('$A R1 7*00')).toMatchObject({ ok: false, error: expect.stringMatching(/bad checksum/) });
    expect(decodeRadio('hello')).toMatchObject({ ok: false });
    expect(decodeRadio(`$${'M R1 1 '.padEnd(400, 'x')}*00`)).toMatchObject({ ok: false, error: expect.stringMatching(/longer/) });
  });

  it('in the firmware reference (docs/protocol.md) all carry correct checksums', () => {
    const lines = [...readFileSync('docs/protocol.md', 'utf8').matchAll(/(?:→|Example: `)\s*(\$[^\s`]+(?: [^\s`*]+)*\*[0-9A-F]{2})/g)].map((m) => m[1]);
    expect(lines.length).toBeGreaterThanOrEqual(10);
    for (const line of lines) expect([line, decodeRadio(line).ok]).toEqual([line, true]);
  });

  it('accept a trailing carriage return', () => {
    expect(decodeRadio(`${encodeRadio({ t: 'Q', robot: '_' })}\r`)).toEqual({ ok: true, packet: { t: 'Q', robot: '_' } });
  });

  it('refuse to encode a motion outside the alphabet, a broadcast motion or sequence number 0', () => {
    expect(() => encodeRadio({ t: 'M', robot: 'R1', seq: 1, motion: 'step forward' })).toThrow(/motion string/);
    expect(() => encodeRadio({ t: 'M', robot: 'R1', seq: 1, motion: `s${'x'.repeat(240)}` })).toThrow(/motion string/);
    expect(() => encodeRadio({ t: 'M', robot: '_', seq: 1, motion: 'step' })).toThrow(/robot id/);
    expect(() => encodeRadio({ t: 'A', robot: 'R1', seq: 0 })).toThrow(/seq/);
  });

  it('count a foot as seated only when both of its sensors are engaged', () => {
    expect(footSeated('B', [true, true, false, false])).toBe(true);
    expect(footSeated('B', [true, false, true, true])).toBe(false);
    expect(footSeated('F', [true, true, true, false])).toBe(false);
    expect(footSeated('-', [false, false, false, false])).toBe(true);
  });
});

describe('WebSocket messages', () => {
  it('parse a valid client request', () => {
    expect(parseClientMessage('{"op":"motion","id":3,"robot":"R1","motion":"step"}')).toEqual({ ok: true, msg: { op: 'motion', id: 3, robot: 'R1', motion: 'step' } });
  });

  it('name the problem and keep the request id of an invalid one', () => {
    expect(parseClientMessage('{"op":"motion","id":"a","robot":"R1","motion":5}')).toMatchObject({ ok: false, code: 'bad_message', id: 'a', message: expect.stringMatching(/motion/) });
    expect(parseClientMessage('{"op":"fly","id":9}')).toMatchObject({ ok: false, code: 'unknown_op', id: 9 });
    expect(parseClientMessage('{"op":"ping","id":1,"extra":true}')).toMatchObject({ ok: false, code: 'bad_message' });
    expect(parseClientMessage('[1,2]')).toMatchObject({ ok: false, code: 'bad_message', id: null });
    expect(parseClientMessage('{')).toMatchObject({ ok: false, code: 'bad_json', id: null });
  });

  it('never throw on arbitrary input', () => {
    fc.assert(fc.property(fc.oneof(fc.string(), fc.json()), (s) => {
      const p = parseClientMessage(s);
      if (!p.ok) expect(p.message).not.toContain('\n');
      parseServerMessage(s);
    }));
  });

  it('validate server messages on the client side', () => {
    expect(parseServerMessage('{"op":"sensor","seq":1,"robot":"R1","n":4,"sensors":[true,true,false,true]}').ok).toBe(true);
    expect(parseServerMessage('{"op":"sensor","seq":0,"robot":"R1","n":4,"sensors":[true]}').ok).toBe(false);
  });
});

describe('plan identity', () => {
  const plan = realPlan('beam:3', 2);
  const copy = () => JSON.parse(JSON.stringify(plan)) as typeof plan;

  it('is 16 hex digits, and the same for a plan exported and read again with other statistics, pitch or extra fields', () => {
    const id = planIdentity(plan);
    expect(id).toMatch(/^[0-9a-f]{16}$/);
    const again = { ...copy(), pitch_mm: 50, stats: { makespan_s: 1, motions: 1, note: 'x' }, supports: [] };
    expect(planIdentity(again)).toBe(id);
  });

  it('differs when one motion differs in time, type, pose, cell or robot, when two motions swap, or when a robot starts elsewhere', () => {
    const id = planIdentity(plan);
    const moved = plan.motions.findIndex((m) => m.pose);
    const placed = plan.motions.findIndex((m) => m.type === 'place');
    const variants: ((p: typeof plan) => void)[] = [
      (p) => { p.motions[0].t1 += 0.5; },
      (p) => { p.motions[moved].type = 'step_back'; },
      (p) => { p.motions[moved].pose!.front.face = '-z'; },
      (p) => { p.motions[placed].cell![0] += 1; },
      (p) => { p.motions[0].robot = p.motions[0].robot === 'R1' ? 'R2' : 'R1'; },
      (p) => { [p.motions[0], p.motions[1]] = [p.motions[1], p.motions[0]]; },
      (p) => { p.robots[0].start.back.cell[2] += 1; },
    ];
    const ids = variants.map((change) => { const p = copy(); change(p); return planIdentity(p); });
    for (const other of ids) expect(other).not.toBe(id);
    expect(new Set(ids).size).toBe(ids.length);
  });
});
