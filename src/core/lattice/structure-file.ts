/**
 * The structure file, `latticework/structure` version 1 (contracts/plan.md):
 *
 *   { "format": "latticework/structure", "version": 1, "pitch_mm": 101.6,
 *     "voxels": [[0,0,0], ...], "seed": [[-3,0,0], ...], "stations": [{ "id": "S1", "supply": [-4,0,0] }] }
 *
 * Reading validates with a zod schema and reports the first problem as one line that names what and where,
 * for example `voxels[12][1]: expected an integer, got 1.5`. Unknown top-level fields are allowed (the
 * contract lets producers add fields) and left out of the result.
 */
import { z } from 'zod';
import { describe, formatPath, jsonDepthProblem, jsonErrorWhere } from '../schema-issue.ts';
import type { Vec3 } from './faces.ts';

export const STRUCTURE_FORMAT = 'latticework/structure';
export const STRUCTURE_VERSION = 1;
/** Lattice pitch used when a file leaves `pitch_mm` out (the paper's voxels: 4 in). */
export const DEFAULT_PITCH_MM = 101.6;
/** Default ceiling on `voxels.length`; files with more are refused before any per-cell work. */
export const DEFAULT_MAX_VOXELS = 2_000_000;
/** Cell coordinates must lie within ±COORD_LIMIT (keeps index arithmetic exact and grids sane). */
export const COORD_LIMIT = 1_000_000;

export interface Station { id: string; supply: Vec3 }

/** A structure: target voxels (integer cells), optional seed cells and part stations. */
export interface StructureDoc {
  pitch_mm: number;
  voxels: Vec3[];
  seed?: Vec3[];
  stations?: Station[];
  /** Which of `voxels` are sacrificial supports (plan/supports.ts), built with the rest and removed afterwards. */
  supports?: Vec3[];
}

export interface StructureReadOptions {
  /** Largest accepted number of voxels (seed cells count too); default DEFAULT_MAX_VOXELS. */
  maxVoxels?: number;
}

/** A bad structure file (or parsed value); the message is one line: `where: what`. */
export class StructureError extends Error {
  override name = 'StructureError';
}

/**
 * A list of cells [x, y, z] with integer coordinates within ±COORD_LIMIT. Checked by one tight loop inside
 * the schema (a zod tuple per cell costs about 1 µs, too slow for millions of cells); the first bad cell
 * is reported with its path, e.g. `voxels[12][1]`.
 */
const cellList = z.custom<Vec3[]>().superRefine((v, ctx) => {
  if (!Array.isArray(v)) {
    ctx.addIssue({ code: 'custom', message: v === undefined ? 'missing; expected an array of cells [x, y, z]' : `expected an array of cells [x, y, z], got ${describe(v)}`, input: v });
    return;
  }
  for (let i = 0; i < v.length; i++) {
    const problem = cellProblem(v[i]);
    if (problem) { ctx.addIssue({ code: 'custom', path: problem.axis < 0 ? [i] : [i, problem.axis], message: problem.message, input: v[i] }); return; }
  }
});

/** What is wrong with one cell value, or null when it is a valid cell. */
function cellProblem(c: unknown): { axis: number; message: string } | null {
  if (!Array.isArray(c) || c.length !== 3) return { axis: -1, message: `expected a cell [x, y, z], got ${describe(c)}` };
  for (let a = 0; a < 3; a++) {
    const x = c[a];
    if (typeof x !== 'number' || !Number.isInteger(x)) return { axis: a, message: `expected an integer, got ${describe(x)}` };
    if (x < -COORD_LIMIT || x > COORD_LIMIT) return { axis: a, message: `${x} is out of range (cell coordinates lie within ±${COORD_LIMIT})` };
  }
  return null;
}

const cell = z.custom<Vec3>().superRefine((v, ctx) => {
  const problem = cellProblem(v);
  if (problem) ctx.addIssue({ code: 'custom', path: problem.axis < 0 ? [] : [problem.axis], message: problem.message, input: v });
});

/** Largest `pitch_mm` a structure file holds (1 km): beyond it a "pitch" is a unit mistake. */
export const MAX_PITCH_MM = 1e6;

