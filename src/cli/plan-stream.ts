/**
 * Reads a plan file (contracts/plan.md) front to back in bounded memory with @streamparser/json: the
 * header fields as whole values, the motions one at a time, each dropped by the parser once handed on.
 * A 50³ single-robot plan has ~25 M motions in several GB of JSON, far more than one string or
 * `JSON.parse` can hold.
 */
import { open } from 'node:fs/promises';
import { TokenParser, Tokenizer, TokenType, type ParsedElementInfo } from '@streamparser/json';
import { z } from 'zod';
import { checkPlanFormat, parseMotion, PlanFileError, planSchema, type Motion } from '../core/plan/planfile.ts';
import { describe, firstIssue, MAX_JSON_DEPTH } from '../core/schema-issue.ts';

/** Bytes read and parsed at a time. */
export const PLAN_CHUNK_BYTES = 1 << 20;

/** The fields of a plan file the reader hands over whole (everything the verifier needs but the motions). */
const HEADER_KEYS = ['format', 'version', 'pitch_mm', 'gravity', 'seed', 'target', 'stations', 'robots', 'stats'] as const;
/** The header fields that must come before the first motion for a one-pass replay (`stats` may follow). */
const HEAD_KEYS = HEADER_KEYS.filter((k) => k !== 'stats');
const motionsSchema = z.object({ motions: planSchema.shape.motions });

export interface PlanStreamHandlers {
  /**
   * Called once, before the first motion (or at the end when there is none), with the header fields read
   * so far, unvalidated; `complete` says whether every field the replay needs is among them.
   */
  onHead?(fields: Record<string, unknown>, complete: boolean): void;
  /** Called with motion `index` (file order), validated with the motion schema unless `validate` is false. */
  onMotion(m: Motion, index: number): void;
}
export interface PlanStreamOptions {
  /** Validate each motion (default true; a second pass over a file already checked may skip it). */
  validate?: boolean;
  chunkBytes?: number;
}
export interface PlanStreamResult {
  /** The header fields (unvalidated: `parsePlanHeader`). */
  header: Record<string, unknown>;
  motions: number;
  bytes: number;
}

/**
 * Streams the plan file at `path` to `handlers`. Throws `PlanFileError` with one line on a file that is
 * not JSON (the byte offset, line and column of the first bad byte, or that it ends early), on a bad
 * motion (`plan file: motions[123456].t1: …`), on a wrong format or version, and when `motions` is
 * missing or no array. Errors of reading the file itself (missing, unreadable) are thrown as they come.
 */
