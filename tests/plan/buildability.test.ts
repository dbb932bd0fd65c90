import { describe, expect, it } from 'vitest';
import { checkBuildability } from '../../src/core/plan/buildability.ts';
import type { Cell } from '../../src/core/plan/planfile.ts';
import { box, key, SEED, STATIONS } from './helpers.ts';

const check = (target: Cell[], gravity = true) => checkBuildability({ target, seed: SEED, stations: STATIONS, gravity });

describe('checkBuildability', () => {
  it('accepts a solid cube next to the seed', () => {
    expect(check(box(4, 4, 4))).toEqual({ ok: true, problems: [], support: [] });
  });

  it('names a floating voxel as an unconnected area with nothing below', () => {
    const r = check([...box(3, 1, 1), [1, 2, 2]]);
    expect(r.ok).toBe(false);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['unsupported', ['1,2,2']]]);
  });

  it('names an under-hang: an area that hangs from the layer above with nothing below', () => {
    // A pillar with a cantilever at the top, and a voxel hanging under the cantilever's tip.
    const target: Cell[] = [[0, 0, 0], [0, 0, 1], [0, 0, 2], [1, 0, 2], [2, 0, 2], [2, 0, 1]];
    const r = check(target);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['under-hang', ['2,0,1']]]);
  });

  it('names a layer-0 area that does not touch the seed', () => {
    const r = check([...box(2, 1, 1), [5, 3, 0], [6, 3, 0]]);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['unsupported', ['5,3,0', '6,3,0']]]);
  });

  it('names cells below the table with gravity and accepts them without', () => {
    const target: Cell[] = [[0, 0, 0], [0, 0, -1]];
    expect(check(target).problems.map((p) => p.rule)).toEqual(['below-ground']);
    expect(check(target, false).ok).toBe(true);
  });

  it('without gravity needs only face-connection to the seed', () => {
    expect(check([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 2]], false).ok).toBe(true);
    const r = check([[0, 0, 0], [3, 3, 3]], false);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['not-connected', ['3,3,3']]]);
  });

  it('suggests sacrificial supports that make an unsupported area buildable', () => {
    const target: Cell[] = [...box(3, 1, 1), [1, 2, 2], [2, 2, 2]];
    const r = check(target);
    expect(r.support.length).toBeGreaterThan(0);
    // The suggested column stands on the table under the area, so with it added every area is supported
    // except the column's own foot, which must then touch the seed or the rest.
    const column = r.support;
    expect(column.every((c) => c[2] < 2)).toBe(true);
    const withSupport = check([...target, ...column, [1, 1, 0]]);
    expect(withSupport.ok).toBe(true);
  });

  it('refuses target cells that are seed or station cells', () => {
    const r = check([[-1, 0, 0], [0, 0, 0], [-4, 0, 0]]);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['overlap', ['-1,0,0', '-4,0,0']]]);
  });
});
