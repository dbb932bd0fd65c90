// `npm test` needs two system programs; say which one is missing in one line instead of skipping tests.
import { accessSync, constants } from 'node:fs';
import { execFileSync } from 'node:child_process';

const chromium = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
const problems = [];
try { accessSync(chromium, constants.X_OK); } catch {
  problems.push(`Chromium not found at ${chromium} (browser tests): apt-get install chromium, or set CHROMIUM_PATH`);
}
try { execFileSync('socat', ['-V'], { stdio: 'ignore' }); } catch {
  problems.push('socat not found (serial tests use a pseudo-terminal pair): apt-get install socat');
}
if (problems.length) {
  for (const p of problems) console.error(`npm test: ${p}`);
  process.exit(1);
}
