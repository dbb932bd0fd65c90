import { describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { loadPreset } from './harness.ts';
import { cpuBetween, tracedAppPerSuite, tracePage } from './page-trace.ts';

const count = (page: Page) => page.evaluate(() => (window as any).__latticework.doc.count as number);

/**
 * Most CPU time of the page's main thread in one task, and before a STOP click is handled (Chromium's
 * trace: page-trace.ts). Before the design worker and the bit-set document this sphere's preview and
 * Apply held the page 1.4–3.5 s (wall, 2 cores, load 1.5–10) and STOP waited 1.6 s; now the longest task
 * is 70–115 ms of CPU (load 4–19, where its wall time was 150–1 000 ms: a wall-clock limit of 800 ms
 * failed in CI at load 3–4 and cannot hold at load 20).
 */
const LIMIT_CPU_MS = 400;

describe('a design of 904 089 voxels', () => {
  const app = tracedAppPerSuite();

  it(`is previewed, applied, undone, redone and autosaved with no task of the page over ${LIMIT_CPU_MS} ms of CPU, and a STOP click during the Apply waits for less than that`, async () => {
    const { page, browser } = app;
    // The line and skin shaders compile with the first structure drawn as lines; a 30³ cube does that first.
    await loadPreset(page, 'cube', '30');
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 27_000);
    await page.evaluate(() => {
      for (const [id, v] of Object.entries({ 'frep-x0': -60, 'frep-y0': -60, 'frep-z0': 0, 'frep-x1': 60, 'frep-y1': 60, 'frep-z1': 120 })) {
        (document.getElementById(id) as HTMLInputElement).value = String(v);
      }
      document.querySelector('#estop')!.addEventListener('click', () => { (window as any).__stopped = true; }, { once: true });
    });
    const stop = (await page.locator('#estop').boundingBox())!;
    const trace = await tracePage(browser, page, async () => {
      await page.fill('#frep', 'sqrt(x^2+y^2+(z-60)^2)-60');
      await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('preview: 904089 voxels'), null, { timeout: 30_000 });
      await page.evaluate(() => { setTimeout(() => (document.querySelector('#frep-apply') as HTMLButtonElement).click(), 0); });
      await page.waitForTimeout(100);
      // A raw mouse event: playwright's click would first wait for the page to answer.
      await page.mouse.click(stop.x + stop.width / 2, stop.y + stop.height / 2);
      await page.waitForFunction(() => (window as any).__latticework.doc.count === 904_089, null, { timeout: 30_000 });
      await page.keyboard.press('Control+z');
      await page.waitForFunction(() => (window as any).__latticework.doc.count === 27_000, null, { timeout: 30_000 });
      await page.keyboard.press('Control+Shift+z');
      await page.waitForFunction(() => (window as any).__latticework.doc.count === 904_089, null, { timeout: 30_000 });
      // Autosave runs 200 ms after the change (its text written in the design worker; a few kB to store).
      await page.waitForFunction(() => JSON.parse(localStorage.getItem('latticework.design') ?? '{}').voxels?.count === 904_089, null, { timeout: 30_000 });
    });
    expect(await count(page)).toBe(904_089);
    const long = trace.tasks.filter((t) => t.wall > 50).map((t) => `${t.wall.toFixed(0)}/${t.cpu.toFixed(0)}`);
    expect(Math.max(0, ...trace.tasks.map((t) => t.cpu)), `tasks over 50 ms (wall/CPU, ms): ${long.join(' ')}`).toBeLessThan(LIMIT_CPU_MS);
    expect(trace.click).not.toBeNull();
    const { sent, handled } = trace.click!;
    expect(cpuBetween(trace.tasks, sent, handled), `STOP handled ${(handled - sent).toFixed(0)} ms (wall) after it was sent`).toBeLessThan(LIMIT_CPU_MS);
    expect(await page.evaluate(() => (window as any).__stopped)).toBe(true);
    expect(app.errors).toEqual([]);
  });
});
