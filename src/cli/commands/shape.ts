import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { readStructureSpec, withSupports, writeStructure } from '../structure-input.ts';
import { SHAPE_FORMS } from '../../core/lattice/shapes.ts';

interface ShapeFlags { bounds?: string; out?: string; scale?: string; pitch?: string; maxVoxels?: string; maxCells?: string; supports?: boolean; maxSupports?: string }

function positive(name: string, text: string | undefined, integer: boolean): number | undefined {
  if (text === undefined) return undefined;
  const n = Number(text);
  if (!(n > 0) || !Number.isFinite(n) || (integer && !Number.isInteger(n))) {
    throw new CliError(`shape: --${name} must be a positive ${integer ? 'integer' : 'number'}, got ${JSON.stringify(text)}`, 2);
  }
  return n;
}

/** `shape SPEC`: writes a structure file from a preset, an f-rep, or a .json/.vox/.stl file (contracts/plan.md). */
export function registerShape(program: Command): void {
  program.command('shape')
    .description('write a structure file from a preset, an f-rep or a .json/.vox/.stl file (JSON to stdout without --out)')
    .argument('<spec>', `a preset (${SHAPE_FORMS.join(', ')}), frep:EXPR (docs/frep.md), or FILE.json, FILE.vox, FILE.stl`)
    .option('--bounds <x0,y0,z0,x1,y1,z1>', 'inclusive cell bounds for frep: (default -32,-32,-32,32,32,32)')
    .option('--out <file>', 'write to FILE; .json (structure file) or .vox (MagicaVoxel) by extension')
    .option('--scale <n|nmm>', 'for .stl: N cells along the longest side, or Nmm mesh units per cell')
    .option('--pitch <mm>', 'lattice pitch written for presets, f-reps and meshes (default 101.6)')
    .option('--max-voxels <n>', 'refuse structures with more voxels (default 2000000)')
    .option('--max-cells <n>', 'refuse f-rep bounds or mesh grids with more cells (default 16777216 for f-rep)')
    .option('--supports', 'add sacrificial support voxels so that every buildability rule holds (gravity on); writes the seed and station used and lists the added cells in "supports"')
    .option('--max-supports <n>', 'with --supports: most support voxels to add (default 10000, or 4 × the voxels)')
    .action(async (spec: string, flags: ShapeFlags) => {
      const maxSupports = positive('max-supports', flags.maxSupports, true);
      if (maxSupports !== undefined && !flags.supports) throw new CliError('shape: --max-supports needs --supports', 2);
      const doc = await readStructureSpec('shape', spec, {
        bounds: flags.bounds, scale: flags.scale,
        pitchMm: positive('pitch', flags.pitch, false),
        maxVoxels: positive('max-voxels', flags.maxVoxels, true),
        maxCells: positive('max-cells', flags.maxCells, true),
      });
      const out = flags.supports ? withSupports('shape', doc, { gravity: true, maxAdded: maxSupports }) : doc;
      writeStructure('shape', out, flags.out);
      if (flags.out) process.stderr.write(`shape: wrote ${out.voxels.length} voxels to ${flags.out}\n`);
    });
}
