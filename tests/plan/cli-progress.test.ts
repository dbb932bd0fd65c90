import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { parsePlan } from '../../src/core/plan/planfile.ts';
import type { PlanProgress } from '../../src/core/plan/progress.ts';
import { progressLine, showsProgress } from '../../src/cli/plan-progress.ts';
import { planProblems } from './helpers.ts';

const dir = mkdtempSync(join(tmpdir(), 'lw-progress-'));
const report: PlanProgress = { phase: 'placing', done: 410, total: 1000, schedule: 2, schedules: 3, sequence: 'rank', placed: 77, voxels: 333, regions: 0, searches: 0, expansions: 0 };

describe('latticework plan progress on stderr', () => {
  it('is shown only when the stream is a terminal', () => {
    expect(showsProgress({ isTTY: true })).toBe(true);
    expect(showsProgress({ isTTY: false })).toBe(false);
    expect(showsProgress({})).toBe(false);
  });

  it("reads as the planner's fraction, its candidate and the time taken", () => {
    expect(progressLine('333 voxels, 3 robots:', report, 4_200)).toBe('333 voxels, 3 robots: 41 % (candidate 2 of 3: rank), 4 s');
    expect(progressLine('8000 voxels, 1 robot:', { ...report, phase: 'bound', done: 1000 }, 3_725_000)).toBe('8000 voxels, 1 robot: 100 %, lower bound, 1 h 2 min');
    expect(progressLine('333 voxels, 3 robots:', { ...report, phase: 'searching', searches: 1234 }, 75_000)).toBe('333 voxels, 3 robots: 41 % (candidate 2 of 3: rank), searching · 1234 searches, 1 min 15 s');
  });

  it('prints nothing on stderr when stderr is a pipe, and only the stats on stdout', () => {
    const out = join(dir, 'pipe.json');
    const r = spawnSync('node', ['bin/latticework.js', 'plan', '--shape', 'cube:4', '--robots', '2', '--out', out, '--stats'], { encoding: 'utf8', timeout: 60_000 });
    expect(r.status).toBe(0);
    expect(r.stderr).toBe('');
    expect(JSON.parse(r.stdout)).toMatchObject({ status: 'complete', voxels: 64 });
    expect(planProblems(parsePlan(readFileSync(out, 'utf8')))).toEqual([]);
  });

  // A real terminal: util-linux's `script` gives the command a PTY; stdout goes to a file inside it, so
  // what `script` passes on is stderr alone.
  it('draws a bar on a terminal, on stderr, with one robot and with several, keeping stdout clean', () => {
    for (const robots of ['1', '2']) {
      const out = join(dir, `tty${robots}.json`), stats = join(dir, `tty${robots}.stats`);
      const command = `node bin/latticework.js plan --shape cube:5 --robots ${robots} --out ${out} --stats > ${stats}`;
      const r = spawnSync('/usr/bin/script', ['-qec', command, '/dev/null'], { encoding: 'utf8', timeout: 60_000 });
      expect(r.status).toBe(0);
      // Redraws of one line (carriage returns or cursor moves), ending at 100 %.
      const text = r.stdout.replace(/\x1b\[[0-9;?]*[A-Za-z]|\x1b[78]/g, '');
      // The heartbeat (searches made) follows the schedule once the first search is done.
      expect(text).toMatch(robots === '1' ? /plan \|[█░]+\| 125 voxels, 1 robot: \d+ % \(manhattan\)( · \d+ searches)?, \d+ s/ : /plan \|[█░]+\| 125 voxels, 2 robots: \d+ % \(candidate 1 of 2: stepped\)( · \d+ searches)?, \d+ s/);
      expect(text).toMatch(/plan \|█+\| 125 voxels, \d robots?: 100 %, \d+ s/);
      const json = readFileSync(stats, 'utf8');
      expect(json).not.toMatch(/[\x1b\r]|plan \|/);
      expect(JSON.parse(json).voxels).toBe(125);
      expect(planProblems(parsePlan(readFileSync(out, 'utf8')))).toEqual([]);
    }
  });
});
