import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { sequenceManhattan, sequencePyramid, sequenceRanks, sequenceStepped, type Sequence, type SequenceInput } from '../../src/core/plan/sequence.ts';
import { manhattan } from '../../src/core/plan/spec.ts';
import type { Cell } from '../../src/core/plan/planfile.ts';
import { box, key, SEED, STATIONS } from './helpers.ts';

const input = (target: Cell[], gravity = true): SequenceInput => ({ target, seed: SEED, pickup: STATIONS[0].supply, gravity });

/** Every voxel in order touches the seed or a voxel placed before it (or, with gravity, rests on one). */
function touchesEarlier(target: Cell[], order: Int32Array): boolean {
  const built = new Set(SEED.map(key));
  for (const t of order) {
    const [x, y, z] = target[t];
    const nbrs = [[x + 1, y, z], [x - 1, y, z], [x, y + 1, z], [x, y - 1, z], [x, y, z + 1], [x, y, z - 1]];
    if (!nbrs.some((n) => built.has(key(n)))) return false;
    built.add(key(target[t]));
  }
  return true;
}

/** Random height maps on a small footprint touching [0,0,0]: always buildable with gravity. */
const heightMaps = fc.array(fc.integer({ min: 1, max: 3 }), { minLength: 9, maxLength: 9 }).map((h) => {
  const cells: Cell[] = [];
  h.forEach((height, i) => { for (let z = 0; z < height; z++) cells.push([i % 3, Math.floor(i / 3), z]); });
  return cells;
});

describe('algorithm 1 (Manhattan)', () => {
  it('builds layer by layer and every voxel touches what is built before it', () => {
    fc.assert(fc.property(heightMaps, (target) => {
      const s = sequenceManhattan(input(target));
      expect(s.status).toBe('ok');
      expect(s.order.length).toBe(target.length);
      const zs = Array.from(s.order, (t) => target[t][2]);
      expect(zs).toEqual([...zs].sort((a, b) => a - b));
      expect(touchesEarlier(target, s.order)).toBe(true);
    }));
  });

  it('starts each layer at the supported voxel closest to the pickup and grows from it', () => {
    const target = [...box(4, 4, 1), ...box(4, 4, 2).filter((c) => c[2] === 1 && c[0] >= 2)];
    const s = sequenceManhattan(input(target));
    const layer1 = Array.from(s.order).filter((t) => target[t][2] === 1).map((t) => target[t]);
    const supported = target.filter((c) => c[2] === 1);
    const closest = Math.min(...supported.map((c) => manhattan(c, STATIONS[0].supply)));
    expect(manhattan(layer1[0], STATIONS[0].supply)).toBe(closest);
    // The next voxel must have a sorted neighbour, so it is next to the first.
    expect(manhattan(layer1[1], layer1[0])).toBe(1);
  });

  it('returns to the pickup as reference for a second unconnected area of a layer', () => {
    const target = [...box(5, 1, 1), [0, 0, 1] as Cell, [4, 0, 1] as Cell];
    const s = sequenceManhattan(input(target));
    const layer1 = Array.from(s.order).filter((t) => target[t][2] === 1).map((t) => key(target[t]));
    expect(layer1).toEqual(['0,0,1', '4,0,1']);
  });

  it('reports a floating voxel as stuck instead of looping', () => {
    const target = [...box(3, 1, 1), [1, 0, 2] as Cell];
    const s = sequenceManhattan(input(target));
    expect(s.status).toBe('stuck');
    expect(Array.from(s.stuck, (t) => key(target[t]))).toEqual(['1,0,2']);
  });

  it('orders a zero-g structure by face distance from the seed, hanging below it too', () => {
    const target: Cell[] = [[0, 0, 0], [0, 0, -1], [0, 0, -2], [1, 0, -2]];
    const s = sequenceManhattan(input(target, false));
    expect(s.status).toBe('ok');
    expect(touchesEarlier(target, s.order)).toBe(true);
  });
});

