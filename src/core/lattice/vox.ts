/**
 * MagicaVoxel `.vox` files, read and written with a DataView (pure: no three here).
 *
 * Layout (little-endian): "VOX " magic, int32 version (150 or 200), then a MAIN chunk whose children are
 * the model chunks (optional PACK; SIZE + XYZI per model), the palette RGBA and scene/material chunks.
 * Every chunk is: 4-byte id, int32 content bytes N, int32 children bytes M, content, children.
 *
 * Reading keeps every chunk it does not interpret as raw bytes in its original place, so
 * writeVox(readVox(bytes)) reproduces a file byte for byte. MagicaVoxel's z is up, like ours; a model's
 * voxel (x, y, z) becomes cell [x, y, z] (plus an origin, see structureFromVox).
 */
import type { Vec3 } from './faces.ts';
import { DEFAULT_MAX_VOXELS, DEFAULT_PITCH_MM, StructureError, validateStructureDoc, type StructureDoc } from './structure-file.ts';
import { jsonDepthProblem, printable } from '../schema-issue.ts';

/** One model: its box size (each 1..256) and voxels as (x, y, z, colour index) byte quadruples. */
export interface VoxModel { size: Vec3; xyzi: Uint8Array }

/** A chunk kept as raw bytes (scene graph, materials, layers, notes and anything unknown). */
export interface VoxRawChunk { id: string; content: Uint8Array; children: Uint8Array }

/** The order of MAIN's children: interpreted chunks by reference, the rest raw. */
export type VoxEntry = { id: 'PACK' } | { id: 'MODEL'; model: number } | { id: 'RGBA' } | VoxRawChunk;

export interface VoxFile {
  version: number;
  models: VoxModel[];
  /** 256 palette entries as stored (entry k is colour index k + 1), or null for MagicaVoxel's default. */
  palette: Uint32Array | null;
  chunks: VoxEntry[];
}

/** A malformed or unsupported .vox file; the message is one line naming the byte offset where it applies. */
export class VoxError extends Error {
  override name = 'VoxError';
}

/**
 * Our own chunk carrying what .vox cannot: the structure's origin, pitch, seed, stations and supports, as
 * UTF-8 JSON. MagicaVoxel skips chunks it does not know (and does not write them back when it saves).
 */
export const STRUCTURE_CHUNK = 'LWKS';

/** Colour index of a structure's voxels in a written model: white in MagicaVoxel's default palette. */
export const VOXEL_COLOUR_INDEX = 1;
/**
 * Colour index of its support voxels: orange (#ff6600) in MagicaVoxel's default palette, so they show
 * there. Written only: reading takes which voxels are supports from the LWKS chunk, never from colours
 * (a model from elsewhere uses its palette freely).
 */
export const SUPPORT_COLOUR_INDEX = 24;

const MAGIC = 0x20584f56; // "VOX " little-endian

export interface VoxReadOptions { /** Largest accepted total voxel count; default DEFAULT_MAX_VOXELS. */ maxVoxels?: number }

