import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import {
  FrepError, IntervalEvaluator, MAX_FREP_LENGTH, compileFrepText, evaluatePoint, frepToGrid, voxelizeFrep,
} from '../../src/core/lattice/frep/index.ts';
import type { Bounds } from '../../src/core/lattice/grid.ts';

const f = (text: string, x = 0, y = 0, z = 0) => evaluatePoint(compileFrepText(text), x, y, z);
const cube = (n: number): Bounds => ({ min: [-n, -n, -n], max: [n, n, n] });

function errorOf(text: string): string {
  try { compileFrepText(text); } catch (e) {
    expect(e).toBeInstanceOf(FrepError);
    expect((e as Error).message).not.toContain('\n');
    return (e as Error).message;
  }
  throw new Error(`expected ${JSON.stringify(text)} to be refused`);
}

describe('f-rep language: operators and precedence', () => {
  it.each([
    ['-x^2', 3, -9], ['(-x)^2', 3, 9], ['-(x)^2', 3, -9], ['2^3^2', 0, 512], ['(2^3)^2', 0, 64], ['--x^2', 3, 9],
    ['2^-1', 0, 0.5], ['-2^-2', 0, -0.25], ['x*-x^2', 2, -8], ['2+3*4', 0, 14], ['(2+3)*4', 0, 20], ['2*3+4', 0, 10],
    ['8/2/2', 0, 2], ['10-4-3', 0, 3], ['+x', 5, 5], ['-x-x', 1, -2], ['2^0.5^2', 0, 2 ** 0.25], ['1e2+.5', 0, 100.5],
  ])('%s at x = %d is %d', (text, x, want) => {
    expect(f(text as string, x as number)).toBeCloseTo(want as number, 12);
  });

  it('reads x, y and z as the sample point and pi and e as constants', () => {
    expect(f('x + 10*y + 100*z', 1, 2, 3)).toBe(321);
    expect(f('pi')).toBe(Math.PI);
    expect(f('e')).toBe(Math.E);
  });
});

describe('f-rep language: functions, primitives, CSG and transforms', () => {
  it.each([
    ['min(3, x, 5)', 4, 3], ['max(3, x, 5)', 7, 7], ['min(x)', 2, 2], ['abs(x)', -2.5, 2.5], ['sqrt(x)', 9, 3],
    ['exp(x)', 1, Math.E], ['log(x)', Math.E, 1], ['sin(x)', Math.PI / 2, 1], ['cos(x)', Math.PI, -1],
    ['tan(x)', Math.PI / 4, 1], ['atan2(x, -1)', 0, Math.PI], ['atan2(1, x)', 1, Math.PI / 4], ['pow(x, 3)', 2, 8],
    ['pow(2, x)', 0.5, Math.SQRT2], ['floor(x)', -1.5, -2],
  ])('%s at x = %d is %d', (text, x, want) => {
    expect(f(text as string, x as number)).toBeCloseTo(want as number, 12);
  });

  it('evaluates the primitives as signed distances (negative inside)', () => {
    expect(f('sphere(2)', 0, 0, 3)).toBe(1);
    expect(f('sphere(1, 2, 3, 1)', 1, 2, 3)).toBe(-1);
    expect(f('box(1, 2, 3)', 0, 0, 0)).toBe(-1);
    expect(f('box(1, 2, 3)', 3, 0, 0)).toBe(2);
    expect(f('box(0, 0, 0, 4, 4, 4)', 4, 4, 4)).toBe(0);
    expect(f('box(0, 0, 0, 4, 4, 4)', 5, 2, 2)).toBe(1);
    expect(f('cylinder(2, 0, 10)', 0, 1, 5)).toBe(-1);
    expect(f('cylinder(2, 0, 10)', 0, 0, 12)).toBe(2);
    expect(f('cylinder(5, 5, 2, 0, 10)', 5, 5, 5)).toBe(-2);
    expect(f('torus(10, 2)', 10, 0, 0)).toBe(-2);
    expect(f('torus(10, 2)', 0, 0, 0)).toBeCloseTo(Math.hypot(10, 0) - 2, 12);
    expect(f('torus(1, 1, 1, 10, 2)', 11, 1, 1)).toBe(-2);
    expect(f('plane(0, 0, 1, 3)', 9, 9, 5)).toBe(2);
  });

  it('combines shapes with union, intersection, difference, offset and shell', () => {
    expect(f('union(sphere(1), sphere(5, 0, 0, 1))', 5, 0, 0)).toBe(-1);
    expect(f('intersection(sphere(3), plane(1, 0, 0, 0))', 1, 0, 0)).toBe(1);
    expect(f('difference(sphere(3), sphere(2))', 0, 0, 0)).toBe(2);
    expect(f('difference(sphere(3), sphere(2))', 2.5, 0, 0)).toBe(-0.5);
    expect(f('offset(sphere(3), 1)', 4, 0, 0)).toBe(0);
    expect(f('shell(sphere(5), 1)', 4.5, 0, 0)).toBe(-0.5);
    expect(f('shell(sphere(5), 1)', 0, 0, 0)).toBe(4);
  });

  it('moves, turns and scales shapes', () => {
    expect(f('translate(10, 0, 0, sphere(1))', 10, 0, 0)).toBe(-1);
    // Right-handed turns: about z, +x goes to +y; about x, +y goes to +z; about y, +z goes to +x.
    expect(f('rotate(90, sphere(5, 0, 0, 1))', 0, 5, 0)).toBeCloseTo(-1, 12);
    expect(f('rotate(0, 0, 90, sphere(5, 0, 0, 1))', 0, 5, 0)).toBeCloseTo(-1, 12);
    expect(f('rotate(90, 0, 0, sphere(0, 5, 0, 1))', 0, 0, 5)).toBeCloseTo(-1, 12);
    expect(f('rotate(0, 90, 0, sphere(0, 0, 5, 1))', 5, 0, 0)).toBeCloseTo(-1, 12);
    // x first, then y: +y turns to +z about x, then +z turns to +x about y.
    expect(f('rotate(90, 90, 0, sphere(0, 5, 0, 1))', 5, 0, 0)).toBeCloseTo(-1, 12);
    expect(f('rotate(90, box(5, 1, 1))', 4, 0, 0)).toBeGreaterThan(0);
    expect(f('scale(2, sphere(1))', 0, 0, 3)).toBe(1);
    expect(f('scale(1, 1, 3, sphere(1))', 0, 0, 2.5)).toBeLessThan(0);
  });
});

