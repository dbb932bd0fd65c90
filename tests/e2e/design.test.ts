import { mkdirSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { appPerSuite, loadPreset, openApp, pixelCensus, screenOf, screenshot, settled, waitReady } from './harness.ts';

const count = (page: Page) => page.evaluate(() => (window as any).__latticework.doc.count as number);
const has = (page: Page, c: number[]) => page.evaluate((q) => (window as any).__latticework.doc.has(...q) as boolean, c);

describe('the page in a window that changes size', () => {
  it('keeps the tabs on screen and the view filling the rest when the window is made narrow and short, then wide again', async () => {
    const { page, errors } = await openApp();
    const box = (sel: string) => page.locator(sel).boundingBox().then((b) => b!);
    for (const [width, height] of [[800, 600], [600, 480], [1280, 800]]) {
      await page.setViewportSize({ width, height });
      await settled(page);
      await settled(page);
      const side = await box('#side'), view = await box('#view'), tabs = await box('.tabs');
      expect(tabs.y + tabs.height).toBeLessThanOrEqual(height);
      expect(side.y + side.height).toBeLessThanOrEqual(height + 1);
      expect(side.height).toBeGreaterThan(100);
      // The canvas draws at its new size (no stale, larger drawing buffer).
      const canvas = await page.$eval('#canvas', (c) => ({ w: (c as HTMLCanvasElement).clientWidth, h: (c as HTMLCanvasElement).clientHeight }));
      expect(canvas).toEqual({ w: Math.round(view.width), h: Math.round(view.height) });
    }
    await screenshot(page, 'resized');
    expect(errors).toEqual([]);
    await page.context().close();
  });
});

describe('design view in Chromium', () => {
  const app = appPerSuite();

  it('loads without console errors and draws the starting structure as struts on the table', async () => {
    const px = await pixelCensus(app.page);
    await screenshot(app.page, 'design');
    expect(app.errors).toEqual([]);
    expect(await count(app.page)).toBe(7);
    // The struts cover a visible part of the view, and the table/grid the rest of the middle.
    expect(px.voxel / px.total).toBeGreaterThan(0.01);
    expect(px.background).toBeGreaterThan(0);
  });

  it('adds a voxel by clicking a top face, removes it with shift-click, and undo/redo replay both', async () => {
    const { page } = app;
    const before = await pixelCensus(page);
    const top = await screenOf(page, [1, 1, 1.5]);
    await page.mouse.click(top.x, top.y);
    expect(await has(page, [1, 1, 2])).toBe(true);
    expect(await count(page)).toBe(8);
    const after = await pixelCensus(page);
    expect(after.voxel).toBeGreaterThan(before.voxel);

    const top2 = await screenOf(page, [1, 1, 2.5]);
    await page.keyboard.down('Shift');
    await page.mouse.click(top2.x, top2.y);
    await page.keyboard.up('Shift');
    expect(await has(page, [1, 1, 2])).toBe(false);

    await page.keyboard.press('Control+z');
    expect(await has(page, [1, 1, 2])).toBe(true);
    await page.keyboard.press('Control+z');
    expect(await has(page, [1, 1, 2])).toBe(false);
    expect(await count(page)).toBe(7);
    await page.click('#redo');
    expect(await has(page, [1, 1, 2])).toBe(true);
    expect(app.errors).toEqual([]);
  });

  it('keeps the design across a reload through autosave', async () => {
    const { page } = app;
    // Wait until the autosave holds the voxel added above (its bits, in the autosave's own format), then reload.
    await page.waitForFunction(() => JSON.parse(localStorage.getItem('latticework.design') ?? '{}').voxels?.count === 8, undefined, { timeout: 10_000 });
    await page.reload();
    await waitReady(page);
    expect(await has(page, [1, 1, 2])).toBe(true);
    expect(await count(page)).toBe(8);
  });

  it('renders nothing while idle or while the pointer moves within one cell, and redraws when the hovered cell changes', async () => {
    const { page } = app;
    const frames = () => page.evaluate(() => (window as any).__latticework.viewer.frames as number);
    const p = await screenOf(page, [1, 0, 0.5]);
    await page.mouse.move(p.x, p.y);
    await settled(page);
    const f0 = await frames();
    await page.waitForTimeout(300);
    await page.mouse.move(p.x + 1, p.y);
    await settled(page);
    expect(await frames()).toBe(f0);
    const q = await screenOf(page, [-3, 3, -0.5]);
    await page.mouse.move(q.x, q.y);
    await settled(page);
    expect(await frames()).toBeGreaterThan(f0);
  });

  it('previews an f-rep typed in the editor, shows an error with a caret at the column for a bad one, and applies as one undoable edit', async () => {
    const { page } = app;
    const facesBefore = await page.evaluate(() => (window as any).__latticework.viewer.drawnFaces);
    await page.fill('#frep', 'sqrt(x^2+y^2+(z-2)^2)-2');
    await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('preview:'));
    const n = Number((await page.textContent('#frep-info'))!.match(/preview: (\d+)/)![1]);
    expect(n).toBeGreaterThan(20);
    await settled(page);
    expect(await page.evaluate(() => (window as any).__latticework.viewer.drawnFaces)).not.toBe(facesBefore);
    await screenshot(page, 'frep-preview');

    await page.fill('#frep', 'sqrt(x^2+y^2+(z-2)^2)-2 + foo');
    await page.waitForSelector('#frep-error:not([hidden])');
    const err = (await page.textContent('#frep-error'))!;
    expect(err).toMatch(/unknown name "foo" at column 27/);
    expect(err.split('\n').at(-1)).toBe(`${' '.repeat(26)}^`);
    await screenshot(page, 'frep-error');
    expect(await count(page)).toBe(8);

    await page.fill('#frep', 'sqrt(x^2+y^2+(z-2)^2)-2');
    // Wait for the preview to replace the error box: hiding it moves the Apply button (a click racing
    // that layout shift once missed under load).
    await page.waitForSelector('#frep-error[hidden]', { state: 'attached' });
    await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('preview:'));
    await page.click('#frep-apply');
    expect(await count(page)).toBe(n);
    await page.keyboard.press('Control+z');
    expect(await count(page)).toBe(8);
    expect(app.errors).toEqual([]);
  });

  it('applies the f-rep on preview without evaluating it again, rebuilding the view once, and undoes as one edit', async () => {
    const { page } = app;
    const before = await count(page);
    await page.fill('#frep', 'sphere(3)');
    await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('preview:'));
    const n = Number((await page.textContent('#frep-info'))!.match(/preview: (\d+)/)![1]);
    // Count the view's structure rebuilds (each costs ~2 s at 268 000 voxels on this machine).
    await page.evaluate(() => {
      const v = (window as any).__latticework.viewer, own = v.setStructure.bind(v);
      (window as any).__rebuilds = 0;
      v.setStructure = (...a: unknown[]) => { (window as any).__rebuilds++; return own(...a); };
    });
    await page.click('#frep-apply');
    expect(await count(page)).toBe(n);
    expect(await page.evaluate(() => (window as any).__rebuilds)).toBe(1);
    expect(await page.textContent('#frep-info')).toBe('');
    await page.evaluate(() => { const v = (window as any).__latticework.viewer; delete v.setStructure; });
    await page.keyboard.press('Control+z');
    expect(await count(page)).toBe(before);
    expect(app.errors).toEqual([]);
  });

  it('loads a preset with its seed and stations and reports a bad parameter inline', async () => {
    const { page } = app;
    await loadPreset(page, 'plate', '4x3');
    // Right after an edit: undo offered, nothing to redo (the f-rep test left a redo behind).
    expect(await page.isDisabled('#undo')).toBe(false);
    expect(await page.isDisabled('#redo')).toBe(true);
    const snap = await page.evaluate(() => (window as any).__latticework.doc.snapshot());
    expect(snap.voxels).toHaveLength(12);
    expect(snap.seed.length).toBeGreaterThan(0);
    expect(snap.stations.length).toBeGreaterThan(0);
    await settled(page);
    await screenshot(page, 'preset-plate');
    await page.fill('#preset-arg', '0x3');
    await page.click('#preset-load');
    expect(await page.textContent('#preset-error')).toMatch(/size "0"/);
    expect(await count(page)).toBe(12);
  });

  it('fills a box between two clicked corners on the table as one command, chosen with the B shortcut', async () => {
    const { page } = app;
    const before = await count(page);
    await page.keyboard.press('b');
    expect(await page.evaluate(() => (window as any).__latticework.tools.tool)).toBe('box');
    const a = await screenOf(page, [-3, -4, -0.5]);
    const b = await screenOf(page, [-2, -3, -0.5]);
    await page.mouse.click(a.x, a.y);
    await page.mouse.click(b.x, b.y);
    expect(await count(page)).toBe(before + 4);
    expect(await has(page, [-3, -4, 0])).toBe(true);
    expect(await has(page, [-2, -3, 0])).toBe(true);
    await page.keyboard.press('Control+z');
    expect(await count(page)).toBe(before);
    await page.keyboard.press('a');
  });

  it('hides the layers above the slicer and draws them again at the top position', async () => {
    const { page } = app;
    await loadPreset(page, 'pyramid', '3');
    const faces = () => page.evaluate(() => (window as any).__latticework.viewer.drawnFaces as number);
    const all = await faces();
    await page.fill('#slice', '0');
    expect(await page.textContent('#slice-out')).toBe('0');
    const bottom = await faces();
    expect(bottom).toBeLessThan(all);
    await settled(page);
    await screenshot(page, 'slicer-layer0');
    const max = await page.getAttribute('#slice', 'max');
    await page.fill('#slice', max!);
    expect(await page.textContent('#slice-out')).toBe('all');
    expect(await faces()).toBe(all);
  });

  it('offers the design tools only in the design tab, and Clear says what it removed and how to get it back', async () => {
    const { page } = app;
    await page.click('[data-tab=simulate]');
    expect(await page.isDisabled('[data-tool=add]')).toBe(true);
    expect(await page.textContent('#status')).not.toContain('tool:');
    await page.click('[data-tab=design]');
    expect(await page.isDisabled('[data-tool=add]')).toBe(false);
    expect(await page.textContent('#status')).toContain('tool: add');
    const n = await count(page);
    await page.click('#clear');
    expect(await page.textContent('#status')).toMatch(new RegExp(`^0 voxels · .* · tool: add · cleared ${n} voxels \\(Ctrl\\+Z brings them back\\)$`));
    await page.keyboard.press('Control+z');
    expect(await count(page)).toBe(n);
  });

  it('exports the design as .vox and imports it back, and names the problem of a malformed file inline', async () => {
    const { page } = app;
    const before = await page.evaluate(() => (window as any).__latticework.doc.snapshot());
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-vox')]);
    mkdirSync('artifacts', { recursive: true });
    const path = 'artifacts/exported.vox';
    await download.saveAs(path);
    await page.click('#clear');
    expect(await count(page)).toBe(0);
    await page.setInputFiles('#import', { name: 'structure.vox', mimeType: 'application/octet-stream', buffer: readFileSync(path) });
    await page.waitForFunction((n) => (window as any).__latticework.doc.count === n, before.voxels.length);
    expect(await page.evaluate(() => (window as any).__latticework.doc.snapshot())).toEqual(before);
    await page.setInputFiles('#import', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"format":"latticework/structure","version":1,"voxels":[[0,0,"a"]]}') });
    await page.waitForSelector('#file-error:not([hidden])');
    expect(await page.textContent('#file-error')).toMatch(/^bad\.json: .*voxels\[0\]\[2\]/);
    expect(await count(page)).toBe(before.voxels.length);
  });
});

describe('the autosave of a large design', () => {
  const app = appPerSuite();

  it('keeps a large design edited just before a reload, saved as the page goes away, before the debounced save ran', async () => {
    const { page } = app;
    await loadPreset(page, 'cube', '30');
    await page.waitForFunction(() => JSON.parse(localStorage.getItem('latticework.design') ?? '{}').voxels?.count === 27_000, undefined, { timeout: 20_000 });
    // The reload is asked for before the debounced save's timer (200 ms after the edit) can run.
    const reloaded = page.waitForEvent('load');
    const faces = await page.evaluate(() => {
      const lw = (window as any).__latticework;
      lw.tools.applyBox([0, 0, 30], [0, 0, 30], false);
      setTimeout(() => location.reload(), 0);
      return lw.viewer.drawnFaces as number;
    });
    await reloaded;
    await waitReady(page);
    expect(await count(page)).toBe(27_001);
    expect(await has(page, [0, 0, 30])).toBe(true);
    expect(await page.evaluate(() => (window as any).__latticework.viewer.drawnFaces)).toBe(faces);
  });
});
