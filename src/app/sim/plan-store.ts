/**
 * Keeps the Simulate tab's last plan across reloads: its plan file text, where it came from and when, in
 * IndexedDB (asynchronous, so saving a 27 658-motion plan, 3.8 MB of text, does not hold the page as
 * localStorage's synchronous setItem would; and out of localStorage's ~5 MB a site, which the design's
 * autosave uses).
 */

/** The plan last shown: its file text, a name for it (the file's, or what was planned) and when it was kept (ms since 1970). */
export interface SavedPlan { text: string; name: string; savedAt: number }

/** Where the last plan is kept. Every method resolves (a failure is a message, never a rejection). */
export interface PlanStore {
  /** Keeps `plan` in place of the one before; resolves with an error line when it could not. */
  save(plan: SavedPlan): Promise<string | null>;
  /** The plan kept, null when there is none, or an error line when it cannot be read. */
  load(): Promise<SavedPlan | null | string>;
  /** Forgets the plan kept (the plan shown was cleared). */
  clear(): Promise<void>;
}

const DB = 'latticework', STORE = 'plans', KEY = 'last';

const isSaved = (v: unknown): v is SavedPlan => typeof v === 'object' && v !== null
  && typeof (v as SavedPlan).text === 'string' && typeof (v as SavedPlan).name === 'string' && typeof (v as SavedPlan).savedAt === 'number';

/** The plan store in the browser's IndexedDB (database `latticework`, object store `plans`, one record). */
export function indexedDbPlanStore(idb: IDBFactory = indexedDB): PlanStore {
  let db: Promise<IDBDatabase> | null = null;
  const open = (): Promise<IDBDatabase> => (db ??= new Promise((resolve, reject) => {
    const req = idb.open(DB, 1);
    req.onupgradeneeded = () => { req.result.createObjectStore(STORE); };
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => { db = null; reject(req.error ?? new Error('IndexedDB did not open')); };
  }));
  /** Runs one request on the store and resolves with its result when its transaction has completed. */
  const request = async <T>(mode: IDBTransactionMode, make: (s: IDBObjectStore) => IDBRequest<T>): Promise<T> => {
    const tx = (await open()).transaction(STORE, mode);
    const req = make(tx.objectStore(STORE));
    return new Promise((resolve, reject) => {
      tx.oncomplete = () => resolve(req.result);
      tx.onerror = tx.onabort = () => reject(tx.error ?? req.error ?? new Error('IndexedDB transaction failed'));
    });
  };
  const why = (e: unknown) => (e as Error)?.message ?? String(e);
  return {
    async save(plan) {
      try { await request('readwrite', (s) => s.put(plan, KEY)); return null; } catch (e) { return `the plan was not kept for the next visit: ${why(e)}`; }
    },
    async load() {
      try {
        const v = await request('readonly', (s) => s.get(KEY));
        if (v === undefined) return null;
        return isSaved(v) ? v : 'the plan kept from the last visit is unreadable (not a saved plan)';
      } catch (e) { return `the plan kept from the last visit cannot be read: ${why(e)}`; }
    },
    async clear() {
      try { await request('readwrite', (s) => s.delete(KEY)); } catch { /* nothing kept is what was asked */ }
    },
  };
}