describe('f-rep language: errors name the column', () => {
  it.each([
    ['x + 2*foo', 'f-rep: unknown name "foo" at column 7'],
    ['constructor', 'f-rep: unknown name "constructor" at column 1'],
    ['__proto__ + 1', 'f-rep: unknown name "__proto__" at column 1'],
    ['this', 'f-rep: unknown name "this" at column 1'],
    ['true', 'f-rep: unknown name "true" at column 1'],
    ['1 + toString(x)', 'f-rep: unknown function "toString" at column 5'],
    ['x.constructor', 'f-rep: member access is not allowed at column 2'],
    ['sphere(1)["constructor"]', 'f-rep: member access is not allowed at column 10'],
    ['x(1)', 'f-rep: "x" is not a function at column 1'],
    ['2 * pi(3)', 'f-rep: "pi" is not a function at column 5'],
    ['(x + 1)(2)', 'f-rep: only named functions can be called at column 1'],
    ['sin + 1', 'f-rep: "sin" is a function; call it as sin(a) at column 1'],
    ['1 - sphere(1, 2)', 'f-rep: sphere takes 1 or 4 arguments (sphere(r) or sphere(cx, cy, cz, r)), got 2 at column 5'],
    ['sin()', 'f-rep: sin takes 1 argument (sin(a)), got 0 at column 1'],
    ['max()', 'f-rep: max takes 1 or more arguments (max(a, b, ...)), got 0 at column 1'],
    ['x && y', 'f-rep: unexpected "&" at column 3'],
    ['x % 2', 'f-rep: unexpected "%" at column 3'],
    ['!x', 'f-rep: unexpected "!" at column 1'],
    ['x y', 'f-rep: expected one expression; missing an operator or a comma outside a call at column 3'],
    ['sin(x', 'f-rep: expected ) at column 6'],
    ['"x"', 'f-rep: strings are not allowed at column 1'],
    ['[1, 2]', 'f-rep: arrays are not allowed at column 1'],
    ['x > 0 ? 1 : 2', 'f-rep: unexpected ">" at column 3'],
    ['x ? 1 : 2', 'f-rep: conditional expressions (? :) are not allowed at column 3'],
    ['1e999', 'f-rep: number 1e999 is out of range at column 1'],
    ['   ', 'f-rep: empty expression'],
  ])('%s → %s', (text, msg) => {
    expect(errorOf(text)).toBe(msg);
  });

  it('refuses oversized input and deep nesting before parsing it', () => {
    expect(errorOf('x+'.repeat(MAX_FREP_LENGTH) + 'x')).toBe(`f-rep: expression is ${2 * MAX_FREP_LENGTH + 1} characters long; the limit is ${MAX_FREP_LENGTH}`);
    expect(errorOf('('.repeat(70) + 'x' + ')'.repeat(70))).toBe('f-rep: brackets nest deeper than 64 levels at column 65');
    expect(errorOf('-'.repeat(300) + 'x')).toMatch(/^f-rep: expression nests deeper than 256 levels( at column \d+)?$/);
    expect(f('abs('.repeat(64) + 'x' + ')'.repeat(64), -3)).toBe(3);
    expect(errorOf('abs('.repeat(65) + 'x' + ')'.repeat(65))).toBe('f-rep: brackets nest deeper than 64 levels at column 260');
  });
});