/** The zod schema of a version-1 structure file (format and version included). */
export const StructureFileSchema = z.looseObject({
  format: z.literal(STRUCTURE_FORMAT),
  version: z.literal(STRUCTURE_VERSION),
  pitch_mm: z.number().positive().max(MAX_PITCH_MM).optional(),
  voxels: cellList,
  seed: cellList.optional(),
  stations: z.array(z.object({ id: z.string().min(1).max(64), supply: cell })).optional(),
  supports: cellList.optional(),
});

/**
 * The longest structure file read for a limit of `maxVoxels` voxels (seed cells included), in characters:
 * 64 a cell (one takes at least 8, "[0,0,0],") and 1 MiB for the rest. Absurd inputs are refused before
 * JSON.parse allocates them (and, by the CLI, before they are read).
 */
export function structureFileChars(maxVoxels: number): number {
  return maxVoxels * 64 + (1 << 20);
}

/** Parses the text of a structure file. Throws StructureError (one line) on any problem. */
export function parseStructureJson(text: string, opts: StructureReadOptions = {}): StructureDoc {
  const max = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  if (text.length > structureFileChars(max)) {
    throw new StructureError(`structure: file of ${text.length} characters is too large for the limit of ${max} voxels`);
  }
  const deep = jsonDepthProblem(text);
  if (deep) throw new StructureError(`structure: ${deep}`);
  let value: unknown;
  try {
    value = JSON.parse(text);
  } catch (err) {
    throw new StructureError(`structure: not JSON (${jsonErrorWhere(text, err)})`);
  }
  return validateStructureDoc(value, opts);
}

/** Validates an already-parsed structure file. Throws StructureError (one line) on any problem. */
export function validateStructureDoc(value: unknown, opts: StructureReadOptions = {}): StructureDoc {
  const max = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  if (typeof value !== 'object' || value === null || Array.isArray(value)) {
    throw new StructureError(`structure: expected a JSON object, got ${describe(value)}`);
  }
  const v = value as Record<string, unknown>;
  // Format and version first, so that a different kind of file says so instead of listing field errors.
  if (v.format !== STRUCTURE_FORMAT) {
    throw new StructureError(v.format === undefined
      ? `format: missing; expected "${STRUCTURE_FORMAT}"`
      : `format: expected "${STRUCTURE_FORMAT}", got ${describe(v.format)}`);
  }
  if (v.version !== STRUCTURE_VERSION) {
    throw new StructureError(v.version === undefined
      ? `version: missing; expected ${STRUCTURE_VERSION}`
      : `version: unsupported version ${describe(v.version)}; this reads version ${STRUCTURE_VERSION}`);
  }
  // The limit is checked on the raw array lengths, before validating or allocating per cell.
  const nVox = Array.isArray(v.voxels) ? v.voxels.length : 0;
  const nSeed = Array.isArray(v.seed) ? v.seed.length : 0;
  if (nVox + nSeed > max) {
    throw new StructureError(`voxels: ${nVox + nSeed} cells exceed the limit of ${max}`);
  }
  const r = StructureFileSchema.safeParse(value, { reportInput: true });
  if (!r.success) throw new StructureError(formatIssues(r.error.issues));
  const f = r.data;
  const doc: StructureDoc = { pitch_mm: f.pitch_mm ?? DEFAULT_PITCH_MM, voxels: f.voxels as Vec3[] };
  if (f.seed) doc.seed = f.seed as Vec3[];
  if (f.stations) doc.stations = f.stations.map((s) => ({ id: s.id, supply: s.supply as Vec3 }));
  if (f.supports) doc.supports = f.supports as Vec3[];
  checkCells(doc);
  return doc;
}

/** The JSON object of a structure file (format and version first). */
export function toStructureFile(doc: StructureDoc): Record<string, unknown> {
  const out: Record<string, unknown> = {
    format: STRUCTURE_FORMAT, version: STRUCTURE_VERSION, pitch_mm: doc.pitch_mm, voxels: doc.voxels,
  };
  if (doc.seed) out.seed = doc.seed;
  if (doc.stations) out.stations = doc.stations.map((s) => ({ id: s.id, supply: s.supply }));
  if (doc.supports) out.supports = doc.supports;
  return out;
}

