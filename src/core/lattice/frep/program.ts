/**
 * A compiled f-rep: a flat register program (no closures, no eval). Registers 0, 1, 2 hold x, y, z;
 * constant registers are filled once; every instruction writes one new register (SSA), so one pass in
 * order evaluates it. The same program runs two ways:
 *
 * - over a batch of points (one Float64Array per register, the loop inside each instruction), and
 * - over a box, in interval arithmetic: each register holds [lo, hi] enclosing every value the point
 *   evaluation can give for points in the box, plus a flag saying whether a point may give NaN.
 *
 * A NaN value counts as outside (NaN ≤ 0 is false), so a box is "wholly inside" only when hi ≤ 0 and the
 * NaN flag is clear, and "wholly outside" when lo > 0. Where an op cannot bound its result (a NaN end,
 * division by an interval holding 0) the interval is [-∞, ∞]. The basic ops (+ - * / sqrt, x²) are
 * correctly rounded and monotone, so their intervals are exact in floating point; results of the
 * transcendental ops are widened by a few ulps.
 */

export const OP = {
  ADD: 0, SUB: 1, MUL: 2, DIV: 3, NEG: 4, MIN: 5, MAX: 6, ABS: 7, SQRT: 8, EXP: 9, LOG: 10,
  SIN: 11, COS: 12, TAN: 13, ATAN2: 14, FLOOR: 15, POW: 16, /** a ^ imm, imm a whole number */ POWI: 17,
} as const;
export type OpCode = (typeof OP)[keyof typeof OP];

/** Ops computed by library functions without a correct-rounding guarantee (x² excepted, see below). */
const INEXACT = new Uint8Array(18);
for (const op of [OP.EXP, OP.LOG, OP.SIN, OP.COS, OP.TAN, OP.ATAN2, OP.POW, OP.POWI]) INEXACT[op] = 1;

export interface FrepProgram {
  /** Instructions, 4 ints each: op, destination register, operand a, operand b (-1 when unary). */
  code: Int32Array;
  /** Immediate operand per instruction (the exponent of POWI). */
  imm: Float64Array;
  /** Number of registers. */
  nregs: number;
  /** Constant registers and their values. */
  constRegs: Int32Array;
  constVals: Float64Array;
  /** The register holding f. */
  out: number;
}

/** The scalar semantics of every op; used for constant folding and single points. */
export function applyOp(op: number, a: number, b: number, imm: number): number {
  switch (op) {
    case OP.ADD: return a + b;
    case OP.SUB: return a - b;
    case OP.MUL: return a * b;
    case OP.DIV: return a / b;
    case OP.NEG: return -a;
    case OP.MIN: return Math.min(a, b);
    case OP.MAX: return Math.max(a, b);
    case OP.ABS: return Math.abs(a);
    case OP.SQRT: return Math.sqrt(a);
    case OP.EXP: return Math.exp(a);
    case OP.LOG: return Math.log(a);
    case OP.SIN: return Math.sin(a);
    case OP.COS: return Math.cos(a);
    case OP.TAN: return Math.tan(a);
    case OP.ATAN2: return Math.atan2(a, b);
    case OP.FLOOR: return Math.floor(a);
    case OP.POW: return Math.pow(a, b);
    case OP.POWI: return powi(a, imm);
    default: throw new Error(`f-rep: bad opcode ${op}`);
  }
}

/** f at one point (slow path: tests and single queries). */
export function evaluatePoint(p: FrepProgram, x: number, y: number, z: number): number {
  const r = new Float64Array(p.nregs);
  r[0] = x; r[1] = y; r[2] = z;
  for (let k = 0; k < p.constRegs.length; k++) r[p.constRegs[k]] = p.constVals[k];
  const c = p.code;
  for (let i = 0; i < c.length; i += 4) r[c[i + 1]] = applyOp(c[i], r[c[i + 2]], c[i + 3] >= 0 ? r[c[i + 3]] : 0, p.imm[i >> 2]);
  return r[p.out];
}

/**
 * Evaluates a program over batches of up to `capacity` points. Fill xs/ys/zs (the x, y, z registers)
 * for n points, call run(n), read the result array. Reuses its buffers; not reentrant.
 */
export class BatchEvaluator {
  readonly regs: Float64Array[];
  readonly xs: Float64Array; readonly ys: Float64Array; readonly zs: Float64Array;

  constructor(readonly program: FrepProgram, readonly capacity: number) {
    this.regs = Array.from({ length: program.nregs }, () => new Float64Array(capacity));
    for (let k = 0; k < program.constRegs.length; k++) this.regs[program.constRegs[k]].fill(program.constVals[k]);
    [this.xs, this.ys, this.zs] = this.regs;
  }

