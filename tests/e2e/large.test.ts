import { describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { appPerSuite, loadPreset } from './harness.ts';

const count = (page: Page) => page.evaluate(() => (window as any).__latticework.doc.count as number);

/**
 * Longest main-thread task allowed ('longtask' entries). Before the design worker and the bit-set
 * document (2 cores) this sphere's preview took 1.4–3.5 s and its Apply 1.4–2.1 s, and this test saw a
 * 2.5 s task and STOP handled after 1.6 s (load average 10); after, 0.3–0.45 s and 0.25–0.3 s at load 10–12.
 */
const LIMIT_MS = 800;

describe('a design of 904 089 voxels', () => {
  const app = appPerSuite();

  it(`is previewed, applied, undone and redone with no task of the page over ${LIMIT_MS} ms, and a STOP click during the Apply is handled within that`, async () => {
    const { page } = app;
    // The line and skin shaders compile with the first structure drawn as lines; a 30³ cube does that first.
    await loadPreset(page, 'cube', '30');
    expect(await count(page)).toBe(27_000);
    await page.evaluate(() => {
      const w = window as any;
      w.__tasks = [];
      new PerformanceObserver((l) => { for (const e of l.getEntries()) w.__tasks.push(Math.round(e.duration)); }).observe({ type: 'longtask' });
      for (const [id, v] of Object.entries({ 'frep-x0': -60, 'frep-y0': -60, 'frep-z0': 0, 'frep-x1': 60, 'frep-y1': 60, 'frep-z1': 120 })) {
        (document.getElementById(id) as HTMLInputElement).value = String(v);
      }
      document.querySelector('#estop')!.addEventListener('click', () => { w.__stopEpoch = performance.timeOrigin + performance.now(); }, { once: true });
    });
    await page.fill('#frep', 'sqrt(x^2+y^2+(z-60)^2)-60');
    await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('preview: 904089 voxels'), null, { timeout: 20_000 });

    const stop = (await page.locator('#estop').boundingBox())!;
    await page.evaluate(() => { setTimeout(() => (document.querySelector('#frep-apply') as HTMLButtonElement).click(), 0); });
    await page.waitForTimeout(100);
    const clickedAt = Date.now();
    // A raw mouse event: playwright's click would first wait for the page to answer.
    await page.mouse.click(stop.x + stop.width / 2, stop.y + stop.height / 2);
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 904_089, null, { timeout: 20_000 });
    await page.keyboard.press('Control+z');
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 27_000, null, { timeout: 20_000 });
    await page.keyboard.press('Control+Shift+z');
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 904_089, null, { timeout: 20_000 });
    // Autosave runs 200 ms after the change (its text written in the design worker; a few kB to store).
    await page.waitForFunction(() => JSON.parse(localStorage.getItem('latticework.design') ?? '{}').voxels?.count === 904_089, null, { timeout: 20_000 });

    const { tasks, stopEpoch } = await page.evaluate(() => ({ tasks: (window as any).__tasks as number[], stopEpoch: (window as any).__stopEpoch as number }));
    expect(Math.max(0, ...tasks), `long tasks (ms): ${tasks.join(', ')}`).toBeLessThan(LIMIT_MS);
    expect(stopEpoch - clickedAt).toBeLessThan(LIMIT_MS);
    expect(app.errors).toEqual([]);
  });
});
