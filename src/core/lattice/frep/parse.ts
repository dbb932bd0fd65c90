/**
 * F-rep text → our own AST, through jsep (tokenising and precedence climbing) and a whitelist.
 *
 * jsep is configured once for this language (its configuration is global; nothing else in the codebase
 * uses jsep): binary + - (precedence 9), * / (10) and ^ (16, right-associative); unary - and + only; no
 * literals (true/false/null), no `this`, no `$` in names. jsep binds unary operators tighter than any binary
 * operator, so `-x^2` comes out as (-x)^2; `toAst` rotates such nodes into -(x^2) unless the minus was
 * inside parentheses, which a token hook records. The same hooks record each token's position, so every
 * error names a 1-based column.
 */
import jsep from 'jsep';

/** Limits on user text; all generous for hand-written expressions. */
export const MAX_FREP_LENGTH = 4096;
/** Deepest nesting of brackets (checked on the raw text, before jsep recurses into them). */
export const MAX_FREP_BRACKETS = 64;
/** Deepest nesting of the AST (a sum of n terms nests n deep). */
export const MAX_FREP_DEPTH = 256;

export type BinaryOp = '+' | '-' | '*' | '/' | '^';

/** The f-rep AST. `col` is the 1-based column where the node's text starts. */
export type FrepNode =
  | { kind: 'num'; value: number; col: number }
  | { kind: 'name'; name: string; col: number }
  | { kind: 'neg'; arg: FrepNode; col: number }
  | { kind: 'bin'; op: BinaryOp; left: FrepNode; right: FrepNode; col: number }
  | { kind: 'call'; name: string; args: FrepNode[]; col: number };

/** Bad f-rep text; the message is one line, `f-rep: what at column N`. */
export class FrepError extends Error {
  override name = 'FrepError';
  constructor(message: string, readonly column?: number) {
    super(`f-rep: ${message}${column !== undefined ? ` at column ${column}` : ''}`);
  }
}

// ---- jsep configuration (once, at module load) -----------------------------------------------------------

type JsepNode = jsep.Expression & { start?: number; parens?: boolean };


jsep.removeAllBinaryOps();
jsep.addBinaryOp('+', 9);
jsep.addBinaryOp('-', 9);
jsep.addBinaryOp('*', 10);
jsep.addBinaryOp('/', 10);
jsep.removeBinaryOp('^'); // (already gone; kept next to its replacement for the reader)
jsep.addBinaryOp('^', 16, true);
jsep.removeAllUnaryOps();
jsep.addUnaryOp('-');
jsep.addUnaryOp('+');
jsep.removeAllLiterals();
jsep.removeIdentifierChar('$');
(jsep as unknown as { Jsep: { this_str: string } }).Jsep.this_str = '\u0000'; // `this` is an ordinary (unknown) name

// Token start positions: a stack pushed when jsep begins a token and popped when it finishes one.
// Numbers are gobbled here because jsep returns numeric literals without running the after-token hook.
const starts: number[] = [];
jsep.hooks.add('gobble-token', function (env) {
  starts.push(this.index);
  const c = this.expr.charCodeAt(this.index);
  if ((c >= 48 && c <= 57) || c === 46) env.node = (this as jsep.HookScope & { gobbleNumericLiteral(): jsep.Expression }).gobbleNumericLiteral();
});
jsep.hooks.add('after-token', function (env) {
  const start = starts.pop() ?? 0;
  const node = env.node as JsepNode | undefined;
  if (!node) return;
  if (this.expr.charCodeAt(start) === 40 /* ( */) node.parens = true;
  if (node.start === undefined) node.start = start;
});

// ---- parsing ---------------------------------------------------------------------------------------------

/** Parses f-rep text into an AST. Throws FrepError on syntax errors, disallowed constructs and limits. */
export function parseFrep(text: string): FrepNode {
  if (text.length > MAX_FREP_LENGTH) throw new FrepError(`expression is ${text.length} characters long; the limit is ${MAX_FREP_LENGTH}`);
  if (text.trim() === '') throw new FrepError('empty expression');
  // Bracket depth is checked before jsep (which recurses per bracket) so deep nesting cannot exhaust the stack.
  let depth = 0;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (c === '(' || c === '[') { if (++depth > MAX_FREP_BRACKETS) throw new FrepError(`brackets nest deeper than ${MAX_FREP_BRACKETS} levels`, i + 1); }
    else if (c === ')' || c === ']') depth--;
  }
  let root: JsepNode;
  starts.length = 0;
  try {
    root = jsep(text) as JsepNode;
  } catch (err) {
    if (err instanceof RangeError) throw new FrepError(`expression nests deeper than ${MAX_FREP_DEPTH} levels`);
    const e = err as Error & { index?: number; description?: string };
    const d = e.description ?? e.message;
    const what = d.charAt(0).toLowerCase() + d.slice(1);
    throw new FrepError(what, (e.index ?? 0) + 1);
  }
  return toAst(root, text, 0);
}

