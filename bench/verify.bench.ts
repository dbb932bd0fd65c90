// Streaming `verify`: plans a 25³ cube (~1.1 M motions, ~150 MiB of JSON) to a temp file, then verifies it
// streaming in a child process (MB/s, motions/s, peak RSS through /usr/bin/time when there is one) and,
// for the ratio, whole-file in this process (JSON.parse + verifyPlan, what `verify` did before).
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, statSync } from 'node:fs';
import { loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { run } from '../src/cli/main.ts';
import { parsePlan } from '../src/core/plan/planfile.ts';
import { verifyPlan } from '../src/core/plan/verify.ts';

export default async function (): Promise<void> {
  const dir = mkdtempSync(join(tmpdir(), 'lw-bench-verify-'));
  const file = join(dir, 'c25.json');
  try {
    if (await run(['plan', '--shape', 'cube:25', '--out', file]) !== 0) throw new Error('planning cube:25 failed');
    const mib = statSync(file).size / 2 ** 20;
    console.log(`cube:25 plan file: ${mib.toFixed(0)} MiB (load average ${loadavg()[0].toFixed(1)} on this machine)`);

    const timed = existsSync('/usr/bin/time');
    const args = ['bin/latticework.js', 'verify', file];
    const t0 = performance.now();
    const r = timed ? spawnSync('/usr/bin/time', ['-f', 'maxrss_kb %M cpu_s %U %S', process.execPath, ...args], { encoding: 'utf8' })
      : spawnSync(process.execPath, args, { encoding: 'utf8' });
    const streamS = (performance.now() - t0) / 1000;
    const motions = Number(/valid: (\d+) motions/.exec(r.stdout)?.[1] ?? NaN);
    const usage = /maxrss_kb (\d+) cpu_s ([\d.]+) ([\d.]+)/.exec(r.stderr);
    console.log(`verify streaming (CLI, incl. start-up) ${streamS.toFixed(1).padStart(6)} s  ${(mib / streamS).toFixed(1)} MiB/s  ` +
      `${(motions / streamS / 1e3).toFixed(0)} k motions/s  ${r.stdout.trim()}`);
    if (usage) {
      const cpuS = Number(usage[2]) + Number(usage[3]);
      console.log(`  per CPU second (less load-dependent)  ${cpuS.toFixed(1).padStart(6)} s  ${(mib / cpuS).toFixed(1)} MiB/s  ` +
        `${(motions / cpuS / 1e3).toFixed(0)} k motions/s  peak RSS ${(Number(usage[1]) / 1024).toFixed(0)} MiB`);
    }

    const t1 = performance.now();
    const whole = verifyPlan(parsePlan(readFileSync(file, 'utf8')));
    const wholeS = (performance.now() - t1) / 1000;
    console.log(`verify whole-file (JSON.parse)        ${wholeS.toFixed(1).padStart(6)} s  ${(mib / wholeS).toFixed(1)} MiB/s  ` +
      `streaming takes ×${(streamS / wholeS).toFixed(2)} the time; ${whole.ok ? 'valid' : 'INVALID'}`);
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
