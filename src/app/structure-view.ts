import * as THREE from 'three';
import type { Vec3 } from '../core/lattice/faces.ts';
import { cellKey, keyCell, type DesignDocument } from './doc/document.ts';
import type { StructureView } from './viewer/viewer.ts';

const VOXEL = new THREE.Color(0x7fd3f7);
const SEED = new THREE.Color(0x9aa3ad);

/** Build-order colouring: the order value of each target cell (sequence index or rank) and its maximum. */
export interface OrderColouring { order: Map<number, number>; max: number }

/** Blue (first) through yellow (last): a perceptually ordered ramp for sequence indices and ranks. */
export function orderColour(v: number, max: number, out: THREE.Color): THREE.Color {
  const t = max > 0 ? v / max : 0;
  return out.setHSL(0.66 - 0.5 * t, 0.85, 0.45 + 0.15 * t);
}

/**
 * What the viewer draws for a document: target voxels up to the slicer's top layer (the sliced layer
 * itself brighter), the seed in grey, and with a build order each voxel coloured by it.
 * With `present` (playback), only those target voxels are drawn: the ones placed so far.
 */
export function structureView(doc: DesignDocument, sliceTop: number, colouring: OrderColouring | null, present?: Set<number>): { view: StructureView; extent: { lo: Vec3; hi: Vec3 }; solid: (x: number, y: number, z: number) => boolean } {
  const cells: Vec3[] = [];
  const kinds: number[] = []; // 0 voxel, 1 seed
  const lo: Vec3 = [0, 0, 0], hi: Vec3 = [0, 0, 0];
  let any = false;
  const grow = (c: Vec3): void => {
    if (!any) { lo[0] = hi[0] = c[0]; lo[1] = hi[1] = c[1]; lo[2] = hi[2] = c[2]; any = true; return; }
    for (let a = 0; a < 3; a++) { if (c[a] < lo[a]) lo[a] = c[a]; if (c[a] > hi[a]) hi[a] = c[a]; }
  };
  const targets = present ?? doc.voxels;
  // The extent covers every target, placed or not, so the camera and table do not jump during playback.
  if (present) for (const k of doc.voxels) grow(keyCell(k));
  for (const k of targets) {
    const c = keyCell(k);
    grow(c);
    if (c[2] <= sliceTop) { cells.push(c); kinds.push(0); }
  }
  for (const k of doc.seed) { const c = keyCell(k); grow(c); cells.push(c); kinds.push(1); }
  for (const s of doc.stations) grow(s.supply);
  const visible = (x: number, y: number, z: number): boolean => {
    const k = cellKey(x, y, z);
    return doc.seed.has(k) || (z <= sliceTop && targets.has(k));
  };
  const view: StructureView = {
    cells,
    solid: visible,
    colour: (i, out) => {
      if (kinds[i] === 1) { out.copy(SEED); return; }
      const c = cells[i];
      const ord = colouring?.order.get(cellKey(c[0], c[1], c[2]));
      if (ord !== undefined && colouring) orderColour(ord, colouring.max, out);
      else out.copy(VOXEL);
      if (c[2] === sliceTop && sliceTop < Infinity) out.offsetHSL(0, 0, 0.12);
    },
  };
  return { view, extent: { lo, hi }, solid: visible };
}
