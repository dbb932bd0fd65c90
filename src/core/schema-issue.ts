/**
 * One-line messages about untrusted input, shared by every reader of it (structure, plan and .vox files,
 * f-rep text, robot descriptions, WebSocket and worker messages) so that all of them name the place the
 * same way (`motions[3].pose.back.face: …`) and quote what they got the same way: short, with nothing a
 * terminal would act on, and at a cost that does not grow with the input.
 */
import type { z } from 'zod';

/**
 * Formats a zod issue path as JSON-ish text (`motions[3].pose.back.face`); `top` names the empty path.
 * A key that is no plain name (a record's key comes from the input: 100 KB of it, control characters)
 * is quoted as `describe` quotes values: `start["R1 x"]`.
 */
export function formatPath(path: readonly PropertyKey[], top = '(top level)'): string {
  let s = '';
  for (const p of path) {
    if (typeof p === 'number') s += `[${p}]`;
    else if (typeof p === 'string' && /^[A-Za-z_$][\w$]{0,39}$/.test(p)) s += s === '' ? p : `.${p}`;
    else s += `[${describe(String(p))}]`;
  }
  return s === '' ? top : s;
}

/**
 * `path: message` for the first issue of a failed parse, with how many more there are. `at` is the path
 * of the parsed value inside the document; `top` names the document when the issue has no path.
 */
export function firstIssue(err: z.ZodError, at: readonly PropertyKey[] = [], top?: string): string {
  const issue = err.issues[0];
  const more = err.issues.length > 1 ? ` (and ${err.issues.length - 1} more problem${err.issues.length > 2 ? 's' : ''})` : '';
  return `${formatPath([...at, ...issue.path], top)}: ${issueMessage(issue)}${more}`;
}

/** zod's message, but for unknown keys, which zod lists whole: they are quoted short (three at most). */
function issueMessage(issue: z.core.$ZodIssue): string {
  if (issue.code !== 'unrecognized_keys') return printable(issue.message);
  const k = issue.keys;
  return `unknown field${k.length === 1 ? '' : 's'} ${k.slice(0, 3).map((key) => describe(key)).join(', ')}${k.length > 3 ? ` and ${k.length - 3} more` : ''}`;
}

/**
 * Text with the characters a terminal would act on escaped as `\uXXXX`: the C0 and C1 controls, DEL,
 * the line and paragraph separators and U+FFFD (what undecodable bytes become). Messages quote untrusted
 * input; a byte 0x9B from a binary file must not reach the terminal as a control sequence.
 */
export function printable(text: string): string {
  return text.replace(/[\u0000-\u001f\u007f-\u009f\u2028\u2029\ufffd]/g, (c) => `\\u${c.charCodeAt(0).toString(16).padStart(4, '0')}`);
}

/** Characters `describe` shows at most. */
const DESCRIBE_CHARS = 40;

/**
 * A short rendering of a JSON value for messages (at most 40 characters, control characters escaped), as
 * JSON.stringify would start it (non-finite numbers as `NaN`, `Infinity`). Only the part shown is
 * rendered: JSON.stringify (and String) of a value nested 5 000 deep overflows the stack, which turned
 * a 10 KB structure file or WebSocket frame into a RangeError (the bridge died of one), and rendering a
 * 100 MB value to show 40 characters of it took its size in time and memory.
 */
