import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  DEFAULT_PITCH_MM, StructureError, parseStructureJson, stringifyStructure, toStructureFile, validateStructureDoc,
  type StructureDoc,
} from '../../src/core/lattice/structure-file.ts';

const CONTRACT_EXAMPLE = `{ "format": "latticework/structure", "version": 1, "pitch_mm": 101.6,
  "voxels": [[0,0,0], [1,0,0], [1,0,1]],
  "seed":   [[-3,0,0], [-2,0,0], [-1,0,0]],
  "stations": [{ "id": "S1", "supply": [-4,0,0] }] }`;

const file = (extra: Record<string, unknown>) => JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0]], ...extra });

function errorOf(text: string, opts = {}): string {
  try { parseStructureJson(text, opts); } catch (e) {
    expect(e).toBeInstanceOf(StructureError);
    const msg = (e as Error).message;
    expect(msg).not.toContain('\n');
    return msg;
  }
  throw new Error('expected the file to be refused');
}

describe('structure file (latticework/structure v1)', () => {
  it('reads the contract example', () => {
    expect(parseStructureJson(CONTRACT_EXAMPLE)).toEqual({
      pitch_mm: 101.6,
      voxels: [[0, 0, 0], [1, 0, 0], [1, 0, 1]],
      seed: [[-3, 0, 0], [-2, 0, 0], [-1, 0, 0]],
      stations: [{ id: 'S1', supply: [-4, 0, 0] }],
    });
  });

  it('round-trips exactly through stringify and parse, with and without the optional fields', () => {
    const docs: StructureDoc[] = [
      parseStructureJson(CONTRACT_EXAMPLE),
      { pitch_mm: 50, voxels: [[5, -2, 3], [0, 0, 0]] },
      { pitch_mm: 101.6, voxels: [], seed: [], stations: [] },
      { pitch_mm: 1.25, voxels: [[1, 2, 3]], stations: [{ id: 'A "quoted" id', supply: [9, 9, 0] }] },
      { pitch_mm: 101.6, voxels: [[0, 0, 0], [0, 0, 1]], supports: [[0, 0, 0]] },
    ];
    for (const d of docs) {
      const text = stringifyStructure(d);
      expect(parseStructureJson(text)).toEqual(d);
      expect(JSON.parse(text)).toEqual(toStructureFile(d));
      expect(stringifyStructure(parseStructureJson(text))).toBe(text);
    }
  });

  it('defaults a missing pitch and accepts (and drops) fields it does not know', () => {
    expect(parseStructureJson(file({ name: 'mine', colours: [1, 2] }))).toEqual({ pitch_mm: DEFAULT_PITCH_MM, voxels: [[0, 0, 0]] });
  });

  it('names the element and axis of a non-integer coordinate', () => {
    const voxels = Array.from({ length: 13 }, (_, i) => [i, 0, 0]);
    voxels[12] = [12, 1.5, 0];
    expect(errorOf(file({ voxels }))).toBe('voxels[12][1]: expected an integer, got 1.5');
    expect(errorOf(file({ voxels: [[0, 'a', 0]] }))).toBe('voxels[0][1]: expected an integer, got "a"');
    expect(errorOf(file({ voxels: [[0, 0]] }))).toBe('voxels[0]: expected a cell [x, y, z], got [0,0]');
    expect(errorOf(file({ voxels: [[0, 0, 0], 7] }))).toBe('voxels[1]: expected a cell [x, y, z], got 7');
    expect(errorOf(file({ voxels: [[0, 0, 3e6]] }))).toMatch(/^voxels\[0\]\[2\]: 3000000 is out of range/);
    expect(errorOf(file({ seed: [[0, 1, null]] }))).toBe('seed[0][2]: expected an integer, got null');
    expect(errorOf(file({ stations: [{ id: 'S1', supply: [1, 0, 0.5] }] }))).toBe('stations[0].supply[2]: expected an integer, got 0.5');
    expect(errorOf(file({ stations: [{ supply: [1, 0, 0] }] }))).toBe('stations[0].id: missing; expected a string');
    expect(errorOf(file({ pitch_mm: 0 }))).toMatch(/^pitch_mm: expected a positive number/);
    expect(errorOf(file({ voxels: 'none' }))).toBe('voxels: expected an array of cells [x, y, z], got "none"');
  });

  it('says how many more problems there are after the first', () => {
    expect(errorOf(file({ voxels: [[0, 0, 0.5]], pitch_mm: 'x' }))).toMatch(/\(and 1 more problem\)$/);
  });

  it('refuses another format, another version, a missing field and text that is not JSON', () => {
    expect(errorOf('{"format":"latticework/plan","version":1}')).toBe('format: expected "latticework/structure", got "latticework/plan"');
    expect(errorOf('{"version":1}')).toBe('format: missing; expected "latticework/structure"');
    expect(errorOf('{"format":"latticework/structure","version":2,"voxels":[]}')).toBe('version: unsupported version 2; this reads version 1');
    expect(errorOf('{"format":"latticework/structure","version":1}')).toBe('voxels: missing; expected an array of cells [x, y, z]');
    expect(errorOf('{"format":"latticework/structure",\n "version": 1,}')).toMatch(/^structure: not JSON \(.* at line 2 column 15\)$/);
    expect(errorOf('')).toMatch(/^structure: not JSON/);
    // V8 quotes the input in some messages; the quote (which may hold a newline) is not repeated.
    expect(errorOf('not json\n')).toBe("structure: not JSON (Unexpected token 'o')");
    expect(errorOf('[1,2]')).toBe('structure: expected a JSON object, got [1,2]');
  });

  it('refuses duplicate cells, seed cells on voxels, duplicate station ids and supply cells on voxels', () => {
    expect(errorOf(file({ voxels: [[0, 0, 0], [1, 0, 0], [0, 0, 0]] }))).toBe('voxels[2]: duplicate cell [0,0,0] (also voxels[0])');
    expect(errorOf(file({ seed: [[-1, 0, 0], [0, 0, 0]] }))).toBe('seed[1]: cell [0,0,0] is also voxels[0]');
    expect(errorOf(file({ seed: [[-1, 0, 0], [-1, 0, 0]] }))).toBe('seed[1]: duplicate cell [-1,0,0] (also seed[0])');
    expect(errorOf(file({ stations: [{ id: 'S1', supply: [1, 0, 0] }, { id: 'S1', supply: [2, 0, 0] }] })))
      .toBe('stations[1].id: duplicate station id "S1" (also stations[0])');
    expect(errorOf(file({ stations: [{ id: 'S1', supply: [0, 0, 0] }] }))).toBe('stations[0].supply: cell [0,0,0] is also voxels[0]');
  });

  it('names the first station whose supply is a voxel or seed cell, in any box, as one look at each supply would', () => {
    fc.assert(fc.property(
      fc.uniqueArray(fc.tuple(fc.integer({ min: -2, max: 2 }), fc.integer({ min: -2, max: 2 }), fc.integer({ min: 0, max: 2 })), { minLength: 1, maxLength: 12, selector: (c) => c.join(',') }),
      fc.nat(12), fc.array(fc.tuple(fc.integer({ min: -2, max: 2 }), fc.integer({ min: -2, max: 2 }), fc.integer({ min: 0, max: 3 })), { maxLength: 5 }), fc.boolean(),
      (cells, nSeed, supplies, huge) => {
        const far = huge ? [[1e6, -1e6, 1e6]] : [];
        const voxels = [...cells.slice(Math.min(nSeed, cells.length - 1)), ...far], seed = cells.slice(0, Math.min(nSeed, cells.length - 1));
        const stations = supplies.map((supply, i) => ({ id: `S${i}`, supply }));
        const all = [...voxels.map((c, i) => [c, `voxels[${i}]`] as const), ...seed.map((c, i) => [c, `seed[${i}]`] as const)];
        const i = stations.findIndex((st) => all.some(([c]) => c.join() === st.supply.join()));
        const expected = i < 0 ? null : `stations[${i}].supply: cell [${stations[i].supply.join(',')}] is also ${all.find(([c]) => c.join() === stations[i].supply.join())![1]}`;
        let got: string | null = null;
        try { parseStructureJson(file({ voxels, seed, stations })); } catch (e) { got = (e as Error).message; }
        return got === expected;
      }), { numRuns: 500, seed: 37 });
  });

  it('checks 200 000 stations against 200 000 voxels in one pass (it looked each supply up among the cells: 17 s)', () => {
    const n = 200_000;
    const voxels = Array.from({ length: n }, (_, i) => [i % 1000, Math.floor(i / 1000), 0]);
    const stations = Array.from({ length: n }, (_, i) => ({ id: `S${i}`, supply: [i % 1000, Math.floor(i / 1000), i === 150_000 ? 0 : 5] }));
    const t0 = performance.now();
    expect(errorOf(file({ voxels, stations }))).toBe('stations[150000].supply: cell [0,150,0] is also voxels[150000]');
    expect(performance.now() - t0).toBeLessThan(10_000); // 1.1 s at load 10
  });

  it('refuses supports that are not among the voxels or are not cells', () => {
    expect(errorOf(file({ supports: [[0, 0, 0], [4, 0, 0]] }))).toBe('supports[1]: cell [4,0,0] is not one of the voxels');
    expect(errorOf(file({ supports: [[0, 0]] }))).toBe('supports[0]: expected a cell [x, y, z], got [0,0]');
  });

  it('finds duplicates in sparse files spanning a huge box', () => {
    expect(errorOf(file({ voxels: [[-1e6, -1e6, -1e6], [1e6, 1e6, 1e6], [5, 5, 5], [1e6, 1e6, 1e6]] })))
      .toBe('voxels[3]: duplicate cell [1000000,1000000,1000000] (also voxels[1])');
    expect(errorOf(file({ voxels: [[-1e6, 0, 0], [1e6, 0, 0], [1e6, 0, 0]] })))
      .toBe('voxels[2]: duplicate cell [1000000,0,0] (also voxels[1])');
  });

  it('refuses more voxels than the configured limit before looking at the cells', () => {
    const voxels = Array.from({ length: 11 }, () => 'not even a cell');
    expect(errorOf(file({ voxels }), { maxVoxels: 10 })).toBe('voxels: 11 cells exceed the limit of 10');
    expect(() => validateStructureDoc(JSON.parse(file({ voxels: [[0, 0, 0], [1, 0, 0]] })), { maxVoxels: 2 })).not.toThrow();
    expect(errorOf('x'.repeat(2_000_000), { maxVoxels: 10 })).toMatch(/too large for the limit of 10 voxels/);
  });
});
