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
import { DoubleSide, Ray, Vector3, type BufferGeometry } from 'three';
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

/**
 * Triangles read at most: 1 M take about 2 s and 310 MB to voxelize (64 cells, load 7), so 5 M about
 * 10 s and 1.5 GB; a binary STL of 5 M is 250 MB. A file whose header claims more is refused unread.
 */
export const MAX_STL_TRIANGLES = 5_000_000;
/**
 * ASCII STL bytes at most: the text is decoded into one string (at most 512 Mi characters in V8) and
 * parsed by regular expressions into more; 256 MiB is about 1.5 M triangles. Binary STL is a fifth the size.
 */
export const MAX_ASCII_STL_BYTES = 256 << 20;
/**
 * Ray crossings a row of the grid at most, on average over the rows: a closed mesh crosses a row 0 to
 * a few times (a lattice-like part a few dozen at most where it is thickest, fewer on average). A soup of
 * random or open triangles spanning the box crossed every row hundreds of times, and a ray's cost grows
 * with the triangles it passes, not only those it hits: 10 000 such triangles at 128 cells took 12 s,
 * 100 000 over 5 minutes. With this budget, 50 000 are refused after about 5 s (load 16), 2 s for 5 000.
 */
const CROSSINGS_PER_ROW = 32;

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
  const { geometry, triangles } = parseStl(bytes);
  if (triangles < 4) throw new StlError(`stl: the mesh has ${triangles} triangles; a closed solid needs at least 4`);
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
  const budget = CROSSINGS_PER_ROW * size[1] * size[2];
  let crossings = 0;
  for (let k = 0; k < size[2]; k++) {
    for (let j = 0; j < size[1]; j++) {
      ray.origin.set(x0, box.min.y + (j + 0.5) * s + dy, box.min.z + (k + 0.5) * s + dz);
      hits.length = 0;
      for (const h of bvh.raycast(ray, DoubleSide)) hits.push(h.distance);
      crossings += hits.length;
      if (crossings > budget) {
        throw new StlError(`stl: the mesh crosses the grid's rows more than ${CROSSINGS_PER_ROW} times a row on average (${crossings} by row y ${j}, z ${k}): it is not a closed surface, or far finer than the lattice at this scale`);
      }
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
  if (voxels.length === 0) throw new StlError(`stl: no cell centre of the ${size.join('×')} grid is inside the mesh: is it closed, and thicker than a cell at this scale?`);
  return { doc: { pitch_mm: opts.pitch_mm ?? DEFAULT_PITCH_MM, voxels }, triangles, size, unitsPerCell: s };
}

/** The mesh of an STL file and its triangle count; each way the file is wrong is named with where. */
function parseStl(bytes: Uint8Array): { geometry: BufferGeometry; triangles: number } {
  let buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
  const view = new DataView(buffer);
  const claimed = bytes.length >= 84 ? view.getUint32(80, true) : -1;
  // STLLoader takes a file for binary when its size matches the triangle count in the header.
  const binary = claimed >= 0 && 84 + 50 * claimed === bytes.length;
  let triangles: number;
  if (binary) {
    if (claimed > MAX_STL_TRIANGLES) throw new StlError(`stl: the binary header claims ${claimed} triangles, over the limit of ${MAX_STL_TRIANGLES}`);
    checkBinaryCoordinates(view, claimed);
    triangles = claimed;
  } else {
    const head = bytes.subarray(0, Math.min(bytes.length, 512));
    // A binary header may say "solid" too; its triangle count (bytes 80-83) and floats hold control bytes.
    const text = !head.some((b) => b < 9 || (b > 13 && b < 32) || b === 127);
    if (!text || !new TextDecoder().decode(head).trimStart().startsWith('solid')) {
      if (bytes.length < 84) throw new StlError(`stl: not an STL file: ${bytes.length} bytes, too short for binary (84 at least), and it does not start with "solid"`);
      if (text) throw new StlError('stl: not an STL file: text that does not start with "solid"');
      const whole = Math.floor((bytes.length - 84) / 50), extra = (bytes.length - 84) % 50;
      throw new StlError(`stl: the binary header (byte 80) claims ${claimed} triangles, ${84 + 50 * claimed} bytes, but the file has ${bytes.length}: ${whole} triangles${extra ? ` and ${extra} bytes of one more` : ''} (cut short, or not an STL)`);
    }
    if (bytes.length > MAX_ASCII_STL_BYTES) {
      throw new StlError(`stl: an ASCII STL of ${bytes.length} bytes is over the ${MAX_ASCII_STL_BYTES} read as text; save it as binary STL (a fifth the size)`);
    }
    triangles = checkAscii(new TextDecoder().decode(bytes));
    // STLLoader reads a binary header before it looks for "solid"; pad short text with newlines.
    if (bytes.length < 84) {
      const padded = new Uint8Array(84).fill(10);
      padded.set(bytes);
      buffer = padded.buffer;
    }
  }
  let geometry: BufferGeometry;
  try {
    geometry = new STLLoader().parse(buffer);
  } catch (e) {
    throw new StlError(`stl: cannot read the mesh (${(e instanceof Error ? e.message : String(e)).split('\n')[0]})`);
  }
  const read = (geometry.getAttribute('position')?.count ?? 0) / 3;
  if (read !== triangles) throw new StlError(`stl: read ${read} triangles where the file has ${triangles}`);
  return { geometry, triangles };
}

/** Names the first triangle of a binary STL with a coordinate that is NaN or infinite, and its byte. */
function checkBinaryCoordinates(view: DataView, triangles: number): void {
  for (let t = 0; t < triangles; t++) {
    for (let k = 0; k < 9; k++) {
      const at = 84 + 50 * t + 12 + 4 * k;
      const x = view.getFloat32(at, true);
      if (!Number.isFinite(x)) throw new StlError(`stl: triangle ${t + 1} (byte ${at}): vertex ${Math.floor(k / 3) + 1} has a coordinate that is ${x}, not a finite number`);
    }
  }
}

/** A number as STLLoader's ASCII parser reads it. */
const STL_NUMBER = String.raw`[-+]?(?:[0-9]*\.)?[0-9]+(?:[eE][-+]?[0-9]+)?`;
const VERTEX_LINE = new RegExp(`^vertex\\s+(${STL_NUMBER})\\s+(${STL_NUMBER})\\s+(${STL_NUMBER})\\s*$`);
/** What may follow each line of an ASCII STL (blank lines aside), by its first word. */
const NEXT: Record<string, readonly string[]> = {
  solid: ['facet', 'endsolid'], facet: ['outer'], outer: ['vertex'], vertex: ['vertex', 'endloop'],
  endloop: ['endfacet'], endfacet: ['facet', 'endsolid'], endsolid: ['solid'],
};

/**
 * Checks an ASCII STL line by line (solid, facets of one outer loop of three vertices of three finite
 * numbers, endsolid) and returns its facet count. STLLoader would skip a vertex it cannot read (`nan`, a
 * missing coordinate), log to the console and return a mesh of 2-vertex faces, and return nothing for a
 * file cut short (no "endsolid"); this names the line instead.
 */
function checkAscii(text: string): number {
  let last = 'endsolid', vertices = 0, facets = 0, line = 0;
  for (let at = 0; at < text.length; ) {
    const end = text.indexOf('\n', at);
    const row = text.slice(at, end < 0 ? text.length : end).trim();
    at = end < 0 ? text.length : end + 1;
    line++;
    if (row === '') continue;
    const word = row.split(/\s/, 1)[0];
    if (!NEXT[last].includes(word)) {
      // Whatever follows the last solid is not read (exporters leave a name or a blank there).
      if (last === 'endsolid' && facets > 0) break;
      throw new StlError(`stl: line ${line}: expected ${NEXT[last].map((w) => `"${w}"`).join(' or ')}, got ${describe(row)}`);
    }
    if (word === 'vertex') {
      const m = VERTEX_LINE.exec(row);
      if (!m) throw new StlError(`stl: line ${line}: a vertex needs three numbers, got ${describe(row)}`);
      const bad = m.slice(1).find((x) => !Number.isFinite(parseFloat(x)));
      if (bad !== undefined) throw new StlError(`stl: line ${line}: the coordinate ${describe(bad)} is not a finite number`);
      vertices++;
    } else if (word === 'outer') vertices = 0;
    else if (word === 'endloop' && vertices !== 3) throw new StlError(`stl: line ${line}: a facet has ${vertices} vertices, not 3`);
    else if (word === 'facet' && ++facets > MAX_STL_TRIANGLES) throw new StlError(`stl: line ${line}: more than ${MAX_STL_TRIANGLES} triangles`);
    last = word;
  }
  if (last !== 'endsolid') throw new StlError(`stl: the file ends at line ${line} inside a ${last === 'solid' || last === 'endfacet' ? 'solid' : 'facet'}, without "endsolid": cut short?`);
  return facets;
}
