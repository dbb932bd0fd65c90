// A new user's pass over every numeric flag of every command: bad values (not a number, hex, empty,
// blank, with a unit, negative, huge, just past either end) are one usage line (exit 2) naming the flag
// and its range, before any work; the ends of each range are accepted.
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { buildProgram } from '../../src/cli/main.ts';
import { cli } from '../cli-run.ts';

/** Flags that take a value but no number (names, files, switches, lists parsed elsewhere), by command. */
const NOT_NUMERIC: Record<string, string[]> = {
  shape: ['--out'],
  plan: ['--shape', '--structure', '--sequence', '--split', '--gravity', '--out'],
  study: ['--sizes', '--robots', '--stations', '--strategy', '--out-dir'],
  serve: ['--serial', '--app', '--host', '--token', '--seat-fail', '--foot-off'],
};

/**
 * Each numeric flag: the arguments it needs beside it to get as far as reading it (the command's
 * other required flags), its range as the message words it, and values just inside its ends.
 */
interface FlagCase { cmd: string; flag: string; rest: string[]; range: RegExp; inside: string[]; outside: string[] }
/** A one-run sweep into a scratch directory, should a bad value ever slip through. */
const study = ['--sizes', '2', '--robots', '1', '--stations', '1', '--no-progress', '--out-dir', join(mkdtempSync(join(tmpdir(), 'lw-flags-')), 'study')];
const ik = ['--a1', '72', '--a2', '60', '--x', '50', '--y', '-60'];
const withoutIk = (flag: string) => ik.filter((_, i) => ik[i] !== flag && ik[i - 1] !== flag);
const CASES: FlagCase[] = [
  ...['--a1', '--a2'].map((flag) => ({ cmd: 'ik', flag, rest: withoutIk(flag), range: /a number of mm above 0 and at most 1000000000/, inside: ['72', '1e2'], outside: ['0', '1000000001'] })),
  ...['--x', '--y'].map((flag) => ({ cmd: 'ik', flag, rest: withoutIk(flag), range: /a number of mm from -1000000000 to 1000000000/, inside: ['-60', '50'], outside: ['1e10', '-1e10'] })),
  { cmd: 'ik', flag: '--tilt', rest: ik, range: /a number of degrees from -180 to 180/, inside: ['180', '-180', '0'], outside: ['180.5', '1000', '-181'] },
  { cmd: 'shape', flag: '--pitch', rest: ['beam:2'], range: /a number of mm above 0 and at most 1000000/, inside: ['101.6', '1000000'], outside: ['0', '1e300'] },
  { cmd: 'shape', flag: '--max-voxels', rest: ['beam:2'], range: /a whole number from 1 to 16777216 \(a structure of more does not fit in memory\)/, inside: ['2', '16777216'], outside: ['0', '16777217', '2.5'] },
  { cmd: 'shape', flag: '--max-cells', rest: ['beam:2'], range: /a whole number from 1 to 134217728/, inside: ['1'], outside: ['0', '1e30'] },
  { cmd: 'shape', flag: '--max-supports', rest: ['beam:2', '--supports'], range: /a whole number from 1 to 1000000/, inside: ['1'], outside: ['0', '1000001'] },
  { cmd: 'shape', flag: '--bounds', rest: ['frep:x'], range: /six whole numbers x0,y0,z0,x1,y1,z1 from -1000000 to 1000000, each start at most its end/, inside: ['0,0,0,1,1,1', '-1,-1,-1,-1,-1,-1'], outside: ['0,0,0,-1,1,1', '0,0,0,1,1,1000001', '1,2,3', '0,0,0,1,1,1.5'] },
  { cmd: 'shape', flag: '--scale', rest: ['missing.stl'], range: /N \(cells along the longest side, a whole number\) or Nmm \(mesh units per cell\), above 0 and at most 1000000/, inside: [], outside: ['0', '2.5', '0mm', '1000001', '5cm', '-3mm'] },
  { cmd: 'plan', flag: '--robots', rest: ['--shape', 'beam:3', '--stats'], range: /a whole number from 1 to 1024/, inside: ['1', '+2'], outside: ['0', '1025', '1e1'] },
  { cmd: 'plan', flag: '--stations', rest: ['--shape', 'beam:3', '--stats'], range: /a whole number from 1 to 4/, inside: ['1'], outside: ['0', '5'] },
  { cmd: 'plan', flag: '--max-seconds', rest: ['--shape', 'beam:3', '--stats'], range: /a whole number from 1 to 604800/, inside: ['1', '604800'], outside: ['0', '604801', '1.5'] },
  { cmd: 'plan', flag: '--max-supports', rest: ['--shape', 'beam:3', '--stats', '--supports'], range: /a whole number from 1 to 1000000/, inside: ['1'], outside: ['0', '1000001'] },
  { cmd: 'plan', flag: '--bounds', rest: ['--shape', 'frep:z', '--stats'], range: /six whole numbers/, inside: ['0,0,0,1,0,0'], outside: ['0,0,1,1,0,0'] },
  { cmd: 'plan', flag: '--scale', rest: ['--shape', 'missing.stl'], range: /N \(cells along the longest side/, inside: [], outside: ['0', 'x'] },
  { cmd: 'study', flag: '--max-seconds', rest: study, range: /a whole number from 1 to 604800/, inside: [], outside: ['0', '1e400', '0.5'] },
  { cmd: 'study', flag: '--workers', rest: study, range: /a whole number from 1 to 64/, inside: [], outside: ['0', '65', '0x2'] },
  { cmd: 'serve', flag: '--baud', rest: [], range: /a whole number from 50 to 4000000/, inside: [], outside: ['49', '9600.5'] },
  { cmd: 'serve', flag: '--port', rest: [], range: /a whole number from 0 to 65535/, inside: [], outside: ['-1', '65536'] },
  { cmd: 'serve', flag: '--virtual', rest: [], range: /a whole number from 1 to 99/, inside: [], outside: ['0', '100'] },
  { cmd: 'serve', flag: '--time-scale', rest: [], range: /a number from 0.0001 to 100/, inside: [], outside: ['0', '1e-300', '101'] },
  { cmd: 'serve', flag: '--ack-timeout', rest: [], range: /a whole number of ms from 1 to 60000/, inside: [], outside: ['0', '60001', '1e3'] },
  { cmd: 'serve', flag: '--retries', rest: [], range: /a whole number from 0 to 10/, inside: [], outside: ['-1', '11'] },
  ...['--drop', '--dup'].map((flag) => ({ cmd: 'serve', flag, rest: [], range: /a number from 0 to 0\.9 \(a probability\)/, inside: [], outside: ['-0.1', '0.95', '1'] })),
];
/** Bad whatever the range: not a number, hex, empty, blank, with a unit, infinite, absurdly large. */
const ALWAYS_BAD = ['abc', '0x10', '', ' ', '12kg', '12 s', 'Infinity', 'NaN', '1e999', '-99999999999999999999'];

describe('numeric flags', () => {
  it('lists every flag of every command that takes a value, numeric or not, so none is left unchecked', async () => {
    const seen: string[] = [];
    for (const cmd of (await buildProgram()).commands) {
      for (const opt of cmd.options) if (opt.required || opt.optional) seen.push(`${cmd.name()} ${opt.long}`);
    }
    const listed = [...Object.entries(NOT_NUMERIC).flatMap(([cmd, flags]) => flags.map((f) => `${cmd} ${f}`)), ...CASES.map((c) => `${c.cmd} ${c.flag}`)];
    expect([...new Set(listed)].sort()).toEqual(seen.sort());
  });

  it('refuses every bad value of every numeric flag with one usage line naming the flag and its range, before any work', async () => {
    const t0 = performance.now();
    const wrong: string[] = [];
    for (const c of CASES) {
      for (const value of [...ALWAYS_BAD, ...c.outside]) {
        // `serve` reads every number before it checks --app: a value that slipped through fails there (exit 1), not by listening.
        const guard = c.cmd === 'serve' ? ['--app', '/nonexistent/lw-app'] : [];
        const r = await cli(c.cmd, ...c.rest, ...guard, `${c.flag}=${value}`);
        const line = r.stderr.trimEnd();
        const ok = r.status === 2 && r.stdout === '' && !line.includes('\n') && line.startsWith(`latticework: ${c.cmd}: ${c.flag} must be `) &&
          c.range.test(line) && line.endsWith(`got ${JSON.stringify(value)}`);
        if (!ok) wrong.push(`${c.cmd} ${c.flag}=${JSON.stringify(value)} → ${r.status}: ${line}`);
      }
    }
    expect(wrong).toEqual([]);
    // Refused before any planning, reading or listening: a few ms a call in this process.
    expect(performance.now() - t0).toBeLessThan(10_000);
  });

  it('accepts the ends of each range', async () => {
    const wrong: string[] = [];
    for (const c of CASES) {
      for (const value of c.inside) {
        const r = await cli(c.cmd, ...c.rest, `${c.flag}=${value}`);
        if (r.status === 2) wrong.push(`${c.cmd} ${c.flag}=${value} → ${r.stderr.trim()}`);
      }
    }
    expect(wrong).toEqual([]);
  });

  it('refuses a foot tilt beyond a half turn in the solver too, instead of wrapping it to another angle', async () => {
    const { legIk } = await import('../../src/core/robot/kinematics.ts');
    expect(() => legIk(72, 60, 50, -60, 540)).toThrow(/foot tilt within ±180°/);
    expect(legIk(72, 60, 50, -60, 180).theta1_deg).toBeCloseTo(legIk(72, 60, 50, -60, 0).theta1_deg, 12);
  });
});