/** Parses a .vox file. Throws VoxError on anything malformed; the voxel limit is checked before allocating. */
export function readVox(bytes: Uint8Array, opts: VoxReadOptions = {}): VoxFile {
  const max = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  if (bytes.length < 8 || view.getUint32(0, true) !== MAGIC) throw new VoxError('vox: not a MagicaVoxel file (no "VOX " magic at byte 0)');
  const version = view.getInt32(4, true);
  if (version !== 150 && version !== 200) throw new VoxError(`vox: unsupported version ${version} at byte 4 (reads 150 and 200)`);
  const main = readHeader(view, 8, bytes.length);
  if (main.id !== 'MAIN') throw new VoxError(`vox: expected chunk MAIN at byte 8, got ${JSON.stringify(main.id)}`);
  const file: VoxFile = { version, models: [], palette: null, chunks: [] };
  let total = 0;
  let pendingSize: { size: Vec3; at: number } | null = null;
  let p = main.childStart;
  const end = main.end;
  while (p < end) {
    const c = readHeader(view, p, end);
    const at = p;
    if (c.id === 'PACK') file.chunks.push({ id: 'PACK' });
    else if (c.id === 'SIZE') {
      if (c.contentBytes < 12) throw new VoxError(`vox: SIZE chunk at byte ${at} holds ${c.contentBytes} bytes, expected 12`);
      const size: Vec3 = [view.getInt32(c.contentStart, true), view.getInt32(c.contentStart + 4, true), view.getInt32(c.contentStart + 8, true)];
      if (size.some((n) => n < 1 || n > 256)) throw new VoxError(`vox: model size ${size.join('×')} at byte ${at} is outside 1..256 per axis`);
      pendingSize = { size, at };
    } else if (c.id === 'XYZI') {
      if (!pendingSize) throw new VoxError(`vox: XYZI chunk at byte ${at} without a SIZE chunk before it`);
      if (c.contentBytes < 4) throw new VoxError(`vox: XYZI chunk at byte ${at} is too short`);
      const n = view.getUint32(c.contentStart, true);
      total += n;
      if (total > max) throw new VoxError(`vox: ${total} voxels exceed the limit of ${max} (XYZI chunk at byte ${at})`);
      if (4 + 4 * n > c.contentBytes) throw new VoxError(`vox: XYZI chunk at byte ${at} claims ${n} voxels but holds ${Math.floor((c.contentBytes - 4) / 4)}`);
      const xyzi = bytes.slice(c.contentStart + 4, c.contentStart + 4 + 4 * n);
      const [sx, sy, sz] = pendingSize.size;
      for (let i = 0; i < xyzi.length; i += 4) {
        if (xyzi[i] >= sx || xyzi[i + 1] >= sy || xyzi[i + 2] >= sz) {
          throw new VoxError(`vox: voxel ${i / 4} [${xyzi[i]},${xyzi[i + 1]},${xyzi[i + 2]}] of the XYZI chunk at byte ${at} lies outside the model size ${sx}×${sy}×${sz}`);
        }
      }
      file.chunks.push({ id: 'MODEL', model: file.models.length });
      file.models.push({ size: pendingSize.size, xyzi });
      pendingSize = null;
    } else if (c.id === 'RGBA') {
      if (c.contentBytes < 1024) throw new VoxError(`vox: RGBA chunk at byte ${at} holds ${c.contentBytes} bytes, expected 1024`);
      file.palette = new Uint32Array(256);
      for (let k = 0; k < 256; k++) file.palette[k] = view.getUint32(c.contentStart + 4 * k, true);
      file.chunks.push({ id: 'RGBA' });
    } else {
      file.chunks.push({
        id: c.id,
        content: bytes.slice(c.contentStart, c.contentStart + c.contentBytes),
        children: bytes.slice(c.childStart, c.end),
      });
    }
    p = c.end;
  }
  if (pendingSize) throw new VoxError(`vox: SIZE chunk at byte ${pendingSize.at} has no XYZI chunk after it`);
  return file;
}

/** Encodes a VoxFile; models, palette and raw chunks not referenced by `chunks` are appended in order. */
export function writeVox(file: VoxFile): Uint8Array {
  const parts: Uint8Array[] = [];
  const usedModels = new Set<number>();
  let paletteWritten = false;
  const emit = (e: VoxEntry) => {
    if (e.id === 'PACK' && !('content' in e)) {
      const b = new Uint8Array(4); new DataView(b.buffer).setInt32(0, file.models.length, true);
      parts.push(chunk('PACK', b));
    } else if (e.id === 'MODEL' && 'model' in e) {
      const m = file.models[e.model];
      usedModels.add(e.model);
      const s = new Uint8Array(12), sv = new DataView(s.buffer);
      m.size.forEach((n, a) => sv.setInt32(4 * a, n, true));
      parts.push(chunk('SIZE', s));
      const x = new Uint8Array(4 + m.xyzi.length);
      new DataView(x.buffer).setUint32(0, m.xyzi.length / 4, true);
      x.set(m.xyzi, 4);
      parts.push(chunk('XYZI', x));
    } else if (e.id === 'RGBA' && !('content' in e)) {
      if (!file.palette) return;
      paletteWritten = true;
      const b = new Uint8Array(1024), v = new DataView(b.buffer);
      for (let k = 0; k < 256; k++) v.setUint32(4 * k, file.palette[k], true);
      parts.push(chunk('RGBA', b));
    } else if ('content' in e) {
      parts.push(chunk(e.id, e.content, e.children));
    }
  };
  if (file.models.length > 1 && !file.chunks.some((e) => e.id === 'PACK')) emit({ id: 'PACK' });
  for (const e of file.chunks) emit(e);
  file.models.forEach((_m, i) => { if (!usedModels.has(i)) emit({ id: 'MODEL', model: i }); });
  if (file.palette && !paletteWritten) emit({ id: 'RGBA' });
  const children = concat(parts);
  const head = new Uint8Array(8), hv = new DataView(head.buffer);
  hv.setUint32(0, MAGIC, true); hv.setInt32(4, file.version, true);
  return concat([head, chunk('MAIN', new Uint8Array(0), children)]);
}