describe('algorithm 2 (ranks)', () => {
  it('builds the centre of an upper layer first and rings outwards', () => {
    const target = box(5, 5, 2);
    const s = sequenceRanks(input(target));
    const layer1 = Array.from(s.order).filter((t) => target[t][2] === 1);
    expect(key(target[layer1[0]])).toBe('2,2,1');
    const ranks = layer1.map((t) => s.rank![t]);
    expect(ranks).toEqual([...ranks].sort((a, b) => a - b));
    expect(new Set(ranks).size).toBe(3);
  });

  it('grows layer 0 outwards from the seed, one rank per step of distance', () => {
    const target = box(4, 1, 1);
    const s = sequenceRanks(input(target));
    expect(Array.from(s.order, (t) => key(target[t]))).toEqual(['0,0,0', '1,0,0', '2,0,0', '3,0,0']);
    expect(Array.from(s.order, (t) => s.rank![t])).toEqual([0, 1, 2, 3]);
  });

  it('gives every voxel a rank above the neighbour that anchors it and above every lower layer', () => {
    fc.assert(fc.property(heightMaps, (target) => {
      const s = sequenceRanks(input(target));
      expect(s.status).toBe('ok');
      expect(touchesEarlier(target, s.order)).toBe(true);
      const ranks = Array.from(s.order, (t) => s.rank![t]);
      expect(ranks).toEqual([...ranks].sort((a, b) => a - b));
      const lo = new Map<number, number>(), hi = new Map<number, number>();
      for (const t of s.order) {
        const z = target[t][2], r = s.rank![t];
        lo.set(z, Math.min(lo.get(z) ?? Infinity, r)); hi.set(z, Math.max(hi.get(z) ?? -Infinity, r));
      }
      for (const [z, r] of lo) if (hi.has(z - 1)) expect(hi.get(z - 1)!).toBeLessThan(r);
    }));
  });
});

/** Random height maps on a 6×6 footprint touching [0,0,0], some columns empty (areas the seed may not reach). */
const bigHeightMaps = fc.array(fc.integer({ min: 0, max: 3 }), { minLength: 36, maxLength: 36 }).map((h) => {
  const cells: Cell[] = [];
  h.forEach((height, i) => { for (let z = 0; z < Math.max(height, i === 0 ? 1 : 0); z++) cells.push([i % 6, Math.floor(i / 6), z]); });
  return cells;
});

/**
 * The rules every order of column ranks keeps (the stepped front, the pyramid): ok exactly when the
 * structure is buildable, every voxel anchored by the seed or an earlier rank, never under a voxel,
 * ranks consecutive from 0 in order.
 */
function expectColumnRanks(target: Cell[], s: Sequence): void {
  expect(s.status).toBe(sequenceManhattan(input(target)).status);
  if (s.status !== 'ok') return;
  expect(s.order.length).toBe(target.length);
  expect(touchesEarlier(target, s.order)).toBe(true);
  const ranks = Array.from(s.order, (t) => s.rank![t]);
  expect(ranks).toEqual([...ranks].sort((a, b) => a - b));
  expect(new Set(ranks).size).toBe(Math.max(...ranks) + 1);
  const rankAt = new Map(target.map((c, t) => [key(c), s.rank![t]]));
  const seed = new Set(SEED.map(key));
  for (const [t, c] of target.entries()) {
    const [x, y, z] = c, r = s.rank![t];
    // Nothing is ever placed under a voxel: the cell below (a target) comes in an earlier rank.
    if (rankAt.has(key([x, y, z - 1]))) expect(rankAt.get(key([x, y, z - 1]))!).toBeLessThan(r);
    // Anchored by the seed or a voxel of an earlier rank.
    const nbrs = [[x + 1, y, z], [x - 1, y, z], [x, y + 1, z], [x, y - 1, z], [x, y, z - 1], [x, y, z + 1]].map(key);
    expect(nbrs.some((n) => seed.has(n) || (rankAt.get(n) ?? Infinity) < r)).toBe(true);
  }
}

