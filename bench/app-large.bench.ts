// Large designs on the page, in headless Chromium: the longest main-thread task ('longtask' entries,
// and the total of them) while an f-rep sphere of ~268 000 voxels is previewed and applied, while the
// same structure is imported as JSON, and while that import is undone and redone; and for a ~905 000-voxel
// sphere, how long a STOP click waits during its Apply. `LW_PROFILE=1` adds the top self-time functions of
// a CDP CPU profile per step (build with `vite build --minify false` into LW_DIST for readable names).
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { longTasks, sphereJson, withAppPage } from './long-tasks.ts';


async function profiled<T>(page: Page, label: string, run: () => Promise<T>): Promise<T> {
  if (!process.env.LW_PROFILE) return run();
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 200 });
  await cdp.send('Profiler.start');
  const r = await run();
  const { profile } = await cdp.send('Profiler.stop') as { profile: { nodes: { id: number; callFrame: { functionName: string; url: string; lineNumber: number } }[]; samples: number[]; timeDeltas: number[] } };
  const self = new Map<string, number>();
  const byId = new Map(profile.nodes.map((n) => [n.id, n]));
  profile.samples.forEach((id, i) => {
    const f = byId.get(id)!.callFrame;
    const name = `${f.functionName || '(anon)'} ${f.url.split('/').pop()}:${f.lineNumber + 1}`;
    self.set(name, (self.get(name) ?? 0) + (profile.timeDeltas[i] ?? 0) / 1000);
  });
  console.log(`  profile ${label}: ${[...self].sort((a, b) => b[1] - a[1]).slice(0, 14).map(([n, ms]) => `${n} ${ms.toFixed(0)} ms`).join('; ')}`);
  await cdp.detach();
  return r;
}

/** Sets the f-rep bounds without input events (each would start a preview), then types the text. */
async function typeFrep(page: Page, text: string, r: number, z0: number): Promise<void> {
  await page.evaluate(({ r, z0 }) => {
    const v: Record<string, number> = { 'frep-x0': -r, 'frep-y0': -r, 'frep-z0': z0, 'frep-x1': r, 'frep-y1': r, 'frep-z1': z0 + 2 * r };
    for (const [id, n] of Object.entries(v)) (document.getElementById(id) as HTMLInputElement).value = String(n);
  }, { r, z0 });
  await page.fill('#frep', text);
}

const voxelCount = (page: Page): Promise<number> => page.evaluate(() => (window as any).__latticework.doc.count);

export default async function bench(): Promise<void> {
  await withAppPage(async (page, row) => {
    console.log('| step | voxels | longest task (ms) | long tasks, total (ms) | start to end of the last long task (ms) |');
    console.log('| --- | --- | --- | --- | --- |');

    const r = 40;
    row('f-rep preview (typing)', 0, await profiled(page, 'preview', () => longTasks(page, () => typeFrep(page, `sqrt(x^2+y^2+(z-${r})^2)-${r}`, r, 0))));
    const applied = await profiled(page, 'apply', () => longTasks(page, () => page.click('#frep-apply')));
    const n = await voxelCount(page);
    row('f-rep Apply', n, applied);
    row('undo Apply', n, await profiled(page, 'undo', () => longTasks(page, () => page.keyboard.press('Control+z'))));
    row('redo Apply', n, await profiled(page, 'redo', () => longTasks(page, () => page.keyboard.press('Control+Shift+z'))));
    // From a file on disk: a buffer would be base64-decoded by playwright on the page's thread.
    const file = join(mkdtempSync(join(tmpdir(), 'lw-')), 'sphere.json');
    writeFileSync(file, sphereJson(r));
    row('import JSON', n, await profiled(page, 'import', () => longTasks(page, () => page.setInputFiles('#import', file))));
    row('undo import', n, await profiled(page, 'undo-import', () => longTasks(page, () => page.keyboard.press('Control+z'))));
    row('redo import', n, await profiled(page, 'redo-import', () => longTasks(page, () => page.keyboard.press('Control+Shift+z'))));

    // ~905 000 voxels: typed (live preview), then Apply with STOP clicked 200 ms into it; the STOP
    // handler measures its input latency (now - the event's timestamp).
    const R = 60;
    row('f-rep preview (typing)', 0, await profiled(page, 'preview-905k', () => longTasks(page, () => typeFrep(page, `sqrt(x^2+y^2+(z-${R})^2)-${R}`, R, 0))));
    const stop = (await page.locator('#estop').boundingBox())!;
    await page.evaluate(() => {
      const w = window as any;
      document.querySelector('#estop')!.addEventListener('click', () => { w.__stopEpoch = performance.timeOrigin + performance.now(); }, { once: true });
    });
    let clickedAt = 0;
    const big = await profiled(page, 'apply-905k', () => longTasks(page, async () => {
      await page.evaluate(() => { setTimeout(() => (document.querySelector('#frep-apply') as HTMLButtonElement).click(), 0); });
      await page.waitForTimeout(200);
      // A raw mouse click (no actionability checks, which would wait for the page's thread).
      clickedAt = Date.now();
      await page.mouse.click(stop.x + stop.width / 2, stop.y + stop.height / 2);
    }));
    row('f-rep Apply', await voxelCount(page), big);
    console.log(`STOP clicked 200 ms into that Apply: handled ${(await page.evaluate(() => (window as any).__stopEpoch) - clickedAt).toFixed(0)} ms after the click`);
  });
}
