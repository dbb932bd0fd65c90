// Bad input of any kind gives the module's own one-line error, never another exception or a hang.
import { readFileSync } from 'node:fs';
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { FrepError, frepToGrid } from '../../src/core/lattice/frep/index.ts';
import { StructureError, parseStructureJson } from '../../src/core/lattice/structure-file.ts';
import { STRUCTURE_CHUNK, VoxError, readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { ShapeError, shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { PlanFileError, parsePlan } from '../../src/core/plan/planfile.ts';
import { parseClientMessage } from '../../src/core/protocol/messages.ts';
import { describe as describeValue, jsonDepthProblem, MAX_JSON_DEPTH } from '../../src/core/schema-issue.ts';
import { StlError, voxelizeStl } from '../../src/io/stl.ts';
import { asciiStl, binaryStl, boxMesh, type Tri } from './stl-meshes.ts';

function outcome(fn: () => unknown, errorClass: new (...a: never[]) => Error): boolean {
  try { fn(); return true; } catch (e) {
    return e instanceof errorClass && !(e as Error).message.includes('\n');
  }
}

/** A message fit for a terminal: one line, short, no control characters. */
const shortLine = (m: string) => m.length <= 300 && !/[\u0000-\u001f\u007f-\u009f]/.test(m);

/** Like `outcome`, and the error is a short printable line. */
function refusedShort(fn: () => unknown, errorClass: new (...a: never[]) => Error): boolean {
  try { fn(); return true; } catch (e) {
    return e instanceof errorClass && shortLine((e as Error).message);
  }
}

/**
 * JSON text of values that broke the readers: arrays or objects nested thousands deep (JSON.stringify of
 * one, to quote it in a message, overflowed the stack at 5 000 levels), strings of 100 000 characters
 * with control characters in them, keys like that.
 */
const hostileJson = fc.oneof(
  fc.integer({ min: 1000, max: 20_000 }).map((n) => '['.repeat(n) + ']'.repeat(n)),
  fc.integer({ min: 1000, max: 20_000 }).map((n) => '{"a":'.repeat(n) + '1' + '}'.repeat(n)),
  fc.integer({ min: 1000, max: 20_000 }).map((n) => '[{"k":'.repeat(n) + '0' + '}]'.repeat(n)),
  fc.constantFrom('"\u009b[2J' + 'x'.repeat(100_000) + '"', `{"${'\u001b'.repeat(3)}${'k'.repeat(100_000)}":1}`, '1e400', '-0'),
  fc.jsonValue({ maxDepth: 2 }).map((v) => JSON.stringify(v)),
);

/** A JSON object text whose field `key` is `value` (text), the other fields those of `base`. */
function withField(base: Record<string, unknown>, key: string, value: string): string {
  const fields = Object.entries(base).filter(([k]) => k !== key).map(([k, v]) => `${JSON.stringify(k)}:${JSON.stringify(v)}`);
  fields.splice(Math.min(1, fields.length), 0, `${JSON.stringify(key)}:${value}`);
  return `{${fields.join(',')}}`;
}

const cat = new Uint8Array(readFileSync('tests/fixtures/vox/chr_cat.vox'));

/**
 * Runs of every property, times this: 1 in the suite (each property well under 2 s); `npm run bench fuzz`
 * runs them 20 times longer (bench/fuzz.bench.ts), the same seeds going on to new inputs.
 */
const SCALE = Number(process.env.LATTICEWORK_FUZZ_SCALE ?? '1');

describe('fuzzing the readers', () => {
  it('a .vox file with random bytes overwritten or cut short is read or refused with a VoxError', () => {
    fc.assert(fc.property(
      fc.array(fc.tuple(fc.nat(cat.length - 1), fc.integer({ min: 0, max: 255 })), { minLength: 1, maxLength: 6 }),
      fc.nat(cat.length),
      (edits, cut) => {
        const b = cat.slice(0, Math.max(cut, 1));
        for (const [i, v] of edits) if (i < b.length) b[i] = v;
        return outcome(() => structureFromVox(readVox(b)), VoxError);
      }), { numRuns: 500 * SCALE, seed: 3 });
  });

  it('a .vox file of random chunks with random sizes and counts (up to 2³² - 1) is read or refused with a VoxError, at once and without allocating what they claim', () => {
    const u32 = fc.oneof(fc.integer({ min: 0, max: 300 }), fc.constantFrom(2 ** 31, 2 ** 32 - 1, 2 ** 31 - 1, 1e9));
    const chunk = fc.oneof(
      fc.tuple(fc.constant('SIZE'), fc.array(fc.oneof(fc.integer({ min: -2, max: 300 }), fc.constant(2 ** 31 - 1)), { minLength: 0, maxLength: 4 })).map(([id, v]) => ({ id, words: v })),
      fc.tuple(fc.constant('XYZI'), u32, fc.uint8Array({ maxLength: 64 })).map(([id, n, b]) => ({ id, words: [n], bytes: b })),
      fc.tuple(fc.constantFrom('RGBA', 'PACK', 'nTRN', 'MAIN', STRUCTURE_CHUNK), fc.uint8Array({ maxLength: 40 })).map(([id, b]) => ({ id, words: [], bytes: b })),
      fc.tuple(fc.constant(STRUCTURE_CHUNK), fc.constantFrom('{"origin":[0,0,0],"seed":' + '['.repeat(5000) + ']'.repeat(5000) + '}', '{"origin":[1e300,0,0]}', '{"origin":[0,0,0],"stations":[{"id":"S","supply":[0,0,0]}]}', 'null', '[]'))
        .map(([id, t]) => ({ id, words: [], bytes: new TextEncoder().encode(t) })),
    );
    const build = (chunks: { id: string; words: number[]; bytes?: Uint8Array }[], lie: number | null) => {
      const parts = chunks.map((c) => {
        const content = new Uint8Array(4 * c.words.length + (c.bytes?.length ?? 0));
        const v = new DataView(content.buffer);
        c.words.forEach((w, i) => v.setUint32(4 * i, w >>> 0, true));
        content.set(c.bytes ?? [], 4 * c.words.length);
        const out = new Uint8Array(12 + content.length), ov = new DataView(out.buffer);
        for (let k = 0; k < 4; k++) out[k] = c.id.charCodeAt(k);
        ov.setUint32(4, content.length, true);
        out.set(content, 12);
        return out;
      });
      const children = parts.reduce((n, p) => n + p.length, 0);
      const file = new Uint8Array(20 + children), fv = new DataView(file.buffer);
      file.set(new TextEncoder().encode('VOX '), 0); fv.setInt32(4, 150, true);
      file.set(new TextEncoder().encode('MAIN'), 8); fv.setUint32(16, lie ?? children, true);
      let o = 20;
      for (const p of parts) { file.set(p, o); o += p.length; }
      return file;
    };
    fc.assert(fc.property(fc.array(chunk, { maxLength: 8 }), fc.option(u32), (chunks, lie) => {
      const t0 = performance.now();
      const ok = outcome(() => structureFromVox(readVox(build(chunks, lie))), VoxError);
      return ok && performance.now() - t0 < 200;
    }), { numRuns: 1500 * SCALE, seed: 31 });
  });

  it('a structure file with random JSON in any field is read or refused with a StructureError', () => {
    const value = fc.jsonValue({ maxDepth: 3 });
    fc.assert(fc.property(
      fc.record({ format: fc.oneof(fc.constant('latticework/structure'), value), version: fc.oneof(fc.constant(1), value),
        pitch_mm: value, voxels: fc.oneof(fc.array(fc.array(fc.integer({ min: -3, max: 3 }), { minLength: 2, maxLength: 4 })), value),
        seed: value, stations: fc.oneof(fc.array(fc.record({ id: fc.string(), supply: value })), value) }, { requiredKeys: [] }),
      fc.boolean(),
      (doc, truncate) => {
        let text = JSON.stringify(doc);
        if (truncate) text = text.slice(0, Math.floor(text.length / 2));
        return outcome(() => parseStructureJson(text), StructureError);
      }), { numRuns: 1000 * SCALE, seed: 5 });
  });

  it('random f-rep text is evaluated or refused with a FrepError', () => {
    const token = fc.constantFrom('x', 'y', 'z', '1', '2.5', '+', '-', '*', '/', '^', '(', ')', ',', 'sin', 'sphere', 'max', 'box',
      'rotate', '.', '[', ']', '"', '?', ':', 'constructor', '__proto__', 'this', ' ', '!', '&&', 'e', 'pi', '1e400');
    fc.assert(fc.property(fc.array(token, { maxLength: 25 }), (tokens) =>
      outcome(() => frepToGrid(tokens.join(''), { min: [-2, -2, -2], max: [2, 2, 2] }), FrepError)), { numRuns: 2000 * SCALE, seed: 9 });
  });

  it('random shape specs give a structure or a ShapeError', () => {
    fc.assert(fc.property(fc.string({ maxLength: 20 }), fc.constantFrom('beam', 'plate', 'cube', 'enclosure', 'pyramid', 'branch', 'stairs', 'toString'),
      (tail, name) => outcome(() => shapeFromSpec(`${name}${tail}`), ShapeError)), { numRuns: 1000 * SCALE, seed: 13 });
  });

  it('a structure file with a value nested 20 000 deep or 100 000 characters long in any field is refused with one short line', () => {
    const base = { format: 'latticework/structure', version: 1, pitch_mm: 50, voxels: [[0, 0, 0]], seed: [[1, 0, 0]], stations: [{ id: 'S', supply: [2, 0, 0] }] };
    const key = fc.constantFrom('format', 'version', 'pitch_mm', 'voxels', 'seed', 'stations', 'supports', 'extra');
    fc.assert(fc.property(key, hostileJson, fc.boolean(), (k, value, inCell) => {
      const text = inCell && k !== 'format' && k !== 'version' ? withField(base, k, `[${value}]`) : withField(base, k, value);
      return refusedShort(() => parseStructureJson(text), StructureError);
    }), { numRuns: 150 * SCALE, seed: 17 });
  });

  it('a plan file with a value nested 20 000 deep or 100 000 characters long in any field is refused with one short line', () => {
    const base = JSON.parse(readFileSync('tests/fixtures/plan-contract-example.json', 'utf8')) as Record<string, unknown>;
    const key = fc.constantFrom('format', 'version', 'pitch_mm', 'gravity', 'seed', 'target', 'stations', 'robots', 'motions', 'stats');
    fc.assert(fc.property(key, hostileJson, (k, value) => refusedShort(() => parsePlan(withField(base, k, value)), PlanFileError)),
      { numRuns: 150 * SCALE, seed: 19 });
  });

  it('a bridge message with a value nested 20 000 deep or 100 000 characters long in any field is answered with one short line, never a throw', () => {
    const key = fc.constantFrom('op', 'id', 'version', 'client', 'robot', 'motion', 'start', 'retries', 'other');
    const op = fc.constantFrom('hello', 'ping', 'motion', 'run', 'estop');
    fc.assert(fc.property(op, key, hostileJson, (o, k, value) => {
      const r = parseClientMessage(withField({ op: o, id: 1, robot: 'R1', motion: 'SF:d=1' }, k, value));
      return r.ok || shortLine(r.message);
    }), { numRuns: 300 * SCALE, seed: 23 });
  });

  it('quotes a value as JSON.stringify starts it, in at most 40 characters, whatever its size or depth', () => {
    expect(describeValue({ a: [1, 'x', null, true], b: { c: -0.5 } })).toBe(JSON.stringify({ a: [1, 'x', null, true], b: { c: -0.5 } }));
    expect(describeValue([NaN, undefined, Infinity])).toBe('[NaN,null,Infinity]');
    expect(describeValue('\u009b2J')).toBe('"\\u009b2J"');
    expect(describeValue(JSON.parse('['.repeat(100_000) + ']'.repeat(100_000)))).toBe(`${'['.repeat(37)}...`);
    const huge = Array.from({ length: 1_000_000 }, (_, i) => i);
    const t0 = performance.now();
    expect(describeValue(huge)).toBe(`${JSON.stringify(huge.slice(0, 20)).slice(0, 37)}...`);
    expect(performance.now() - t0).toBeLessThan(500); // reads 16 of the million: about 0.01 ms (JSON.stringify of it: 60 ms)
  });

  it('finds JSON nested deeper than 64 levels where it starts, counting no bracket inside a string, escaped quotes included', () => {
    const at = (n: number) => '['.repeat(n) + ']'.repeat(n);
    expect(jsonDepthProblem(at(MAX_JSON_DEPTH))).toBeNull();
    expect(jsonDepthProblem(`{"a":\n ${at(MAX_JSON_DEPTH)}}`)).toBe('nested deeper than 64 levels at line 2 column 65');
    expect(jsonDepthProblem(JSON.stringify({ a: `\\"${'['.repeat(1000)}`, b: '\\', c: [[1]] }))).toBeNull();
    expect(jsonDepthProblem(`"${'{'.repeat(1000)}"`)).toBeNull();
    // Agrees with JSON.parse's own nesting on any valid JSON.
    const depth = (v: unknown): number => (v !== null && typeof v === 'object' ? 1 + Math.max(0, ...Object.values(v as object).map(depth)) : 0);
    fc.assert(fc.property(fc.jsonValue({ maxDepth: 70 }), (v) => {
      const text = JSON.stringify(v);
      return (jsonDepthProblem(text) === null) === (depth(JSON.parse(text)) <= MAX_JSON_DEPTH);
    }), { numRuns: 300 * SCALE, seed: 29 });
  });

  it('a binary STL of random triangles (NaN, infinite, huge and tiny coordinates), with a header count that lies or the file cut short, is voxelized or refused with one short StlError line, in well under a second', () => {
    const coordinate = fc.oneof(fc.double({ min: -10, max: 10, noNaN: true }), fc.constantFrom(NaN, Infinity, -Infinity, 3e38, -3e38, 1e-38, 0, -0));
    const triangle = fc.tuple(...[0, 1, 2].map(() => fc.tuple(coordinate, coordinate, coordinate))) as fc.Arbitrary<Tri>;
    const count = fc.oneof(fc.nat(40), fc.constantFrom(2 ** 32 - 1, 2 ** 31, 1e9, 5_000_001));
    fc.assert(fc.property(fc.array(triangle, { maxLength: 30 }), fc.boolean(), fc.option(count), fc.option(fc.nat(2000)), fc.boolean(), fc.integer({ min: 1, max: 16 }),
      (tris, box, lie, cut, solid, cells) => {
        let b = binaryStl(box ? [...boxMesh([0, 0, 0], [3, 2, 1]), ...tris] : tris);
        if (lie !== null) new DataView(b.buffer).setUint32(80, lie, true);
        if (cut !== null) b = b.slice(0, cut);
        if (solid) b.set(new TextEncoder().encode('solid binary').subarray(0, b.length), 0);
        const t0 = performance.now();
        return refusedShort(() => voxelizeStl(b, { cellsAlongLongest: cells }), StlError) && performance.now() - t0 < 1000;
      }), { numRuns: 400 * SCALE, seed: 41 });
  });

  it('an ASCII STL with lines dropped, repeated, swapped or garbled, numbers replaced by nan, inf or 1e400, or the text cut anywhere, is voxelized or refused with one short StlError line', () => {
    const lines = new TextDecoder().decode(asciiStl(boxMesh([0, 0, 0], [3, 2, 1]))).split('\n');
    const edit = fc.oneof(
      fc.tuple(fc.constant('drop'), fc.nat(lines.length - 1), fc.constant('')),
      fc.tuple(fc.constant('repeat'), fc.nat(lines.length - 1), fc.constant('')),
      fc.tuple(fc.constant('swap'), fc.nat(lines.length - 1), fc.constant('')),
      fc.tuple(fc.constant('number'), fc.nat(lines.length - 1), fc.constantFrom('nan', 'inf', '-inf', '1e400', '', '-', '0x10', '1e38', '1,5', '.')),
      fc.tuple(fc.constant('line'), fc.nat(lines.length - 1), fc.oneof(fc.string({ maxLength: 30 }), fc.constantFrom('solid x', 'endsolid', 'facet', 'outer loop', 'endloop', 'vertex 1 2', '\u0000'))),
    );
    fc.assert(fc.property(fc.array(edit, { minLength: 1, maxLength: 4 }), fc.option(fc.nat(4000)), fc.integer({ min: 1, max: 16 }), (edits, cut, cells) => {
      const l = [...lines];
      for (const [kind, i, text] of edits) {
        if (kind === 'drop') l.splice(i, 1);
        else if (kind === 'repeat') l.splice(i, 0, l[i] ?? '');
        else if (kind === 'swap') [l[i], l[(i + 1) % l.length]] = [l[(i + 1) % l.length], l[i]];
        else if (kind === 'number') l[i] = (l[i] ?? '').replace(/-?[0-9.]+e[-+][0-9]+/, text);
        else l.splice(i, 0, text);
      }
      let t = l.join('\n');
      if (cut !== null) t = t.slice(0, cut);
      const t0 = performance.now();
      return refusedShort(() => voxelizeStl(new TextEncoder().encode(t), { cellsAlongLongest: cells }), StlError) && performance.now() - t0 < 1000;
    }), { numRuns: 600 * SCALE, seed: 43 });
  });

  it('never grows without bound: a long run of nested calls or signs is refused with an FrepError', () => {
    expect(outcome(() => frepToGrid('sin('.repeat(1000) + 'x' + ')'.repeat(1000), { min: [0, 0, 0], max: [1, 1, 1] }), FrepError)).toBe(true);
    expect(outcome(() => frepToGrid('-'.repeat(4000) + 'x', { min: [0, 0, 0], max: [1, 1, 1] }), FrepError)).toBe(true);
  });
});
