/**
 * STL (binary or ASCII) → structure, by voxelizing the mesh onto the lattice. Runs in Node and the browser.
 *
 * Scale: exactly one of
 * - `cellsAlongLongest: N`: the mesh's longest bounding-box side spans N cells, or
 * - `unitsPerCell: s`: one cell is s mesh units (an STL in millimetres with s = pitch_mm is life size).
 *
 * The mesh's bounding box minimum sits at the corner of cell [0, 0, 0], so the structure stands on the
 * table (z ≥ 0) in the +x +y quadrant. Cell [i, j, k] is solid when its centre, at mesh point
 * min + (i + ½, j + ½, k + ½)·s, is inside the mesh by ray parity: one ray per (j, k) row along +x through
 * a three-mesh-bvh tree, every crossing toggling inside/outside. The ray is nudged off the row centre by
 * a tiny fixed offset so it does not run exactly along edges of axis-aligned meshes, and crossings at the
 * same distance (a shared edge hit twice) count once. Meshes need to be closed for a meaningful result.
 */
import { DoubleSide, Ray, Vector3 } from 'three';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { MeshBVH } from 'three-mesh-bvh';
import { DEFAULT_MAX_CELLS } from '../core/lattice/grid.ts';
import { DEFAULT_MAX_VOXELS, DEFAULT_PITCH_MM, type StructureDoc } from '../core/lattice/structure-file.ts';
import { describe } from '../core/schema-issue.ts';
import type { Vec3 } from '../core/lattice/faces.ts';

export interface StlVoxelizeOptions {
  cellsAlongLongest?: number;
  unitsPerCell?: number;
  /** Largest accepted grid (cells of the voxelized bounding box); default DEFAULT_MAX_CELLS. */
  maxCells?: number;
  /** Largest accepted number of voxels in the result; default DEFAULT_MAX_VOXELS. */
  maxVoxels?: number;
  pitch_mm?: number;
}

/** A mesh that cannot be read or voxelized; one line. */
export class StlError extends Error {
  override name = 'StlError';
}

export interface StlVoxelizeResult {
  doc: StructureDoc;
  /** Triangles read, grid size in cells and mesh units per cell actually used. */
  triangles: number; size: Vec3; unitsPerCell: number;
}

/** Voxelizes STL bytes. Throws StlError for unreadable or empty meshes, a bad scale or a grid over the limits. */
export function voxelizeStl(bytes: Uint8Array, opts: StlVoxelizeOptions): StlVoxelizeResult {
  if ((opts.cellsAlongLongest === undefined) === (opts.unitsPerCell === undefined)) {
    throw new StlError('stl: give the scale as cells along the longest side or as mesh units per cell (exactly one)');
  }
  const geometry = parseStl(bytes);
  const pos = geometry.getAttribute('position');
  const triangles = pos ? pos.count / 3 : 0;
  if (triangles < 4) throw new StlError(`stl: the mesh has ${triangles} triangles; a closed solid needs at least 4`);
  for (let i = 0; i < pos.count * 3; i++) {
    if (!Number.isFinite(pos.array[i])) throw new StlError(`stl: vertex ${Math.floor(i / 3)} of the mesh is not a finite number`);
  }
  geometry.computeBoundingBox();
  const box = geometry.boundingBox!;
  const ext = [box.max.x - box.min.x, box.max.y - box.min.y, box.max.z - box.min.z];
  const longest = Math.max(...ext);
  if (!(longest > 0)) throw new StlError('stl: the mesh has no extent');
  let s: number;
  if (opts.cellsAlongLongest !== undefined) {
    const n = opts.cellsAlongLongest;
    if (!Number.isInteger(n) || n < 1) throw new StlError(`stl: cells along the longest side must be a whole number ≥ 1, got ${n}`);
    s = longest / n;
  } else {
    s = opts.unitsPerCell as number;
    if (!(s > 0) || !Number.isFinite(s)) throw new StlError(`stl: mesh units per cell must be a positive number, got ${s}`);
  }
  // A tiny tolerance keeps an exact fit (N cells of exactly longest/N) from growing an extra cell.
  const size = ext.map((e) => Math.max(1, Math.ceil(e / s - 1e-9))) as Vec3;
  const cells = size[0] * size[1] * size[2];
  const maxCells = opts.maxCells ?? DEFAULT_MAX_CELLS;
  if (cells > maxCells) throw new StlError(`stl: at this scale the mesh needs ${size.join('×')} = ${cells} cells, over the limit of ${maxCells}`);

  const bvh = new MeshBVH(geometry);
  const ray = new Ray(new Vector3(), new Vector3(1, 0, 0));
  const x0 = box.min.x - s; // start outside the mesh
  const maxVoxels = opts.maxVoxels ?? DEFAULT_MAX_VOXELS;
  const voxels: Vec3[] = [];
  // Off-centre nudge: irrational fractions of a cell, far below any cell-scale feature.
  const dy = s * 1.3e-5 * Math.SQRT2, dz = s * 1.1e-5 * Math.PI;
  const hits: number[] = [];
  for (let k = 0; k < size[2]; k++) {
    for (let j = 0; j < size[1]; j++) {
      ray.origin.set(x0, box.min.y + (j + 0.5) * s + dy, box.min.z + (k + 0.5) * s + dz);
      hits.length = 0;
      for (const h of bvh.raycast(ray, DoubleSide)) hits.push(h.distance);
      hits.sort((a, b) => a - b);
      // Crossings: drop repeats at (nearly) the same distance.
      let m = 0;
      for (let q = 0; q < hits.length; q++) if (m === 0 || hits[q] - hits[m - 1] > s * 1e-9) hits[m++] = hits[q];
      let q = 0, inside = false;
      for (let i = 0; i < size[0]; i++) {
        const d = box.min.x + (i + 0.5) * s - x0;
        while (q < m && hits[q] <= d) { inside = !inside; q++; }
        if (inside) {
          if (voxels.length >= maxVoxels) throw new StlError(`stl: the voxelized mesh exceeds the limit of ${maxVoxels} voxels`);
          voxels.push([i, j, k]);
        }
      }
    }
  }
  geometry.dispose();
  return { doc: { pitch_mm: opts.pitch_mm ?? DEFAULT_PITCH_MM, voxels }, triangles, size, unitsPerCell: s };
}