describe('f-rep evaluation over the lattice', () => {
  it('samples cell [i, j, k] at (i, j, k) over inclusive bounds, solid where f ≤ 0 (the contract example)', () => {
    const g = frepToGrid('sqrt(x^2+y^2+z^2)-8', cube(10));
    let n = 0;
    for (let k = -10; k <= 10; k++) for (let j = -10; j <= 10; j++) for (let i = -10; i <= 10; i++) {
      const inside = i * i + j * j + k * k <= 64;
      if (inside) n++;
      expect(g.has(i, j, k)).toBe(inside);
    }
    expect(g.count).toBe(n);
    expect(frepToGrid('x', { min: [0, 0, 0], max: [3, 0, 0] }).cells()).toEqual([[0, 0, 0]]);
  });

  it.each([10, 15, 24])('fills a sphere of radius %i within 1% of 4/3·π·r³ cells', (r) => {
    const g = frepToGrid(`sphere(${r})`, cube(r + 1));
    const ideal = (4 / 3) * Math.PI * r ** 3;
    expect(Math.abs(g.count - ideal) / ideal).toBeLessThan(0.01);
  });

  it.each([
    'difference(sphere(20), box(12, 12, 12))',
    'union(torus(15, 4), rotate(90, 0, 0, torus(15, 4)))',
    'shell(sphere(18), 2)',
    'sqrt(x) - 5 + y^2/100',
    'log(z + 5) - 2 + abs(x) / 10',
    'sin(x / 3) + cos(y / 4) - z / 20',
    'tan(x / 7) - y',
    'atan2(y, x) - z / 10',
    '1 / (x - 0.5) + y',
    'pow(abs(x) + 1, 1.5) - 30 + y + z',
    'floor(x / 4) - floor(y / 3)',
    '-1',
    '1',
  ])('gives the same grid with and without the octree for %s', (text) => {
    const p = compileFrepText(text);
    const b: Bounds = { min: [-25, -23, -22], max: [24, 22, 21] };
    const a = voxelizeFrep(p, b), c = voxelizeFrep(p, b, { octree: false });
    expect(a.count).toBe(c.count);
    expect(Array.from(a.bits)).toEqual(Array.from(c.bits));
  });

  it('skips wholly empty and wholly full blocks', () => {
    const stats = { intervalEvals: 0, fullBlocks: 0, emptyBlocks: 0, pointEvals: 0 };
    const g = voxelizeFrep(compileFrepText('sphere(40)'), cube(64), {}, stats);
    expect(stats.fullBlocks).toBeGreaterThan(0);
    expect(stats.emptyBlocks).toBeGreaterThan(0);
    expect(stats.pointEvals).toBeLessThan(g.size / 4);
  });

  it('refuses bounds over the cell limit, inverted bounds and fractional bounds with one line', () => {
    expect(() => frepToGrid('x', { min: [0, 0, 0], max: [999, 999, 999] })).toThrow('f-rep: bounds of 1000×1000×1000 = 1000000000 cells exceed the limit of 16777216 cells');
    expect(() => frepToGrid('x', cube(10), { maxCells: 1000 })).toThrow(/exceed the limit of 1000 cells/);
    expect(() => frepToGrid('x', { min: [0, 5, 0], max: [1, 2, 1] })).toThrow('f-rep: bounds y0 = 5 is greater than y1 = 2');
    expect(() => frepToGrid('x', { min: [0, 0.5, 0], max: [1, 2, 1] })).toThrow(/bounds must be whole cells/);
  });

  it('refuses an evaluation over its work budget (operations × points) with one line before doing it, octree or not, and evaluates within it alike', () => {
    // 4 000 characters of waves: 1 224 operations, no block wholly in or out. Over 256³ cells it would have taken 7 minutes.
    let waves = '';
    while (waves.length < 3970) waves += 'sin(x*7.1+y)*sin(y*3.3+z)-';
    waves += '0.1';
    const ops = compileFrepText(waves).code.length / 4;
    const budget = (cells: number) => `evaluating its ${ops} operations over the ${cells}×${cells}×${cells} cells of the bounds takes more than`;
    const t0 = performance.now();
    expect(() => frepToGrid(waves, cube(16), { maxWork: 1e6 })).toThrow(`f-rep: ${budget(33)} 1000000 operation evaluations; narrow the bounds or simplify the expression`);
    expect(() => frepToGrid(waves, cube(16), { maxWork: 1e6, octree: false })).toThrow(budget(33));
    // The default budget is 64 evaluations per cell of the cell limit.
    expect(() => frepToGrid(waves, cube(16), { maxCells: 40_000 })).toThrow(`${budget(33)} ${40_000 * 64} operation`);
    expect(performance.now() - t0).toBeLessThan(5000); // refused before evaluating: a few ms each
    // Within the budget it is the same grid as without one (the octree's one block: 7³ points and one interval, counted 8).
    const small = frepToGrid(waves, cube(3), { maxWork: (7 ** 3 + 8) * ops });
    expect(small.count).toBe(frepToGrid(waves, cube(3), { maxWork: Infinity }).count);
    expect(() => frepToGrid(waves, cube(3), { maxWork: 7 ** 3 * ops - 1, octree: false })).toThrow(budget(7));
  });
});