  /** f for the first n points; the returned array is a register, valid until the next run. */
  run(n: number): Float64Array {
    const { code, imm } = this.program, R = this.regs;
    for (let i = 0; i < code.length; i += 4) {
      const d = R[code[i + 1]], a = R[code[i + 2]], b = code[i + 3] >= 0 ? R[code[i + 3]] : a;
      switch (code[i]) {
        case OP.ADD: for (let j = 0; j < n; j++) d[j] = a[j] + b[j]; break;
        case OP.SUB: for (let j = 0; j < n; j++) d[j] = a[j] - b[j]; break;
        case OP.MUL: for (let j = 0; j < n; j++) d[j] = a[j] * b[j]; break;
        case OP.DIV: for (let j = 0; j < n; j++) d[j] = a[j] / b[j]; break;
        case OP.NEG: for (let j = 0; j < n; j++) d[j] = -a[j]; break;
        case OP.MIN: for (let j = 0; j < n; j++) d[j] = Math.min(a[j], b[j]); break;
        case OP.MAX: for (let j = 0; j < n; j++) d[j] = Math.max(a[j], b[j]); break;
        case OP.ABS: for (let j = 0; j < n; j++) d[j] = Math.abs(a[j]); break;
        case OP.SQRT: for (let j = 0; j < n; j++) d[j] = Math.sqrt(a[j]); break;
        case OP.POWI: {
          const e = imm[i >> 2];
          if (e === 2) for (let j = 0; j < n; j++) d[j] = a[j] * a[j];
          else for (let j = 0; j < n; j++) d[j] = Math.pow(a[j], e);
          break;
        }
        default: {
          const op = code[i], e = imm[i >> 2];
          for (let j = 0; j < n; j++) d[j] = applyOp(op, a[j], b[j], e);
        }
      }
    }
    return R[this.program.out];
  }
}

/**
 * Evaluates a program over boxes in interval arithmetic. run() fills lo/hi/nan per register and returns the
 * output register; results enclose the point values for every point of the box (see the module comment).
 */
export class IntervalEvaluator {
  readonly lo: Float64Array; readonly hi: Float64Array; readonly nan: Uint8Array;

  constructor(readonly program: FrepProgram) {
    this.lo = new Float64Array(program.nregs);
    this.hi = new Float64Array(program.nregs);
    this.nan = new Uint8Array(program.nregs);
    for (let k = 0; k < program.constRegs.length; k++) {
      const r = program.constRegs[k], v = program.constVals[k];
      this.lo[r] = v; this.hi[r] = v; this.nan[r] = Number.isNaN(v) ? 1 : 0;
    }
  }

  /** Evaluates over x ∈ [x0, x1], y ∈ [y0, y1], z ∈ [z0, z1]; returns the output register. */
  run(x0: number, x1: number, y0: number, y1: number, z0: number, z1: number): number {
    const { lo, hi, nan } = this;
    lo[0] = x0; hi[0] = x1; lo[1] = y0; hi[1] = y1; lo[2] = z0; hi[2] = z1;
    nan[0] = nan[1] = nan[2] = 0;
    const { code, imm } = this.program;
    for (let i = 0; i < code.length; i += 4) {
      const d = code[i + 1], a = code[i + 2], b = code[i + 3];
      const bl = b >= 0 ? lo[b] : 0, bh = b >= 0 ? hi[b] : 0;
      nan[d] = nan[a] | (b >= 0 ? nan[b] : 0);
      const op = code[i];
      intervalOp(op, lo[a], hi[a], bl, bh, imm[i >> 2], d, this);
      if (Number.isNaN(lo[d]) || Number.isNaN(hi[d])) { lo[d] = -Infinity; hi[d] = Infinity; nan[d] = 1; }
      else if (INEXACT[op] && !(op === OP.POWI && imm[i >> 2] === 2)) {
        // Math.exp, sin, pow, ... are not guaranteed correctly rounded or monotone: widen by a few ulps.
        if (Number.isFinite(lo[d])) lo[d] -= Math.abs(lo[d]) * 2 ** -50;
        if (Number.isFinite(hi[d])) hi[d] += Math.abs(hi[d]) * 2 ** -50;
      }
    }
    return this.program.out;
  }
}