/** The voxels of a model as cells [x, y, z] (shifted by `origin`), in file order. */
export function voxCells(model: VoxModel, origin: Vec3 = [0, 0, 0]): Vec3[] {
  const v = model.xyzi, [ox, oy, oz] = origin;
  const out: Vec3[] = new Array(v.length / 4);
  for (let i = 0; i < v.length; i += 4) out[i >> 2] = [v[i] + ox, v[i + 1] + oy, v[i + 2] + oz];
  return out;
}

/**
 * A structure from a .vox file with one model (several models are refused: their placement lives in the
 * scene graph). Cells are the model's voxels shifted by the origin stored in our LWKS chunk (none: [0,0,0]);
 * seed, stations and pitch come from that chunk too (none: no seed or stations, the default pitch).
 * Duplicate voxels are refused like in a structure file.
 */
export function structureFromVox(file: VoxFile, opts: VoxReadOptions = {}): StructureDoc {
  if (file.models.length !== 1) throw new VoxError(`vox: file holds ${file.models.length} models; only a single model converts to a structure`);
  const meta = readStructureChunk(file);
  const voxels = voxCells(file.models[0], meta.origin);
  const raw: Record<string, unknown> = {
    format: 'latticework/structure', version: 1, pitch_mm: meta.pitch_mm ?? DEFAULT_PITCH_MM, voxels,
  };
  if (meta.seed) raw.seed = meta.seed;
  if (meta.stations) raw.stations = meta.stations;
  if (meta.supports) raw.supports = meta.supports;
  try {
    return validateStructureDoc(raw, opts);
  } catch (e) {
    if (e instanceof StructureError) throw new VoxError(`vox: ${e.message}`);
    throw e;
  }
}

/**
 * A .vox file of a structure: one model over the voxels' bounding box (at most 256 cells per axis),
 * MagicaVoxel's default palette with the voxels in VOXEL_COLOUR_INDEX and the supports in
 * SUPPORT_COLOUR_INDEX, and an LWKS chunk with the origin, pitch, seed, stations and supports, so that
 * structureFromVox(voxFromStructure(doc)) equals doc. The seed and stations are not in the model
 * (voxFromStructureLeavesOut says so in one line): a reader without LWKS would take seed voxels for
 * part of the structure.
 */
export function voxFromStructure(doc: StructureDoc): VoxFile {
  const v = doc.voxels;
  const min: Vec3 = [0, 0, 0], size: Vec3 = [1, 1, 1];
  if (v.length) {
    for (let a = 0; a < 3; a++) {
      let lo = Infinity, hi = -Infinity;
      for (const c of v) { if (c[a] < lo) lo = c[a]; if (c[a] > hi) hi = c[a]; }
      min[a] = lo; size[a] = hi - lo + 1;
    }
  }
  if (size.some((n) => n > 256)) throw new VoxError(`vox: structure spans ${size.join('×')} cells; .vox models hold at most 256 per axis`);
  const xyzi = new Uint8Array(4 * v.length);
  v.forEach((c, i) => { xyzi[4 * i] = c[0] - min[0]; xyzi[4 * i + 1] = c[1] - min[1]; xyzi[4 * i + 2] = c[2] - min[2]; xyzi[4 * i + 3] = VOXEL_COLOUR_INDEX; });
  if (doc.supports?.length) {
    // The model's box index of each voxel, to find the supports' entries without a map of strings.
    const at = new Map<number, number>();
    v.forEach((c, i) => at.set(c[0] - min[0] + 256 * (c[1] - min[1] + 256 * (c[2] - min[2])), i));
    for (const c of doc.supports) {
      const i = at.get(c[0] - min[0] + 256 * (c[1] - min[1] + 256 * (c[2] - min[2])));
      if (i !== undefined) xyzi[4 * i + 3] = SUPPORT_COLOUR_INDEX;
    }
  }
  const meta: Record<string, unknown> = { origin: min, pitch_mm: doc.pitch_mm };
  if (doc.seed) meta.seed = doc.seed;
  if (doc.stations) meta.stations = doc.stations;
  if (doc.supports) meta.supports = doc.supports;
  return {
    version: 150,
    models: [{ size, xyzi }],
    palette: null,
    chunks: [{ id: 'MODEL', model: 0 }, { id: STRUCTURE_CHUNK, content: new TextEncoder().encode(JSON.stringify(meta)), children: new Uint8Array(0) }],
  };
}

