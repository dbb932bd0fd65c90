// The page's long tasks during one step, shared by the app benches (run.ts runs only *.bench.ts).
import type { Page } from 'playwright-core';

/**
 * Runs `act` and returns the page's long tasks (ms) from its start until the page has been idle for
 * `quietMs`: the longest, their total, and `wall`, from the start to the end of the last one.
 */
export async function longTasks(page: Page, act: () => Promise<void>, quietMs = 1500): Promise<{ longest: number; total: number; wall: number }> {
  await page.evaluate(() => {
    const w = window as any;
    w.__tasks = [];
    w.__t0 = performance.now();
    w.__obs?.disconnect();
    w.__obs = new PerformanceObserver((l) => { for (const e of l.getEntries()) w.__tasks.push([e.startTime, e.duration]); });
    w.__obs.observe({ type: 'longtask' });
  });
  await act();
  // Idle: no long task for quietMs.
  for (;;) {
    const n = await page.evaluate(() => (window as any).__tasks.length);
    await page.waitForTimeout(quietMs);
    if (await page.evaluate(() => (window as any).__tasks.length) === n) break;
  }
  const { tasks, t0 } = await page.evaluate(() => ({ tasks: (window as any).__tasks as [number, number][], t0: (window as any).__t0 as number }));
  const d = tasks.map((t) => t[1]);
  return { longest: Math.max(0, ...d), total: d.reduce((a, b) => a + b, 0), wall: Math.max(0, ...tasks.map((t) => t[0] + t[1] - t0)) };
}
