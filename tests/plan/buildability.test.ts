import { describe, expect, it } from 'vitest';
import { checkBuildability, reachProblems } from '../../src/core/plan/buildability.ts';
import { lowerBound } from '../../src/core/plan/bounds.ts';
import type { Cell } from '../../src/core/plan/planfile.ts';
import { box, key, SEED, STATIONS } from './helpers.ts';

const check = (target: Cell[], gravity = true) => checkBuildability({ target, seed: SEED, stations: STATIONS, gravity });

describe('checkBuildability', () => {
  it('accepts a solid cube next to the seed', () => {
    expect(check(box(4, 4, 4))).toEqual({ ok: true, problems: [] });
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

  it('refuses target cells that are seed or station cells', () => {
    const r = check([[-1, 0, 0], [0, 0, 0], [-4, 0, 0]]);
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['overlap', ['-1,0,0', '-4,0,0']]]);
  });

  it('names target cells right under a seed voxel, where nothing can be placed', () => {
    const seed: Cell[] = [...SEED, [0, 0, 1], [-1, 0, 1]];
    const r = checkBuildability({ target: [[0, 0, 0], [1, 0, 0]], seed, stations: STATIONS, gravity: true });
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['under-hang', ['0,0,0']]]);
    expect(checkBuildability({ target: [[0, 0, 0], [1, 0, 0]], seed, stations: STATIONS, gravity: false }).ok).toBe(true);
  });

  it('counts a seed voxel beside an area above the table as its support', () => {
    // A seed step at z = 1 with a voxel beside it over empty space: touching the seed, so placeable.
    const seed: Cell[] = [...SEED, [-1, 0, 1], [-2, 0, 1]];
    expect(checkBuildability({ target: [[0, 0, 1]], seed, stations: STATIONS, gravity: true }).ok).toBe(true);
    expect(check([[0, 0, 1]]).problems.map((p) => p.rule)).toEqual(['unsupported']);
  });

  it('names seed voxels in the air or below the table with gravity, as the seed stands before anything is built', () => {
    // [-1, 0, 2] has an empty cell under it; [-2, 0, 1] stands on the seed, [-3, 0, -1] is under the table.
    const seed: Cell[] = [...SEED, [-2, 0, 1], [-1, 0, 2], [-3, 0, -1]];
    const r = checkBuildability({ target: [[0, 0, 0]], seed, stations: STATIONS, gravity: true });
    expect(r.problems.map((p) => [p.rule, p.cells.map(key)])).toEqual([['below-ground', ['-3,0,-1']], ['unsupported', ['-1,0,2']]]);
    expect(r.problems[1].message).toBe('1 seed voxel stands in the air, on neither the table nor another seed voxel: [-1,0,2]');
    expect(checkBuildability({ target: [[0, 0, 0]], seed, stations: STATIONS, gravity: false }).ok).toBe(true);
  });
});

describe('reachProblems', () => {
  const bound = (target: Cell[], supply: Cell) =>
    lowerBound({ target, seed: SEED, supplies: [supply], gravity: true, robots: 1, moveS: 10, pickS: 10, placeS: 10 });

  it('finds no problem where a station reaches every cell', () => {
    const target = box(3, 2, 2);
    expect(reachProblems(target, bound(target, STATIONS[0].supply).unplaceable)).toEqual([]);
  });

  it('names every cell, in one line, when no pose can pick from the station', () => {
    // The supply floats far from anything a foot could grip: no pose can ever pick, so nothing is placed.
    const target = box(3, 1, 1);
    const got = reachProblems(target, bound(target, [-8, 6, 5]).unplaceable);
    expect(got.map((p) => [p.rule, p.cells.map(key)])).toEqual([['unreachable', ['0,0,0', '1,0,0', '2,0,0']]]);
    expect(got[0].message).toMatch(/^3 cells can be placed by no plan: .*\[0,0,0\] \[1,0,0\] \[2,0,0\]$/);
    expect(got[0].message).not.toMatch(/\n/);
  });
});
