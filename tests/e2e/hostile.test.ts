// A hostile user in the browser: typos, bad files picked or dropped, and the bridge going away mid-run.
// Every problem is shown as one line where the user is looking; nothing throws in the page.
import type { ChildProcess } from 'node:child_process';
import { readFileSync } from 'node:fs';
import type { Page } from 'playwright-core';
import { afterAll, describe, expect, it } from 'vitest';
import { appPerSuite, loadPreset, openApp, startBridge } from './harness.ts';

const example = JSON.parse(readFileSync('tests/fixtures/plan-contract-example.json', 'utf8'));

/** Drops a file with these bytes on the 3D view, as a user dragging it from the desktop does. */
async function drop(page: Page, name: string, bytes: Buffer): Promise<void> {
  const dt = await page.evaluateHandle(({ name, b64 }) => {
    const d = new DataTransfer();
    d.items.add(new File([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], name));
    return d;
  }, { name, b64: bytes.toString('base64') });
  await page.dispatchEvent('#canvas', 'drop', { dataTransfer: dt });
}

const count = (page: Page) => page.evaluate(() => (window as any).__latticework.doc.count as number);

describe('bad input in the app', () => {
  const app = appPerSuite();

  it('shows an f-rep division by zero at the column of the zero and keeps the design', async () => {
    const { page } = app;
    const before = await count(page);
    await page.fill('#frep', 'sphere(3)/(1-1)');
    await page.waitForSelector('#frep-error:not([hidden])');
    const err = (await page.textContent('#frep-error'))!;
    expect(err.split('\n')[0]).toBe('f-rep: division by zero at column 12');
    expect(err.split('\n').at(-1)).toBe(`${' '.repeat(11)}^`);
    await page.click('#frep-apply');
    expect(await count(page)).toBe(before);
    expect(app.errors).toEqual([]);
  });

  it('says a design that does not fit the browser storage left to the site is not autosaved, what a reload would do, and to export it', async () => {
    const { page } = app;
    // The ~5 MB a site may keep, filled by other data to a few kB (an 80³ cube's save is ~3 kB).
    await page.evaluate(() => {
      let text = 'x'.repeat(1 << 20);
      for (let i = 0; text.length > 16; i++) {
        try { localStorage.setItem(`filler-${i}`, text); } catch { text = text.slice(text.length >> 1); }
      }
    });
    try {
      await loadPreset(page, 'cube', '80');
      await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('autosave failed'), null, { timeout: 20_000 });
      expect(await page.textContent('#status')).toMatch(/autosave failed: the design \([1-9]\d? KiB saved\) does not fit the browser's storage \(.*\); a reload brings back the last design that did, so Export JSON to keep this one$/);
    } finally {
      // The next tests of this page autosave too.
      await page.evaluate(() => { for (const k of Object.keys(localStorage)) if (k.startsWith('filler-')) localStorage.removeItem(k); });
    }
    await page.keyboard.press('Control+z');
    // The undo is done before the next test types (its rebuild of 512 000 voxels takes a while under load).
    await page.waitForFunction(() => (window as any).__latticework.doc.count < 512_000);
    expect(app.errors).toEqual([]);
  });

  it('skips the live preview of bounds over 2 M cells with a note, and Apply still evaluates them', async () => {
    const { page } = app;
    for (const [id, v] of [['frep-x0', '0'], ['frep-y0', '0'], ['frep-z0', '0'], ['frep-x1', '199'], ['frep-y1', '199'], ['frep-z1', '99']]) await page.fill(`#${id}`, v);
    await page.fill('#frep', 'sphere(100,100,50,5)');
    await page.waitForFunction(() => document.querySelector('#frep-info')?.textContent?.startsWith('4000000 cells: no live preview above 2000000'));
    expect(await page.isHidden('#frep-error')).toBe(true);
    await page.click('#frep-apply');
    // The design itself, not the status line, which the autosave may already have written over.
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 515);
    expect(app.errors).toEqual([]);
  });

  it('refuses a plan file whose robot has no start or whose motion has no pose with one line, and a plan the verifier rejects with its first problem', async () => {
    const { page } = app;
    await page.click('[data-tab=simulate]');
    await page.setInputFiles('#sim-load', { name: 'plan.json', mimeType: 'application/json', buffer: readFileSync('tests/fixtures/plan-contract-example.json') });
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent === 'loaded plan.json');
    const cases: [string, unknown, RegExp][] = [
      ['nostart.json', { ...example, robots: [{ id: 'R1' }] }, /^nostart\.json: plan file: robots\[0\]\.start: /],
      ['pose.json', { ...example, motions: example.motions.map((m: any) => (m.pose ? { ...m, pose: 5 } : m)) }, /^pose\.json: plan file: motions\[1\]\.pose: /],
      ['robot.json', { ...example, motions: example.motions.map((m: any) => ({ ...m, robot: 'R9' })) }, /^robot\.json: plan is not valid: rule 0 at motion 0: motion names the unknown robot "R9" \(and \d+ more problems\)$/],
      ['v9.json', { ...example, version: 9 }, /^v9\.json: plan file: version 9 is not supported/],
    ];
    for (const [name, plan, message] of cases) {
      await page.setInputFiles('#sim-load', { name, mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(plan)) });
      await page.waitForFunction((n) => document.querySelector('#sim-message')?.textContent?.startsWith(n), name);
      expect(await page.textContent('#sim-message')).toMatch(message);
      expect(await page.getAttribute('#sim-message', 'class')).toBe('error');
      // The plan loaded before is still the one shown.
      expect(await page.textContent('#sim-stats td[data-stat=motions]')).toBe('3');
    }
    expect(app.errors).toEqual([]);
  });

  it('imports a .vox or structure dropped on the view into the design and a dropped plan into the simulate tab', async () => {
    const { page } = app;
    await drop(page, 'cat.vox', readFileSync('tests/fixtures/vox/chr_cat.vox'));
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 563);
    expect(await page.getAttribute('[data-tab=design]', 'aria-selected')).toBe('true');
    await drop(page, 'beam.json', Buffer.from(JSON.stringify({ format: 'latticework/structure', version: 1, voxels: [[0, 0, 0], [1, 0, 0]] })));
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 2);
    await drop(page, 'plan.json', readFileSync('tests/fixtures/plan-contract-example.json'));
    await page.waitForFunction(() => document.querySelector('#sim-message')?.textContent === 'loaded plan.json');
    expect(await page.getAttribute('[data-tab=simulate]', 'aria-selected')).toBe('true');
    expect(app.errors).toEqual([]);
  });

  it('names a corrupt dropped .vox in the design tab, a dropped text file in the status line, and changes nothing', async () => {
    const { page } = app;
    const before = await count(page);
    const vox = readFileSync('tests/fixtures/vox/chr_cat.vox');
    await drop(page, 'cut.vox', vox.subarray(0, 100));
    await page.waitForSelector('#file-error:not([hidden])');
    expect(await page.textContent('#file-error')).toMatch(/^cut\.vox: vox: /);
    expect(await page.getAttribute('[data-tab=design]', 'aria-selected')).toBe('true');
    await drop(page, 'notes.txt', Buffer.from('hello'));
    await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('notes.txt: drop a .json structure or plan, or a .vox model'));
    expect(await count(page)).toBe(before);
    expect(app.errors).toEqual([]);
  });
});

