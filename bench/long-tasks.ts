// The page's long tasks during one step, and the app in a headless Chromium to measure them on, shared
// by the app benches (run.ts runs only *.bench.ts), and the sphere they load.
import { chromium, type Page } from 'playwright-core';
import { CHROMIUM_ARGS, CHROMIUM_PATH, ensureBuilt } from '../tests/e2e/build.ts';
import { serveStatic } from '../tests/e2e/static-server.ts';

export interface LongTasks { longest: number; total: number; wall: number }

/**
 * Opens the built app (`LW_DIST`, default dist, built when stale) in a 1280×800 page, waits until it is
 * ready and runs `steps` with it and a printer of one table row per step; closes everything after.
 */
export async function withAppPage(steps: (page: Page, row: (what: string, voxels: number, t: LongTasks) => void) => Promise<void>): Promise<void> {
  const dist = process.env.LW_DIST ?? 'dist';
  if (dist === 'dist') ensureBuilt();
  const server = await serveStatic(dist);
  const browser = await chromium.launch({ executablePath: CHROMIUM_PATH, args: CHROMIUM_ARGS });
  const row = (what: string, voxels: number, t: LongTasks) =>
    console.log(`| ${what} | ${voxels} | ${t.longest.toFixed(0)} | ${t.total.toFixed(0)} | ${t.wall.toFixed(0)} |`);
  try {
    const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await ctx.newPage();
    await page.goto(server.url);
    await page.waitForFunction(() => (window as any).__latticework?.ready === true, null, { timeout: 120_000 });
    await steps(page, row);
    await ctx.close();
  } finally {
    await browser.close();
    await server.close();
  }
}

/**
 * Runs `act` and returns the page's long tasks (ms) from its start until the page has been idle for
 * `quietMs`: the longest, their total, and `wall`, from the start to the end of the last one.
 */
export async function longTasks(page: Page, act: () => Promise<void>, quietMs = 1500): Promise<LongTasks> {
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

/** A structure file of the sphere of radius `r` (cells within r of its centre), resting on the table. */
export function sphereJson(r: number): string {
  const voxels: number[][] = [];
  for (let z = -r; z <= r; z++) for (let y = -r; y <= r; y++) for (let x = -r; x <= r; x++) if (x * x + y * y + z * z <= r * r) voxels.push([x, y, z + r]);
  return JSON.stringify({ format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels });
}
