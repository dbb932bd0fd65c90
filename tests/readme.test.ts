// Every `npx latticework …` command README.md shows works as shown: it is run here (in this process,
// files it names in a scratch directory) and must exit 0 without a failure line. The few that cannot
// run in a test are named below with the reason, so a new example is run unless someone says why not.
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { isAbsolute, join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { cli } from './cli-run.ts';

/** The examples not run here, and why. */
const NOT_RUN: Record<string, string> = {
  'shape SPEC [--bounds x0,y0,z0,x1,y1,z1] [--out FILE.json|FILE.vox] [--scale N|Nmm]': 'a synopsis, not a command',
  serve: 'runs until stopped; tests/bridge/control.test.ts starts it and drives robots through it',
  'study --sizes 5,10 --robots 1-4 --stations 1-4 --out-dir out': '32 plans, about a minute of CPU: run by hand (docs/errors.md); tests/multi/study.test.ts runs smaller sweeps',
};

/** The README's `npx latticework ARGS` spans, whitespace (line breaks too) folded to single spaces. */
function readmeCommands(): string[] {
  const text = readFileSync('README.md', 'utf8');
  return [...text.matchAll(/`npx latticework ([^`]+)`/g)].map((m) => m[1].replace(/\s+/g, ' ').trim());
}

/** Splits a command as a POSIX shell would for these examples: spaces, and single or double quotes. */
function shellWords(line: string): string[] {
  const words: string[] = [];
  for (const m of line.matchAll(/'([^']*)'|"([^"]*)"|(\S+)/g)) {
    const piece = m[1] ?? m[2] ?? m[3];
    // A quoted part glued to what precedes it (frep:"…") continues the same word.
    if (m.index > 0 && line[m.index - 1] !== ' ' && words.length > 0) words[words.length - 1] += piece;
    else words.push(piece);
  }
  return words;
}

describe('README', () => {
  const commands = readmeCommands();

  it('shows commands, and every one it does not run here is named with a reason', () => {
    expect(commands.length).toBeGreaterThan(5);
    for (const skipped of Object.keys(NOT_RUN)) expect(commands).toContain(skipped);
  });

  it('runs every command it shows as shown, each exiting 0 without a failure line', async () => {
    const dir = mkdtempSync(join(tmpdir(), 'lw-readme-'));
    const runnable = commands.filter((c) => !(c in NOT_RUN));
    // Commands that read a file the others write (verify plan.json) go last; otherwise README order.
    const order = [...runnable.filter((c) => !c.startsWith('verify ')), ...runnable.filter((c) => c.startsWith('verify '))];
    const results: string[] = [];
    for (const command of order) {
      // Relative file names the examples write and read live in the scratch directory.
      const args = shellWords(command).map((a) => (/\.(json|vox)$/.test(a) && !isAbsolute(a) ? join(dir, a) : a));
      const r = await cli(...args);
      results.push(`${command} → ${r.status}${/^latticework: /m.test(r.stderr) ? `: ${r.stderr.trim()}` : ''}`);
    }
    expect(results).toEqual(order.map((c) => `${c} → 0`));
  }, 120_000);
});
