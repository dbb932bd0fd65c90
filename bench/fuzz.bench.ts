// The readers' fuzz properties (tests/lattice/fuzz.test.ts) run 20 times longer than the suite runs them:
// any byte string as a .vox file, any JSON in a structure or plan file or a bridge frame, random f-rep
// text and shape specs are read or refused in one short line. Prints the time and vitest's verdict.
import { spawnSync } from 'node:child_process';
import { loadavg } from 'node:os';

const SCALE = 20;

export default async function (): Promise<void> {
  const t0 = performance.now();
  const r = spawnSync('npx', ['vitest', 'run', 'tests/lattice/fuzz.test.ts', '--testTimeout', '600000'], {
    encoding: 'utf8', env: { ...process.env, LATTICEWORK_FUZZ_SCALE: String(SCALE) },
  });
  const s = ((performance.now() - t0) / 1000).toFixed(1);
  const summary = (r.stdout.match(/Tests\s+.*$/m)?.[0] ?? '').replace(/\x1b\[[0-9;]*m/g, '');
  console.log(`fuzz properties ×${SCALE}: ${r.status === 0 ? 'all hold' : 'FAILED'} (${summary}) in ${s} s, load ${loadavg()[0].toFixed(1)}`);
  if (r.status !== 0) {
    process.stdout.write(r.stdout.replace(/\x1b\[[0-9;]*m/g, '').split('\n').filter((l) => /FAIL|Counterexample|Error|seed/.test(l)).slice(0, 20).join('\n') + '\n');
    process.exitCode = 1;
  }
}
