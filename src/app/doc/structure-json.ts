import type { Vec3 } from '../../core/lattice/faces.ts';
import { inCellRange, type DesignSnapshot } from './document.ts';

/** Result of reading user-supplied text: the value, or a message that says what is wrong and where. */
export type Parsed<T> = { ok: true; value: T } | { ok: false; error: string };

/** Writes a design as a `latticework/structure` v1 file (contracts/plan.md). */
export function structureToJson(s: DesignSnapshot): string {
  const file: Record<string, unknown> = { format: 'latticework/structure', version: 1, pitch_mm: s.pitch_mm, voxels: s.voxels };
  if (s.seed.length) file.seed = s.seed;
  if (s.stations.length) file.stations = s.stations;
  return JSON.stringify(file);
}

function cellList(v: unknown, name: string): Parsed<Vec3[]> {
  if (!Array.isArray(v)) return { ok: false, error: `"${name}" must be a list of [x, y, z] cells` };
  for (let i = 0; i < v.length; i++) {
    const c = v[i];
    if (!Array.isArray(c) || c.length !== 3 || !inCellRange(c as Vec3)) {
      return { ok: false, error: `"${name}"[${i}] is ${JSON.stringify(c)}: expected three integers within ±1023` };
    }
  }
  return { ok: true, value: v as Vec3[] };
}

/** Reads a structure file; never throws. Unknown fields are ignored, as the contract allows. */
export function parseStructureJson(text: string): Parsed<DesignSnapshot> {
  let raw: unknown;
  try { raw = JSON.parse(text); } catch (e) {
    return { ok: false, error: `not JSON: ${(e as Error).message}` };
  }
  if (typeof raw !== 'object' || raw === null) return { ok: false, error: 'expected a JSON object with "voxels"' };
  const o = raw as Record<string, unknown>;
  if (o.format !== undefined && o.format !== 'latticework/structure') return { ok: false, error: `"format" is ${JSON.stringify(o.format)}, expected "latticework/structure"` };
  if (o.version !== undefined && o.version !== 1) return { ok: false, error: `"version" ${JSON.stringify(o.version)} is not supported (only 1)` };
  const pitch = o.pitch_mm ?? 101.6;
  if (typeof pitch !== 'number' || !(pitch > 0)) return { ok: false, error: '"pitch_mm" must be a positive number' };
  const voxels = cellList(o.voxels, 'voxels');
  if (!voxels.ok) return voxels;
  const seed = cellList(o.seed ?? [], 'seed');
  if (!seed.ok) return seed;
  const st = o.stations ?? [];
  if (!Array.isArray(st)) return { ok: false, error: '"stations" must be a list' };
  const stations = [];
  for (let i = 0; i < st.length; i++) {
    const s = st[i] as { id?: unknown; supply?: unknown };
    const sup = cellList([s?.supply], `stations[${i}].supply`);
    if (typeof s?.id !== 'string' || !sup.ok) return { ok: false, error: `"stations"[${i}] must be {"id": string, "supply": [x, y, z]}` };
    stations.push({ id: s.id, supply: sup.value[0] });
  }
  return { ok: true, value: { pitch_mm: pitch, voxels: voxels.value, seed: seed.value, stations } };
}
