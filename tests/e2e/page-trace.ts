// The page's main-thread work as Chromium's tracing records it: each task's wall time and the CPU time of
// the thread during it. Timing tests assert on the CPU time, which is the page's own work: at load 15-20
// on the 2 shared cores a task of 71 ms of CPU took 984 ms of wall time (the renderer waiting for a core),
// so a wall-clock limit either fails there or is too wide to catch a regression.
import { chromium, type Browser, type Page } from 'playwright-core';
import { afterAll, beforeAll } from 'vitest';
import { CHROMIUM_ARGS, CHROMIUM_PATH } from './build.ts';
import { openApp, type AppPage } from './harness.ts';

/** One task of the page's main thread: start (ms, trace clock), wall and thread CPU (ms). */
export interface PageTask { start: number; wall: number; cpu: number }

/** What a trace of the page shows: its main thread's tasks, and when a real mouse click was sent and handled. */
export interface PageTrace {
  tasks: PageTask[];
  /** The browser sending the first mouse event (ms, trace clock), and the page dispatching the first click after it; null without one. */
  click: { sent: number; handled: number } | null;
  /** Every DOM event the page dispatched, in order: its type and the thread's CPU time in its handlers (ms). */
  dispatches: { type: string; cpu: number }[];
}

interface TraceEvent { name: string; ph: string; pid: number; tid: number; ts: number; dur?: number; tdur?: number; args?: any }

/**
 * The app in a browser of its own (tracing is one session a browser, and the suite's browser is shared by
 * the files running at once), opened before the block's tests and closed after them.
 */
export function tracedAppPerSuite(): AppPage & { browser: Browser } {
  const app = {} as AppPage & { browser: Browser };
  beforeAll(async () => {
    app.browser = await chromium.launch({ executablePath: CHROMIUM_PATH, args: CHROMIUM_ARGS });
    Object.assign(app, await openApp(undefined, undefined, app.browser));
  });
  afterAll(async () => { await app.browser?.close(); });
  return app;
}

/** Runs `act` under a Chromium trace and returns what the page's main thread did meanwhile. */
export async function tracePage(browser: Browser, page: Page, act: () => Promise<unknown>): Promise<PageTrace> {
  await browser.startTracing(page, { categories: ['toplevel', 'devtools.timeline', 'disabled-by-default-devtools.timeline', 'input'] });
  try { await act(); } catch (e) { await browser.stopTracing(); throw e; }
  const events = (JSON.parse((await browser.stopTracing()).toString()) as { traceEvents: TraceEvent[] }).traceEvents;
  // The page's renderer: the process of its frame, as the trace's start names it; its main thread by name.
  const started = events.find((e) => e.name === 'TracingStartedInBrowser');
  const pid = started?.args?.data?.frames?.find((f: { url: string }) => f.url.startsWith(page.url().split('#')[0]))?.processId;
  const main = events.find((e) => e.ph === 'M' && e.name === 'thread_name' && e.pid === pid && e.args?.name === 'CrRendererMain');
  if (!main) throw new Error(`trace: no main thread of the page's renderer (process ${pid})`);
  const mine = events.filter((e) => e.pid === main.pid && e.tid === main.tid && e.ph === 'X');
  const tasks = mine.filter((e) => e.name === 'ThreadControllerImpl::RunTask')
    .map((e) => ({ start: e.ts / 1000, wall: (e.dur ?? 0) / 1000, cpu: (e.tdur ?? 0) / 1000 }));
  const sent = events.find((e) => e.name === 'RenderWidgetHostImpl::ForwardMouseEvent');
  const handled = sent && mine.find((e) => e.name === 'EventDispatch' && e.args?.data?.type === 'click' && e.ts > sent.ts);
  const dispatches = mine.filter((e) => e.name === 'EventDispatch').map((e) => ({ type: String(e.args?.data?.type), cpu: (e.tdur ?? 0) / 1000 }));
  return { tasks, click: sent && handled ? { sent: sent.ts / 1000, handled: handled.ts / 1000 } : null, dispatches };
}

/** The CPU time of the page's main thread in the tasks that ran (or were running) between two moments of the trace. */
export function cpuBetween(tasks: readonly PageTask[], from: number, to: number): number {
  return tasks.filter((t) => t.start < to && t.start + t.wall > from).reduce((s, t) => s + t.cpu, 0);
}
