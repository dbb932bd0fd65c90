import type { DesignDocument } from './document.ts';
import { readStructureText, writeStructureText } from './io.ts';

export const AUTOSAVE_KEY = 'latticework.design';

/** The subset of Web Storage used here, so Node tests can pass a Map-backed fake. */
export interface KeyValueStore { getItem(k: string): string | null; setItem(k: string, v: string): void }

/**
 * Restores the last design from storage (returns false and leaves the document alone when there is
 * none or it is unreadable) and then saves after every change, debounced so a drag of edits writes once.
 * A full storage quota is reported through onError, never thrown: the design stays in memory.
 */
export function attachAutosave(doc: DesignDocument, store: KeyValueStore, onError: (msg: string) => void, delayMs = 200): { restored: boolean; flush: () => void } {
  let restored = false;
  const saved = store.getItem(AUTOSAVE_KEY);
  if (saved) {
    const p = readStructureText(saved);
    if (p.ok) { doc.load(p.value); doc.changed(); restored = true; } else onError(`autosaved design unreadable (${p.error}); starting empty`);
  }
  let timer: ReturnType<typeof setTimeout> | null = null;
  const flush = (): void => {
    if (timer) { clearTimeout(timer); timer = null; }
    try { store.setItem(AUTOSAVE_KEY, writeStructureText(doc.snapshot())); } catch (e) {
      onError(`autosave failed: ${(e as Error).message}`);
    }
  };
  doc.onChange(() => { if (timer) clearTimeout(timer); timer = setTimeout(flush, delayMs); });
  return { restored, flush };
}
