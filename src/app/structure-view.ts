import * as THREE from 'three';
import type { Vec3 } from '../core/lattice/faces.ts';
import { unionBounds, VoxelGrid } from '../core/lattice/grid.ts';
import { cellKey, keyCell, type DesignDocument } from './doc/document.ts';
import { CellSet } from './doc/cell-set.ts';
import type { StructureView } from './viewer/viewer.ts';

const VOXEL = new THREE.Color(0x7fd3f7);
const SEED = new THREE.Color(0x9aa3ad);
/** Support voxels: orange, as in the .vox export (MagicaVoxel's default colour 24, #ff6600), lighter. */
export const SUPPORT_COLOUR = new THREE.Color(0xff8c3a);

/** Build-order colouring: the order value of each target cell (sequence index or rank) and its maximum. */
export interface OrderColouring { order: Map<number, number>; max: number }

/** Blue (first) through yellow (last): a perceptually ordered ramp for sequence indices and ranks. */
export function orderColour(v: number, max: number, out: THREE.Color): THREE.Color {
  const t = max > 0 ? v / max : 0;
  return out.setHSL(0.66 - 0.5 * t, 0.85, 0.45 + 0.15 * t);
}

/**
 * What the viewer draws for a document: target voxels up to the slicer's top layer (the sliced layer
 * itself brighter), the supports among them in orange, the seed in grey, and with a build order each
 * other voxel coloured by it (the plan builds the supports like the others, but they are what goes again).
 * With `present` (playback: packed cell keys), only those target voxels are drawn: the ones placed so far.
 * The drawn cells are one bit grid, which is also what picking and exposure test.
 */
export function structureView(doc: DesignDocument, sliceTop: number, colouring: OrderColouring | null, present?: Set<number>): { view: StructureView; extent: { lo: Vec3; hi: Vec3 }; solid: (x: number, y: number, z: number) => boolean } {
  const targets = present ? CellSet.of(Array.from(present, (k) => keyCell(k))) : doc.voxels;
  // The extent covers every target, placed or not, so the camera and table do not jump during playback.
  let all = unionBounds(doc.voxels.bounds(), doc.seed.bounds());
  for (const s of doc.stations) all = unionBounds(all, { min: s.supply, max: s.supply });
  const extent = all ? { lo: all.min, hi: all.max } : { lo: [0, 0, 0] as Vec3, hi: [0, 0, 0] as Vec3 };
  const grid = drawnGrid(targets, doc.seed, sliceTop);
  const view: StructureView = {
    grid,
    colour: (x, y, z, out) => {
      if (doc.seed.has(x, y, z)) { out.copy(SEED); return; }
      // Supports stay orange under a build-order colouring too, so a replay tells them apart.
      const ord = colouring?.order.get(cellKey(x, y, z));
      if (doc.supports.has(x, y, z)) out.copy(SUPPORT_COLOUR);
      else if (ord !== undefined && colouring) orderColour(ord, colouring.max, out);
      else out.copy(VOXEL);
      if (z === sliceTop && sliceTop < Infinity) out.offsetHSL(0, 0, 0.12);
    },
  };
  return { view, extent, solid: (x, y, z) => grid.has(x, y, z) };
}

/**
 * The cells drawn: the targets up to layer sliceTop, and the seed. Usually the targets' bits copied
 * whole (z is the slowest axis of the index, so the layers above sliceTop are one tail of bits to clear);
 * cell by cell only when the seed lies outside the targets' box.
 */
function drawnGrid(targets: CellSet, seed: CellSet, sliceTop: number): VoxelGrid {
  const t = targets.grid, sb = seed.bounds();
  const inside = !sb || (t.inBounds(...sb.min) && t.inBounds(...sb.max));
  let grid: VoxelGrid;
  if (inside) {
    grid = t.clone();
    const from = t.nx * t.ny * Math.max(0, Math.min(t.nz, sliceTop - t.oz + 1));
    if (from < t.size) {
      const w = from >>> 5;
      if (from & 31) grid.bits[w] &= (1 << (from & 31)) - 1;
      grid.bits.fill(0, (from & 31) ? w + 1 : w);
      grid.recount();
    }
  } else {
    grid = VoxelGrid.fromBounds(unionBounds(targets.bounds(), sb)!, 0, Infinity);
    targets.forEach((x, y, z) => { if (z <= sliceTop) grid.setIndex(grid.index(x, y, z)); });
  }
  seed.forEach((x, y, z) => grid.setIndex(grid.index(x, y, z)));
  return grid;
}