/**
 * The text of a structure file: two-space indented, one cell per line, ending with a newline.
 * parseStructureJson(stringifyStructure(doc)) equals doc.
 */
export function stringifyStructure(doc: StructureDoc): string {
  const cells = (list: Vec3[]) => list.length === 0 ? '[]'
    : `[\n    ${list.map((c) => `[${c[0]},${c[1]},${c[2]}]`).join(',\n    ')}\n  ]`;
  const parts = [
    `  "format": ${JSON.stringify(STRUCTURE_FORMAT)}`,
    `  "version": ${STRUCTURE_VERSION}`,
    `  "pitch_mm": ${JSON.stringify(doc.pitch_mm)}`,
    `  "voxels": ${cells(doc.voxels)}`,
  ];
  if (doc.seed) parts.push(`  "seed": ${cells(doc.seed)}`);
  if (doc.stations) {
    const st = doc.stations.map((s) => `{ "id": ${JSON.stringify(s.id)}, "supply": [${s.supply.join(',')}] }`);
    parts.push(`  "stations": ${st.length ? `[\n    ${st.join(',\n    ')}\n  ]` : '[]'}`);
  }
  if (doc.supports) parts.push(`  "supports": ${cells(doc.supports)}`);
  return `{\n${parts.join(',\n')}\n}\n`;
}

// ---------------------------------------------------------------------------------------------------------

/** Duplicate cells, seed/voxel overlaps, duplicate station ids, supply cells on voxels, supports that are not voxels. */
function checkCells(doc: StructureDoc): void {
  if (doc.supports) {
    const voxels = new Set(doc.voxels.map((c) => c.join(',')));
    const k = doc.supports.findIndex((c) => !voxels.has(c.join(',')));
    if (k >= 0) throw new StructureError(`supports[${k}]: cell [${doc.supports[k].join(',')}] is not one of the voxels`);
  }
  const seed = doc.seed ?? [];
  const nv = doc.voxels.length, n = nv + seed.length;
  const at = (i: number): Vec3 => i < nv ? doc.voxels[i] : seed[i - nv];
  const name = (i: number) => i < nv ? `voxels[${i}]` : `seed[${i - nv}]`;
  const supplies = (doc.stations ?? []).map((s) => s.supply);
  const keyer = new CellKeyer([doc.voxels, seed, supplies]);
  const keys = new Float64Array(n);
  for (let i = 0; i < n; i++) keys[i] = keyer.key(at(i));
  const dup = keyer.firstDuplicate(keys, at);
  if (dup) {
    const [j, i] = dup, c = at(i);
    if (i < nv) throw new StructureError(`${name(i)}: duplicate cell [${c.join(',')}] (also ${name(j)})`);
    if (j < nv) throw new StructureError(`${name(i)}: cell [${c.join(',')}] is also ${name(j)}`);
    throw new StructureError(`${name(i)}: duplicate cell [${c.join(',')}] (also ${name(j)})`);
  }
  if (!doc.stations?.length) return;
  // The first cell on each supply, from one pass over the cells: looking each supply up among the cells
  // was cells × stations (200 000 of each: 17 s; a 50 MB file of a million each, minutes).
  const supplyKey = (c: Vec3): number | string => keyer.exact ? keyer.key(c) : `${c[0]},${c[1]},${c[2]}`;
  const firstOn = new Map<number | string, number>();
  for (const st of doc.stations) firstOn.set(supplyKey(st.supply), -1);
  for (let i = 0; i < n; i++) {
    const k = keyer.exact ? keys[i] : supplyKey(at(i));
    if (firstOn.get(k) === -1) firstOn.set(k, i);
  }
  const ids = new Map<string, number>();
  doc.stations.forEach((s, i) => {
    const j = ids.get(s.id);
    if (j !== undefined) throw new StructureError(`stations[${i}].id: duplicate station id ${describe(s.id)} (also stations[${j}])`);
    ids.set(s.id, i);
    const k = firstOn.get(supplyKey(s.supply))!;
    if (k >= 0) throw new StructureError(`stations[${i}].supply: cell [${s.supply.join(',')}] is also ${name(k)}`);
  });
}

