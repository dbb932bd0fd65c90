import { spawn, type ChildProcess } from 'node:child_process';
import { mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { chromium, type Browser, type Page } from 'playwright-core';
import { afterAll, beforeAll, inject } from 'vitest';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';

export interface AppPage { page: Page; errors: string[] }

let browser: Browser | undefined;

/** The suite's one browser (started by global-setup.ts), connected once per test file. */
export async function sharedBrowser(): Promise<Browser> {
  browser ??= await chromium.connect(inject('browserWs'));
  return browser;
}

/**
 * Opens the app in a fresh context (empty localStorage) of `browser` (default: the suite's) and waits until
 * the page says it is ready. Console errors and uncaught exceptions are collected so tests can assert there were none.
 */
export async function openApp(url = inject('appUrl'), viewport = { width: 1280, height: 800 }, browser?: Browser): Promise<AppPage> {
  const ctx = await (browser ?? await sharedBrowser()).newContext({ viewport });
  const page = await ctx.newPage();
  const errors: string[] = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await waitReady(page);
  return { page, errors };
}

/**
 * The app for every test of the enclosing describe block: opened (openApp, at `url()` when given) before
 * them and its context closed after them. The returned object is filled in when the block starts.
 */
export function appPerSuite(url?: () => string): AppPage {
  const app = {} as AppPage;
  beforeAll(async () => { Object.assign(app, await openApp(url?.())); });
  afterAll(async () => { await app.page?.context().close(); });
  return app;
}

export async function waitReady(page: Page): Promise<void> {
  await page.waitForFunction(() => (window as any).__latticework?.ready === true, null, { timeout: 20_000 });
}

/** Waits until the viewer has drawn everything asked of it (no frame pending). */
export async function settled(page: Page): Promise<void> {
  await page.evaluate(() => new Promise<void>((r) => requestAnimationFrame(() => requestAnimationFrame(() => r()))));
}

/**
 * Counts canvas pixels by class: `background` (the clear colour), `voxel` (cyan-blue struts) and
 * `other`, of which `red` are the marks' pure red (the cells a failed plan names) and `orange` the
 * support voxels' struts, lit or in shade. Reads the WebGL canvas through a 2D canvas (the renderer keeps its drawing buffer).
 */
export async function pixelCensus(page: Page): Promise<{ background: number; voxel: number; red: number; orange: number; other: number; total: number }> {
  await settled(page);
  return page.evaluate(() => {
    const src = document.querySelector('#canvas') as HTMLCanvasElement;
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d')!;
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let background = 0, voxel = 0, red = 0, orange = 0, other = 0;
    for (let i = 0; i < d.length; i += 4) {
      const r = d[i], gg = d[i + 1], b = d[i + 2];
      if (Math.abs(r - 0x1d) < 4 && Math.abs(gg - 0x20) < 4 && Math.abs(b - 0x26) < 4) background++;
      else if (b > 150 && gg > 120 && r < gg - 20) voxel++;
      else {
        other++;
        if (r > 230 && gg < 90 && b < 90) red++;
        else if (r > 90 && gg > 0.4 * r && gg < 0.75 * r && b < 0.4 * r) orange++;
      }
    }
    return { background, voxel, red, orange, other, total: d.length / 4 };
  });
}

export async function screenshot(page: Page, name: string): Promise<void> {
  mkdirSync('artifacts', { recursive: true });
  await page.screenshot({ path: `artifacts/${name}.png` });
}

/** Screen position of a lattice point (lattice units), from the page's own camera. */
export async function screenOf(page: Page, p: [number, number, number]): Promise<{ x: number; y: number }> {
  const box = (await page.locator('#canvas').boundingBox())!;
  const s = await page.evaluate((q) => (window as any).__latticework.viewer.project(q), p);
  return { x: box.x + s.x, y: box.y + s.y };
}

/** Loads a preset from the design tab (switching to it), e.g. loadPreset(page, 'plate', '3x3'). */
export async function loadPreset(page: Page, name: string, arg: string): Promise<void> {
  await page.click('[data-tab=design]');
  await page.selectOption('#preset', name);
  await page.fill('#preset-arg', arg);
  await page.click('#preset-load');
}

/**
 * The plan the simulate tab holds (null when none), as JSON text across the DevTools protocol: returned
 * as an object, Playwright serializes it value by value, 12.8 s for a 10³ cube's 20 000 motions at load
 * 14 (most of a 30 s test), against a fraction of a second for the text.
 */
export async function planInPage(page: Page): Promise<PlanDoc | null> {
  return JSON.parse(await page.evaluate(() => JSON.stringify((window as any).__latticework.sim.plan ?? null))) as PlanDoc | null;
}

/** Waits until the simulate tab's playback has reached the end of the plan. */
export async function playedToEnd(page: Page, timeoutMs: number): Promise<void> {
  await page.waitForFunction(() => document.querySelector('#sim-time')?.getAttribute('data-ended') === 'true', null, { timeout: timeoutMs });
}

/**
 * Plans in the simulate tab (its Plan button) and waits until the message says "planned in …" or shows
 * an error; returns the message, so that a failed plan's reason is in the test's failure.
 */
export async function planInSimulate(page: Page): Promise<string | null> {
  await page.click('#sim-plan');
  await page.waitForFunction(() => { const m = document.querySelector('#sim-message'); return m?.className === 'error' || m?.textContent?.startsWith('planned in'); }, null, { timeout: 20_000 });
  return page.textContent('#sim-message');
}

/**
 * Starts `latticework serve --virtual 2 --app dist` on `port` (0: a free one) with robots at `timeScale`
 * (and `extra` flags, e.g. faults); resolves with the process and its URLs once it has printed them.
 */
export async function startBridge(port = 0, timeScale = 0.05, extra: string[] = []): Promise<{ proc: ChildProcess; http: string; ws: string }> {
  const proc = spawn(process.execPath, ['bin/latticework.js', 'serve', '--virtual', '2', '--app', 'dist', '--port', String(port), '--time-scale', String(timeScale), ...extra], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  proc.stderr!.on('data', (d) => { stderr += d; });
  const lines: string[] = [];
  const rl = createInterface({ input: proc.stdout! });
  await new Promise<void>((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`serve did not print its URLs: ${stderr}`)), 20_000);
    rl.on('line', (l) => { lines.push(l.trim()); if (lines.length === 2) { clearTimeout(timer); resolve(); } });
    proc.on('exit', (code) => { clearTimeout(timer); reject(new Error(`serve exited ${code}: ${stderr}`)); });
  });
  const ws = lines.find((l) => l.startsWith('ws://'))!, http = lines.find((l) => l.startsWith('http://'))!;
  return { proc, http, ws };
}

