import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it, vi } from 'vitest';
import { run } from '../../src/cli/main.ts';
import { chartSpecs, findings, parseIntList, reusableRows, studyRuns, toCsv, type StudyRow } from '../../src/core/plan/multi/study.ts';
import { parsePlan } from '../../src/core/plan/planfile.ts';
import { planProblems } from '../plan/helpers.ts';
import { cli } from '../cli-run.ts';


function row(size: number, robots: number, stations: number, makespan: number, extra: Partial<StudyRow> = {}): StudyRow {
  return { size, robots, stations, strategy: 'sipp', status: 'complete', reason: '', voxels: size ** 3, placed: size ** 3,
    makespan_s: makespan, build_time_min: makespan / 60, total_motions: 0, lower_bound_s: makespan / 2, ratio_to_lower_bound: 2,
    searches: 0, expansions: 0, planning_ms: 0, ...extra };
}

describe('study sweep description', () => {
  it('parses counts, ranges and lists, and refuses malformed or backwards ones in one line', () => {
    expect(parseIntList('1-4', 'x')).toEqual([1, 2, 3, 4]);
    expect(parseIntList('1,2,4-5,16', 'x')).toEqual([1, 2, 4, 5, 16]);
    expect(() => parseIntList('4-1', '--robots')).toThrow('--robots: range 4-1 runs backwards');
    expect(() => parseIntList('two', '--robots')).toThrow(/not a number/);
    expect(() => parseIntList('0', '--robots')).toThrow(/below 1/);
  });

  it('makes the cartesian product of sizes, robots, stations and schedulers', () => {
    const runs = studyRuns([5, 10], [1, 2], [1, 4], ['sipp', 'wait']);
    expect(runs).toHaveLength(16);
    expect(runs[0]).toEqual({ size: 5, robots: 1, stations: 1, strategy: 'sipp' });
    expect(new Set(runs.map((r) => JSON.stringify(r))).size).toBe(16);
  });

  it('writes CSV with a header, one line per run, and quotes reasons with commas', () => {
    const csv = toCsv([row(5, 1, 1, 100), row(5, 2, 1, 60, { status: 'deadlock', reason: 'stuck, at t = 3 s' })]);
    const lines = csv.trim().split('\n');
    expect(lines[0].split(',')).toContain('ratio_to_lower_bound');
    expect(lines).toHaveLength(3);
    expect(lines[2].endsWith('"stuck, at t = 3 s"')).toBe(true);
  });

  it('states which factor shortens the build more, and how build time grows with size', () => {
    const rows = [row(5, 1, 1, 1000), row(5, 4, 1, 400), row(5, 1, 4, 700), row(5, 4, 4, 300), row(10, 1, 1, 9000), row(10, 4, 1, 3000)];
    const text = findings(rows).join('\n');
    expect(text).toMatch(/1→4 robots cut build time by 60%, 1→4 stations by 30% — more robots help more/);
    // Sizes compare the mean over the station counts run at each size: (1000 + 700) / 2 s at 5³.
    expect(text).toMatch(/1 robot \(sipp\): build time grows with size, 5³ 14 min, 10³ 150 min/);
    const flipped = findings([row(5, 1, 1, 1000), row(5, 4, 1, 900), row(5, 1, 4, 500), row(5, 4, 4, 450)]).join('\n');
    expect(flipped).toMatch(/more stations help more than more robots/);
  });

  it('reuses only the complete rows of an earlier study that belong to the sweep, and names a malformed file\'s first problem', () => {
    const runs = studyRuns([5], [1, 2, 3], [4], ['sipp']);
    const text = JSON.stringify({ format: 'latticework/study', version: 1,
      rows: [row(5, 1, 4, 100), row(5, 2, 4, 50, { status: 'deadline' }), row(10, 3, 4, 9)] });
    const reused = reusableRows(runs, text);
    expect(reused.map((r) => r?.makespan_s)).toEqual([100, undefined, undefined]);
    expect(() => reusableRows(runs, '{"format":"latticework/study","version":1,"rows":[{"size":"5"}]}'))
      .toThrow(/^not a latticework\/study file: rows\[0\]\.size: /);
    expect(() => reusableRows(runs, '{"rows": [')).toThrow(/^not JSON/);
  });

  it('draws build time against robots and stations, and against size on log axes only when sizes vary', () => {
    const one = chartSpecs([row(5, 1, 1, 1000), row(5, 2, 1, 600), row(5, 1, 2, 800), row(5, 2, 2, 500)]).map((c) => c.name);
    expect(one).toEqual(['build_time_vs_robots', 'build_time_vs_stations', 'ratio_to_lower_bound']);
    const sized = chartSpecs([row(5, 1, 1, 1000), row(10, 1, 1, 9000)]);
    const vsSize = sized.find((c) => c.name === 'build_time_vs_size')!;
    const enc = vsSize.spec.encoding as Record<string, { scale?: { type: string } }>;
    expect(enc.x.scale?.type).toBe('log');
    expect(enc.y.scale?.type).toBe('log');
  });
});

