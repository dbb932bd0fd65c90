// The Simulate tab's plan kept across a reload, in headless Chromium: the page's long tasks ('longtask'
// entries) while a 10³ cube's one-robot plan (27 658 motions, 3.8 MB) is loaded from a file (read and
// verified in the design worker, then kept in IndexedDB), and after a reload from the page being ready to
// the plan restored (read back from IndexedDB and verified in the worker).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { longTasks, withAppPage } from './long-tasks.ts';

export default async function bench(): Promise<void> {
  const file = join(mkdtempSync(join(tmpdir(), 'lw-')), 'cube10.json');
  execFileSync(process.execPath, ['bin/latticework.js', 'plan', '--shape', 'cube:10', '--out', file], { stdio: 'ignore' });
  await withAppPage(async (page, row) => {
    console.log(`plan file: ${(statSync(file).size / 2 ** 20).toFixed(1)} MiB`);
    console.log('| step | motions | longest task (ms) | long tasks, total (ms) | start to end of the last long task (ms) |');
    console.log('| --- | --- | --- | --- | --- |');
    await page.click('[data-tab=simulate]');
    const motions = () => page.evaluate(() => (window as any).__latticework.sim.plan?.motions.length ?? 0);
    const loaded = await longTasks(page, async () => {
      await page.setInputFiles('#sim-load', file);
      await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('loaded'), null, { timeout: 120_000 });
    });
    row('load the plan file (read and verified in the worker, kept in IndexedDB)', await motions(), loaded);
    // An app without the plan kept across reloads (LW_DIST of an older build) has only the first row.
    if (!await page.evaluate(() => typeof (window as any).__latticework.sim.restore === 'function')) return;
    await page.addInitScript(() => {
      const w = window as any;
      w.__tasks = [];
      new PerformanceObserver((l) => { for (const e of l.getEntries()) w.__tasks.push([e.startTime, e.duration]); }).observe({ type: 'longtask', buffered: true });
    });
    for (let k = 0; k < 3; k++) {
      await page.reload();
      await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('restored'), null, { timeout: 120_000 });
      const restoredAt = await page.evaluate(() => performance.now());
      await page.waitForTimeout(1500);
      const { tasks, ready } = await page.evaluate(() => ({ tasks: (window as any).__tasks as [number, number][], ready: (window as any).__latticework.readyAt as number }));
      const after = tasks.filter((t) => t[0] + t[1] > ready).map((t) => t[1]);
      const before = tasks.filter((t) => t[0] + t[1] <= ready).map((t) => t[1]);
      row(`reload ${k + 1}: ready to restored ${(restoredAt - ready).toFixed(0)} ms (start-up before ready: longest ${Math.max(0, ...before).toFixed(0)} ms)`, await motions(),
        { longest: Math.max(0, ...after), total: after.reduce((a, b) => a + b, 0), wall: Math.max(0, ...tasks.filter((t) => t[0] + t[1] > ready).map((t) => t[0] + t[1] - ready)) });
    }
  });
}
