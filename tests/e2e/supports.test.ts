import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { appPerSuite, pixelCensus, planInSimulate, screenshot } from './harness.ts';

describe('Add supports in Chromium', () => {
  const app = appPerSuite();

  it('lists why an imported chr_cat.vox cannot be built, adds supports as one undoable edit, and then plans it', async () => {
    const { page } = app;
    await page.setInputFiles('#import', { name: 'chr_cat.vox', mimeType: 'application/octet-stream', buffer: readFileSync('tests/fixtures/vox/chr_cat.vox') });
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 563);
    await page.waitForSelector('#build-problems:not([hidden])');
    expect(await page.textContent('#build-status')).toMatch(/^cannot be built, on a default seed pad: \d+ problems$/);
    expect(await page.textContent('#build-problems')).toMatch(/^• (unsupported|under-hang): /);
    // The x axis has a few red pixels of its own.
    const before = await pixelCensus(page);

    await page.click('#add-supports');
    await page.waitForFunction(() => (window as any).__latticework.doc.count > 563);
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent === "buildable: every rule holds, on the design's seed and stations");
    expect(await page.isHidden('#build-problems')).toBe(true);
    expect(await page.textContent('#build-problems')).toBe('');
    const added = await page.evaluate(() => (window as any).__latticework.doc.count - 563);
    expect(await page.textContent('#status')).toContain(`added ${added} support voxels, outlined in red`);
    // The supports are drawn distinguishably: outlined in red over the view.
    expect((await pixelCensus(page)).red).toBeGreaterThan(before.red + 200);
    await screenshot(page, 'design-supports');

    // One command: undo brings the design and its problems back, redo the supports.
    await page.click('#undo');
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 563);
    await page.waitForSelector('#build-problems:not([hidden])');
    expect((await pixelCensus(page)).red).toBe(before.red);
    await page.click('#redo');
    await page.waitForFunction((n) => (window as any).__latticework.doc.count === n, 563 + added);
    await page.waitForSelector('#build-problems[hidden]', { state: 'attached' });

    await page.click('[data-tab=simulate]');
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    expect(await page.textContent('#sim-stats td[data-stat=voxels]')).toBe(String(563 + added));
    expect(app.errors).toEqual([]);
  });

  it('says in the status line that a buildable design needs no supports', async () => {
    const { page } = app;
    await page.click('[data-tab=design]');
    await page.selectOption('#preset', 'cube');
    await page.fill('#preset-arg', '3');
    await page.click('#preset-load');
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent?.startsWith('buildable'));
    await page.click('#add-supports');
    expect(await page.textContent('#status')).toContain('no supports needed: every buildability rule holds');
    expect(await page.evaluate(() => (window as any).__latticework.doc.count)).toBe(27);
    // Above the live limit the section says when it is checked instead of holding the page on every edit.
    await page.fill('#preset-arg', '18');
    await page.click('#preset-load');
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent === '5832 voxels: not checked on every change above 5000; Plan build and Add supports check it');
  });
});
