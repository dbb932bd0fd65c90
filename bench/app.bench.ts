// App rendering in headless Chromium (SwiftShader, so CPU-bound): time to first render and frame time
// for solid 10³ and 50³ cubes. The design is put into localStorage before the page loads, so "first
// render" is navigation start → first frame with the structure drawn (the page's `ready` flag).
import { mkdirSync } from 'node:fs';
import { chromium } from 'playwright-core';
import { CHROMIUM_ARGS, CHROMIUM_PATH, ensureBuilt } from '../tests/e2e/build.ts';
import { serveStatic } from '../tests/e2e/static-server.ts';

function cube(n: number): string {
  const voxels: number[][] = [];
  for (let z = 0; z < n; z++) for (let y = 0; y < n; y++) for (let x = 0; x < n; x++) voxels.push([x, y, z]);
  return JSON.stringify({ format: 'latticework/structure', version: 1, pitch_mm: 101.6, voxels });
}

export default async function bench(): Promise<void> {
  ensureBuilt();
  const server = await serveStatic('dist');
  const browser = await chromium.launch({ executablePath: CHROMIUM_PATH, args: CHROMIUM_ARGS });
  try {
    console.log('| cube | voxels | faces drawn | first render (ms) | frame, median (ms) | frame, p90 (ms) |');
    console.log('| --- | --- | --- | --- | --- | --- |');
    for (const n of [10, 50]) {
      const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      const design = cube(n);
      await ctx.addInitScript((text) => { localStorage.setItem('latticework.design', text); }, design);
      const page = await ctx.newPage();
      await page.goto(server.url);
      await page.waitForFunction(() => (window as any).__latticework?.ready === true, null, { timeout: 120_000 });
      const r = await page.evaluate(async () => {
        const lw = (window as any).__latticework;
        const firstRender = lw.readyAt as number;
        const v = lw.viewer;
        const gl = v.renderer.getContext() as WebGL2RenderingContext;
        const px = new Uint8Array(4);
        const times: number[] = [];
        for (let i = 0; i < 30; i++) {
          // Orbit a little each frame, as a user dragging would; readPixels waits for the GPU.
          const c = v.controls.target, p = v.camera.position, a = 0.05;
          const dx = p.x - c.x, dy = p.y - c.y;
          p.x = c.x + dx * Math.cos(a) - dy * Math.sin(a); p.y = c.y + dx * Math.sin(a) + dy * Math.cos(a);
          v.camera.lookAt(c);
          const t = performance.now();
          v.renderer.render(v.scene, v.camera);
          gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
          times.push(performance.now() - t);
        }
        times.sort((a, b) => a - b);
        return { firstRender, median: times[15], p90: times[27], faces: v.drawnFaces as number, voxels: lw.doc.count as number };
      });
      mkdirSync('artifacts', { recursive: true });
      await page.screenshot({ path: `artifacts/bench-cube-${n}.png` });
      console.log(`| ${n}³ | ${r.voxels} | ${r.faces} | ${r.firstRender.toFixed(0)} | ${r.median.toFixed(1)} | ${r.p90.toFixed(1)} |`);
      await ctx.close();
    }
  } finally {
    await browser.close();
    await server.close();
  }
}