// ---- property: the interval evaluation encloses every point value -----------------------------------------

const leaf = fc.oneof(
  fc.constantFrom('x', 'y', 'z', 'pi'),
  fc.integer({ min: -5, max: 5 }).map(String),
  fc.double({ min: -4, max: 4, noNaN: true, noDefaultInfinity: true }).map((v) => `(${v})`),
);
const expr: fc.Arbitrary<string> = fc.letrec<{ e: string }>((tie) => ({
  e: fc.oneof(
    { depthSize: 'small', withCrossShrink: true },
    leaf,
    fc.tuple(tie('e'), fc.constantFrom('+', '-', '*', '/'), tie('e')).map(([a, o, b]) => `(${a} ${o} ${b})`),
    fc.tuple(tie('e'), fc.integer({ min: -3, max: 4 })).map(([a, n]) => `(${a})^${n}`),
    fc.tuple(tie('e'), tie('e')).map(([a, b]) => `(${a})^(${b})`),
    tie('e').map((a) => `-${a}`),
    fc.tuple(fc.constantFrom('abs', 'sqrt', 'exp', 'log', 'sin', 'cos', 'tan', 'floor'), tie('e')).map(([fn, a]) => `${fn}(${a})`),
    fc.tuple(fc.constantFrom('min', 'max', 'atan2', 'pow', 'union', 'intersection', 'difference', 'offset', 'shell'), tie('e'), tie('e')).map(([fn, a, b]) => `${fn}(${a}, ${b})`),
    fc.tuple(fc.constantFrom('sphere(2)', 'box(1, 2, 3)', 'torus(3, 1)', 'cylinder(2, -1, 1)', 'sphere(1, -1, 0.5, 2)'), tie('e'))
      .map(([p, a]) => `min(${p}, ${a})`),
    fc.tuple(fc.integer({ min: -180, max: 180 }), tie('e')).map(([deg, a]) => `rotate(${deg}, ${a})`),
    fc.tuple(fc.integer({ min: -3, max: 3 }), tie('e')).map(([d, a]) => `translate(${d}, 1, -1, ${a})`),
  ),
})).e;
const span = fc.tuple(fc.double({ min: -6, max: 6, noNaN: true }), fc.double({ min: 0, max: 5, noNaN: true })).map(([a, w]) => [a, a + w] as const);
const unit = fc.double({ min: 0, max: 1, noNaN: true });

describe('f-rep interval arithmetic', () => {
  it('encloses the point value at every point of the box, and never calls a box full when a point is NaN', () => {
    fc.assert(fc.property(expr, span, span, span, fc.array(fc.tuple(unit, unit, unit), { minLength: 1, maxLength: 8 }), (text, sx, sy, sz, ts) => {
      let p;
      try { p = compileFrepText(text); } catch (e) { if (e instanceof FrepError) return true; throw e; }
      const iv = new IntervalEvaluator(p);
      const r = iv.run(sx[0], sx[1], sy[0], sy[1], sz[0], sz[1]);
      const lo = iv.lo[r], hi = iv.hi[r], full = hi <= 0 && !iv.nan[r];
      const corners = ts.concat([[0, 0, 0], [1, 1, 1]]);
      for (const [tx, ty, tz] of corners) {
        const at = (s: readonly [number, number], t: number) => Math.min(s[1], s[0] + t * (s[1] - s[0]));
        const v = evaluatePoint(p, at(sx, tx), at(sy, ty), at(sz, tz));
        if (Number.isNaN(v)) { if (full) return false; } else if (!(lo <= v && v <= hi)) return false;
      }
      return true;
    }), { numRuns: 3000, seed: 20261212 });
  });
});