describe('the stepped front', () => {
  it('keeps every voxel anchored, every column bottom-up and every rank buildable once the ranks before it are', () => {
    fc.assert(fc.property(bigHeightMaps, fc.integer({ min: 1, max: 3 }), (target, run) => {
      expectColumnRanks(target, sequenceStepped(input(target), run));
    }));
  });

  it('raises the columns far from the seed first, in treads two columns deep, so the front is a ramp down to the pad', () => {
    // A 6×6×6 cube with the seed row along −x at y = 0: column distance from the seed is max(x, y) here.
    const target = box(6, 6, 6);
    const s = sequenceStepped(input(target));
    const top = Math.max(...s.rank!);
    for (let r = 0; r <= top; r++) {
      const h = new Map<string, number>();
      target.forEach((c, t) => { if (s.rank![t] <= r) h.set(key([c[0], c[1]]), Math.max(h.get(key([c[0], c[1]])) ?? 0, c[2] + 1)); });
      const at = (x: number, y: number) => h.get(key([x, y])) ?? 0;
      for (let x = 0; x < 6; x++) for (let y = 0; y < 6; y++) {
        // Adjacent columns differ by at most one level (one step_up), the farther one never lower once layer 0 is done.
        if (x < 5) expect(Math.abs(at(x + 1, y) - at(x, y))).toBeLessThanOrEqual(1);
        if (y < 5) expect(Math.abs(at(x, y + 1) - at(x, y))).toBeLessThanOrEqual(1);
      }
    }
    // The far corner, 5 columns from the seed, stands ⌊5/2⌋ to ⌈5/2⌉ levels above the column by the seed
    // while it rises from 3 to 5 levels: two columns per level.
    let seen = 0;
    for (let r = 0; r <= top; r++) {
      const height = (x: number, y: number) => Math.max(0, ...target.filter((c, t) => s.rank![t] <= r && c[0] === x && c[1] === y).map((c) => c[2] + 1));
      const far = height(5, 5);
      if (far < 3 || far > 5) continue;
      seen++;
      expect(far - height(0, 0)).toBeGreaterThanOrEqual(2);
      expect(far - height(0, 0)).toBeLessThanOrEqual(3);
    }
    expect(seen).toBeGreaterThan(0);
  });

  it('is algorithm 2 without gravity, and refuses a run of columns per level that is not a whole number ≥ 1', () => {
    const target = box(3, 3, 2);
    expect(sequenceStepped(input(target, false))).toEqual(sequenceRanks(input(target, false)));
    expect(() => sequenceStepped(input(target), 0)).toThrow(RangeError);
    expect(() => sequenceStepped(input(target), 1.5)).toThrow(/whole run/);
  });
});

describe('the stepped pyramid', () => {
  it('keeps every voxel anchored, every column bottom-up and every rank buildable once the ranks before it are', () => {
    fc.assert(fc.property(bigHeightMaps, (target) => expectColumnRanks(target, sequencePyramid(input(target)))));
  });

  it('raises each ring two levels below the ring inside it, the inner ring first, and never leaves two columns of a ring one level over layer 0', () => {
    // An 8×8×8 cube: rings 0–3 from the edge in (ring 3 the 2×2 top); the seed row is the one pad.
    const target = box(8, 8, 8);
    const s = sequencePyramid(input(target));
    expect(s.status).toBe('ok');
    const ringOf = (x: number, y: number) => Math.min(x, y, 7 - x, 7 - y);
    const top = new Map<string, number>();
    const at = (x: number, y: number) => top.get(key([x, y])) ?? -1;
    for (const t of s.order) {
      const [x, y, z] = target[t];
      const k = ringOf(x, y);
      // From z = 2 up, the columns of the next ring in beside this one already stand two levels higher
      // (or full): a riser two high, what step_down climbs.
      if (z >= 2 && k < 3) {
        for (let dx = -1; dx <= 1; dx++) for (let dy = -1; dy <= 1; dy++) {
          if (ringOf(x + dx, y + dy) === k + 1) expect(at(x + dx, y + dy)).toBeGreaterThanOrEqual(Math.min(7, z + 2));
        }
      }
      top.set(key([x, y]), z);
      const oneHigh = (ring: number) => [...top.entries()].filter(([c, h]) => h === 1 && ringOf(...(c.split(',').map(Number) as [number, number])) === ring).length;
      expect(oneHigh(k)).toBeLessThanOrEqual(1);
    }
  });

  it('is algorithm 2 without gravity', () => {
    const target = box(3, 3, 2);
    expect(sequencePyramid(input(target, false))).toEqual(sequenceRanks(input(target, false)));
  });
});