describe('latticework study', () => {
  it('runs a small sweep on worker threads and writes CSV, JSON and SVG plots, printing the findings', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lw-study-'));
    const r = await cli('study', '--sizes', '3', '--robots', '1-2', '--stations', '1-2', '--workers', '2', '--out-dir', dir, '--no-progress');
    expect(r.stderr).toBe('');
    expect(r.status).toBe(0);
    expect(r.stdout).toMatch(/robots cut build time by/);
    expect(r.stdout).toMatch(/makespan over the lower bound/);
    const csv = readFileSync(join(dir, 'study.csv'), 'utf8').trim().split('\n');
    expect(csv).toHaveLength(5);
    const json = JSON.parse(readFileSync(join(dir, 'study.json'), 'utf8'));
    expect(json.rows).toHaveLength(4);
    for (const rr of json.rows) expect(rr.status).toBe('complete');
    for (const f of ['build_time_vs_robots.svg', 'build_time_vs_stations.svg']) {
      const svg = readFileSync(join(dir, f), 'utf8');
      expect(svg.startsWith('<svg')).toBe(true);
      expect(svg).toMatch(/build time \(h\)/);
    }
  });

  it('reports each finished run on a line of its own off a terminal, with its row already on disk', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lw-study-'));
    const onDisk: number[] = [];
    let stderr = '';
    const o = vi.spyOn(process.stdout, 'write').mockImplementation(() => true);
    const e = vi.spyOn(process.stderr, 'write').mockImplementation((c) => {
      stderr += String(c);
      onDisk.push(JSON.parse(readFileSync(join(dir, 'study.json'), 'utf8')).rows.length);
      return true;
    });
    let status: number;
    try { status = await run(['study', '--sizes', '3', '--robots', '1-2', '--stations', '1', '--workers', '1', '--out-dir', dir]); } finally { o.mockRestore(); e.mockRestore(); }
    expect(status).toBe(0);
    const lines = stderr.trim().split('\n');
    expect(lines).toHaveLength(2);
    expect(lines[0]).toMatch(/^study: 1\/2 runs · 3³ [12]R 1S sipp: complete [\d.]+ h · [\d.]+ s planning$/);
    expect(lines[1]).toMatch(/^study: 2\/2 runs · /);
    expect(onDisk).toEqual([1, 2]);
  });

  it('resumes a sweep: the complete runs already in --out-dir are kept as they are and only the others are made', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lw-study-'));
    expect((await cli('study', '--sizes', '3', '--robots', '1', '--stations', '1', '--out-dir', dir, '--no-progress')).status).toBe(0);
    const first = JSON.parse(readFileSync(join(dir, 'study.json'), 'utf8')).rows[0];
    const r = await cli('study', '--sizes', '3', '--robots', '1-2', '--stations', '1', '--workers', '1', '--out-dir', dir, '--resume');
    expect(r.status).toBe(0);
    expect(r.stderr.split('\n')[0]).toBe(`study: reusing 1 complete runs of ${join(dir, 'study.json')}, 1 to make`);
    const rows = JSON.parse(readFileSync(join(dir, 'study.json'), 'utf8')).rows;
    expect(rows.map((x: StudyRow) => x.robots)).toEqual([1, 2]);
    expect(rows[0]).toEqual(first);
    expect(rows[1].status).toBe('complete');
    writeFileSync(join(dir, 'study.json'), '{"format":"latticework/study","version":2,"rows":[]}');
    const bad = await cli('study', '--sizes', '3', '--robots', '1', '--stations', '1', '--out-dir', dir, '--resume');
    expect(bad.status).toBe(1);
    expect(bad.stderr.trim().split('\n')).toHaveLength(1);
    expect(bad.stderr).toMatch(/study: --resume: .*study\.json: not a latticework\/study file: version: /);
    // A binary or hostile study.json reaches the terminal as one printable line (V8 quoted the file: escape sequences and all).
    writeFileSync(join(dir, 'study.json'), '\u001b[31m\u009b2J garbage');
    const binary = await cli('study', '--sizes', '3', '--robots', '1', '--stations', '1', '--out-dir', dir, '--resume');
    expect(binary.stderr).toBe(`latticework: study: --resume: ${join(dir, 'study.json')}: not JSON (Unexpected token '\\u001b': is it a binary file?)\n`);
    writeFileSync(join(dir, 'study.json'), `{"format":"latticework/study","version":1,"rows":[${'['.repeat(10_000)}${']'.repeat(10_000)}]}`);
    const deep = await cli('study', '--sizes', '3', '--robots', '1', '--stations', '1', '--out-dir', dir, '--resume');
    expect(deep.stderr).toBe(`latticework: study: --resume: ${join(dir, 'study.json')}: not a latticework/study file: nested deeper than 64 levels at line 1 column 113\n`);
  });

  it('refuses a bad flag with exit code 2 and one line', async () => {
    const r = await cli('study', '--robots', '4-1');
    expect(r.status).toBe(2);
    expect(r.stderr.trim().split('\n')).toHaveLength(1);
    expect(r.stderr).toMatch(/--robots: range 4-1 runs backwards/);
  });
});

describe('latticework plan --robots N', () => {
  it('plans the branching structure with two robots into a plan file that verifies', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lw-multi-'));
    const out = join(dir, 'branch.json');
    const r = await cli('plan', '--shape', 'branch', '--robots', '2', '--out', out, '--stats');
    expect(r.status).toBe(0);
    const stats = JSON.parse(r.stdout);
    expect(stats.status).toBe('complete');
    const plan = parsePlan(readFileSync(out, 'utf8'));
    expect(plan.robots).toHaveLength(2);
    expect(planProblems(plan)).toEqual([]);
  });
});
