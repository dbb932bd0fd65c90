/**
 * F-rep AST → flat register program, through a whitelist of names. Everything a user can write resolves
 * to an entry of NAMES (a Map, so `constructor`, `__proto__` and friends are simply unknown); primitives,
 * CSG and transforms are macros that emit core ops. Transforms compile their shape argument with new
 * coordinate registers, so nesting them costs a few instructions each instead of copying subtrees.
 * Subexpressions without x, y, z are folded to constants at compile time.
 */
import { OP, applyOp, type FrepProgram } from './program.ts';
import { FrepError, parseFrep, type FrepNode } from './parse.ts';

/** Coordinate registers of the current frame: [x, y, z]. */
type Frame = readonly [number, number, number];

class Emitter {
  code: number[] = [];
  imm: number[] = [];
  nregs = 3;
  private constOf = new Map<number, number>(); // register → value
  private regOf = new Map<number | string, number>(); // value → register; -0 keyed apart from 0

  konst(v: number): number {
    const key = Object.is(v, -0) ? '-0' : v;
    let r = this.regOf.get(key);
    if (r === undefined) {
      r = this.nregs++;
      this.constOf.set(r, v);
      this.regOf.set(key, r);
    }
    return r;
  }

  isConst(r: number): boolean { return this.constOf.has(r); }
  value(r: number): number { return this.constOf.get(r) as number; }

  /** Emits op (folding it when every operand is constant) and returns its register. */
  op(op: number, a: number, b = -1, imm = 0): number {
    if (this.isConst(a) && (b < 0 || this.isConst(b))) return this.konst(applyOp(op, this.value(a), b < 0 ? 0 : this.value(b), imm));
    const d = this.nregs++;
    this.code.push(op, d, a, b);
    this.imm.push(imm);
    return d;
  }

  // Small helpers for macros.
  add(a: number, b: number) { return this.op(OP.ADD, a, b); }
  sub(a: number, b: number) { return this.op(OP.SUB, a, b); }
  mul(a: number, b: number) { return this.op(OP.MUL, a, b); }
  div(a: number, b: number) { return this.op(OP.DIV, a, b); }
  neg(a: number) { return this.op(OP.NEG, a); }
  sq(a: number) { return this.op(OP.POWI, a, -1, 2); }
  sqrt(a: number) { return this.op(OP.SQRT, a); }
  fold(op: number, regs: number[]) { return regs.reduce((acc, r) => this.op(op, acc, r)); }

  program(out: number): FrepProgram {
    const consts = [...this.constOf.entries()];
    return {
      code: Int32Array.from(this.code), imm: Float64Array.from(this.imm), nregs: this.nregs,
      constRegs: Int32Array.from(consts.map((c) => c[0])), constVals: Float64Array.from(consts.map((c) => c[1])), out,
    };
  }
}

interface Ctx { e: Emitter; compile: (n: FrepNode, f: Frame) => number }

interface Entry {
  /** Accepted argument counts; `[n, Infinity]` means n or more (variadic). */
  arity: number[];
  usage: string;
  emit: (c: Ctx, args: FrepNode[], f: Frame) => number;
}

const DEG = Math.PI / 180;

/** Compiles each argument in frame f. */
const all = (c: Ctx, args: FrepNode[], f: Frame) => args.map((a) => c.compile(a, f));

function unary(op: number, name: string): Entry {
  return { arity: [1], usage: `${name}(a)`, emit: (c, a, f) => c.e.op(op, c.compile(a[0], f)) };
}
function binary(op: number, usage: string): Entry {
  return { arity: [2], usage, emit: (c, a, f) => c.e.op(op, c.compile(a[0], f), c.compile(a[1], f)) };
}
function variadic(op: number, usage: string): Entry {
  return { arity: [1, Infinity], usage, emit: (c, a, f) => c.e.fold(op, all(c, a, f)) };
}

/** Euclidean length of the offsets (regs), with squares as POWI 2 (tight intervals). */
const length = (e: Emitter, regs: number[]) => e.sqrt(e.fold(OP.ADD, regs.map((r) => e.sq(r))));

/**
 * The shape argument (last) compiled in a frame made by `frame` from the other arguments. `divides`: the
 * transform divides by its parameters, so a parameter that is the constant 0 is an error at its column.
 */
function transform(usage: string[], arity: number[], frame: (e: Emitter, p: number[], f: Frame) => Frame, after?: (e: Emitter, p: number[], v: number) => number, divides?: string): Entry {
  return {
    arity, usage: usage.join(' or '),
    emit: (c, a, f) => {
      const params = all(c, a.slice(0, -1), f);
      if (divides) params.forEach((r, i) => { if (c.e.isConst(r) && c.e.value(r) === 0) throw new FrepError(divides, a[i].col); });
      const v = c.compile(a[a.length - 1], frame(c.e, params, f));
      return after ? after(c.e, params, v) : v;
    },
  };
}

