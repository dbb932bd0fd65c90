import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { availableParallelism } from 'node:os';
import { join } from 'node:path';
import cliProgress from 'cli-progress';
import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { fileProblem, writeFileWhole } from '../out-file.ts';
import { numberFlag } from '../flags.ts';
import { PLAN_MAX_ROBOTS, PLAN_MAX_SECONDS, PLAN_MAX_STATIONS, PLAN_MAX_VOXELS } from './plan.ts';
import { chartSpecs, findings, parseIntList, studyRuns, toCsv, reusableRows, type StudyRow, type StudyRun } from '../../core/plan/multi/study.ts';
import { runPool } from '../study/pool.ts';

/** Most `--workers`: each is a thread holding a planner (about 1 GB at 50³), so more exhaust memory long before they help. */
const MAX_WORKERS = 64;

interface StudyFlags {
  sizes: string; robots: string; stations: string; strategy: string;
  outDir: string; maxSeconds: string; workers?: string; progress: boolean; resume?: boolean;
}

/** `latticework study`: the paper's Fig. 15 sweep (cubes × robots × stations), CSV/JSON/SVG out, findings on stdout. */
export function registerStudy(program: Command): void {
  program.command('study')
    .description('sweep solid cubes × robots × stations (the paper\'s Fig. 15); writes study.csv, study.json and SVG plots to --out-dir and prints the findings')
    .option('--sizes <list>', 'cube sides, e.g. 5 or 5,10,25,50', '5')
    .option('--robots <list>', 'robot counts, e.g. 1-4 or 1,2,4,8,16', '1-4')
    .option('--stations <list>', 'station counts (1-4, default pads around the cube)', '1-4')
    .option('--strategy <name>', 'scheduler: sipp, wait (the paper\'s) or both', 'sipp')
    .option('--out-dir <dir>', 'where to write the results', 'study-out')
    .option('--max-seconds <s>', 'planning time limit per run, 1-604800 s', '600')
    .option('--workers <n>', 'parallel runs, 1-64 (default: all cores)')
    .option('--no-progress', 'no progress bar on stderr')
    .option('--resume', 'keep the complete runs of --out-dir\'s study.json and make only the others')
    .action(async (flags: StudyFlags) => {
      let runs: StudyRun[];
      try {
        const sizes = parseIntList(flags.sizes, '--sizes', 2);
        const robots = parseIntList(flags.robots, '--robots');
        const stations = parseIntList(flags.stations, '--stations');
        if (stations.some((s) => s > PLAN_MAX_STATIONS)) {
          throw new RangeError(`--stations: at most ${PLAN_MAX_STATIONS} (default station pads, one on each side of the cube), got ${Math.max(...stations)}`);
        }
        // The limits of `plan`: 10⁵ robots per run took minutes and gigabytes before any run's budget applied.
        const maxSide = Math.floor(Math.cbrt(PLAN_MAX_VOXELS) + 1e-9);
        if (sizes.some((n) => n > maxSide)) throw new RangeError(`--sizes: at most ${maxSide} (a cube of ${PLAN_MAX_VOXELS} voxels), got ${Math.max(...sizes)}`);
        if (robots.some((n) => n > PLAN_MAX_ROBOTS)) throw new RangeError(`--robots: at most ${PLAN_MAX_ROBOTS}, got ${Math.max(...robots)}`);
        const strategies = flags.strategy === 'both' ? ['sipp', 'wait'] as const : [flags.strategy];
        for (const s of strategies) if (s !== 'sipp' && s !== 'wait') throw new RangeError(`--strategy: expected sipp, wait or both, got ${s}`);
        runs = studyRuns(sizes, robots, stations, strategies as StudyRun['strategy'][]);
      } catch (e) {
        throw new CliError(`study: ${(e as Error).message}`, 2);
      }
      // As plan's --max-seconds.
      const maxS = numberFlag('study', '--max-seconds', flags.maxSeconds, { min: 1, max: PLAN_MAX_SECONDS, integer: true });
      const workers = flags.workers === undefined ? availableParallelism() : numberFlag('study', '--workers', flags.workers, { min: 1, max: MAX_WORKERS, integer: true });
      try { mkdirSync(flags.outDir, { recursive: true }); } catch (e) {
        // EEXIST from a recursive mkdir: the path, or a directory on the way to it, is a file.
        const why = (e as NodeJS.ErrnoException).code === 'EEXIST' || (e as NodeJS.ErrnoException).code === 'ENOTDIR' ? 'a file is in the way (give a directory)' : fileProblem(e, flags.outDir);
        throw new CliError(`study: cannot create ${flags.outDir}: ${why}`);
      }
      // Finished runs go to disk as they come (in sweep order), so a sweep stopped part-way keeps them.
      const finished: (StudyRow | undefined)[] = flags.resume ? previousRows(runs, flags.outDir) : new Array(runs.length);
      const todo = runs.map((_, i) => i).filter((i) => finished[i] === undefined);
      if (flags.resume && flags.progress) process.stderr.write(`study: reusing ${runs.length - todo.length} complete runs of ${join(flags.outDir, 'study.json')}, ${todo.length} to make\n`);
      // A bar on a terminal; a line per finished run in a log (cli-progress prints nothing off a TTY).
      const bar = flags.progress && process.stderr.isTTY ? new cliProgress.SingleBar({ format: 'study |{bar}| {value}/{total} runs | {last}', stream: process.stderr, hideCursor: true }, cliProgress.Presets.shades_classic) : null;
      const lines = flags.progress && bar === null;
      bar?.start(todo.length, 0, { last: '' });
      await runPool(todo.map((i) => runs[i]), workers, maxS * 1000, (row, done, id) => {
        finished[todo[id]] = row;
        writeTables(flags.outDir, finished.filter((r) => r !== undefined));
        const last = `${row.size}³ ${row.robots}R ${row.stations}S ${row.strategy}: ${row.status} ${(row.makespan_s / 3600).toFixed(1)} h`;
        bar?.update(done, { last });
        if (lines) process.stderr.write(`study: ${done}/${todo.length} runs · ${last} · ${(row.planning_ms / 1000).toFixed(1)} s planning\n`);
      });
      const rows = finished as StudyRow[];
      bar?.stop();
      writeTables(flags.outDir, rows);
      const written = ['study.csv', 'study.json'];
      // vega and vega-lite take a second or more to load: only a sweep that draws its charts pays for them,
      // not every start of the CLI (serve printed its URL seconds later under load).
      const { renderSvg } = await import('../study/svg.ts');
      for (const chart of chartSpecs(rows)) {
        writeFileWhole('study', join(flags.outDir, `${chart.name}.svg`), await renderSvg(chart.spec));
        written.push(`${chart.name}.svg`);
      }
      const table = rows.map((r) => `${`${r.size}³`.padStart(5)} ${String(r.robots).padStart(3)}R ${String(r.stations).padStart(2)}S ${r.strategy.padEnd(4)} ` +
        `${r.status.padEnd(8)} ${(r.makespan_s / 3600).toFixed(2).padStart(8)} h  ×${Number.isFinite(r.ratio_to_lower_bound) ? r.ratio_to_lower_bound.toFixed(2) : '—'} of bound  ${(r.planning_ms / 1000).toFixed(1)} s planning`);
      process.stdout.write(['size robots stations scheduler status build-time ratio planning', ...table, '', ...findings(rows), '',
        `wrote ${written.map((f) => join(flags.outDir, f)).join(', ')}`].join('\n') + '\n');
    });
}

/**
 * study.csv and study.json for the rows given (format latticework/study, version 1), each replaced whole so
 * that a sweep stopped while writing leaves the previous table for --resume.
 */
function writeTables(dir: string, rows: readonly StudyRow[]): void {
  writeFileWhole('study', join(dir, 'study.csv'), toCsv(rows));
  writeFileWhole('study', join(dir, 'study.json'), JSON.stringify({ format: 'latticework/study', version: 1, rows }, null, 1) + '\n');
}

/** The complete runs of the sweep found in dir/study.json (none when there is no such file). */
function previousRows(runs: readonly StudyRun[], dir: string): (StudyRow | undefined)[] {
  const file = join(dir, 'study.json');
  if (!existsSync(file)) return new Array(runs.length);
  try { return reusableRows(runs, readFileSync(file, 'utf8')); } catch (e) {
    throw new CliError(`study: --resume: ${file}: ${(e as Error).message.split('\n')[0]}`);
  }
}