/**
 * `latticework serve --virtual 2` at `timeScale` with `extra` flags (startBridge) and the app opened from it,
 * for every test of the enclosing describe block; the page and the bridge (if still running) are closed after them.
 */
export function bridgeAndApp(timeScale: number, extra: string[] = []): { bridge: Awaited<ReturnType<typeof startBridge>>; app: AppPage } {
  const both = {} as { bridge: Awaited<ReturnType<typeof startBridge>>; app: AppPage };
  beforeAll(async () => {
    both.bridge = await startBridge(0, timeScale, extra);
    both.app = await openApp(both.bridge.http);
  });
  afterAll(async () => {
    await both.app?.page.context().close();
    if (both.bridge?.proc.exitCode === null) both.bridge.proc.kill('SIGTERM');
  });
  return both;
}

/** Loads `plan` into the Simulate tab as a user would (a file named `name` picked in "load plan"), and waits until it is loaded. */
export async function loadPlanFile(page: Page, plan: PlanDoc, name: string): Promise<void> {
  const dir = mkdtempSync(join(tmpdir(), 'lw-e2e-'));
  try {
    const file = join(dir, name);
    writeFileSync(file, JSON.stringify(plan));
    await page.click('[data-tab=simulate]');
    await page.setInputFiles('#sim-load', file);
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent?.startsWith('loaded'));
  } finally { rmSync(dir, { recursive: true, force: true }); }
}
