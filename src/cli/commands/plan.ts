import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { numberFlag } from '../flags.ts';
import { checkWritable, fileProblem, openWhole } from '../out-file.ts';
import { readStructureSpec, withSupports } from '../structure-input.ts';
import { planMultiCli } from './plan-multi.ts';
import { planProgressBar } from '../plan-progress.ts';
import type { StructureDoc } from '../../core/lattice/structure-file.ts';
import { writePlanStream, type Cell, type MotionLog, type PlanHeader } from '../../core/plan/planfile.ts';
import { SEQUENCES, type SequenceName } from '../../core/plan/sequence.ts';
import { simulateSingle } from '../../core/plan/simulate.ts';
import { chooseLayout, MAX_DEFAULT_STATIONS } from '../../core/plan/multi/layout.ts';
import type { BuildSpec } from '../../core/plan/spec.ts';

/** Most target voxels `plan` accepts (a 100³ cube); larger structures are refused before planning. */
export const PLAN_MAX_VOXELS = 1_000_000;

interface PlanOptions {
  shape?: string; structure?: string; bounds?: string; scale?: string; robots: string; stations?: string; sequence?: string; split?: string; gravity: string;
  out?: string; stats?: boolean; maxSeconds: string; supports?: boolean; maxSupports?: string;
}

/** Default planning budget (s): enough for a 50³ single-robot build and a 25³ build with 16 robots here. */
const DEFAULT_MAX_SECONDS = 600;

/**
 * Most robots `plan` accepts. The scheduler's set-up grows with the square of the robot count before its
 * time budget applies (10⁵ robots ran for minutes and 10²¹ exhausted memory); the studies use up to 16.
 */
export const PLAN_MAX_ROBOTS = 1024;

/**
 * Most `--stations`: the flag lays out default station pads, one on each side of the structure
 * (multi/layout.ts), so a fifth has nowhere to stand; more stations are listed in a structure file.
 */
export const PLAN_MAX_STATIONS = MAX_DEFAULT_STATIONS;

/** Most seconds of `--max-seconds` (a week; study's too): beyond it a timer cannot hold the budget. */
export const PLAN_MAX_SECONDS = 7 * 24 * 3600;

/** A whole number from 1 to `max` (plan's counts and seconds), or a usage error naming the flag. */
function positiveInt(name: string, text: string, max: number, why = ''): number {
  return numberFlag('plan', name, text, { min: 1, max, integer: true, why });
}

/**
 * The one layout rule of `plan`, for one robot and several: `--stations N` lays out N default station
 * pads (multi/layout.ts) round the structure, whatever stations it lists; without the flag, a structure
 * that lists stations and a seed is built from them (several robots: on as many default pads after all
 * when its seed has no room for every robot, the --stats report's `layout` says so), one that lists
 * stations and no seed on as many default pads, and one that lists none on 1. Returns how many default
 * pads to lay out, or undefined for the structure's own seed and stations. Throws a one-line CliError
 * for more than 4 stations listed without a seed (default pads go on four sides).
 */
export function defaultPadsOf(doc: StructureDoc, stations?: number): number | undefined {
  if (stations !== undefined) return stations;
  const own = doc.stations?.length ?? 0;
  if (own > 0 && (doc.seed?.length ?? 0) > 0) return undefined;
  if (own > MAX_DEFAULT_STATIONS) {
    throw new CliError(`plan: the structure lists ${own} stations and no seed, and default station pads go on at most ${MAX_DEFAULT_STATIONS} sides; give a seed for its stations`);
  }
  return own || 1;
}

/**
 * The build problem of one robot, laid out as for several (`defaultPadsOf`, then multi/layout.ts's
 * `chooseLayout`: default pads, or the structure's own seed and stations, or pads after all when that
 * seed has no room for the robot), and `layout`, which of them (the --stats report's field, as for
 * several robots). Throws a one-line CliError where the layout cannot be made.
 */
export function buildSpecOf(doc: StructureDoc, gravity: boolean, stations?: number): { spec: BuildSpec; layout: string } {
  let lay;
  try { lay = chooseLayout({ target: doc.voxels, seed: doc.seed ?? [], stations: doc.stations ?? [], gravity }, 1, defaultPadsOf(doc, stations), true); } catch (e) {
    if (e instanceof RangeError) throw new CliError(`plan: ${e.message}`);
    throw e;
  }
  return { spec: { pitch_mm: doc.pitch_mm, gravity, target: doc.voxels, seed: lay.seed, stations: lay.stations }, layout: lay.layout };
}

