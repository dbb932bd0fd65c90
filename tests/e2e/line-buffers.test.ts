import { describe, expect, it } from 'vitest';
import type { Page } from 'playwright-core';
import { appPerSuite, loadPreset, settled } from './harness.ts';

/**
 * What the line mode draws now: its geometry's id (the same id: the buffers were kept and only a range
 * uploaded), its room in faces, an FNV-1a hash of the bytes in the drawn range of its four attributes, and a hash of the
 * canvas's pixels (what the GPU drew from them).
 */
async function drawn(page: Page): Promise<{ geometry: string; capacity: number; buffers: number; pixels: number; faces: number }> {
  await settled(page);
  return page.evaluate(() => {
    const v = (window as any).__latticework.viewer;
    const kids = v.meshes.children as any[];
    const lines = kids.find((c) => c.isLineSegments), skin = kids.find((c) => c.isMesh && !c.isInstancedMesh);
    let h = 0x811c9dc5;
    const add = (bytes: Uint8Array) => { for (let i = 0; i < bytes.length; i++) h = Math.imul(h ^ bytes[i], 16777619) >>> 0; };
    for (const [g, per] of [[lines.geometry, 1], [skin.geometry, 4 / 6]] as const) {
      const vertices = Math.round(g.drawRange.count * per);
      for (const name of ['position', 'color']) {
        const a = g.getAttribute(name);
        add(new Uint8Array(a.array.buffer, a.array.byteOffset, vertices * 3 * a.array.BYTES_PER_ELEMENT));
      }
    }
    const buffers = h;
    const src = document.querySelector('#canvas') as HTMLCanvasElement;
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g2 = c.getContext('2d')!;
    g2.drawImage(src, 0, 0);
    h = 0x811c9dc5;
    add(new Uint8Array(g2.getImageData(0, 0, c.width, c.height).data.buffer));
    return { geometry: lines.geometry.uuid as string, capacity: lines.geometry.getAttribute('position').count / 8, buffers, pixels: h, faces: v.drawnFaces as number };
  });
}

/** Draws the structure again from nothing: the slicer at layer 0 (a few faces, as prisms) and back to all. */
async function fresh(page: Page): Promise<void> {
  await page.fill('#slice', '0');
  await page.fill('#slice', (await page.getAttribute('#slice', 'max'))!);
}

const addVoxel = (page: Page, cell: number[]) => page.evaluate((c) => { (window as any).__latticework.tools.applyBox(c, c, false); }, cell);

describe('the line mode of a large structure', () => {
  const app = appPerSuite();

  it('draws a new design into buffers of exactly its faces, makes room once an edit outgrows them, then keeps them through one-voxel edits and undo, uploading only what changed, and draws exactly what a fresh build of the same design draws', async () => {
    const { page } = app;
    await loadPreset(page, 'cube', '30');
    const start = await drawn(page);
    expect(start.faces).toBeGreaterThan(4000); // drawn as lines
    expect(start.capacity).toBe(start.faces);
    // On top (only the end of the face list changes; the first edit makes room), then on a side at mid height (from the middle on).
    await addVoxel(page, [0, 0, 30]);
    const top = await drawn(page);
    expect(top.geometry).not.toBe(start.geometry);
    expect(top.capacity).toBe(Math.ceil(top.faces * 1.25));
    await addVoxel(page, [30, 5, 15]);
    const side = await drawn(page);
    expect(side.geometry).toBe(top.geometry);
    expect(side.faces).toBeGreaterThan(top.faces);
    expect(top.faces).toBeGreaterThan(start.faces);
    await fresh(page);
    const rebuilt = await drawn(page);
    expect(rebuilt.geometry).not.toBe(side.geometry);
    expect(rebuilt).toMatchObject({ capacity: side.faces, buffers: side.buffers, pixels: side.pixels, faces: side.faces });
    // Undone: the kept buffers draw the cube as it was, as a fresh build does.
    await page.keyboard.press('Control+z');
    await page.keyboard.press('Control+z');
    const undone = await drawn(page);
    expect(undone.geometry).toBe(rebuilt.geometry);
    expect(undone).toMatchObject({ buffers: start.buffers, pixels: start.pixels, faces: start.faces });
    expect(app.errors).toEqual([]);
  }, 60_000);
});
