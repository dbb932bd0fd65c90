import { describe, expect, it, vi } from 'vitest';
import { DesignDocument } from '../../src/app/doc/document.ts';
import { EditVoxels, History } from '../../src/app/doc/commands.ts';
import { AUTOSAVE_KEY, UNREADABLE_KEY, attachAutosave, type KeyValueStore } from '../../src/app/doc/autosave.ts';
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
    expect(errors).toEqual([expect.stringMatching(/^autosave failed: the design \(0\.0 MiB as JSON\) does not fit the browser's storage \(quota exceeded\); a reload brings back the last design that did, so Export JSON to keep this one$/)]);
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
