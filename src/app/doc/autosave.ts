import { snapshotOf, type DesignDocument, type DesignState } from './document.ts';
import { readStructureText, writeStructureText, type Parsed } from './io.ts';

export const AUTOSAVE_KEY = 'latticework.design';
/**
 * Where an autosaved design this app cannot read is kept: the next save would write over it, and it may
 * be the only copy of someone's work (written by another version of the app, or one edit away from
 * readable).
 */
export const UNREADABLE_KEY = 'latticework.design.unreadable';

/** The subset of Web Storage used here, so Node tests can pass a Map-backed fake. */
export interface KeyValueStore { getItem(k: string): string | null; setItem(k: string, v: string): void }

/**
 * Restores the last design from storage (returns false and leaves the document alone when there is
 * none or it is unreadable) and then saves after every change, debounced so a drag of edits writes once.
 * A full storage quota is reported through onError (with the design's size and the way out), never
 * thrown: the design stays in memory. `write` makes the text of a debounced save (the app's writes it
 * in the design worker, handed a capture); flush() writes it in place (the page is going away).
 */
export function attachAutosave(
  doc: DesignDocument, store: KeyValueStore, onError: (msg: string) => void, delayMs = 200,
  write: (s: DesignState) => Promise<Parsed<string>> = async (s) => ({ ok: true, value: writeStructureText(snapshotOf(s)) }),
): { restored: boolean; flush: () => void } {
  let restored = false;
  const saved = store.getItem(AUTOSAVE_KEY);
  if (saved) {
    const p = readStructureText(saved);
    if (p.ok) { doc.load(p.value); doc.changed(); restored = true; } else {
      let kept = `kept in localStorage as "${UNREADABLE_KEY}"`;
      try { store.setItem(UNREADABLE_KEY, saved); } catch (e) { kept = `it could not be kept (${(e as Error).message}) and the next save replaces it`; }
      onError(`autosaved design unreadable (${p.error}); starting empty, the unreadable text ${kept}`);
    }
  }
  let timer: ReturnType<typeof setTimeout> | null = null;
  const save = (text: string): void => {
    try { store.setItem(AUTOSAVE_KEY, text); } catch (e) {
      // Browsers keep ~5 MB a site, ~400 000 voxels as JSON: say what that means for a reload, and the way out.
      onError(`autosave failed: the design (${(text.length / 2 ** 20).toFixed(1)} MiB as JSON) does not fit the browser's storage (${(e as Error).message}); a reload brings back the last design that did, so Export JSON to keep this one`);
    }
  };
  const flush = (): void => {
    if (timer) { clearTimeout(timer); timer = null; }
    save(writeStructureText(doc.snapshot()));
  };
  const later = async (): Promise<void> => {
    timer = null;
    const revision = doc.revision;
    const r = await write(doc.capture());
    // A change while the text was being written has scheduled its own save.
    if (doc.revision !== revision || timer) return;
    if (r.ok) save(r.value); else onError(`autosave failed: ${r.error}`);
  };
  doc.onChange(() => { if (timer) clearTimeout(timer); timer = setTimeout(() => void later(), delayMs); });
  return { restored, flush };
}
