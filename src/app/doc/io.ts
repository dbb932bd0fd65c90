import { parseStructureJson, stringifyStructure, StructureError, type StructureDoc } from '../../core/lattice/structure-file.ts';
import { readVox, structureFromVox, voxFromStructure, voxFromStructureLeavesOut, writeVox, VoxError } from '../../core/lattice/vox.ts';
import { CELL_LIMIT, inCellRange, type DesignSnapshot } from './document.ts';
import { MAX_BOX_CELLS } from './cell-set.ts';
import { boundsOf } from '../../core/lattice/grid.ts';

/** Result of reading user-supplied data: the value, or one line saying what is wrong and where. */
export type Parsed<T> = { ok: true; value: T } | { ok: false; error: string };

/**
 * A structure (core format) as a design. The app packs cells into keys of ±CELL_LIMIT per axis,
 * a tighter range than the file format's, so larger coordinates are refused with the first offender;
 * and it keeps voxels (and seed) as bits over their box, so a box over MAX_BOX_CELLS is refused too.
 */
export function designFromStructure(doc: StructureDoc): Parsed<DesignSnapshot> {
  for (const [name, list] of [['voxels', doc.voxels], ['seed', doc.seed ?? []], ...(doc.stations ?? []).map((s, i) => [`stations[${i}].supply`, [s.supply]] as const)] as const) {
    const bad = list.findIndex((c) => !inCellRange(c));
    if (bad >= 0) return { ok: false, error: `${name}[${bad}] = [${list[bad].join(',')}] is outside the ±${CELL_LIMIT} cells the editor handles` };
  }
  for (const [name, list] of [['voxels', doc.voxels], ['seed', doc.seed ?? []]] as const) {
    const b = boundsOf(list);
    const size = b ? [0, 1, 2].map((a) => b.max[a] - b.min[a] + 1) : [0];
    if (size.reduce((p, n) => p * n, 1) > MAX_BOX_CELLS) return { ok: false, error: `${name} span ${size.join('×')} cells, more than the ${MAX_BOX_CELLS} cells of box the editor holds` };
  }
  return { ok: true, value: { pitch_mm: doc.pitch_mm, voxels: doc.voxels, seed: doc.seed ?? [], stations: doc.stations ?? [], ...(doc.supports?.length ? { supports: doc.supports } : {}) } };
}

/** The structure file of a design: its optional fields only when they hold something. */
const asStructure = (s: DesignSnapshot): StructureDoc => ({
  pitch_mm: s.pitch_mm, voxels: s.voxels, ...(s.seed.length ? { seed: s.seed } : {}), ...(s.stations.length ? { stations: s.stations } : {}),
  ...(s.supports?.length ? { supports: s.supports } : {}),
});

function guarded<T>(read: () => T, known: (e: unknown) => boolean): Parsed<T> {
  try { return { ok: true, value: read() }; } catch (e) {
    if (known(e)) return { ok: false, error: (e as Error).message };
    throw e;
  }
}

/** Reads a `latticework/structure` JSON file; never throws for bad content. */
export function readStructureText(text: string): Parsed<DesignSnapshot> {
  const r = guarded(() => parseStructureJson(text), (e) => e instanceof StructureError);
  return r.ok ? designFromStructure(r.value) : r;
}

/** Reads a MagicaVoxel .vox file (one model); never throws for bad content. */
export function readVoxBytes(bytes: Uint8Array): Parsed<DesignSnapshot> {
  const r = guarded(() => structureFromVox(readVox(bytes)), (e) => e instanceof VoxError || e instanceof StructureError);
  return r.ok ? designFromStructure(r.value) : r;
}

export const writeStructureText = (s: DesignSnapshot): string => stringifyStructure(asStructure(s));
export const writeVoxBytes = (s: DesignSnapshot): Uint8Array => writeVox(voxFromStructure(asStructure(s)));
/** One line saying what of the design a .vox export shows only to latticework (its seed and stations), or null. */
export const voxLeavesOut = (s: DesignSnapshot): string | null => voxFromStructureLeavesOut(asStructure(s));