/** Exact numeric keys for cells: their index in the bounding box of every cell involved. */
class CellKeyer {
  private ox: number; private oy: number; private oz: number;
  private nx: number; private ny: number; private volume: number;
  constructor(lists: Vec3[][]) {
    const min = [0, 0, 0], max = [0, 0, 0];
    let any = false;
    for (const list of lists) for (const c of list) for (let a = 0; a < 3; a++) {
      if (!any) { min[0] = max[0] = c[0]; min[1] = max[1] = c[1]; min[2] = max[2] = c[2]; any = true; }
      if (c[a] < min[a]) min[a] = c[a];
      if (c[a] > max[a]) max[a] = c[a];
    }
    [this.ox, this.oy, this.oz] = min;
    this.nx = max[0] - min[0] + 1; this.ny = max[1] - min[1] + 1;
    // Coordinates are within ±1e6, so the volume is below (2e6+1)³ ≈ 8e18; keys stay exact up to 2^53.
    this.volume = this.nx * this.ny * (max[2] - min[2] + 1);
  }
  /** Whether key() is exact (always, unless the cells span about 2 million cells along every axis). */
  get exact(): boolean { return this.volume < Number.MAX_SAFE_INTEGER; }
  /** The cell's index in the bounding box (a hash that may collide when not exact). */
  key(c: Vec3): number {
    if (this.exact) return (c[0] - this.ox) + this.nx * ((c[1] - this.oy) + this.ny * (c[2] - this.oz));
    return (c[0] + 1048576) + 2097152 * ((c[1] + 1048576) + 2097152 * ((c[2] + 1048576) & 2047));
  }
  /** The first pair (j < i) of list positions with equal cells, or null. */
  firstDuplicate(keys: Float64Array, at: (i: number) => Vec3): [number, number] | null {
    const n = keys.length;
    if (!this.exact) {
      const seen = new Map<string, number>();
      for (let i = 0; i < n; i++) {
        const c = at(i), k = `${c[0]},${c[1]},${c[2]}`, j = seen.get(k);
        if (j !== undefined) return [j, i];
        seen.set(k, i);
      }
      return null;
    }
    if (this.volume <= 1 << 27) {
      // Small box: one bit per cell (at most 16 MiB).
      const bits = new Uint32Array(Math.ceil(this.volume / 32));
      for (let i = 0; i < n; i++) {
        const k = keys[i], w = k >>> 5, m = 1 << (k & 31);
        if (bits[w] & m) return [keys.indexOf(k), i];
        bits[w] |= m;
      }
      return null;
    }
    // Large sparse box: sort a copy of the keys and look for equal neighbours.
    const sorted = keys.slice().sort();
    for (let i = 1; i < n; i++) {
      if (sorted[i] === sorted[i - 1]) {
        const k = sorted[i], first = keys.indexOf(k), second = keys.indexOf(k, first + 1);
        return [first, second];
      }
    }
    return null;
  }
}

type Issue = z.core.$ZodIssue & { input?: unknown };

function formatIssues(issues: readonly Issue[]): string {
  const first = issues[0];
  const more = issues.length > 1 ? ` (and ${issues.length - 1} more problem${issues.length > 2 ? 's' : ''})` : '';
  return `${formatPath(first.path, 'structure')}: ${issueText(first)}${more}`;
}

/** Messages for the issues the schema's built-in checks raise (cells report their own, as custom issues). */
function issueText(issue: Issue): string {
  const got = 'input' in issue ? issue.input : undefined;
  switch (issue.code) {
    case 'invalid_type':
      if (got === undefined) return `missing; expected ${expectedName(issue.expected)}`;
      return `expected ${expectedName(issue.expected)}, got ${describe(got)}`;
    case 'too_small':
    case 'too_big':
      if (issue.origin === 'string') return issue.code === 'too_small' ? 'expected a non-empty string' : `string longer than ${String(issue.maximum)} characters`;
      return `expected a positive number of millimetres up to 1e6, got ${describe(got)}`; // pitch_mm, the one bounded number
    default:
      return issue.message;
  }
}

function expectedName(e: string): string {
  switch (e) {
    case 'int': return 'an integer';
    case 'number': return 'a number';
    case 'string': return 'a string';
    case 'array': return 'an array';
    case 'object': return 'an object';
    default: return e;
  }
}
