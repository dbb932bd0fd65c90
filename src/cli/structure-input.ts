/**
 * Structure specs on the command line (contracts/plan.md), shared by `shape` and `plan --shape`:
 *
 *   beam:6, plate:3x3, ...      a preset (src/core/lattice/shapes.ts)
 *   frep:EXPR                   an f-rep over --bounds (default DEFAULT_FREP_BOUNDS)
 *   FILE.json | FILE.vox        a structure file or a MagicaVoxel file
 *   FILE.stl                    a mesh, voxelized at --scale (N cells along the longest side, or Nmm per cell)
 *
 * Every problem becomes a CliError: exit 2 for malformed flags, exit 1 for bad input.
 */
import { constants } from 'node:buffer';
import { extname } from 'node:path';
import { CliError } from './errors.ts';
import { decimalIn, type FlagRange } from './flags.ts';
import { readInputFile, writeFileWhole } from './out-file.ts';
import { frepToGrid, FrepError, DEFAULT_FREP_MAX_CELLS } from '../core/lattice/frep/index.ts';
import type { Bounds } from '../core/lattice/grid.ts';
import { ShapeError, shapeFromSpec } from '../core/lattice/shapes.ts';
import {
  COORD_LIMIT, DEFAULT_MAX_VOXELS, DEFAULT_PITCH_MM, StructureError, parseStructureJson, stringifyStructure, structureFileChars, type StructureDoc,
} from '../core/lattice/structure-file.ts';
import { VoxError, readVox, structureFromVox, voxFromStructure, voxFromStructureLeavesOut, writeVox } from '../core/lattice/vox.ts';
import { addSupports, type SupportOptions } from '../core/plan/supports.ts';

const MAX_STRING_LENGTH = constants.MAX_STRING_LENGTH;

/** Most bytes read of each kind of input file, and why, for a limit of `maxVoxels` voxels. */
const INPUT_LIMIT: Record<string, (maxVoxels: number) => [number, string]> = {
  // A file longer than the longest string (512 Mi characters) cannot be decoded: said as our line, not V8's.
  '.json': (v) => structureFileChars(v) <= MAX_STRING_LENGTH ? [structureFileChars(v), `for a structure of at most ${v} voxels`]
    : [MAX_STRING_LENGTH, 'as JSON text (the longest string JavaScript holds)'],
  // 4 bytes a voxel; 64 MiB for the palette, scene graph and whatever else a model carries.
  '.vox': (v) => [4 * v + (64 << 20), `for a model of at most ${v} voxels`],
  // 256 MiB: as much ASCII STL as src/io/stl.ts reads (MAX_ASCII_STL_BYTES), more than its 5 M triangles
  // of binary STL (250 MB); said here without loading three.js to read the size.
  '.stl': () => [256 << 20, 'from a mesh'],
};

/** Bounds of `frep:` specs without --bounds: the 65³ cube of cells around the origin. */
export const DEFAULT_FREP_BOUNDS: Bounds = { min: [-32, -32, -32], max: [32, 32, 32] };

export interface StructureInputOptions {
  /** `x0,y0,z0,x1,y1,z1`, for frep specs. */
  bounds?: string;
  /** For .stl: `N` (cells along the longest side) or `Nmm` (mesh units per cell). */
  scale?: string;
  /** Pitch of presets, f-reps and meshes (files carry their own). */
  pitchMm?: number;
  maxVoxels?: number;
  maxCells?: number;
}

/**
 * The structure a spec names; `cmd` (e.g. "shape") starts every error message. Async only because the
 * STL adapter (three, three-mesh-bvh) is loaded when an .stl is given, to keep the CLI's start-up short.
 */
export async function readStructureSpec(cmd: string, spec: string, opts: StructureInputOptions = {}): Promise<StructureDoc> {
  const maxVoxels = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  const pitch_mm = opts.pitchMm ?? DEFAULT_PITCH_MM;
  const ext = spec.startsWith('frep:') ? '' : extname(spec).toLowerCase();
  if (opts.scale !== undefined && ext !== '.stl') throw new CliError(`${cmd}: --scale only applies to .stl files`, 2);
  if (spec.startsWith('frep:')) {
    const bounds = opts.bounds === undefined ? DEFAULT_FREP_BOUNDS : parseBounds(cmd, opts.bounds);
    const grid = guard(cmd, () => frepToGrid(spec.slice(5), bounds, { maxCells: opts.maxCells ?? DEFAULT_FREP_MAX_CELLS }));
    // An empty result is almost always a sign error or bounds that miss the shape; say so instead of writing no voxels.
    if (grid.count === 0) throw new CliError(`${cmd}: f-rep: no cell inside the bounds ${[...bounds.min, ...bounds.max].join(',')} has f ≤ 0`);
    if (grid.count > maxVoxels) throw new CliError(`${cmd}: the f-rep fills ${grid.count} cells, over the limit of ${maxVoxels} voxels${cmd === 'shape' ? ' (--max-voxels)' : ''}`);
    return { pitch_mm, voxels: grid.cells() };
  }
  if (opts.bounds !== undefined) throw new CliError(`${cmd}: --bounds only applies to frep: specs`, 2);
  if (ext === '.json' || ext === '.vox' || ext === '.stl') {
    // Flags first: a mistyped --scale is said at once, whatever the file.
    if (ext === '.stl' && opts.scale === undefined) throw new CliError(`${cmd}: an .stl needs --scale (N cells along the longest side, or Nmm mesh units per cell)`, 2);
    const scale = ext === '.stl' ? parseScale(cmd, opts.scale!) : null;
    const bytes = readInputFile(cmd, spec, ...INPUT_LIMIT[ext](maxVoxels));
    if (ext === '.json') return guard(cmd, () => parseStructureJson(bytes.toString('utf8'), { maxVoxels }), spec);
    if (ext === '.vox') return guard(cmd, () => structureFromVox(readVox(bytes, { maxVoxels }), { maxVoxels }), spec);
    const { voxelizeStl, StlError } = await import('../io/stl.ts');
    try {
      return voxelizeStl(bytes, { ...scale!, maxVoxels, maxCells: opts.maxCells, pitch_mm }).doc;
    } catch (e) {
      if (e instanceof StlError) throw new CliError(`${cmd}: ${spec}: ${e.message}`);
      throw e;
    }
  }
  if (/^[^:]*[./\\]/.test(spec)) throw new CliError(`${cmd}: ${spec}: unsupported file type; expected .json, .vox or .stl`);
  return guard(cmd, () => shapeFromSpec(spec, { maxVoxels, pitch_mm }));
}

