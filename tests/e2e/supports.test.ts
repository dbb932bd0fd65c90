import { mkdirSync, readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { appPerSuite, pixelCensus, planInSimulate, screenOf, screenshot, waitReady } from './harness.ts';
import { planProblems } from '../plan/helpers.ts';
import type { PlanDoc } from '../../src/core/plan/planfile.ts';
import type { StructureDoc } from '../../src/core/lattice/structure-file.ts';

describe('Add supports in Chromium', () => {
  const app = appPerSuite();

  it('keeps the supports of an imported chr_cat.vox as supports through an edit, undo, reload, export and planning', async () => {
    const { page } = app;
    const lw = () => page.evaluate(() => { const d = (window as any).__latticework.doc; return { voxels: d.count as number, supports: d.supports.size as number }; });
    // The same bytes as ../shared/data/vox/chr_cat.vox (tests/fixtures/vox/README.md).
    await page.setInputFiles('#import', { name: 'chr_cat.vox', mimeType: 'application/octet-stream', buffer: readFileSync('tests/fixtures/vox/chr_cat.vox') });
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 563);
    await page.waitForSelector('#build-problems:not([hidden])');
    expect(await page.textContent('#build-status')).toMatch(/^cannot be built, on a default seed pad: \d+ problems$/);
    expect(await page.textContent('#build-problems')).toMatch(/^• (unsupported|under-hang): /);
    expect(await page.textContent('#build-supports')).toBe('no support voxels');
    expect(await page.isDisabled('#remove-supports')).toBe(true);
    const before = await pixelCensus(page);

    // Supports worked out for a design that changed meanwhile are dropped.
    await page.evaluate(() => { (document.querySelector('#add-supports') as HTMLButtonElement).click(); (window as any).__latticework.tools.applyBox([0, 0, 40], [0, 0, 40], false); });
    await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('Add supports: the design changed while they were worked out, so they were not added (click again)'));
    expect(await lw()).toEqual({ voxels: 564, supports: 0 });
    await page.keyboard.press('Control+z');

    await page.click('#add-supports');
    await page.waitForFunction(() => (window as any).__latticework.doc.supports.size > 0);
    const { supports: n } = await lw();
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent === "buildable: every rule holds, on the design's seed and stations");
    expect(await page.textContent('#status')).toContain(`added ${n} support voxels, drawn in orange (Ctrl+Z takes them away)`);
    const seed = await page.evaluate(() => (window as any).__latticework.doc.seed.size as number);
    expect(seed).toBeGreaterThan(0);
    expect(await page.textContent('#status')).toMatch(new RegExp(`^${563 + n} voxels \\(${n} supports\\) · ${seed} seed`));
    expect(await page.textContent('#build-supports')).toBe(`${n} of the ${563 + n} voxels are supports (orange): built with the rest, taken away by hand afterwards`);
    // The supports are drawn in their own colour, and that lasts.
    const supported = await pixelCensus(page);
    expect(supported.orange).toBeGreaterThan(before.orange + 2000);
    await screenshot(page, 'design-supports');

    // An edit: Shift-click a support voxel that the view shows in front; it stops being a support, and undo makes it one again.
    const target = await page.evaluate(() => {
      const { doc, viewer } = (window as any).__latticework;
      for (const c of doc.supports.cells()) {
        const p = viewer.project(c), hit = viewer.pick(p.x, p.y, false);
        if (hit?.kind === 'voxel' && hit.cell.join() === c.join()) return p as { x: number; y: number };
      }
      return null;
    });
    expect(target).not.toBeNull();
    const box = (await page.locator('#canvas').boundingBox())!;
    await page.keyboard.down('Shift');
    await page.mouse.click(box.x + target!.x, box.y + target!.y);
    await page.keyboard.up('Shift');
    await page.waitForFunction((m) => (window as any).__latticework.doc.count === m, 562 + n);
    expect(await lw()).toEqual({ voxels: 562 + n, supports: n - 1 });
    await page.keyboard.press('Control+z');
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });

    // Autosaved with its supports; a reload brings them back, drawn as supports.
    await page.waitForFunction((m) => JSON.parse(localStorage.getItem('latticework.design') ?? '{}').supports?.count === m, n);
    await page.reload();
    await waitReady(page);
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });
    expect(await page.textContent('#build-supports')).toBe(`${n} of the ${563 + n} voxels are supports (orange): built with the rest, taken away by hand afterwards`);
    expect((await pixelCensus(page)).orange).toBeGreaterThan(before.orange + 2000);

    // Exported structure file: the supports field lists them, each one of the voxels.
    const [json] = await Promise.all([page.waitForEvent('download'), page.click('#export-json')]);
    mkdirSync('artifacts', { recursive: true });
    await json.saveAs('artifacts/supported-cat.json');
    const file = JSON.parse(readFileSync('artifacts/supported-cat.json', 'utf8')) as StructureDoc;
    expect(file.supports).toHaveLength(n);
    const voxels = new Set(file.voxels.map((c) => c.join()));
    expect(file.supports!.every((c) => voxels.has(c.join()))).toBe(true);
    expect(file.voxels).toHaveLength(563 + n);
    expect(file.seed).toHaveLength(seed);
    expect(file.stations).toHaveLength(1);
    // Opened again (after a Clear), the file's supports field makes them supports.
    await page.click('#clear');
    expect(await lw()).toEqual({ voxels: 0, supports: 0 });
    await page.setInputFiles('#import', 'artifacts/supported-cat.json');
    await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('imported supported-cat.json'));
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });
    // .vox: the supports in their colour, and a line on what MagicaVoxel does not show; imported back, they are supports.
    const [vox] = await Promise.all([page.waitForEvent('download'), page.click('#export-vox')]);
    expect(await page.textContent('#status')).toMatch(new RegExp(String.raw`exported structure\.vox \(supports in orange, colour 24\); \.vox keeps the seed \(${seed} voxels: .*\) and the station \(S1\) only in latticework's LWKS chunk, which MagicaVoxel does not show and drops when it saves$`));
    await vox.saveAs('artifacts/supported-cat.vox');
    await page.setInputFiles('#import', { name: 'back.vox', mimeType: 'application/octet-stream', buffer: readFileSync('artifacts/supported-cat.vox') });
    await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('imported back.vox'));
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });

    // The plan is of every voxel, supports included, on the seed and station they were checked on, and it verifies.
    await page.click('[data-tab=simulate]');
    const planning = page.waitForFunction((m) => document.querySelector('#sim-message')?.textContent?.startsWith(`planning ${563 + m} voxels (${m} of them supports) with 1 robot…`), n);
    expect(await planInSimulate(page)).toMatch(/^planned in/);
    await planning;
    expect(await page.textContent('#sim-stats td[data-stat=voxels]')).toBe(String(563 + n));
    const plan = await page.evaluate(() => (window as any).__latticework.sim.plan) as PlanDoc;
    expect(plan.target).toHaveLength(563 + n);
    expect(planProblems(plan)).toEqual([]);
    // The plan names its supports, and the replay draws them orange under the build-order colours; the
    // status line counts what the replay shows.
    expect((plan as PlanDoc & { supports?: unknown[] }).supports).toHaveLength(n);
    const atStart = await pixelCensus(page);
    await page.evaluate(() => { const sim = (window as any).__latticework.sim; sim.seek(sim.replay.makespan); });
    await page.waitForFunction((all) => document.querySelector('#status')?.textContent?.startsWith(`replay: placed at the timeline's time ${all} of ${all} voxels`), 563 + n);
    expect(await page.textContent('#status')).toContain(`${563 + n} of ${563 + n} voxels (${n} supports)`);
    expect((await pixelCensus(page)).orange).toBeGreaterThan(atStart.orange + 2000);
    expect(await page.textContent('#legend')).toContain(`${n} supports`);

    // Remove supports takes them all out as one command; undo brings them back.
    await page.click('[data-tab=design]');
    await page.click('#remove-supports');
    expect(await lw()).toEqual({ voxels: 563, supports: 0 });
    expect(await page.textContent('#status')).toContain(`removed ${n} support voxels (Ctrl+Z brings them back)`);
    expect(await page.isDisabled('#remove-supports')).toBe(true);
    await page.keyboard.press('Control+z');
    expect(await lw()).toEqual({ voxels: 563 + n, supports: n });
    expect(app.errors).toEqual([]);
  }, 120_000); // ~25 s at load 8, half of it the verifier's lower bound of the 1152-voxel plan

  it('marks the clicked voxel as a support with the Support tool and unmarks it with a second click, each undone by Ctrl+Z', async () => {
    const { page } = app;
    await page.click('[data-tab=design]');
    await page.selectOption('#preset', 'plate');
    await page.fill('#preset-arg', '3x3');
    await page.click('#preset-load');
    await page.waitForFunction(() => (window as any).__latticework.doc.count === 9);
    const supports = () => page.evaluate(() => (window as any).__latticework.doc.supports.cells() as number[][]);
    const plain = await pixelCensus(page);
    await page.keyboard.press('s');
    expect(await page.getAttribute('[data-tool=support]', 'class')).toContain('active');
    const top = await screenOf(page, [1, 1, 0.5]);
    await page.mouse.click(top.x, top.y);
    expect(await supports()).toEqual([[1, 1, 0]]);
    expect(await page.textContent('#status')).toContain('marked 1,1,0 as a support (orange; Ctrl+Z undoes)');
    expect(await page.textContent('#status')).toMatch(/^9 voxels \(1 supports\)/);
    expect((await pixelCensus(page)).orange).toBeGreaterThan(plain.orange + 200);
    await page.mouse.click(top.x, top.y);
    expect(await supports()).toEqual([]);
    expect(await page.textContent('#status')).toContain('1,1,0 is no longer a support');
    await page.keyboard.press('Control+z');
    expect(await supports()).toEqual([[1, 1, 0]]);
    await page.keyboard.press('Control+z');
    expect(await supports()).toEqual([]);
    expect(await page.evaluate(() => (window as any).__latticework.doc.count)).toBe(9);
    await page.keyboard.press('a');
  });

  it('says in the status line that a buildable design needs no supports', async () => {
    const { page } = app;
    await page.click('[data-tab=design]');
    await page.selectOption('#preset', 'cube');
    await page.fill('#preset-arg', '3');
    await page.click('#preset-load');
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent?.startsWith('buildable'));
    await page.click('#add-supports');
    await page.waitForFunction(() => document.querySelector('#status')?.textContent?.includes('no supports needed: every buildability rule holds'));
    expect(await page.evaluate(() => (window as any).__latticework.doc.count)).toBe(27);
    // Above the live limit the section says when it is checked instead of holding the page on every edit.
    await page.fill('#preset-arg', '18');
    await page.click('#preset-load');
    await page.waitForFunction(() => document.querySelector('#build-status')?.textContent === '5832 voxels: not checked on every change above 5000; Plan build and Add supports check it');
  });
});