/**
 * Writes text chunks to a file (whole or not at all: out-file.ts) or stdout, waiting for the stream to
 * drain (plans can be gigabytes). A write or close failure (a path that cannot be created, a full disk)
 * becomes a one-line CliError and leaves any earlier file in place; a reader that goes away (EPIPE,
 * e.g. `| head`) ends the output quietly, as Unix tools do.
 */
export function sink(path?: string): { write: (s: string) => Promise<void>; close: () => Promise<void>; abort: () => void } {
  const out = path ? openWhole('plan', path) : null;
  const stream = out ? out.stream : process.stdout;
  let failed: Error | null = null;
  const fail = (e: Error): CliError | null => {
    if ((e as NodeJS.ErrnoException).code === 'EPIPE') return null;
    return new CliError(`plan: cannot write ${path ?? 'stdout'}: ${fileProblem(e, path ?? 'stdout')}`);
  };
  stream.on('error', (e: Error) => { failed = e; });
  return {
    write: (s) => new Promise((resolve, reject) => {
      if (failed) { const e = fail(failed); if (e) reject(e); else resolve(); return; }
      if (stream.write(s)) { resolve(); return; }
      const onError = (e: Error) => { stream.off('drain', onDrain); const err = fail(e); if (err) reject(err); else resolve(); };
      const onDrain = () => { stream.off('error', onError); resolve(); };
      stream.once('drain', onDrain).once('error', onError);
    }),
    close: async () => {
      if (!out) return;
      if (failed) { out.abort(); const err = fail(failed); if (err) throw err; return; }
      await out.commit();
    },
    abort: () => out?.abort(),
  };
}

/** Writes a plan to --out or stdout (unless only --stats is asked for) and the report with --stats. */
export async function emitPlan(result: { header: PlanHeader; log: MotionLog; report: object }, o: { out?: string; stats?: boolean; supports?: Cell[] }): Promise<void> {
  if (o.out || !o.stats) {
    const s = sink(o.out);
    // The structure's supports are target cells like the others; the plan names them, as the app's do
    // (docs/contract-changes.md), so that a viewer can tell the voxels to take away afterwards.
    const header = o.supports?.length ? { ...result.header, supports: o.supports } : result.header;
    try {
      await writePlanStream(header, result.log, s.write);
      if (!o.out) await s.write('\n');
      await s.close();
    } catch (e) { s.abort(); throw e; }
  }
  if (o.stats) process.stdout.write(JSON.stringify(result.report) + '\n');
}

