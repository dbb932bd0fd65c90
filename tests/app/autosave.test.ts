import { describe, expect, it, vi } from 'vitest';
import { DesignDocument } from '../../src/app/doc/document.ts';
import { EditVoxels, History } from '../../src/app/doc/commands.ts';
import { AUTOSAVE_FORMAT, AUTOSAVE_KEY, UNREADABLE_KEY, attachAutosave, readAutosaveText, writeAutosaveText, type KeyValueStore } from '../../src/app/doc/autosave.ts';
import { designState, snapshotOf } from '../../src/app/doc/document.ts';
import type { Vec3 } from '../../src/core/lattice/faces.ts';
import { readStructureText, readVoxBytes, writeStructureText, writeVoxBytes } from '../../src/app/doc/io.ts';

const memory = (): KeyValueStore & { map: Map<string, string> } => {
  const map = new Map<string, string>();
  return { map, getItem: (k) => map.get(k) ?? null, setItem: (k, v) => { map.set(k, v); } };
};

describe('autosave', () => {
  it('saves after an edit and restores the same design into a new document', async () => {
    const store = memory();
    const doc = new DesignDocument();
    const a = attachAutosave(doc, store, () => {}, 1);
    expect(a.restored).toBe(false);
    new History(doc).execute(new EditVoxels('a', [[1, 2, 0], [1, 2, 1]]));
    await vi.waitFor(() => expect(store.getItem(AUTOSAVE_KEY)).not.toBeNull());
    const doc2 = new DesignDocument();
    expect(attachAutosave(doc2, store, () => {}).restored).toBe(true);
    expect(doc2.snapshot()).toEqual(doc.snapshot());
  });

  it('keeps working with an empty document and says why when the saved text is unreadable', () => {
    const store = memory();
    store.setItem(AUTOSAVE_KEY, '{"format":"latticework/structure","version":1,"voxels": [[0,0]]}');
    const errors: string[] = [];
    const doc = new DesignDocument();
    expect(attachAutosave(doc, store, (m) => errors.push(m)).restored).toBe(false);
    expect(doc.count).toBe(0);
    expect(errors[0]).toMatch(/^autosaved design unreadable \(voxels\[0\]/);
  });

  it('keeps an unreadable autosaved design under its own key, so the next save does not destroy it', async () => {
    const store = memory();
    const text = '{"format":"latticework/structure","version":2,"voxels": [[0,0,0]]}';
    store.setItem(AUTOSAVE_KEY, text);
    const errors: string[] = [];
    const doc = new DesignDocument();
    attachAutosave(doc, store, (m) => errors.push(m), 1);
    expect(errors).toEqual([`autosaved design unreadable (version: unsupported version 2; this reads version 1); starting empty, the unreadable text kept in localStorage as "${UNREADABLE_KEY}"`]);
    new History(doc).execute(new EditVoxels('a', [[1, 2, 0]]));
    await vi.waitFor(() => expect(store.getItem(AUTOSAVE_KEY)).not.toBe(text));
    expect(store.getItem(UNREADABLE_KEY)).toBe(text);
    // A store too full to keep it says that the next save replaces it.
    const full = memory();
    full.setItem(AUTOSAVE_KEY, text);
    const setItem = full.setItem;
    full.setItem = (k, v) => { if (k === UNREADABLE_KEY) throw new Error('QuotaExceededError'); setItem(k, v); };
    const said: string[] = [];
    attachAutosave(new DesignDocument(), full, (m) => said.push(m));
    expect(said[0]).toMatch(/the unreadable text it could not be kept \(QuotaExceededError\) and the next save replaces it$/);
  });

  it('writes a debounced save through the writer it is given, and drops a text written for a design that changed meanwhile', async () => {
    const store = memory();
    const doc = new DesignDocument();
    const h = new History(doc);
    const writes: ((text: string) => void)[] = [];
    attachAutosave(doc, store, () => {}, 1, (s) => new Promise((resolve) => writes.push((t) => resolve({ ok: true, value: `${t}:${s.voxels.size}` }))));
    h.execute(new EditVoxels('a', [[0, 0, 0]]));
    await vi.waitFor(() => expect(writes).toHaveLength(1));
    h.execute(new EditVoxels('b', [[1, 0, 0]]));
    writes[0]('old');
    await vi.waitFor(() => expect(writes).toHaveLength(2));
    expect(store.getItem(AUTOSAVE_KEY)).toBeNull();
    writes[1]('new');
    await vi.waitFor(() => expect(store.getItem(AUTOSAVE_KEY)).toBe('new:2'));
  });

  it('reports a failing store instead of throwing', () => {
    const doc = new DesignDocument();
    const errors: string[] = [];
    const a = attachAutosave(doc, { getItem: () => null, setItem: () => { throw new Error('quota exceeded'); } }, (m) => errors.push(m));
    expect(() => a.flush()).not.toThrow();
    expect(errors).toEqual([expect.stringMatching(/^autosave failed: the design \(1 KiB saved\) does not fit the browser's storage \(quota exceeded\); a reload brings back the last design that did, so Export JSON to keep this one$/)]);
  });
});

/** The sphere of radius r resting on the table, with a seed row under it, a station and supports in its lower half. */
function sphere(r: number) {
  const voxels: Vec3[] = [], supports: Vec3[] = [];
  for (let z = -r; z <= r; z++) for (let y = -r; y <= r; y++) for (let x = -r; x <= r; x++) {
    if (x * x + y * y + z * z > r * r) continue;
    voxels.push([x, y, z + r + 1]);
    if (z < 0 && (x + y) % 7 === 0) supports.push([x, y, z + r + 1]);
  }
  return { pitch_mm: 80, voxels, seed: [[0, 0, 0], [1, 0, 0]] as Vec3[], stations: [{ id: 'S1', supply: [-1, 0, 0] as Vec3 }], supports };
}

describe('the autosave text', () => {
  it('keeps a 267 761-voxel sphere in under 1 % of its structure JSON, and reads back the same design', () => {
    const design = sphere(40);
    expect(design.voxels).toHaveLength(267_761);
    const text = writeAutosaveText(designState(design));
    const json = writeStructureText(design);
    expect(json.length).toBeGreaterThan(3_000_000);
    expect(text.length).toBeLessThan(json.length / 100);
    const back = readAutosaveText(text);
    if (!back.ok) throw new Error(back.error);
    // The same cells (every one there, and as many), seed, stations, pitch and supports.
    const { voxels, supports, ...rest } = back.value;
    expect([voxels.size, supports.size]).toEqual([design.voxels.length, design.supports.length]);
    expect(design.voxels.every((c) => voxels.has(...c)) && design.supports.every((c) => supports.has(...c))).toBe(true);
    expect({ ...rest, seed: rest.seed.cells() }).toEqual({ pitch_mm: design.pitch_mm, seed: design.seed, stations: design.stations });
  });

  it('still reads a design that versions before it saved as structure JSON', () => {
    const design = { pitch_mm: 80, voxels: [[0, 0, 0], [1, 0, 0]] as Vec3[], seed: [[-1, 0, 0]] as Vec3[], stations: [{ id: 'S1', supply: [-2, 0, 0] as Vec3 }] };
    const store = memory();
    store.setItem(AUTOSAVE_KEY, writeStructureText(design));
    const doc = new DesignDocument();
    expect(attachAutosave(doc, store, () => {}).restored).toBe(true);
    expect(doc.snapshot()).toEqual(design);
  });

  it('names what is wrong with a save whose bits do not decode to what it says, and the app keeps that text under its own key', () => {
    const good = JSON.parse(writeAutosaveText(designState(sphere(3))));
    const bad = (edit: (o: any) => void): string => { const o = structuredClone(good); edit(o); return JSON.stringify(o); };
    const cases: [string, RegExp][] = [
      [bad((o) => { o.voxels.bits = o.voxels.bits.slice(0, 12); }), /^voxels\.bits: not base64 zlib data|^voxels\.bits: \d+ bytes of bits for a 7×7×7 box, which takes 44$/],
      [bad((o) => { o.voxels.bits = '%%%'; }), /^voxels\.bits: not base64 zlib data \(/],
      [bad((o) => { o.voxels.count += 1; }), /^voxels: 123 cells in its bits, but it says 124$/],
      [bad((o) => { o.seed.size = [600, 600, 600]; }), /^seed\.size: a 600×600×600 box is more than the 134217728 cells the editor holds$/],
      [bad((o) => { o.supports = o.voxels; o.voxels = o.seed; }), /^supports: \d+ cells that are not voxels$/],
      [bad((o) => { o.stations[0].supply = [0, 0, 5000]; }), /^stations\[0\]\.supply\[2\]: /],
      [bad((o) => { o.version = 2; }), /^version: /],
      [`{"format":"${AUTOSAVE_FORMAT}",`, /at line 1 column 34$/],
    ];
    for (const [text, error] of cases) expect(readAutosaveText(text)).toEqual({ ok: false, error: expect.stringMatching(error) });
    const store = memory();
    store.setItem(AUTOSAVE_KEY, cases[2][0]);
    const errors: string[] = [];
    const doc = new DesignDocument();
    expect(attachAutosave(doc, store, (m) => errors.push(m)).restored).toBe(false);
    expect(doc.count).toBe(0);
    expect(errors).toEqual([`autosaved design unreadable (voxels: 123 cells in its bits, but it says 124); starting empty, the unreadable text kept in localStorage as "${UNREADABLE_KEY}"`]);
    expect(store.getItem(UNREADABLE_KEY)).toBe(cases[2][0]);
  });
});

describe('structure and .vox import/export', () => {
  const design = { pitch_mm: 80, voxels: [[0, 0, 0], [1, 0, 0]] as [number, number, number][], seed: [[-1, 0, 0]] as [number, number, number][], stations: [{ id: 'S1', supply: [-2, 0, 0] as [number, number, number] }] };
  it('round-trips voxels, seed, stations and pitch through both formats', () => {
    expect(readStructureText(writeStructureText(design))).toEqual({ ok: true, value: design });
    expect(readVoxBytes(writeVoxBytes(design))).toEqual({ ok: true, value: design });
  });
  it('names what is wrong with a malformed file instead of throwing', () => {
    expect(readStructureText('{')).toMatchObject({ ok: false });
    expect(readStructureText('{"format":"latticework/structure","version":1,"voxels":[[0,0,0.5]]}')).toMatchObject({ ok: false, error: expect.stringMatching(/voxels\[0\]/) });
    expect(readVoxBytes(new Uint8Array([1, 2, 3]))).toMatchObject({ ok: false, error: expect.stringMatching(/vox/) });
  });
  it('refuses cells beyond the editor range with the first offending cell', () => {
    expect(readStructureText('{"format":"latticework/structure","version":1,"voxels":[[0,0,0],[5000,0,0]]}')).toEqual({ ok: false, error: 'voxels[1] = [5000,0,0] is outside the ±1023 cells the editor handles' });
  });
});