/** Writes [lo, hi] (and possibly the NaN flag) of one op into register d of `ev`. */
function intervalOp(op: number, al: number, ah: number, bl: number, bh: number, imm: number, d: number, ev: IntervalEvaluator): void {
  const { lo, hi, nan } = ev;
  const set = (l: number, h: number) => { lo[d] = l; hi[d] = h; };
  switch (op) {
    case OP.ADD: return set(al + bl, ah + bh);
    case OP.SUB: return set(al - bh, ah - bl);
    case OP.NEG: return set(-ah, -al);
    case OP.MUL: {
      const p1 = al * bl, p2 = al * bh, p3 = ah * bl, p4 = ah * bh;
      return set(Math.min(p1, p2, p3, p4), Math.max(p1, p2, p3, p4));
    }
    case OP.DIV:
      if (bl <= 0 && bh >= 0) {
        // Dividing by an interval holding 0: anything (and 0/0 = NaN when a holds 0 too).
        if (al <= 0 && ah >= 0) nan[d] = 1;
        return set(-Infinity, Infinity);
      } else {
        const q1 = al / bl, q2 = al / bh, q3 = ah / bl, q4 = ah / bh;
        return set(Math.min(q1, q2, q3, q4), Math.max(q1, q2, q3, q4));
      }
    case OP.MIN: return set(Math.min(al, bl), Math.min(ah, bh));
    case OP.MAX: return set(Math.max(al, bl), Math.max(ah, bh));
    case OP.ABS:
      if (al >= 0) return set(al, ah);
      if (ah <= 0) return set(-ah, -al);
      return set(0, Math.max(-al, ah));
    case OP.SQRT:
      if (al < 0) nan[d] = 1;
      if (ah < 0) return set(NaN, NaN);
      return set(Math.sqrt(Math.max(al, 0)), Math.sqrt(ah));
    case OP.LOG:
      if (al < 0) nan[d] = 1;
      if (ah < 0) return set(NaN, NaN);
      return set(Math.log(Math.max(al, 0)), Math.log(ah));
    case OP.EXP: return set(Math.exp(al), Math.exp(ah));
    case OP.FLOOR: return set(Math.floor(al), Math.floor(ah));
    case OP.SIN: return trig(al, ah, Math.PI / 2, Math.sin, d, ev);
    case OP.COS: return trig(al, ah, 0, Math.cos, d, ev);
    case OP.TAN: {
      if (!Number.isFinite(al) || !Number.isFinite(ah)) { nan[d] = 1; return set(-Infinity, Infinity); }
      // Monotone between asymptotes at π/2 + kπ.
      const k = Math.ceil((al - Math.PI / 2) / Math.PI);
      if (Math.PI / 2 + k * Math.PI <= ah) return set(-Infinity, Infinity);
      return set(Math.tan(al), Math.tan(ah));
    }
    case OP.ATAN2: {
      // a is y, b is x. Off the branch cut (x ≤ 0, y = 0) the angle over a box is extreme at its corners.
      if (bl <= 0 && al <= 0 && ah >= 0) return set(-Math.PI, Math.PI);
      const c1 = Math.atan2(al, bl), c2 = Math.atan2(al, bh), c3 = Math.atan2(ah, bl), c4 = Math.atan2(ah, bh);
      return set(Math.min(c1, c2, c3, c4), Math.max(c1, c2, c3, c4));
    }
    case OP.POWI: return powInt(al, ah, imm, d, ev);
    case OP.POW: {
      if (al < 0) { nan[d] = 1; return set(-Infinity, Infinity); }
      // a ≥ 0: a^b is monotone in a for fixed b and in b for fixed a, so its extremes are at the corners.
      const c1 = Math.pow(al, bl), c2 = Math.pow(al, bh), c3 = Math.pow(ah, bl), c4 = Math.pow(ah, bh);
      return set(Math.min(c1, c2, c3, c4), Math.max(c1, c2, c3, c4));
    }
    default: throw new Error(`f-rep: bad opcode ${op}`);
  }
}

/** sin or cos over [al, ah]: the end values, widened to ±1 when a peak (peak + 2kπ) or trough lies inside. */
function trig(al: number, ah: number, peak: number, f: (v: number) => number, d: number, ev: IntervalEvaluator): void {
  if (!Number.isFinite(al) || !Number.isFinite(ah)) {
    ev.lo[d] = -1; ev.hi[d] = 1;
    ev.nan[d] = 1; // sin(±∞) is NaN
    return;
  }
  const T = 2 * Math.PI;
  let l = Math.min(f(al), f(ah)), h = Math.max(f(al), f(ah));
  if (ah - al >= T) { l = -1; h = 1; } else {
    if (peak + T * Math.ceil((al - peak) / T) <= ah) h = 1;
    const trough = peak + Math.PI;
    if (trough + T * Math.ceil((al - trough) / T) <= ah) l = -1;
  }
  ev.lo[d] = l; ev.hi[d] = h;
}

/** a ^ n for a whole number n (n = 2 as a·a, like the point paths). */
function powInt(al: number, ah: number, n: number, d: number, ev: IntervalEvaluator): void {
  const { lo, hi } = ev;
  if (n === 0) { lo[d] = 1; hi[d] = 1; return; }
  const pl = powi(al, n), ph = powi(ah, n);
  const even = n % 2 === 0, holdsZero = al <= 0 && ah >= 0;
  if (!holdsZero || !even && n > 0) { lo[d] = Math.min(pl, ph); hi[d] = Math.max(pl, ph); return; }
  if (n > 0) { lo[d] = 0; hi[d] = Math.max(pl, ph); return; } // even power through 0
  lo[d] = even ? Math.min(pl, ph) : -Infinity; hi[d] = Infinity; // negative power through 0
}

/** a ^ n as every evaluation path computes it. */
export function powi(a: number, n: number): number {
  return n === 2 ? a * a : Math.pow(a, n);
}