/** Frame rotated by -deg about one axis (so the shape turns by +deg): axes i, j are the rotated plane. */
function unrotate(e: Emitter, deg: number, i: number, j: number, f: Frame): Frame {
  const a = e.mul(deg, e.konst(DEG));
  const c = e.op(OP.COS, a), s = e.op(OP.SIN, a);
  const out = [f[0], f[1], f[2]];
  out[i] = e.add(e.mul(c, f[i]), e.mul(s, f[j]));
  out[j] = e.sub(e.mul(c, f[j]), e.mul(s, f[i]));
  return out as unknown as Frame;
}

const NAMES = new Map<string, Entry | { constant: number } | { coord: 0 | 1 | 2 }>([
  ['x', { coord: 0 }], ['y', { coord: 1 }], ['z', { coord: 2 }],
  ['pi', { constant: Math.PI }], ['e', { constant: Math.E }],
  ['min', variadic(OP.MIN, 'min(a, b, ...)')],
  ['max', variadic(OP.MAX, 'max(a, b, ...)')],
  ['abs', unary(OP.ABS, 'abs')], ['sqrt', unary(OP.SQRT, 'sqrt')], ['exp', unary(OP.EXP, 'exp')],
  ['log', unary(OP.LOG, 'log')], ['sin', unary(OP.SIN, 'sin')], ['cos', unary(OP.COS, 'cos')],
  ['tan', unary(OP.TAN, 'tan')], ['floor', unary(OP.FLOOR, 'floor')],
  ['atan2', binary(OP.ATAN2, 'atan2(y, x)')],
  ['pow', { arity: [2], usage: 'pow(a, b)', emit: (c, a, f) => power(c.e, c.compile(a[0], f), c.compile(a[1], f)) }],
  // Primitives (f ≤ 0 inside, exact distance unless noted).
  ['sphere', {
    arity: [1, 4], usage: 'sphere(r) or sphere(cx, cy, cz, r)',
    emit: (c, a, f) => {
      const p = all(c, a, f), e = c.e;
      if (p.length === 1) return e.sub(length(e, [...f]), p[0]);
      return e.sub(length(e, [e.sub(f[0], p[0]), e.sub(f[1], p[1]), e.sub(f[2], p[2])]), p[3]);
    },
  }],
  ['box', {
    arity: [3, 6], usage: 'box(hx, hy, hz) (centred, half-sizes) or box(x0, y0, z0, x1, y1, z1) (corners)',
    emit: (c, a, f) => {
      const p = all(c, a, f), e = c.e;
      if (p.length === 3) return e.fold(OP.MAX, [0, 1, 2].map((i) => e.sub(e.op(OP.ABS, f[i]), p[i])));
      return e.fold(OP.MAX, [0, 1, 2].flatMap((i) => [e.sub(p[i], f[i]), e.sub(f[i], p[i + 3])]));
    },
  }],
  ['cylinder', {
    arity: [3, 5], usage: 'cylinder(r, z0, z1) (about the z axis) or cylinder(cx, cy, r, z0, z1)',
    emit: (c, a, f) => {
      const p = all(c, a, f), e = c.e;
      const [cx, cy, r, z0, z1] = p.length === 3 ? [e.konst(0), e.konst(0), ...p] : p;
      const radial = e.sub(length(e, [e.sub(f[0], cx), e.sub(f[1], cy)]), r);
      return e.fold(OP.MAX, [radial, e.sub(z0, f[2]), e.sub(f[2], z1)]);
    },
  }],
  ['torus', {
    arity: [2, 5], usage: 'torus(R, r) (in the xy plane, about the z axis) or torus(cx, cy, cz, R, r)',
    emit: (c, a, f) => {
      const p = all(c, a, f), e = c.e;
      const [cx, cy, cz, R, r] = p.length === 2 ? [e.konst(0), e.konst(0), e.konst(0), ...p] : p;
      const ring = e.sub(length(e, [e.sub(f[0], cx), e.sub(f[1], cy)]), R);
      return e.sub(length(e, [ring, e.sub(f[2], cz)]), r);
    },
  }],
  ['plane', {
    arity: [4], usage: 'plane(nx, ny, nz, d) (solid where nx·x + ny·y + nz·z ≤ d)',
    emit: (c, a, f) => {
      const [nx, ny, nz, d] = all(c, a, f), e = c.e;
      return e.sub(e.fold(OP.ADD, [e.mul(nx, f[0]), e.mul(ny, f[1]), e.mul(nz, f[2])]), d);
    },
  }],
  // CSG.
  ['union', variadic(OP.MIN, 'union(a, b, ...)')],
  ['intersection', variadic(OP.MAX, 'intersection(a, b, ...)')],
  ['difference', {
    arity: [2, Infinity], usage: 'difference(a, b, ...) (a minus the others)',
    emit: (c, a, f) => { const [first, ...rest] = all(c, a, f); return c.e.fold(OP.MAX, [first, ...rest.map((r) => c.e.neg(r))]); },
  }],
  ['offset', { arity: [2], usage: 'offset(shape, d) (grown by d)', emit: (c, a, f) => c.e.sub(c.compile(a[0], f), c.compile(a[1], f)) }],
  ['shell', {
    arity: [2], usage: 'shell(shape, t) (the outer t of shape)',
    emit: (c, a, f) => { const v = c.compile(a[0], f), t = c.compile(a[1], f); return c.e.op(OP.MAX, v, c.e.sub(c.e.neg(v), t)); },
  }],
  // Transforms: the shape is the last argument.
  ['translate', transform(['translate(dx, dy, dz, shape)'], [4], (e, [dx, dy, dz], f) => [e.sub(f[0], dx), e.sub(f[1], dy), e.sub(f[2], dz)])],
  ['rotate', transform(['rotate(deg, shape) (about z)', 'rotate(ax, ay, az, shape) (degrees; about x, then y, then z)'], [2, 4],
    (e, p, f) => {
      if (p.length === 1) return unrotate(e, p[0], 0, 1, f);
      // The shape turns by Rz·Ry·Rx; sample it at Rx⁻¹·Ry⁻¹·Rz⁻¹·p.
      return unrotate(e, p[0], 1, 2, unrotate(e, p[1], 2, 0, unrotate(e, p[2], 0, 1, f)));
    })],
  ['scale', transform(['scale(s, shape) (distances scale too)', 'scale(sx, sy, sz, shape)'], [2, 4],
    (e, p, f) => (p.length === 1 ? [e.div(f[0], p[0]), e.div(f[1], p[0]), e.div(f[2], p[0])] : [e.div(f[0], p[0]), e.div(f[1], p[1]), e.div(f[2], p[2])]),
    (e, p, v) => (p.length === 1 ? e.mul(v, p[0]) : v), 'scale by 0 (it flattens the shape to nothing)')],
]);

