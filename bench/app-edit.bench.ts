// One-voxel edits of a large design on the page, in headless Chromium: a voxel added to a ~268 000-voxel
// sphere (on its top, where the faces drawn change only at the end of their list, and on its side at mid
// height, where they change from the middle on) and each undone: how long the edit takes to the view
// rebuilt, how long the frame after it takes (three uploads the changed buffers when it renders), and the
// longest main-thread task after it ('longtask' entries: the autosave's). Medians of ROUNDS.
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { longTasks, sphereJson, withAppPage } from './long-tasks.ts';

const R = 40;
const ROUNDS = 7;

/**
 * Runs one edit on the page (`what`: add the voxel at `cell` as the Box tool does with both corners on it,
 * one undoable command; or undo) and returns how long the edit took to the view rebuilt (synchronous:
 * the command, the document's listeners, the faces found and their buffers filled) and how long the
 * frame after it took to render (which uploads the buffers that changed: three uploads at render).
 */
function edit(page: Page, what: number[] | 'undo'): Promise<{ sync: number; frame: number }> {
  return page.evaluate((w) => new Promise<{ sync: number; frame: number }>((resolve) => {
    const lw = (window as any).__latticework;
    const t0 = performance.now();
    if (w === 'undo') lw.history.undo(); else lw.tools.applyBox(w, w, false);
    const sync = performance.now() - t0;
    // This callback runs after the viewer's render of the same frame (it asked for the frame first).
    requestAnimationFrame(() => resolve({ sync, frame: lw.viewer.lastFrameMs }));
  }), what);
}
const voxelCount = (page: Page): Promise<number> => page.evaluate(() => (window as any).__latticework.doc.count);

export default async function bench(): Promise<void> {
  await withAppPage(async (page, row) => {
    const file = join(mkdtempSync(join(tmpdir(), 'lw-')), 'sphere.json');
    writeFileSync(file, sphereJson(R));
    console.log('| step | voxels | longest task (ms) | long tasks, total (ms) | start to end of the last long task (ms) |');
    console.log('| --- | --- | --- | --- | --- |');
    row('import JSON', 0, await longTasks(page, () => page.setInputFiles('#import', file)));
    const n = await voxelCount(page);
    console.log(`\n| step (${n} voxels, ${await page.evaluate(() => (window as any).__latticework.viewer.drawnFaces)} faces drawn) | edit to view rebuilt (ms) | its frame: render and upload (ms) | longest task after it (ms) |`);
    console.log('| --- | --- | --- | --- |');
    const all = new Map<string, { sync: number[]; frame: number[]; longest: number[] }>();
    for (let k = 0; k < ROUNDS; k++) {
      for (const [where, cell] of [['top', [0, 0, 2 * R + 1]], ['side, mid height', [R + 1, 0, R]]] as const) {
        for (const [label, what] of [[`add one voxel (${where})`, [...cell]], [`undo it (${where})`, 'undo']] as const) {
          let t = { sync: 0, frame: 0 };
          const tasks = await longTasks(page, async () => { t = await edit(page, what as number[] | 'undo'); });
          const m = all.get(label) ?? { sync: [], frame: [], longest: [] };
          m.sync.push(t.sync); m.frame.push(t.frame); m.longest.push(tasks.longest);
          all.set(label, m);
        }
      }
    }
    // Medians (and the range) over the rounds: one edit is a few ms of work on a loaded, shared machine.
    const med = (a: number[]) => { const s = [...a].sort((x, y) => x - y); return `${s[s.length >> 1].toFixed(0)} (${s[0].toFixed(0)}–${s.at(-1)!.toFixed(0)})`; };
    for (const [label, m] of all) console.log(`| ${label}, median (range) of ${ROUNDS} | ${med(m.sync)} | ${med(m.frame)} | ${med(m.longest)} |`);
  });
}