function parseStl(bytes: Uint8Array) {
  let buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  // STLLoader takes a file for binary when its size matches the triangle count in the header.
  const looksBinary = bytes.length >= 84 && 84 + 50 * new DataView(buffer).getUint32(80, true) === bytes.length;
  if (!looksBinary) {
    const head = new TextDecoder().decode(bytes.subarray(0, Math.min(bytes.length, 512))).trimStart();
    if (!head.startsWith('solid')) {
      throw new StlError(bytes.length >= 84
        ? `stl: not an STL file (binary size ${bytes.length} does not match its triangle count, and it does not start with "solid")`
        : 'stl: not an STL file (too short for binary, and it does not start with "solid")');
    }
    checkAsciiFacets(new TextDecoder().decode(bytes));
    // STLLoader reads a binary header before it looks for "solid"; pad short text with newlines.
    if (bytes.length < 84) {
      const padded = new Uint8Array(84).fill(10);
      padded.set(bytes);
      buffer = padded.buffer;
    }
  }
  try {
    return new STLLoader().parse(buffer);
  } catch (e) {
    throw new StlError(`stl: cannot read the mesh (${(e instanceof Error ? e.message : String(e)).split('\n')[0]})`);
  }
}

/** A number as STLLoader's ASCII parser reads it. */
const STL_NUMBER = String.raw`[-+]?(?:[0-9]*\.)?[0-9]+(?:[eE][-+]?[0-9]+)?`;
const VERTEX_LINE = new RegExp(`^vertex\\s+${STL_NUMBER}\\s+${STL_NUMBER}\\s+${STL_NUMBER}\\s*$`);

/**
 * Checks that every facet of an ASCII STL has three vertex lines of three numbers each. STLLoader would
 * skip a vertex it cannot read (`nan`, a missing coordinate), log to the console and return a mesh of
 * 2-vertex faces; this names the line instead.
 */
function checkAsciiFacets(text: string): void {
  const lines = text.split('\n');
  let inLoop = false, vertices = 0;
  for (let i = 0; i < lines.length; i++) {
    const line = lines[i].trim();
    if (line.startsWith('outer')) { inLoop = true; vertices = 0; continue; }
    if (line.startsWith('endloop')) {
      if (vertices !== 3) throw new StlError(`stl: line ${i + 1}: a facet has ${vertices} vertices, not 3`);
      inLoop = false;
      continue;
    }
    if (inLoop && line.startsWith('vertex')) {
      if (!VERTEX_LINE.test(line)) throw new StlError(`stl: line ${i + 1}: a vertex needs three numbers, got ${describe(line)}`);
      vertices++;
    }
  }
}