export function registerPlan(program: Command): void {
  program.command('plan')
    .description('plan the whole build and write the plan file (contracts/plan.md); --stats prints a JSON summary instead')
    .option('--shape <spec>', 'preset (beam:6, plate:3x3, cube:5, enclosure:3x3x3, pyramid:5, branch, stairs:4), frep:EXPR, or a .json/.vox/.stl file')
    .option('--structure <file>', 'structure file (latticework/structure JSON or MagicaVoxel .vox)')
    .option('--bounds <x0,y0,z0,x1,y1,z1>', 'inclusive cell bounds for frep: specs')
    .option('--scale <N|Nmm>', 'for .stl: N cells along the longest side, or N mesh units per cell')
    .option('--robots <n>', 'number of robots, 1-1024', '1')
    .option('--stations <n>', 'lay out N default station pads, 1-4, one on each side, whatever stations the structure lists (default: the structure\'s own stations, or 1)')
    .option('--sequence <name>', 'build sequence: manhattan (algorithm 1), rank (algorithm 2), stepped (a stepped front) or pyramid (a stepped pyramid); default manhattan for one robot, for several the best of stepped, rank and (stations on four sides) pyramid')
    .option('--split <on|off>', 'several robots: split the build among its stations, each station\'s robots building a region of columns alone (default: with two to four stations, 8000 voxels and 4 robots per station or more)')
    .option('--gravity <on|off>', 'gravity on (build on a table, layers upward) or off (zero-g)', 'on')
    .option('--out <file>', 'write the plan here instead of stdout')
    .option('--stats', 'print a JSON summary (the paper\'s Table II columns) instead of the plan')
    .option('--max-seconds <s>', 'planning time budget, 1-604800 s; a build that runs out writes its partial plan and exits 1', String(DEFAULT_MAX_SECONDS))
    .option('--supports', 'first add sacrificial support voxels so that every buildability rule holds (as shape --supports), on the layout the plan uses')
    .option('--max-supports <n>', 'with --supports: most support voxels to add (default 10000, or 4 × the voxels)')
    .action(async (o: PlanOptions) => {
      const robots = positiveInt('--robots', o.robots, PLAN_MAX_ROBOTS);
      const stations = o.stations === undefined ? undefined : positiveInt('--stations', o.stations, PLAN_MAX_STATIONS,
        ' (default station pads, one on each side of the structure; list more in a structure file)');
      if (o.sequence !== undefined && !(SEQUENCES as readonly string[]).includes(o.sequence)) {
        throw new CliError(`plan: --sequence must be ${SEQUENCES.join(', ')}, got ${JSON.stringify(o.sequence)}`, 2);
      }
      const sequence = o.sequence as SequenceName | undefined;
      if (o.split !== undefined && o.split !== 'on' && o.split !== 'off') throw new CliError(`plan: --split must be on or off, got ${JSON.stringify(o.split)}`, 2);
      if (o.split !== undefined && robots === 1) throw new CliError('plan: --split needs --robots 2 or more (one robot builds alone)', 2);
      if (o.gravity !== 'on' && o.gravity !== 'off') throw new CliError(`plan: --gravity must be on or off, got ${JSON.stringify(o.gravity)}`, 2);
      if ((o.shape === undefined) === (o.structure === undefined)) throw new CliError('plan: give exactly one of --shape SPEC or --structure FILE', 2);
      if (o.structure !== undefined && !/\.(json|vox)$/i.test(o.structure)) throw new CliError(`plan: --structure takes a .json or .vox file, got ${JSON.stringify(o.structure)} (use --shape for presets, frep: and .stl)`, 2);
      const maxSeconds = positiveInt('--max-seconds', o.maxSeconds, PLAN_MAX_SECONDS);
      const maxSupports = o.maxSupports === undefined ? undefined : positiveInt('--max-supports', o.maxSupports, PLAN_MAX_VOXELS);
      if (maxSupports !== undefined && !o.supports) throw new CliError('plan: --max-supports needs --supports', 2);
      if (o.out === '') throw new CliError('plan: --out needs a file name (leave it out to write to stdout)', 2);
      // Before planning, which can take minutes: a plan made for a place it cannot go is lost work.
      if (o.out !== undefined) checkWritable('plan', o.out);
      let doc = await readStructureSpec('plan', o.shape ?? o.structure!, { bounds: o.bounds, scale: o.scale, maxVoxels: PLAN_MAX_VOXELS });
      // Nothing to build is a mistake in the input (as an f-rep with no cell inside is), for any robots and layout.
      if (doc.voxels.length === 0) throw new CliError('plan: the structure has no voxels');
      let padStations = stations;
      if (o.supports) {
        // On the layout the plan would use: the structure's own, or the default pads defaultPadsOf asks for.
        const pads = defaultPadsOf(doc, stations);
        const supported = withSupports('plan', doc, { gravity: o.gravity === 'on', maxAdded: maxSupports, stations: pads, robots, ownLayout: pads === undefined });
        // A supported structure carries the layout its supports were checked on: plan on that one.
        if (supported !== doc) padStations = undefined;
        doc = supported;
      }
      if (robots > 1) {
        await planMultiCli({ pitch_mm: doc.pitch_mm, gravity: o.gravity === 'on', target: doc.voxels, seed: doc.seed ?? [], stations: doc.stations ?? [] }, { robots, stations: defaultPadsOf(doc, padStations), sequence, split: o.split === undefined ? undefined : o.split === 'on', out: o.out, stats: o.stats, supports: doc.supports, maxMs: 1000 * maxSeconds });
        return;
      }
      const { spec, layout } = buildSpecOf(doc, o.gravity === 'on', padStations);
      let result;
      // A bar on stderr when it is a terminal, never on stdout (the plan goes there).
      const bar = planProgressBar(`${spec.target.length} voxels, 1 robot:`);
      try { result = simulateSingle(spec, { sequence, maxMs: 1000 * maxSeconds, onProgress: bar?.hook }); } catch (e) {
        if (e instanceof RangeError) throw new CliError(`plan: ${e.message}`);
        throw e;
      } finally { bar?.stop(); }
      result = { ...result, report: { ...result.report, layout } };
      if (result.status === 'limit') {
        // As for several robots: the partial plan is written (it breaks only rule 6), then the one-line failure.
        await emitPlan(result, { ...o, supports: doc.supports });
        throw new CliError(`plan: limit: planning time ran out with ${result.report.placed} of ${result.report.voxels} voxels placed (raise --max-seconds)`);
      }
      const why = result.problems.map((p) => `${p.rule}: ${p.message}`).join('; ');
      if (result.status === 'stuck') throw new CliError(`plan: stuck after ${result.report.placed} of ${result.report.voxels} voxels (no order this planner tries gets further; not proof the build is impossible): ${why}`);
      if (result.status !== 'ok') throw new CliError(`plan: unbuildable: ${why}`);
      await emitPlan(result, { ...o, supports: doc.supports });
    });
}
