/**
 * F-rep: text → AST (parse.ts) → flat register program (compile.ts, program.ts) → voxel grid
 * (voxelize.ts). The language is documented in docs/frep.md.
 */
import type { Bounds } from '../grid.ts';
import type { VoxelGrid } from '../grid.ts';
import { compileFrepText } from './compile.ts';
import { voxelizeFrep, type FrepVoxelizeOptions } from './voxelize.ts';

export { FrepError, parseFrep, MAX_FREP_BRACKETS, MAX_FREP_DEPTH, MAX_FREP_LENGTH, type FrepNode } from './parse.ts';
export { compileFrep, compileFrepText, FREP_NAMES } from './compile.ts';
export { evaluatePoint, BatchEvaluator, IntervalEvaluator, type FrepProgram } from './program.ts';
export { voxelizeFrep, DEFAULT_FREP_MAX_CELLS, type FrepVoxelizeOptions, type FrepVoxelizeStats } from './voxelize.ts';

/** Parses, compiles and voxelizes f-rep text over inclusive bounds. Throws FrepError (one line) on bad input. */
export function frepToGrid(text: string, bounds: Bounds, opts: FrepVoxelizeOptions = {}): VoxelGrid {
  return voxelizeFrep(compileFrepText(text), bounds, opts);
}
