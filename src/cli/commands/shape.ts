import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { optionalNumberFlag } from '../flags.ts';
import { readStructureSpec, withSupports, writeStructure } from '../structure-input.ts';
import { PLAN_MAX_VOXELS } from './plan.ts';
import { DEFAULT_MAX_CELLS } from '../../core/lattice/grid.ts';
import { SHAPE_FORMS } from '../../core/lattice/shapes.ts';
import { MAX_PITCH_MM } from '../../core/lattice/structure-file.ts';

interface ShapeFlags { bounds?: string; out?: string; scale?: string; pitch?: string; maxVoxels?: string; maxCells?: string; supports?: boolean; maxSupports?: string }

/** Voxels and cells are bits of a grid that holds at most DEFAULT_MAX_CELLS (512³) cells: a larger limit could not be reached. */
const CELLS = { min: 1, max: DEFAULT_MAX_CELLS, integer: true };
/**
 * Most voxels a structure may have here: 256³. A structure is a list of cells, about 100 bytes a voxel
 * in memory while it is read or written; Node's heap (4 GB here) held 27 M voxels (cube:300, 4.8 GB,
 * 220 s at load 9) and died of 64 M (cube:400 with the old limit of 512³: out of memory after 4 minutes,
 * a V8 stack dump and exit 134).
 */
const VOXELS = { min: 1, max: 256 ** 3, integer: true, why: ' (a structure of more does not fit in memory)' };

/** `shape SPEC`: writes a structure file from a preset, an f-rep, or a .json/.vox/.stl file (contracts/plan.md). */
export function registerShape(program: Command): void {
  program.command('shape')
    .description('write a structure file from a preset, an f-rep or a .json/.vox/.stl file (JSON to stdout without --out)')
    .argument('<spec>', `a preset (${SHAPE_FORMS.join(', ')}), frep:EXPR (docs/frep.md), or FILE.json, FILE.vox, FILE.stl`)
    .option('--bounds <x0,y0,z0,x1,y1,z1>', 'inclusive cell bounds for frep: (default -32,-32,-32,32,32,32)')
    .option('--out <file>', 'write to FILE; .json (structure file) or .vox (MagicaVoxel) by extension')
    .option('--scale <n|nmm>', 'for .stl: N cells along the longest side, or Nmm mesh units per cell')
    .option('--pitch <mm>', 'lattice pitch written for presets, f-reps and meshes, mm, up to 1000000 (default 101.6)')
    .option('--max-voxels <n>', 'refuse structures with more voxels, 1-16777216 (default 2000000)')
    .option('--max-cells <n>', 'refuse f-rep bounds or mesh grids with more cells, 1-134217728 (default 16777216 for f-rep)')
    .option('--supports', 'add sacrificial support voxels so that every buildability rule holds (gravity on); writes the seed and station used and lists the added cells in "supports"')
    .option('--max-supports <n>', 'with --supports: most support voxels to add (default 10000, or 4 × the voxels)')
    .action(async (spec: string, flags: ShapeFlags) => {
      const maxSupports = optionalNumberFlag('shape', '--max-supports', flags.maxSupports, { min: 1, max: PLAN_MAX_VOXELS, integer: true });
      if (maxSupports !== undefined && !flags.supports) throw new CliError('shape: --max-supports needs --supports', 2);
      const doc = await readStructureSpec('shape', spec, {
        bounds: flags.bounds, scale: flags.scale,
        // The structure file's own range for pitch_mm, so that what is written can be read back.
        pitchMm: optionalNumberFlag('shape', '--pitch', flags.pitch, { min: 0, above: true, max: MAX_PITCH_MM, unit: 'mm' }),
        maxVoxels: optionalNumberFlag('shape', '--max-voxels', flags.maxVoxels, VOXELS),
        maxCells: optionalNumberFlag('shape', '--max-cells', flags.maxCells, CELLS),
      });
      const out = flags.supports ? withSupports('shape', doc, { gravity: true, maxAdded: maxSupports }) : doc;
      writeStructure('shape', out, flags.out);
      if (flags.out) process.stderr.write(`shape: wrote ${out.voxels.length} voxels to ${flags.out}\n`);
    });
}