/**
 * One line for the user saying what of `doc` a .vox written by voxFromStructure shows only to latticework
 * (its seed and stations live in the LWKS chunk, not in the model), naming the seed's cells; null when it
 * has neither.
 */
export function voxFromStructureLeavesOut(doc: StructureDoc): string | null {
  const seed = doc.seed ?? [], stations = doc.stations ?? [];
  if (seed.length === 0 && stations.length === 0) return null;
  const cells = seed.slice(0, 3).map((c) => `[${c.join(',')}]`).join(' ') + (seed.length > 3 ? ' …' : '');
  const what = [
    seed.length ? `the seed (${seed.length} voxel${seed.length === 1 ? '' : 's'}: ${cells})` : '',
    stations.length ? `the station${stations.length === 1 ? '' : 's'} (${stations.map((s) => s.id).join(', ')})` : '',
  ].filter(Boolean).join(' and ');
  return `.vox keeps ${what} only in latticework's ${STRUCTURE_CHUNK} chunk, which MagicaVoxel does not show and drops when it saves`;
}

// ---------------------------------------------------------------------------------------------------------

interface ChunkHeader { id: string; contentBytes: number; contentStart: number; childStart: number; end: number }

function readHeader(view: DataView, p: number, limit: number): ChunkHeader {
  if (p + 12 > limit) throw new VoxError(`vox: truncated chunk header at byte ${p}`);
  const id = String.fromCharCode(view.getUint8(p), view.getUint8(p + 1), view.getUint8(p + 2), view.getUint8(p + 3));
  // Sizes are unsigned: 0xFFFFFFFF is 4 GiB past the end, not -1.
  const n = view.getUint32(p + 4, true), m = view.getUint32(p + 8, true);
  if (p + 12 + n + m > limit) {
    throw new VoxError(`vox: chunk ${printable(JSON.stringify(id))} at byte ${p} claims ${n} + ${m} bytes, past the end of its parent at byte ${limit}`);
  }
  return { id, contentBytes: n, contentStart: p + 12, childStart: p + 12 + n, end: p + 12 + n + m };
}

function chunk(id: string, content: Uint8Array, children: Uint8Array = new Uint8Array(0)): Uint8Array {
  const b = new Uint8Array(12 + content.length + children.length), v = new DataView(b.buffer);
  for (let k = 0; k < 4; k++) b[k] = id.charCodeAt(k);
  v.setInt32(4, content.length, true); v.setInt32(8, children.length, true);
  b.set(content, 12); b.set(children, 12 + content.length);
  return b;
}

function concat(parts: Uint8Array[]): Uint8Array {
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let o = 0;
  for (const p of parts) { out.set(p, o); o += p.length; }
  return out;
}

interface StructureMeta { origin: Vec3; pitch_mm?: unknown; seed?: unknown; stations?: unknown; supports?: unknown }

function readStructureChunk(file: VoxFile): StructureMeta {
  const c = file.chunks.find((e): e is VoxRawChunk => e.id === STRUCTURE_CHUNK && 'content' in e);
  if (!c) return { origin: [0, 0, 0] };
  const text = new TextDecoder().decode(c.content);
  const deep = jsonDepthProblem(text);
  if (deep) throw new VoxError(`vox: ${STRUCTURE_CHUNK} chunk: ${deep}`);
  let meta: unknown;
  try { meta = JSON.parse(text); } catch {
    throw new VoxError(`vox: ${STRUCTURE_CHUNK} chunk is not JSON`);
  }
  const m = meta as Record<string, unknown>;
  const o = m?.origin;
  if (!Array.isArray(o) || o.length !== 3 || !o.every((n) => Number.isInteger(n))) {
    throw new VoxError(`vox: ${STRUCTURE_CHUNK} chunk: origin must be three integers`);
  }
  return { origin: o as Vec3, pitch_mm: m.pitch_mm, seed: m.seed, stations: m.stations, supports: m.supports };
}