export async function streamPlanFile(path: string, handlers: PlanStreamHandlers, opts: PlanStreamOptions = {}): Promise<PlanStreamResult> {
  const validate = opts.validate ?? true;
  const header: Record<string, unknown> = {};
  let motions = 0, headSent = false;
  /** The first problem met inside the parser's callbacks, thrown once the chunk is done. */
  let failure: Error | undefined;
  const sendHead = (): void => {
    headSent = true;
    handlers.onHead?.(header, HEAD_KEYS.every((k) => k in header));
  };

  const tokenizer = new Tokenizer({ stringBufferSize: 0 });
  const parser = new TokenParser({ paths: [...HEADER_KEYS.map((k) => `$.${k}`), '$.motions.*'], keepStack: false });
  // The parser drops every finished value it does not emit, so whether `motions` is there and an array
  // is seen from the tokens: the token after `"motions":` at depth 1.
  let tokenOffset = 0, depth = 0, prev = TokenType.SEPARATOR, key1: unknown, motionsToken: TokenType | undefined;
  tokenizer.onToken = (t) => {
    tokenOffset = t.offset;
    const tok = t.token;
    if (depth === 0 && tok !== TokenType.LEFT_BRACE) failure ??= new PlanFileError('plan file: (top level): expected an object');
    if (depth === 1) {
      if (prev === TokenType.COLON) { if (key1 === 'motions') motionsToken = tok; } else if (tok === TokenType.STRING) key1 = t.value;
    }
    if (tok === TokenType.LEFT_BRACE || tok === TokenType.LEFT_BRACKET) {
      if (++depth > MAX_JSON_DEPTH) failure ??= new PlanFileError(`plan file: nested deeper than ${MAX_JSON_DEPTH} levels at byte ${t.offset}`);
    } else if (tok === TokenType.RIGHT_BRACE || tok === TokenType.RIGHT_BRACKET) depth--;
    prev = tok;
    // Once the file is known to be bad the rest of the chunk is only tokenized: the parser's cost per
    // token grows with the nesting, so 200 000 brackets took 35 s of CPU to refuse.
    if (!failure) parser.write(t);
  };
  tokenizer.onError = (e) => { failure ??= e; };
  parser.onError = (e) => { failure ??= e; };
  parser.onValue = ({ value, key, stack }: ParsedElementInfo) => {
    if (failure) return;
    try {
      if (stack.length === 1) {
        header[key as string] = value;
        if (key === 'format' || key === 'version') checkPlanFormat(header);
      } else if (typeof key === 'number') {
        if (!headSent) sendHead();
        handlers.onMotion(validate ? parseMotion(value, key) : (value as unknown as Motion), key);
        motions++;
      }
    } catch (e) { failure = e as Error; }
  };

  const file = await open(path, 'r');
  const buf = Buffer.allocUnsafe(opts.chunkBytes ?? PLAN_CHUNK_BYTES);
  let bytes = 0, lines = 1, lineStart = 0;
  try {
    for (;;) {
      const { bytesRead } = await file.read(buf, 0, buf.length, bytes);
      if (bytesRead === 0) break;
      const chunk = buf.subarray(0, bytesRead);
      tokenizer.write(chunk);
      if (failure) throw asPlanFileError(failure, chunk, bytes, lines, lineStart, tokenOffset);
      for (let i = chunk.indexOf(10); i >= 0; i = chunk.indexOf(10, i + 1)) { lines++; lineStart = bytes + i + 1; }
      bytes += bytesRead;
    }
  } finally { await file.close(); }
  if (!tokenizer.isEnded) tokenizer.end();
  if (failure instanceof PlanFileError) throw failure;
  if (failure || !parser.isEnded) {
    throw new PlanFileError(`plan file is not JSON: it ends early, after ${bytes} bytes (is it cut off?)`);
  }
  if (motionsToken !== TokenType.LEFT_BRACKET) {
    const r = motionsSchema.safeParse({ motions: motionsToken === undefined ? undefined : {} });
    throw new PlanFileError(`plan file: ${r.success ? 'motions: expected an array' : firstIssue(r.error)}`);
  }
  if (!headSent) sendHead();
  return { header, motions, bytes };
}

/**
 * One line for a problem met while parsing a chunk that starts at byte `chunkStart` of the file:
 * JSON errors name the byte, line and column where they are (the tokenizer gives the byte; the token
 * parser's errors are placed at the last token read).
 */
function asPlanFileError(e: Error, chunk: Buffer, chunkStart: number, lines: number, lineStart: number, tokenOffset: number): Error {
  if (e instanceof PlanFileError) return e;
  const abs = /absolute position "(\d+)"/.exec(e.message);
  const at = abs ? Number(abs[1]) : tokenOffset;
  for (let i = chunk.indexOf(10); i >= 0 && chunkStart + i < at; i = chunk.indexOf(10, i + 1)) { lines++; lineStart = chunkStart + i + 1; }
  const what = /^Unexpected "(.*)" at chunk/.exec(e.message)?.[1] ?? /^Unexpected (\w+)/.exec(e.message)?.[1];
  const where = at >= chunkStart ? `at byte ${at} (line ${lines}, column ${at - lineStart + 1})` : `at byte ${at}`;
  return new PlanFileError(`plan file is not JSON: ${what === undefined ? 'bad JSON' : `unexpected ${describe(what)}`} ${where}`);
}
