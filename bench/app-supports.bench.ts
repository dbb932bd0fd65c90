// Add supports on the page, in headless Chromium: the longest main-thread task ('longtask' entries) and
// the total of them while a ~20 000-voxel design floating above the table gets its supports, and while
// that is undone, redone and (when the app has the button) the supports are removed again.
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { longTasks, withAppPage } from './long-tasks.ts';

/** A ball of radius r with its centre at height zc: with zc > r it floats and every column under it needs supports. */
const floatingBall = (r: number, zc: number): string => {
  const voxels: number[][] = [];
  for (let z = -r; z <= r; z++) for (let y = -r; y <= r; y++) for (let x = -r; x <= r; x++) if (x * x + y * y + z * z <= r * r) voxels.push([x, y, z + zc]);
  return JSON.stringify({ format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels });
};

const voxelCount = (page: Page): Promise<number> => page.evaluate(() => (window as any).__latticework.doc.count);
const untilCount = (page: Page, n: number): Promise<unknown> => page.waitForFunction((m) => (window as any).__latticework.doc.count === m, n, { timeout: 120_000 });

export default async function bench(): Promise<void> {
  await withAppPage(async (page, row) => {
    const file = join(mkdtempSync(join(tmpdir(), 'lw-')), 'ball.json');
    writeFileSync(file, floatingBall(17, 20));
    await page.setInputFiles('#import', file);
    await page.waitForFunction(() => (window as any).__latticework.doc.count > 20_000, null, { timeout: 120_000 });
    const n = await voxelCount(page);
    await page.waitForTimeout(1500);
    console.log('| step | voxels after | longest task (ms) | long tasks, total (ms) | start to end of the last long task (ms) |');
    console.log('| --- | --- | --- | --- | --- |');
    let t0 = 0, waited = 0;
    const added = await longTasks(page, async () => {
      t0 = Date.now();
      await page.click('#add-supports');
      await page.waitForFunction((m) => (window as any).__latticework.doc.count > m, n, { timeout: 120_000 });
      waited = Date.now() - t0;
    });
    const m = await voxelCount(page);
    row(`Add supports (${m - n} added)`, m, added);
    console.log(`(click to supports in the document: ${waited} ms)`);
    row('undo Add supports', n, await longTasks(page, async () => { await page.keyboard.press('Control+z'); await untilCount(page, n); }));
    row('redo Add supports', m, await longTasks(page, async () => { await page.keyboard.press('Control+Shift+z'); await untilCount(page, m); }));
    if (await page.locator('#remove-supports').count()) {
      row('Remove supports', n, await longTasks(page, async () => { await page.click('#remove-supports'); await untilCount(page, n); }));
      row('undo Remove supports', m, await longTasks(page, async () => { await page.keyboard.press('Control+z'); await untilCount(page, m); }));
    }
  });
}