describe('the bridge going away mid-run', () => {
  const started: { proc: ChildProcess }[] = [];
  afterAll(() => { for (const s of started) s.proc.kill('SIGKILL'); });

  it('marks the run it was waiting for as lost instead of queued for ever, says it is reconnecting, and shows the new bridge after a restart', async () => {
    // Slow robots (a 10 s primitive takes 5 s), so the run is still going when the bridge dies.
    const first = await startBridge(0, 0.5);
    started.push(first);
    const port = Number(new URL(first.http).port);
    const { page, errors } = await openApp(first.http);
    try {
      await page.click('[data-tab=simulate]');
      await page.setInputFiles('#sim-load', 'tests/fixtures/plan-contract-example.json');
      await page.waitForSelector('#sim-stats td[data-stat=motions]');
      await page.click('[data-tab=drive]');
      await page.click('#drive-connect');
      await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'));
      await page.click('#drive-run');
      await page.waitForSelector('#drive-log [data-op=run][data-stage=queued]');
      first.proc.kill('SIGKILL');
      await page.waitForSelector('#drive-log [data-op=run][data-stage=error]', { timeout: 10_000 });
      expect(await page.textContent('#drive-log [data-op=run]')).toMatch(/connection lost before the bridge answered; it may still be running there/);
      expect(await page.textContent('#drive-status')).toMatch(/^connection lost \(code 1006\); reconnecting in \d+ s$/);
      expect(await page.textContent('#link-badge')).toBe('bridge: offline');
      expect(await page.locator('#drive-run').isDisabled()).toBe(true);
      // A new bridge on the same port: the app reconnects by itself and the robots are there again.
      started.push(await startBridge(port, 0.5));
      await page.waitForFunction(() => document.querySelector('#drive-status')?.textContent?.startsWith('connected'), null, { timeout: 20_000 });
      await page.waitForFunction(() => document.querySelector('#link-badge')?.textContent === 'bridge: linked');
      expect(await page.locator('#drive-robots tr[data-robot]').count()).toBe(2);
      // Only the refused WebSocket reconnects (the browser logs each) are console errors.
      expect(errors.filter((e) => !/WebSocket connection to .* failed/.test(e))).toEqual([]);
    } finally {
      await page.context().close();
    }
  }, 90_000);
});
