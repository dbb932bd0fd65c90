// Bad input of any kind gives the module's own one-line error, never another exception or a hang.
import { readFileSync } from 'node:fs';
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { FrepError, frepToGrid } from '../../src/core/lattice/frep/index.ts';
import { StructureError, parseStructureJson } from '../../src/core/lattice/structure-file.ts';
import { VoxError, readVox, structureFromVox } from '../../src/core/lattice/vox.ts';
import { ShapeError, shapeFromSpec } from '../../src/core/lattice/shapes.ts';

function outcome(fn: () => unknown, errorClass: new (...a: never[]) => Error): boolean {
  try { fn(); return true; } catch (e) {
    return e instanceof errorClass && !(e as Error).message.includes('\n');
  }
}

const cat = new Uint8Array(readFileSync('/work/shared/data/vox/chr_cat.vox'));

describe('fuzzing the readers', () => {
  it('a .vox file with random bytes overwritten or cut short is read or refused with a VoxError', () => {
    fc.assert(fc.property(
      fc.array(fc.tuple(fc.nat(cat.length - 1), fc.integer({ min: 0, max: 255 })), { minLength: 1, maxLength: 6 }),
      fc.nat(cat.length),
      (edits, cut) => {
        const b = cat.slice(0, Math.max(cut, 1));
        for (const [i, v] of edits) if (i < b.length) b[i] = v;
        return outcome(() => structureFromVox(readVox(b)), VoxError);
      }), { numRuns: 500, seed: 3 });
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
      }), { numRuns: 1000, seed: 5 });
  });

  it('random f-rep text is evaluated or refused with a FrepError', () => {
    const token = fc.constantFrom('x', 'y', 'z', '1', '2.5', '+', '-', '*', '/', '^', '(', ')', ',', 'sin', 'sphere', 'max', 'box',
      'rotate', '.', '[', ']', '"', '?', ':', 'constructor', '__proto__', 'this', ' ', '!', '&&', 'e', 'pi', '1e400');
    fc.assert(fc.property(fc.array(token, { maxLength: 25 }), (tokens) =>
      outcome(() => frepToGrid(tokens.join(''), { min: [-2, -2, -2], max: [2, 2, 2] }), FrepError)), { numRuns: 2000, seed: 9 });
  });

  it('random shape specs give a structure or a ShapeError', () => {
    fc.assert(fc.property(fc.string({ maxLength: 20 }), fc.constantFrom('beam', 'plate', 'cube', 'enclosure', 'pyramid', 'branch', 'stairs', 'toString'),
      (tail, name) => outcome(() => shapeFromSpec(`${name}${tail}`), ShapeError)), { numRuns: 1000, seed: 13 });
  });

  it('never grows without bound: a long run of nested calls or signs is refused with an FrepError', () => {
    expect(outcome(() => frepToGrid('sin('.repeat(1000) + 'x' + ')'.repeat(1000), { min: [0, 0, 0], max: [1, 1, 1] }), FrepError)).toBe(true);
    expect(outcome(() => frepToGrid('-'.repeat(4000) + 'x', { min: [0, 0, 0], max: [1, 1, 1] }), FrepError)).toBe(true);
  });
});