function colOf(n: JsepNode | undefined, text: string): number {
  if (!n) return 1;
  if (n.start !== undefined) {
    // A parenthesised node points at its "("; report the first character inside instead.
    let s = n.start;
    while (n.parens && (text[s] === '(' || text[s] === ' ')) s++;
    return s + 1;
  }
  const first = (n as { left?: JsepNode; test?: JsepNode }).left ?? (n as { test?: JsepNode }).test;
  return colOf(first, text);
}

function toAst(n: JsepNode, text: string, depth: number): FrepNode {
  const col = colOf(n, text);
  if (depth > MAX_FREP_DEPTH) throw new FrepError(`expression nests deeper than ${MAX_FREP_DEPTH} levels`, col);
  const sub = (m: jsep.Expression) => toAst(m as JsepNode, text, depth + 1);
  switch (n.type) {
    case 'Literal': {
      const v = (n as jsep.Literal).value;
      if (typeof v !== 'number') throw new FrepError('strings are not allowed', col);
      if (!Number.isFinite(v)) throw new FrepError(`number ${(n as jsep.Literal).raw} is out of range`, col);
      return { kind: 'num', value: v, col };
    }
    case 'Identifier':
      return { kind: 'name', name: (n as jsep.Identifier).name, col };
    case 'UnaryExpression': {
      const u = n as jsep.UnaryExpression;
      const arg = sub(u.argument);
      return u.operator === '-' ? { kind: 'neg', arg, col } : arg;
    }
    case 'BinaryExpression': {
      const b = n as jsep.BinaryExpression;
      const op = b.operator as BinaryOp;
      const right = sub(b.right);
      if (op === '^') return power(b.left as JsepNode, right, text, depth);
      return { kind: 'bin', op, left: sub(b.left), right, col };
    }
    case 'CallExpression': {
      const c = n as jsep.CallExpression;
      const callee = c.callee as JsepNode;
      if (callee.type !== 'Identifier' || callee.parens) {
        if (callee.type === 'MemberExpression') throw new FrepError('member access is not allowed', memberCol(callee, text));
        throw new FrepError('only named functions can be called', (n.start ?? 0) + 1);
      }
      return { kind: 'call', name: (callee as jsep.Identifier).name, args: c.arguments.map(sub), col };
    }
    case 'MemberExpression':
      throw new FrepError('member access is not allowed', memberCol(n, text));
    case 'Compound':
    case 'SequenceExpression': {
      const body = ((n as jsep.Compound).body ?? (n as unknown as { expressions: jsep.Expression[] }).expressions) as JsepNode[];
      throw new FrepError('expected one expression; missing an operator or a comma outside a call', colOf(body[1], text));
    }
    case 'ArrayExpression':
      throw new FrepError('arrays are not allowed', col);
    case 'ThisExpression':
      throw new FrepError('unknown name "this"', col);
    case 'ConditionalExpression':
      throw new FrepError('conditional expressions (? :) are not allowed', text.indexOf('?') + 1);
    default:
      throw new FrepError(`${n.type} is not allowed`, col);
  }
}

/**
 * base ^ exponent, with exponentiation binding tighter than a unary minus on its base: jsep's
 * ((-a) ^ b) becomes -(a ^ b), repeatedly for --a^b; a parenthesised (-a)^b stays as written.
 */
function power(base: JsepNode, right: FrepNode, text: string, depth: number): FrepNode {
  if (base.type === 'UnaryExpression' && !base.parens) {
    const u = base as jsep.UnaryExpression & JsepNode;
    const inner = power(u.argument as JsepNode, right, text, depth + 1);
    return u.operator === '-' ? { kind: 'neg', arg: inner, col: colOf(u, text) } : inner;
  }
  return { kind: 'bin', op: '^', left: toAst(base, text, depth + 1), right, col: colOf(base, text) };
}

/** Column of the `.` or `[` of a member access (searching after the object's start). */
function memberCol(n: JsepNode, text: string): number {
  const from = colOf(n, text) - 1;
  const m = /[.[]/.exec(text.slice(from));
  return m ? from + m.index + 1 : from + 1;
}