/**
 * Writes a structure to FILE (.json or .vox by extension) or, without a file, as JSON to stdout. For
 * .vox, stderr says what only latticework's LWKS chunk keeps (the seed and stations).
 */
export function writeStructure(cmd: string, doc: StructureDoc, out?: string): void {
  if (out === undefined) { process.stdout.write(stringifyStructure(doc)); return; }
  const ext = extname(out).toLowerCase();
  if (ext !== '.json' && ext !== '.vox') throw new CliError(`${cmd}: --out ${out}: expected a .json or .vox file name`, 2);
  const data = ext === '.json' ? stringifyStructure(doc) : guard(cmd, () => writeVox(voxFromStructure(doc)));
  writeFileWhole(cmd, out, data);
  const note = ext === '.vox' ? voxFromStructureLeavesOut(doc) : null;
  if (note) process.stderr.write(`${cmd}: ${out}: ${note}\n`);
}

/**
 * `--supports` of shape and plan: the structure with sacrificial supports (plan/supports.ts), with the
 * seed and stations they were checked on (the structure's own, or default pads as `opts` asks) and the
 * added cells in `supports`, so that a plan builds it as checked. Unchanged when it is buildable
 * already; a CliError (exit 1) with the one-line reason when supports cannot make it so. Says what it
 * did on stderr.
 */
export function withSupports(cmd: string, doc: StructureDoc, opts: SupportOptions & { gravity: boolean; ownLayout?: boolean }): StructureDoc {
  const own = opts.ownLayout ?? true;
  const s = addSupports({ target: doc.voxels, seed: own ? doc.seed ?? [] : [], stations: own ? doc.stations ?? [] : [], gravity: opts.gravity }, opts);
  if (s.status !== 'ok') throw new CliError(`${cmd}: ${s.message}`);
  process.stderr.write(`${cmd}: ${s.message}\n`);
  return s.added.length === 0 ? doc : { ...doc, voxels: s.cells, seed: s.seed, stations: s.stations, supports: s.added };
}

/**
 * `x0,y0,z0,x1,y1,z1` → inclusive bounds; malformed text, an axis whose start is past its end, or a
 * coordinate beyond the structure file's ±COORD_LIMIT is a usage error (exit 2) naming --bounds.
 */
export function parseBounds(cmd: string, text: string): Bounds {
  const parts = text.split(',').map((p) => p.trim());
  const n = parts.map(Number);
  const bad = parts.length !== 6 || parts.some((p) => !/^[+-]?\d+$/.test(p)) || n.some((v) => Math.abs(v) > COORD_LIMIT) ||
    n[0] > n[3] || n[1] > n[4] || n[2] > n[5];
  if (bad) {
    throw new CliError(`${cmd}: --bounds must be six whole numbers x0,y0,z0,x1,y1,z1 from -${COORD_LIMIT} to ${COORD_LIMIT}, each start at most its end, got ${JSON.stringify(text)}`, 2);
  }
  return { min: [n[0], n[1], n[2]], max: [n[3], n[4], n[5]] };
}

/** Most cells along an .stl's longest side, and most mesh units per cell: the structure file's coordinate range. */
const SCALE: FlagRange = { min: 0, above: true, max: COORD_LIMIT };

function parseScale(cmd: string, text: string): { cellsAlongLongest: number } | { unitsPerCell: number } {
  const mm = /^(.*?)\s*mm$/i.exec(text.trim());
  const v = mm ? decimalIn(mm[1], SCALE) : decimalIn(text.trim(), { ...SCALE, integer: true });
  if (v !== null) return mm ? { unitsPerCell: v } : { cellsAlongLongest: v };
  throw new CliError(`${cmd}: --scale must be N (cells along the longest side, a whole number) or Nmm (mesh units per cell), above 0 and at most ${COORD_LIMIT}, got ${JSON.stringify(text)}`, 2);
}

/** Runs fn, turning the library's one-line input errors into CliErrors (exit 1), prefixed with the file. */
function guard<T>(cmd: string, fn: () => T, file?: string): T {
  try { return fn(); } catch (e) {
    // A preset spec that names no shape (or one over the limit) is a usage error; bad file or f-rep content is bad input.
    if (e instanceof ShapeError) throw new CliError(`${cmd}: ${e.message}`, 2);
    if (e instanceof StructureError || e instanceof VoxError || e instanceof FrepError) {
      throw new CliError(`${cmd}: ${file ? `${file}: ` : ''}${e.message}`);
    }
    throw e;
  }
}
