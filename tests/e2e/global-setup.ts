// Builds the app once (or reuses a fresh dist), serves dist/ on 127.0.0.1 and starts one Chromium for
// the whole e2e suite; test files connect to it through its WebSocket endpoint.
import type { TestProject } from 'vitest/node';
import { chromium, type BrowserServer } from 'playwright-core';
import { serveStatic, type StaticServer } from './static-server.ts';
import { CHROMIUM_ARGS, CHROMIUM_PATH, ensureBuilt } from './build.ts';

let server: StaticServer | undefined;
let browser: BrowserServer | undefined;

export default async function setup(project: TestProject): Promise<() => Promise<void>> {
  ensureBuilt();
  server = await serveStatic('dist');
  browser = await chromium.launchServer({ executablePath: CHROMIUM_PATH, args: CHROMIUM_ARGS });
  project.provide('appUrl', server.url);
  project.provide('browserWs', browser.wsEndpoint());
  return async () => { await browser?.close(); await server?.close(); };
}

declare module 'vitest' {
  export interface ProvidedContext { appUrl: string; browserWs: string }
}