/** a ^ b: a whole constant exponent (|b| ≤ 1024) compiles to POWI, which has tight intervals. */
function power(e: Emitter, a: number, b: number): number {
  if (e.isConst(b)) {
    const n = e.value(b);
    if (Number.isInteger(n) && Math.abs(n) <= 1024) return e.op(OP.POWI, a, -1, n);
  }
  return e.op(OP.POW, a, b);
}

const BIN: Record<string, number> = { '+': OP.ADD, '-': OP.SUB, '*': OP.MUL, '/': OP.DIV };

/** Every name the language knows, for help and documentation. */
export const FREP_NAMES: readonly string[] = [...NAMES.keys()];

/** Compiles an f-rep AST. Throws FrepError naming the column of an unknown name or a wrong call. */
export function compileFrep(ast: FrepNode): FrepProgram {
  const e = new Emitter();
  const compile = (n: FrepNode, f: Frame): number => {
    switch (n.kind) {
      case 'num': return e.konst(n.value);
      case 'neg': return e.neg(compile(n.arg, f));
      case 'bin': {
        const a = compile(n.left, f), b = compile(n.right, f);
        // A divisor that is the constant 0 is a typo, not a shape (x/0 would be ±∞ or NaN at every cell).
        if (n.op === '/' && e.isConst(b) && e.value(b) === 0) throw new FrepError('division by zero', n.right.col);
        return n.op === '^' ? power(e, a, b) : e.op(BIN[n.op], a, b);
      }
      case 'name': {
        const entry = NAMES.get(n.name);
        if (!entry) throw new FrepError(`unknown name ${JSON.stringify(n.name)}`, n.col);
        if ('coord' in entry) return f[entry.coord];
        if ('constant' in entry) return e.konst(entry.constant);
        throw new FrepError(`"${n.name}" is a function; call it as ${entry.usage}`, n.col);
      }
      case 'call': {
        const entry = NAMES.get(n.name);
        if (!entry) throw new FrepError(`unknown function ${JSON.stringify(n.name)}`, n.col);
        if (!('emit' in entry)) throw new FrepError(`"${n.name}" is not a function`, n.col);
        const k = n.args.length, ar = entry.arity;
        const ok = ar[1] === Infinity ? k >= ar[0] : ar.includes(k);
        if (!ok) {
          const counts = ar[1] === Infinity ? `${ar[0]} or more` : ar.join(' or ');
          throw new FrepError(`${n.name} takes ${counts} argument${ar.length === 1 && ar[0] === 1 ? '' : 's'} (${entry.usage}), got ${k}`, n.col);
        }
        return entry.emit(ctx, n.args, f);
      }
    }
  };
  const ctx: Ctx = { e, compile };
  return e.program(compile(ast, [0, 1, 2]));
}

/** Parses and compiles f-rep text. */
export function compileFrepText(text: string): FrepProgram {
  return compileFrep(parseFrep(text));
}

