// Output files (src/cli/out-file.ts) as a careful tool writes them: through symbolic links to the file
// they name, keeping its permission bits, refusing read-only files, links to nothing and directories, and
// never leaving a `.partial` file behind, not even when the process is stopped by a signal.
import { spawn, spawnSync } from 'node:child_process';
import { chmodSync, lstatSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, readlinkSync, rmSync, statSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { cli } from '../cli-run.ts';

const root = mkdtempSync(join(tmpdir(), 'lw-outfile-'));
const fresh = (name: string) => { const d = join(root, name); mkdirSync(d); return d; };
const mode = (p: string) => statSync(p).mode & 0o777;
const OLD = '{"old": true}\n';
afterAll(() => rmSync(root, { recursive: true, force: true }));

describe('--out FILE', () => {
  it('writes through a symbolic link: the file it names gets the plan, keeps its mode, and the link stays a link', async () => {
    const real = fresh('real'), links = fresh('links');
    const file = join(real, 'plan.json'), link = join(links, 'plan.json');
    writeFileSync(file, OLD);
    chmodSync(file, 0o640);
    symlinkSync('../real/plan.json', link);
    const r = await cli('plan', '--shape', 'beam:2', '--out', link);
    expect([r.status, r.stderr]).toEqual([0, '']);
    expect(lstatSync(link).isSymbolicLink()).toBe(true);
    expect(readlinkSync(link)).toBe('../real/plan.json');
    expect(JSON.parse(readFileSync(file, 'utf8')).target).toEqual([[0, 0, 0], [1, 0, 0]]);
    expect(mode(file)).toBe(0o640);
    expect([readdirSync(real), readdirSync(links)]).toEqual([['plan.json'], ['plan.json']]);
  });

  it('keeps a replaced file\'s permission bits, wider or narrower than the umask gives a new file', async () => {
    const d = fresh('modes');
    for (const [name, m] of [['private.json', 0o600], ['shared.json', 0o666]] as const) {
      const f = join(d, name);
      writeFileSync(f, OLD);
      chmodSync(f, m);
      expect((await cli('shape', 'beam:2', '--out', f)).status).toBe(0);
      expect(JSON.parse(readFileSync(f, 'utf8')).voxels).toHaveLength(2);
      expect(mode(f)).toBe(m);
    }
    expect(readdirSync(d).sort()).toEqual(['private.json', 'shared.json']);
  });

  it('refuses a read-only file, a link to nothing and a link to a directory with one line before planning, and changes nothing', async () => {
    const d = fresh('refused');
    const ro = join(d, 'ro.json'), dangling = join(d, 'dangling.json'), toDir = join(d, 'dir.json');
    writeFileSync(ro, OLD);
    chmodSync(ro, 0o444);
    symlinkSync('nowhere/plan.json', dangling);
    symlinkSync(root, toDir);
    const cases: [string, string][] = [
      [ro, 'it is read-only (mode 0444); make it writable to replace it'],
      [dangling, 'it is a symbolic link to nowhere/plan.json, which does not exist'],
      [toDir, 'it is a directory'],
    ];
    for (const [out, why] of cases) {
      // An unbuildable structure: the file is checked first, so its error is the one reported.
      const r = await cli('plan', '--shape', 'frep:z-100', '--bounds', '0,0,5,0,0,5', '--out', out);
      expect([r.status, r.stdout, r.stderr]).toEqual([1, '', `latticework: plan: cannot write ${out}: ${why}\n`]);
    }
    expect((await cli('shape', 'beam:2', '--out', dangling)).stderr).toBe(`latticework: shape: cannot write ${dangling}: it is a symbolic link to nowhere/plan.json, which does not exist\n`);
    expect([readFileSync(ro, 'utf8'), mode(ro), readlinkSync(dangling)]).toEqual([OLD, 0o444, 'nowhere/plan.json']);
    expect(readdirSync(d).sort()).toEqual(['dangling.json', 'dir.json', 'ro.json']);
  });

  it('writes /dev/stdout, a link to a pipe with no path, directly', () => {
    // Through `| cat`: the CLI's stdout is then a real pipe (spawnSync's own is a socket, which cannot be opened by path).
    const r = spawnSync('sh', ['-c', `"${process.execPath}" bin/latticework.js plan --shape beam:2 --out /dev/stdout | cat`], { encoding: 'utf8', timeout: 60_000 });
    expect([r.status, r.stderr]).toEqual([0, '']);
    expect(JSON.parse(r.stdout).target).toEqual([[0, 0, 0], [1, 0, 0]]);
  });

  it('stops at once on Ctrl-C while a split build plans on worker threads: dies of SIGINT and leaves no file', async () => {
    const d = fresh('ctrl-c-split'), file = join(d, 'plan.json');
    const child = spawn(process.execPath, ['bin/latticework.js', 'plan', '--shape', 'cube:24', '--robots', '4', '--stations', '2', '--split', 'on', '--out', file], { stdio: 'ignore' });
    const ended = new Promise<NodeJS.Signals | null>((resolve) => child.on('exit', (_, sig) => resolve(sig)));
    // Long enough to be planning (its regions on two threads), well short of done: cube:24 takes ~15 s
    // at load 0.5 (cube:12, 3 s since the CLI loads only its command, finished before the signal came).
    await new Promise((resolve) => setTimeout(resolve, 5000));
    const t0 = Date.now();
    child.kill('SIGINT');
    expect(await ended).toBe('SIGINT');
    expect(Date.now() - t0).toBeLessThan(3000);
    expect(readdirSync(d)).toEqual([]);
  }, 30_000);

  for (const signal of ['SIGINT', 'SIGTERM'] as const) {
    it(`removes the partial file when ${signal} stops the process mid-write, leaves the old file byte for byte, and dies of the signal`, async () => {
      const d = fresh(`signal-${signal}`), file = join(d, 'plan.json');
      writeFileSync(file, OLD);
      const child = spawn(process.execPath, ['--import', 'tsx', 'tests/plan/out-file-child.ts', file], { stdio: ['ignore', 'pipe', 'inherit'] });
      const ended = new Promise<NodeJS.Signals | null>((resolve) => child.on('exit', (_, sig) => resolve(sig)));
      await new Promise<void>((resolve) => child.stdout.on('data', (b: Buffer) => { if (b.toString().includes('writing')) resolve(); }));
      const partial = `.plan.json.${child.pid}.partial`;
      expect(readdirSync(d).sort()).toEqual([partial, 'plan.json']);
      expect(statSync(join(d, partial)).size).toBeGreaterThanOrEqual(1 << 16);
      child.kill(signal);
      expect(await ended).toBe(signal);
      expect(readdirSync(d)).toEqual(['plan.json']);
      expect(readFileSync(file, 'utf8')).toBe(OLD);
    }, 30_000);
  }
});