export function describe(v: unknown): string {
  if (v === undefined) return 'nothing';
  let out = '';
  /** Appends; false once the text is longer than is shown (the caller stops there). */
  const put = (s: string): boolean => { out += s; return out.length <= DESCRIBE_CHARS; };
  // Each level of nesting adds at least one character before going deeper: the recursion ends within 41 levels.
  const walk = (x: unknown): boolean => {
    if (typeof x === 'string') return put(JSON.stringify(x.slice(0, DESCRIBE_CHARS + 1)));
    if (typeof x === 'number') return put(Number.isFinite(x) ? JSON.stringify(x) : String(x));
    if (x === null || typeof x === 'boolean') return put(String(x));
    if (Array.isArray(x)) {
      if (!put('[')) return false;
      for (let i = 0; i < x.length; i++) {
        if (i > 0 && !put(',')) return false;
        const e = x[i];
        if (!walk(e === undefined || typeof e === 'function' || typeof e === 'symbol' ? null : e)) return false;
      }
      return put(']');
    }
    if (typeof x === 'object') {
      if (!put('{')) return false;
      let first = true;
      for (const k in x) {
        if (!Object.hasOwn(x, k)) continue;
        const e = (x as Record<string, unknown>)[k];
        if (e === undefined || typeof e === 'function' || typeof e === 'symbol') continue;
        if (!first && !put(',')) return false;
        first = false;
        if (!put(`${JSON.stringify(k.slice(0, DESCRIBE_CHARS + 1))}:`) || !walk(e)) return false;
      }
      return put('}');
    }
    return put(String(x)); // bigint, symbol, function: not JSON, shown as JavaScript would
  };
  walk(v);
  const s = printable(out);
  return s.length > DESCRIBE_CHARS ? `${s.slice(0, DESCRIBE_CHARS - 3)}...` : s;
}

/**
 * One line for a JSON.parse failure: V8's reason with line and column from the position it reports.
 * V8 sometimes quotes the input instead ("…", "not json\n" is not valid JSON, or "…"... when cut); the
 * quote may hold a newline, so it is dropped, and the reason's own quoted character is made printable.
 */
export function jsonErrorWhere(text: string, err: unknown): string {
  const msg = printable((err instanceof Error ? err.message : String(err)).replace(/,\s*"[\s\S]*"(?:\.\.\.)? is not valid JSON$/, ''));
  const m = /position (\d+)/.exec(msg);
  const reason = msg.replace(/\s*in JSON at position \d+.*$/, '').replace(/\s*\(line \d+ column \d+\)$/, '');
  if (!m) {
    if (msg.includes('Unexpected end')) return `${reason} at the end`;
    // V8 names the character but not where it is; one that no JSON text holds means binary data.
    return /^Unexpected token '\\u(00[01]|007f|008|009|fffd)/.test(reason) ? `${reason}: is it a binary file?` : reason;
  }
  return `${reason} at ${lineColumn(text, Number(m[1]))}`;
}

/** `line L column C` of character `pos` of `text` (both from 1). */
function lineColumn(text: string, pos: number): string {
  let line = 1, col = 1;
  for (let i = 0; i < pos && i < text.length; i++) {
    if (text.charCodeAt(i) === 10) { line++; col = 1; } else col++;
  }
  return `line ${line} column ${col}`;
}

/**
 * Deepest nesting of arrays and objects a JSON file we read may have. Ours nest six deep at most
 * (a plan's motions[i].pose.back.cell); fields others add may nest more, but not this much.
 */
export const MAX_JSON_DEPTH = 64;

/**
 * Where JSON text nests deeper than MAX_JSON_DEPTH (`nested deeper than 64 levels at line 1 column 70`),
 * or null. Checked before JSON.parse, which takes nesting of any depth: 120 MB of brackets held `shape`
 * for 2 min 20 s and 6 GB before its one-line refusal. A scan of the characters, about 40 ms for 30 MB.
 */
export function jsonDepthProblem(text: string): string | null {
  let depth = 0, inString = false;
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    if (inString) {
      if (c === 92) i++; // backslash: the next character is escaped
      else if (c === 34) inString = false;
    } else if (c === 34) inString = true;
    else if (c === 91 || c === 123) {
      if (++depth > MAX_JSON_DEPTH) return `nested deeper than ${MAX_JSON_DEPTH} levels at ${lineColumn(text, i)}`;
    } else if (c === 93 || c === 125) depth--;
  }
  return null;
}
