import { z } from 'zod';
import { strFromU8, strToU8, unzlibSync, zlibSync } from 'three/addons/libs/fflate.module.js';
import type { Vec3 } from '../../core/lattice/faces.ts';
import { VoxelGrid } from '../../core/lattice/grid.ts';
import { MAX_PITCH_MM } from '../../core/lattice/structure-file.ts';
import { firstIssue, jsonErrorWhere } from '../../core/schema-issue.ts';
import { CellSet, MAX_BOX_CELLS } from './cell-set.ts';
import { CELL_LIMIT, designState, type DesignDocument, type DesignState } from './document.ts';
import { readStructureText, type Parsed } from './io.ts';

export const AUTOSAVE_KEY = 'latticework.design';
/**
 * Where an autosaved design this app cannot read is kept: the next save would write over it, and it may
 * be the only copy of someone's work (written by another version of the app, or one edit away from
 * readable).
 */
export const UNREADABLE_KEY = 'latticework.design.unreadable';

/**
 * The autosave's own format (the app's, not a contract: files are structure JSON). The document's bit
 * sets as they are (box, count, bits), each zlib-compressed and in base64, in a small JSON object: a
 * 267 761-voxel sphere is ~4 MB as structure JSON, whose synchronous setItem held the page 100–180 ms
 * after every edit, and a few kB this way, so a design up to the 2 M-voxel limit fits the ~5 MB a
 * browser keeps. The old structure JSON is still read.
 */
export const AUTOSAVE_FORMAT = 'latticework/autosave';
const AUTOSAVE_VERSION = 1;

const int = z.number().int();
const coord = int.min(-CELL_LIMIT).max(CELL_LIMIT);
const SavedGrid = z.strictObject({ min: z.tuple([int, int, int]), size: z.tuple([int.min(0), int.min(0), int.min(0)]), count: int.min(0), bits: z.string() });
const AutosaveSchema = z.strictObject({
  format: z.literal(AUTOSAVE_FORMAT),
  version: z.literal(AUTOSAVE_VERSION),
  pitch_mm: z.number().positive().max(MAX_PITCH_MM),
  stations: z.array(z.strictObject({ id: z.string().min(1).max(64), supply: z.tuple([coord, coord, coord]) })),
  voxels: SavedGrid, seed: SavedGrid, supports: SavedGrid,
});
type SavedGrid = z.infer<typeof SavedGrid>;

function packGrid(s: CellSet): SavedGrid {
  const g = s.grid;
  const bytes = new Uint8Array(g.bits.buffer, g.bits.byteOffset, g.bits.byteLength);
  return { min: [g.ox, g.oy, g.oz], size: [g.nx, g.ny, g.nz], count: g.count, bits: btoa(strFromU8(zlibSync(bytes, { level: 6 }), true)) };
}

/** The autosave text of a design (AUTOSAVE_FORMAT). */
export function writeAutosaveText(s: DesignState): string {
  return JSON.stringify({
    format: AUTOSAVE_FORMAT, version: AUTOSAVE_VERSION, pitch_mm: s.pitch_mm, stations: s.stations,
    voxels: packGrid(s.voxels), seed: packGrid(s.seed), supports: packGrid(s.supports),
  });
}

/** One saved grid as a cell set; throws Error (one line, naming the field) when it does not decode to what it says. */
function unpackGrid(name: string, s: SavedGrid): CellSet {
  const cells = s.size[0] * s.size[1] * s.size[2];
  if (cells > MAX_BOX_CELLS) throw new Error(`${name}.size: a ${s.size.join('×')} box is more than the ${MAX_BOX_CELLS} cells the editor holds`);
  const grid = new VoxelGrid(s.min as Vec3, s.size as Vec3, MAX_BOX_CELLS);
  const bytes = new Uint8Array(grid.bits.buffer);
  let n: number;
  try { n = unzlibSync(strToU8(atob(s.bits), true), { out: bytes }).length; } catch (e) { throw new Error(`${name}.bits: not base64 zlib data (${(e as Error).message})`); }
  if (n !== bytes.length) throw new Error(`${name}.bits: ${n} bytes of bits for a ${s.size.join('×')} box, which takes ${bytes.length}`);
  if (grid.recount() !== s.count) throw new Error(`${name}: ${grid.count} cells in its bits, but it says ${s.count}`);
  const b = grid.bounds();
  const out = b && [...b.min, ...b.max].find((v) => Math.abs(v) > CELL_LIMIT);
  if (out != null) throw new Error(`${name}: a cell out at ${out}, outside the ±${CELL_LIMIT} cells the editor handles`);
  return new CellSet(grid);
}

/** Reads autosave text: AUTOSAVE_FORMAT, or the structure JSON that versions before it saved. Never throws for bad content. */
export function readAutosaveText(text: string): Parsed<DesignState> {
  let value: unknown;
  try { value = JSON.parse(text); } catch (e) { return { ok: false, error: jsonErrorWhere(text, e) }; }
  if ((value as { format?: unknown } | null)?.format !== AUTOSAVE_FORMAT) {
    const old = readStructureText(text);
    return old.ok ? { ok: true, value: designState(old.value) } : old;
  }
  const p = AutosaveSchema.safeParse(value);
  if (!p.success) return { ok: false, error: firstIssue(p.error) };
  try {
    const voxels = unpackGrid('voxels', p.data.voxels), supports = unpackGrid('supports', p.data.supports);
    let stray = 0;
    supports.forEach((x, y, z) => { if (!voxels.has(x, y, z)) stray++; });
    if (stray) throw new Error(`supports: ${stray} cells that are not voxels`);
    return { ok: true, value: { pitch_mm: p.data.pitch_mm, voxels, seed: unpackGrid('seed', p.data.seed), stations: p.data.stations.map((s) => ({ id: s.id, supply: [...s.supply] as Vec3 })), supports } };
  } catch (e) { return { ok: false, error: (e as Error).message }; }
}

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
  write: (s: DesignState) => Promise<Parsed<string>> = async (s) => ({ ok: true, value: writeAutosaveText(s) }),
): { restored: boolean; flush: () => void } {
  let restored = false;
  const saved = store.getItem(AUTOSAVE_KEY);
  if (saved) {
    const p = readAutosaveText(saved);
    if (p.ok) { doc.restore(p.value); doc.changed(); restored = true; } else {
      let kept = `kept in localStorage as "${UNREADABLE_KEY}"`;
      try { store.setItem(UNREADABLE_KEY, saved); } catch (e) { kept = `it could not be kept (${(e as Error).message}) and the next save replaces it`; }
      onError(`autosaved design unreadable (${p.error}); starting empty, the unreadable text ${kept}`);
    }
  }
  let timer: ReturnType<typeof setTimeout> | null = null;
  const save = (text: string): void => {
    try { store.setItem(AUTOSAVE_KEY, text); } catch (e) {
      // Browsers keep ~5 MB a site: say what a full one means for a reload, and the way out.
      const size = text.length < 2 ** 20 ? `${Math.ceil(text.length / 1024)} KiB` : `${(text.length / 2 ** 20).toFixed(1)} MiB`;
      onError(`autosave failed: the design (${size} saved) does not fit the browser's storage (${(e as Error).message}); a reload brings back the last design that did, so Export JSON to keep this one`);
    }
  };
  const flush = (): void => {
    if (timer) { clearTimeout(timer); timer = null; }
    save(writeAutosaveText(doc));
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
