/**
 * Numeric flags of every command, read one way: decimal text only (no hex, `Infinity`, blanks or units:
 * `Number('')` is 0 and `Number('0x10')` 16, so `Number` alone let `--port ' '` listen on a random port),
 * checked against a range, and refused as a one-line usage error (exit 2) that names the flag and the range.
 */
import { CliError } from './errors.ts';

export interface FlagRange {
  /** Least value allowed (or, with `above`, the value it must exceed). */
  min: number;
  max: number;
  /** Whole numbers only (`1.5`, `1e3` refused). */
  integer?: boolean;
  /** `min` itself is refused (a positive real: `min: 0, above: true`). */
  above?: boolean;
  /** Unit named in the message (`mm`, `s`, `degrees`). */
  unit?: string;
  /** Said after the range, e.g. why it ends there. */
  why?: string;
}

const DECIMAL = /^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i;
const WHOLE = /^[+-]?\d+$/;

/** The range in words: `a whole number from 1 to 1024`, `a number of mm above 0 and at most 1000000`. */
export function rangeText(r: FlagRange): string {
  const what = `${r.integer ? 'a whole number' : 'a number'}${r.unit ? ` of ${r.unit}` : ''}`;
  return r.above ? `${what} above ${r.min} and at most ${r.max}` : `${what} from ${r.min} to ${r.max}`;
}

/** `text` as a number in `r`, or null (not decimal, not finite, or out of range). `-0` reads as 0. */
export function decimalIn(text: string, r: FlagRange): number | null {
  const v = (r.integer ? WHOLE : DECIMAL).test(text) ? Number(text) : NaN;
  const inRange = Number.isFinite(v) && (r.above ? v > r.min : v >= r.min) && v <= r.max;
  return inRange ? v + 0 : null;
}

/**
 * `text`, the value of `flag` (`--robots`) of command `cmd`, as a number in `r`; anything else throws
 * `CliError(cmd: flag must be RANGE, got "text")` with exit 2.
 */
export function numberFlag(cmd: string, flag: string, text: string, r: FlagRange): number {
  const v = decimalIn(text, r);
  if (v === null) throw new CliError(`${cmd}: ${flag} must be ${rangeText(r)}${r.why ?? ''}, got ${JSON.stringify(text)}`, 2);
  return v;
}

/** `numberFlag` for a flag that may be absent: undefined stays undefined. */
export function optionalNumberFlag(cmd: string, flag: string, text: string | undefined, r: FlagRange): number | undefined {
  return text === undefined ? undefined : numberFlag(cmd, flag, text, r);
}
