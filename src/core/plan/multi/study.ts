/**
 * The scaling study of the paper's Fig. 15, as plain data: which runs to make, how to tabulate them
 * (CSV), what they show (findings as sentences) and the charts (Vega-Lite specs, rendered elsewhere).
 */
import { z } from 'zod';
import { firstIssue, jsonDepthProblem, jsonErrorWhere } from '../../schema-issue.ts';
import type { MultiReport } from './plan.ts';

/** One run of the sweep: a solid cube of side `size` built by `robots` robots from `stations` stations. */
export interface StudyRun { size: number; robots: number; stations: number; strategy: 'sipp' | 'wait' }
/** The report's fields a study row keeps (the run's own fields say robots, stations and strategy). */
export type StudyRow = StudyRun & Pick<MultiReport, 'status' | 'reason' | 'voxels' | 'placed' | 'makespan_s' | 'build_time_min'
  | 'total_motions' | 'lower_bound_s' | 'ratio_to_lower_bound' | 'searches' | 'expansions' | 'planning_ms'>;

/**
 * Parses a list of whole numbers: `4`, `1,2,4`, `1-4`, `1-4,8,16`. Throws RangeError (one line) on
 * anything else, on numbers below `min`, or on more than 1000 values.
 */
export function parseIntList(text: string, what: string, min = 1): number[] {
  const out: number[] = [];
  for (const part of text.split(',')) {
    const m = /^\s*(\d+)\s*(?:-\s*(\d+)\s*)?$/.exec(part);
    if (!m) throw new RangeError(`${what}: "${part}" is not a number or a range like 1-4`);
    const a = Number(m[1]), b = m[2] === undefined ? a : Number(m[2]);
    if (b < a) throw new RangeError(`${what}: range ${part} runs backwards`);
    if (a < min) throw new RangeError(`${what}: ${a} is below ${min}`);
    if (b - a > 1000 || out.length > 1000) throw new RangeError(`${what}: more than 1000 values`);
    for (let k = a; k <= b; k++) if (!out.includes(k)) out.push(k);
  }
  return out;
}

/** The cartesian product of the sweep, in a stable order (size, then robots, then stations, then strategy). */
export function studyRuns(sizes: number[], robots: number[], stations: number[], strategies: StudyRun['strategy'][]): StudyRun[] {
  const runs: StudyRun[] = [];
  for (const size of sizes) for (const r of robots) for (const s of stations) for (const strategy of strategies) runs.push({ size, robots: r, stations: s, strategy });
  return runs;
}

const num = z.number();
/** What a row of a study.json must hold to be reused; the other fields are carried over as they are. */
const reusableRow = z.looseObject({
  size: num, robots: num, stations: num, strategy: z.enum(['sipp', 'wait']), status: z.string(),
  voxels: num, placed: num, makespan_s: num, lower_bound_s: num, planning_ms: num,
});
const studyFile = z.object({ format: z.literal('latticework/study'), version: z.literal(1), rows: z.array(reusableRow) });

/**
 * The rows of an earlier study.json (its text) that finished a run of this sweep, by run index
 * (undefined where the run is still to do). Only complete rows are reused: a run that stopped on its
 * deadline or got stuck is made again. Throws RangeError (one line, naming the first problem) when
 * the text is not a study file.
 */
export function reusableRows(runs: readonly StudyRun[], text: string): (StudyRow | undefined)[] {
  // Said as every reader of a file says it (schema-issue.ts): V8's own message quoted the file, escape
  // sequences and all, and a row nested thousands deep would be carried over into the next study.json.
  const deep = jsonDepthProblem(text);
  if (deep) throw new RangeError(`not a latticework/study file: ${deep}`);
  let data: unknown;
  try { data = JSON.parse(text); } catch (e) { throw new RangeError(`not JSON (${jsonErrorWhere(text, e)})`); }
  const parsed = studyFile.safeParse(data);
  if (!parsed.success) throw new RangeError(`not a latticework/study file: ${firstIssue(parsed.error)}`);
  const key = (r: StudyRun) => `${r.size}/${r.robots}/${r.stations}/${r.strategy}`;
  const done = new Map<string, StudyRow>();
  for (const r of parsed.data.rows) if (r.status === 'complete') done.set(key(r), r as unknown as StudyRow);
  return runs.map((r) => done.get(key(r)));
}

export const CSV_COLUMNS = ['size', 'voxels', 'robots', 'stations', 'strategy', 'status', 'placed', 'makespan_s', 'build_time_min',
  'total_motions', 'lower_bound_s', 'ratio_to_lower_bound', 'searches', 'expansions', 'planning_ms', 'reason'] as const;

