import { describe, expect, it } from 'vitest';
import { DesignDocument } from '../../src/app/doc/document.ts';
import { EditVoxels, History } from '../../src/app/doc/commands.ts';
import { AUTOSAVE_KEY, attachAutosave, type KeyValueStore } from '../../src/app/doc/autosave.ts';
import { parseStructureJson, structureToJson } from '../../src/app/doc/structure-json.ts';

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
    await new Promise((r) => setTimeout(r, 10));
    const doc2 = new DesignDocument();
    expect(attachAutosave(doc2, store, () => {}).restored).toBe(true);
    expect(doc2.snapshot()).toEqual(doc.snapshot());
  });

  it('keeps working with an empty document and says why when the saved text is unreadable', () => {
    const store = memory();
    store.setItem(AUTOSAVE_KEY, '{"voxels": [[0,0]]}');
    const errors: string[] = [];
    const doc = new DesignDocument();
    expect(attachAutosave(doc, store, (m) => errors.push(m)).restored).toBe(false);
    expect(doc.count).toBe(0);
    expect(errors[0]).toMatch(/voxels"\[0\]/);
  });

  it('reports a failing store instead of throwing', () => {
    const doc = new DesignDocument();
    const errors: string[] = [];
    const a = attachAutosave(doc, { getItem: () => null, setItem: () => { throw new Error('quota exceeded'); } }, (m) => errors.push(m));
    expect(() => a.flush()).not.toThrow();
    expect(errors).toEqual(['autosave failed: quota exceeded']);
  });
});

describe('structure JSON', () => {
  it('round-trips voxels, seed, stations and pitch', () => {
    const s = { pitch_mm: 80, voxels: [[0, 0, 0], [1, 0, 0]] as [number, number, number][], seed: [[-1, 0, 0]] as [number, number, number][], stations: [{ id: 'S1', supply: [-2, 0, 0] as [number, number, number] }] };
    expect(parseStructureJson(structureToJson(s))).toEqual({ ok: true, value: s });
  });
  it('names the bad field of a malformed file', () => {
    expect(parseStructureJson('{')).toMatchObject({ ok: false, error: expect.stringMatching(/^not JSON/) });
    expect(parseStructureJson('{"format":"x","voxels":[]}')).toMatchObject({ ok: false, error: expect.stringMatching(/format/) });
    expect(parseStructureJson('{"voxels":[[0,0,0.5]]}')).toMatchObject({ ok: false, error: expect.stringMatching(/voxels"\[0\]/) });
    expect(parseStructureJson('{"voxels":[],"stations":[{"id":3}]}')).toMatchObject({ ok: false, error: expect.stringMatching(/stations"\[0\]/) });
  });
});
