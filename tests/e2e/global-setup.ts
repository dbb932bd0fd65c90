// Builds the app once (or reuses a dist newer than every source file), serves dist/ on 127.0.0.1 and
// starts one Chromium for the whole e2e suite; test files connect to it through its WebSocket endpoint.
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync, statSync } from 'node:fs';
import { join } from 'node:path';
import type { TestProject } from 'vitest/node';
import { chromium, type BrowserServer } from 'playwright-core';
import { serveStatic, type StaticServer } from './static-server.ts';

export const CHROMIUM_ARGS = ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox', '--disable-gpu-sandbox',
  '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'];

function newest(dir: string): number {
  let t = 0;
  for (const name of readdirSync(dir)) {
    const p = join(dir, name);
    const s = statSync(p);
    t = Math.max(t, s.isDirectory() ? newest(p) : s.mtimeMs);
  }
  return t;
}

let server: StaticServer | undefined;
let browser: BrowserServer | undefined;

export default async function setup(project: TestProject): Promise<() => Promise<void>> {
  const index = 'dist/index.html';
  const sourcesTime = Math.max(newest('src'), statSync('vite.config.ts').mtimeMs);
  if (!existsSync(index) || statSync(index).mtimeMs < sourcesTime) {
    execFileSync(process.execPath, ['node_modules/vite/bin/vite.js', 'build', '--logLevel', 'warn'], { stdio: 'inherit' });
  }
  server = await serveStatic('dist');
  browser = await chromium.launchServer({ executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium', args: CHROMIUM_ARGS });
  project.provide('appUrl', server.url);
  project.provide('browserWs', browser.wsEndpoint());
  return async () => { await browser?.close(); await server?.close(); };
}

declare module 'vitest' {
  export interface ProvidedContext { appUrl: string; browserWs: string }
}
