import { createWriteStream, readFileSync, statSync } from 'node:fs';
import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { planMultiCli } from './plan-multi.ts';
import { shapeFromSpec, ShapeError } from '../../core/lattice/shapes.ts';
import { parseStructureJson, StructureError, type StructureDoc } from '../../core/lattice/structure-file.ts';
import { readVox, structureFromVox, VoxError } from '../../core/lattice/vox.ts';
import { writePlanStream } from '../../core/plan/planfile.ts';
import { simulateSingle } from '../../core/plan/simulate.ts';
import { defaultSeedsAndStations, MAX_DEFAULT_STATIONS, type BuildSpec } from '../../core/plan/spec.ts';

/** Most target voxels `plan` accepts (a 100³ cube); larger structures are refused before planning. */
export const PLAN_MAX_VOXELS = 1_000_000;

interface PlanOptions {
  shape?: string; structure?: string; robots: string; stations?: string; sequence: string; gravity: string;
  out?: string; stats?: boolean;
}

const readError = (path: string, e: unknown): CliError => {
  if (e instanceof StructureError || e instanceof VoxError) return new CliError(`${path}: ${e.message}`);
  return new CliError(`cannot read ${path}: ${(e as Error).message.split('\n')[0]}`);
};

/** Reads a structure from a .json or .vox file; one-line CliError on any problem. */
function readStructure(path: string): StructureDoc {
  try { statSync(path); } catch { throw new CliError(`cannot read ${path}: no such file`); }
  try {
    if (path.toLowerCase().endsWith('.vox')) return structureFromVox(readVox(new Uint8Array(readFileSync(path)), { maxVoxels: PLAN_MAX_VOXELS }), { maxVoxels: PLAN_MAX_VOXELS });
    return parseStructureJson(readFileSync(path, 'utf8'), { maxVoxels: PLAN_MAX_VOXELS });
  } catch (e) { throw readError(path, e); }
}

function loadStructure(o: PlanOptions): StructureDoc {
  if ((o.shape === undefined) === (o.structure === undefined)) throw new CliError('plan: give exactly one of --shape SPEC or --structure FILE', 2);
  if (o.structure !== undefined) return readStructure(o.structure);
  const spec = o.shape!;
  if (/\.(json|vox)$/i.test(spec)) return readStructure(spec);
  try { return shapeFromSpec(spec, { maxVoxels: PLAN_MAX_VOXELS }); } catch (e) {
    if (e instanceof ShapeError) throw new CliError(e.message, 2);
    throw e;
  }
}

function positiveInt(name: string, text: string): number {
  if (!/^\d+$/.test(text) || Number(text) < 1) throw new CliError(`plan: ${name} must be a whole number ≥ 1, got ${JSON.stringify(text)}`, 2);
  return Number(text);
}

/** The build problem for a structure and the flags: its own seed/stations, or the defaults. */
export function buildSpecOf(doc: StructureDoc, gravity: boolean, stations?: number): BuildSpec {
  let seed = doc.seed ?? [], st = doc.stations ?? [];
  if (st.length === 0 || seed.length === 0) {
    const n = stations ?? 1;
    if (n > MAX_DEFAULT_STATIONS) throw new CliError(`plan: at most ${MAX_DEFAULT_STATIONS} default stations, got --stations ${n}`, 2);
    const d = defaultSeedsAndStations(doc.voxels, n);
    if (seed.length === 0) seed = d.seed;
    if (st.length === 0) st = d.stations;
  } else if (stations !== undefined) {
    if (stations > st.length) throw new CliError(`plan: --stations ${stations}, but the structure has ${st.length} stations`, 2);
    st = st.slice(0, stations);
  }
  return { pitch_mm: doc.pitch_mm, gravity, target: doc.voxels, seed, stations: st };
}

/** Writes text chunks to a file or stdout, waiting for the stream to drain (plans can be gigabytes). */
export function sink(path?: string): { write: (s: string) => Promise<void>; close: () => Promise<void> } {
  const stream = path ? createWriteStream(path) : process.stdout;
  let failed: Error | null = null;
  stream.on('error', (e: Error) => { failed = e; });
  return {
    write: (s) => new Promise((resolve, reject) => {
      if (failed) { reject(failed); return; }
      if (stream.write(s)) resolve(); else stream.once('drain', () => resolve());
    }),
    close: () => new Promise((resolve, reject) => {
      if (!path) { resolve(); return; }
      (stream as ReturnType<typeof createWriteStream>).end(() => (failed ? reject(failed) : resolve()));
    }),
  };
}

export function registerPlan(program: Command): void {
  program.command('plan')
    .description('plan the whole build and write the plan file (contracts/plan.md); --stats prints a JSON summary instead')
    .option('--shape <spec>', 'preset (beam:6, plate:3x3, cube:5, enclosure:3x3x3, pyramid:5, branch, stairs:4) or a .json/.vox file')
    .option('--structure <file>', 'structure file (latticework/structure JSON or MagicaVoxel .vox)')
    .option('--robots <n>', 'number of robots', '1')
    .option('--stations <n>', 'number of stations (default: those of the structure, or 1)')
    .option('--sequence <name>', 'build sequence: manhattan (algorithm 1) or rank (algorithm 2)', 'manhattan')
    .option('--gravity <on|off>', 'gravity on (build on a table, layers upward) or off (zero-g)', 'on')
    .option('--out <file>', 'write the plan here instead of stdout')
    .option('--stats', 'print a JSON summary (the paper\'s Table II columns) instead of the plan')
    .action(async (o: PlanOptions) => {
      const robots = positiveInt('--robots', o.robots);
      const stations = o.stations === undefined ? undefined : positiveInt('--stations', o.stations);
      if (o.sequence !== 'manhattan' && o.sequence !== 'rank') throw new CliError(`plan: --sequence must be manhattan or rank, got ${JSON.stringify(o.sequence)}`, 2);
      if (o.gravity !== 'on' && o.gravity !== 'off') throw new CliError(`plan: --gravity must be on or off, got ${JSON.stringify(o.gravity)}`, 2);
      const doc = loadStructure(o);
      if (robots > 1) {
        await planMultiCli({ pitch_mm: doc.pitch_mm, gravity: o.gravity === 'on', target: doc.voxels, seed: doc.seed ?? [], stations: doc.stations ?? [] }, { robots, stations, out: o.out, stats: o.stats });
        return;
      }
      const spec = buildSpecOf(doc, o.gravity === 'on', stations);
      let result;
      try { result = simulateSingle(spec, { sequence: o.sequence }); } catch (e) {
        if (e instanceof RangeError) throw new CliError(`plan: ${e.message}`);
        throw e;
      }
      if (result.status !== 'ok') throw new CliError(`unbuildable: ${result.problems.map((p) => `${p.rule}: ${p.message}`).join('; ')}`);
      if (o.out || !o.stats) {
        const s = sink(o.out);
        await writePlanStream(result.header, result.log, s.write);
        if (!o.out) await s.write('\n');
        await s.close();
      }
      if (o.stats) process.stdout.write(JSON.stringify(result.report) + '\n');
    });
}