/** The rows as CSV text (header line first, RFC 4180 quoting where needed). */
export function toCsv(rows: readonly StudyRow[]): string {
  const q = (v: unknown): string => {
    const s = typeof v === 'number' ? (Number.isInteger(v) ? String(v) : v.toFixed(3)) : String(v ?? '');
    return /[",\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
  };
  return [CSV_COLUMNS.join(','), ...rows.map((r) => CSV_COLUMNS.map((c) => q(r[c])).join(','))].join('\n') + '\n';
}

const mean = (xs: number[]): number => xs.reduce((a, b) => a + b, 0) / xs.length;

/**
 * What the sweep shows, as sentences (complete runs only): the effect of robots against stations on
 * build time, the growth of build time with size, and the range of makespan over the lower bound.
 * Empty when there is nothing to compare.
 */
export function findings(rows: readonly StudyRow[]): string[] {
  const done = rows.filter((r) => r.status === 'complete');
  const out: string[] = [];
  const failed = rows.length - done.length;
  if (failed > 0) out.push(`${failed} of ${rows.length} runs did not finish (see the status and reason columns).`);
  const at = (size: number, robots: number, stations: number, strategy: string) =>
    done.find((r) => r.size === size && r.robots === robots && r.stations === stations && r.strategy === strategy);
  for (const size of [...new Set(done.map((r) => r.size))]) {
    for (const strategy of [...new Set(done.map((r) => r.strategy))]) {
      const rs = done.filter((r) => r.size === size && r.strategy === strategy);
      const maxR = Math.max(...rs.map((r) => r.robots)), maxS = Math.max(...rs.map((r) => r.stations));
      const minR = Math.min(...rs.map((r) => r.robots)), minS = Math.min(...rs.map((r) => r.stations));
      const base = at(size, minR, minS, strategy), moreR = at(size, maxR, minS, strategy), moreS = at(size, minR, maxS, strategy);
      // Marginal means: each robot count averaged over the station counts run with it, and vice versa.
      const marg = (k: 'robots' | 'stations', v: number) => mean(rs.filter((r) => r[k] === v).map((r) => r.makespan_s));
      if (maxR > minR && maxS > minS) {
        const mR = 1 - marg('robots', maxR) / marg('robots', minR), mS = 1 - marg('stations', maxS) / marg('stations', minS);
        out.push(`${size}³ (${strategy}), averaged over the other factor: ${minR}→${maxR} robots cut build time by ${(100 * mR).toFixed(0)}%, ${minS}→${maxS} stations by ${(100 * mS).toFixed(0)}%.`);
      }
      if (base && moreR && moreS && maxR > minR && maxS > minS) {
        const gainR = 1 - moreR.makespan_s / base.makespan_s, gainS = 1 - moreS.makespan_s / base.makespan_s;
        out.push(`${size}³ (${strategy}), from ${minR} robot at ${minS} station: ${minR}→${maxR} robots cut build time by ${(100 * gainR).toFixed(0)}%, ` +
          `${minS}→${maxS} stations by ${(100 * gainS).toFixed(0)}% — ${gainR > gainS ? 'more robots help more than more stations (as in the paper)' : 'more stations help more than more robots (unlike the paper)'}.`);
      }
    }
  }
  const sizes = [...new Set(done.map((r) => r.size))].sort((a, b) => a - b);
  if (sizes.length > 1) {
    for (const strategy of [...new Set(done.map((r) => r.strategy))]) {
      for (const robots of [...new Set(done.map((r) => r.robots))].sort((a, b) => a - b)) {
        const line = sizes.map((size) => done.filter((r) => r.size === size && r.robots === robots && r.strategy === strategy))
          .map((rs) => (rs.length ? mean(rs.map((r) => r.build_time_min)) : NaN));
        const pts = sizes.map((s, i) => [s, line[i]] as const).filter(([, t]) => Number.isFinite(t));
        if (pts.length < 2) continue;
        const grows = pts.every(([, t], i) => i === 0 || t > pts[i - 1][1]);
        const [s0, t0] = pts[0], [s1, t1] = pts[pts.length - 1];
        const exponent = Math.log(t1 / t0) / Math.log((s1 ** 3) / (s0 ** 3));
        out.push(`${robots} robot${robots > 1 ? 's' : ''} (${strategy}): build time ${grows ? 'grows' : 'does not grow steadily'} with size, ` +
          `${pts.map(([s, t]) => `${s}³ ${t.toFixed(0)} min`).join(', ')} (about N^${exponent.toFixed(2)} in voxels N).`);
      }
    }
  }
  if (done.length > 0) {
    const ratios = done.map((r) => r.ratio_to_lower_bound).filter(Number.isFinite);
    if (ratios.length) out.push(`makespan over the lower bound: ${Math.min(...ratios).toFixed(2)} to ${Math.max(...ratios).toFixed(2)} (mean ${mean(ratios).toFixed(2)}).`);
  }
  const strategies = [...new Set(done.map((r) => r.strategy))];
  if (strategies.includes('sipp') && strategies.includes('wait')) {
    const pairs = done.filter((r) => r.strategy === 'sipp').map((r) => [r, at(r.size, r.robots, r.stations, 'wait')] as const).filter(([, w]) => w);
    if (pairs.length) {
      const rel = pairs.map(([s, w]) => s.makespan_s / w!.makespan_s);
      const exp = pairs.map(([s, w]) => s.expansions / Math.max(1, w!.expansions));
      out.push(`SIPP against wait-at-start on ${pairs.length} paired runs: makespan ×${mean(rel).toFixed(3)} on average (best ×${Math.min(...rel).toFixed(3)}), search expansions ×${mean(exp).toFixed(2)}.`);
    }
  }
  return out;
}

/** A chart to render: file name (without extension) and a Vega-Lite spec. */
export interface ChartSpec { name: string; spec: Record<string, unknown> }

/**
 * Charts fit for a paper: build time against robots (one line per station count, a panel per size),
 * against stations (one line per robot count), and against size (log–log, one line per robot count).
 * Only complete runs are drawn. Charts that would have one point per line are left out.
 */
export function chartSpecs(rows: readonly StudyRow[]): ChartSpec[] {
  const done = rows.filter((r) => r.status === 'complete').map((r) => ({
    size: `${r.size}³`, side: r.size, voxels: r.voxels, robots: r.robots, stations: r.stations, strategy: r.strategy,
    build_time_h: r.makespan_s / 3600, ratio: r.ratio_to_lower_bound,
  }));
  const base = {
    $schema: 'https://vega.github.io/schema/vega-lite/v6.json',
    config: { font: 'Helvetica, Arial, sans-serif', axis: { labelFontSize: 11, titleFontSize: 12, grid: true }, legend: { labelFontSize: 11, titleFontSize: 12 }, view: { stroke: null } },
  };
  const charts: ChartSpec[] = [];
  // Robot counts often double (1, 2, 4, … 16): a log₂ axis spaces them evenly.
  const rs = done.map((d) => d.robots);
  const robotScale = rs.length && Math.max(...rs) >= 8 * Math.min(...rs) ? { type: 'log', base: 2 } : { type: 'linear' };
  const ordinal = { scheme: 'viridis' };
  const distinct = (k: 'robots' | 'stations' | 'side') => new Set(done.map((d) => d[k])).size;
  const facet = distinct('side') > 1 ? { column: { field: 'size', type: 'ordinal', title: 'cube', sort: { field: 'side' } } } : {};
  // Each cube its own y range when there are panels (5³ and 50³ differ a thousandfold).
  const perCube = distinct('side') > 1 ? { resolve: { scale: { y: 'independent' } } } : {};
  const strategyDash = new Set(done.map((d) => d.strategy)).size > 1 ? { strokeDash: { field: 'strategy', type: 'nominal', title: 'scheduler' } } : {};
  // Build time against one factor, the other in colour (Fig. 15a's two panels).
  const vsFactor = (x: 'robots' | 'stations', xTitle: string, xScale: object, colour: 'robots' | 'stations') => {
    if (distinct(x) < 2) return;
    charts.push({ name: `build_time_vs_${x}`, spec: { ...base, data: { values: done }, width: 220, height: 180,
      mark: { type: 'line', point: true },
      encoding: {
        x: { field: x, type: 'quantitative', title: xTitle, axis: { tickMinStep: 1 }, ...xScale },
        y: { field: 'build_time_h', type: 'quantitative', title: 'build time (h)', scale: { type: distinct('side') > 1 ? 'log' : 'linear' } },
        color: { field: colour, type: 'ordinal', title: colour, scale: ordinal }, ...strategyDash, ...facet,
      }, ...perCube } });
  };
  vsFactor('robots', 'robots', { scale: robotScale }, 'stations');
  vsFactor('stations', 'pickup stations', {}, 'robots');
  if (distinct('side') > 1) {
    charts.push({ name: 'build_time_vs_size', spec: { ...base, data: { values: done }, width: 320, height: 240,
      mark: { type: 'line', point: true },
      encoding: {
        x: { field: 'voxels', type: 'quantitative', title: 'voxels (cube side³)', scale: { type: 'log' } },
        y: { field: 'build_time_h', type: 'quantitative', title: 'build time (h)', scale: { type: 'log' } },
        color: { field: 'robots', type: 'ordinal', title: 'robots', scale: ordinal },
        detail: { field: 'stations', type: 'ordinal' }, ...strategyDash,
      } } });
  }
  if (done.length > 1) {
    charts.push({ name: 'ratio_to_lower_bound', spec: { ...base, data: { values: done }, width: 320, height: 200,
      mark: { type: 'point', filled: true },
      encoding: {
        x: { field: 'robots', type: 'quantitative', title: 'robots', axis: { tickMinStep: 1 }, scale: robotScale },
        y: { field: 'ratio', type: 'quantitative', title: 'makespan / lower bound', scale: { zero: false } },
        color: { field: 'size', type: 'ordinal', title: 'cube', sort: { field: 'side' }, scale: ordinal },
        shape: { field: 'stations', type: 'nominal', title: 'stations' },
      } } });
  }
  return charts;
}
