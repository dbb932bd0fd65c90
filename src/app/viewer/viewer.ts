import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import type { Vec3 } from '../../core/lattice/faces.ts';
import type { VoxelGrid } from '../../core/lattice/grid.ts';
import { faceStrutGeometry, FACE_ROTATIONS } from './cuboct.ts';
import { walkRay, type RayHit } from './raywalk.ts';

/** Above this many voxels only exposed faces are drawn (interior struts are mostly hidden anyway). */
export const EXPOSED_ONLY_ABOVE = 400;
/**
 * Above this many faces the struts are drawn as lines (8 vertices a face instead of 32 for the
 * prisms). Vertex work dominates in software rendering: a 50³ cube's 15k faces took ~400 ms a
 * frame as prisms on SwiftShader; at that size a strut is a few pixels wide on screen anyway.
 */
export const LINES_ABOVE_FACES = 4000;
/** Most cells setMarks outlines (24 vertices each; a problem naming more is still listed in full), and setGhost's limit. */
export const MAX_MARKS = 20_000;

export interface StructureView {
  /** The cells to draw (voxels and seed together); a face against another of them is not exposed. */
  grid: VoxelGrid;
  /** RGB 0..1 of a drawn cell. */
  colour: (x: number, y: number, z: number, out: THREE.Color) => void;
}

/** Corner offsets (lattice units) of what one face draws, per face id: computed once, not per face. */
const corners = (local: number[][], f: number): Float32Array => {
  const v = new THREE.Vector3();
  return Float32Array.from(local.flatMap((p) => v.set(p[0], p[1], p[2]).applyQuaternion(FACE_ROTATIONS[f]).toArray()));
};
const STRUT = [[0.5, 0.5, 0], [0.5, 0, 0.5], [0.5, -0.5, 0], [0.5, 0, -0.5]];
/** The face's four struts as line segments: 8 points. */
const LINE_CORNERS = [0, 1, 2, 3, 4, 5].map((f) => corners([0, 1, 2, 3].flatMap((s) => [STRUT[s], STRUT[(s + 1) % 4]]), f));
/** The skin's quad just inside the face: 4 points. */
const SKIN_CORNERS = [0, 1, 2, 3, 4, 5].map((f) => corners([[0.49, 0.5, 0.5], [0.49, -0.5, 0.5], [0.49, -0.5, -0.5], [0.49, 0.5, -0.5]], f));
/** Shading baked per face (a fixed light from above-front on its normal) keeps the fragment shader trivial. */
const SKIN_SHADE = [0, 1, 2, 3, 4, 5].map((f) => corners([[1, 0, 0]], f)).map((n) => 0.22 + 0.18 * Math.max(0, n[0] * 0.3 - n[1] * 0.5 + n[2] * 0.8));

/** The faces a view draws: x, y, z, face id per face in `cells`, RGB per face in `rgb`. */
interface FaceList { n: number; cells: Int32Array; rgb: Float32Array }

/** The line mode's meshes, their room in faces, and the faces they hold. */
interface LineMode { lines: THREE.LineSegments; skin: THREE.Mesh; capacity: number; faces: FaceList }

/** The first face at which two face lists differ (cell, face or colour), or the shorter one's length. */
function firstDifference(a: FaceList, b: FaceList): number {
  const n = Math.min(a.n, b.n);
  let j = 0;
  while (j < n && a.cells[4 * j] === b.cells[4 * j] && a.cells[4 * j + 1] === b.cells[4 * j + 1] && a.cells[4 * j + 2] === b.cells[4 * j + 2]
    && a.cells[4 * j + 3] === b.cells[4 * j + 3] && a.rgb[3 * j] === b.rgb[3 * j] && a.rgb[3 * j + 1] === b.rgb[3 * j + 1] && a.rgb[3 * j + 2] === b.rgb[3 * j + 2]) j++;
  return j;
}

/**
 * Empty line-mode meshes with room for `capacity` faces: each face's four struts as eight line vertices,
 * and a dark, lit skin just inside it (two triangles), so that the far side of the structure does not
 * show through and the faces read as a shaded solid. Unlit (the shade is baked into the colours), so
 * without normals. Colours are normalised bytes: a quarter of the upload of floats, for the same 8-bit
 * framebuffer. The skin's index depends only on the face's place in the list, so it is written once here.
 */
function lineModeMeshes(capacity: number, lineMaterial: THREE.Material, skinMaterial: THREE.Material): LineMode {
  const lines = new THREE.BufferGeometry();
  lines.setAttribute('position', new THREE.BufferAttribute(new Float32Array(capacity * 24), 3));
  lines.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(capacity * 24), 3, true));
  const skin = new THREE.BufferGeometry();
  skin.setAttribute('position', new THREE.BufferAttribute(new Float32Array(capacity * 12), 3));
  skin.setAttribute('color', new THREE.BufferAttribute(new Uint8Array(capacity * 12), 3, true));
  const idx = new Uint32Array(capacity * 6);
  for (let j = 0; j < capacity; j++) {
    const v = j * 4, i = j * 6;
    idx[i] = v; idx[i + 1] = v + 1; idx[i + 2] = v + 2; idx[i + 3] = v; idx[i + 4] = v + 2; idx[i + 5] = v + 3;
  }
  skin.setIndex(new THREE.BufferAttribute(idx, 1));
  const l = new THREE.LineSegments(lines, lineMaterial), m = new THREE.Mesh(skin, skinMaterial);
  for (const o of [l, m]) { o.frustumCulled = false; o.raycast = () => {}; }
  return { lines: l, skin: m, capacity, faces: { n: 0, cells: new Int32Array(0), rgb: new Float32Array(0) } };
}

/** Writes the line vertices of faces `from`… into `pos` and `col`. */
function fillLines({ n, cells, rgb }: FaceList, from: number, pos: Float32Array, col: Uint8Array): void {
  for (let j = from, k = from * 24; j < n; j++) {
    const x = cells[4 * j], y = cells[4 * j + 1], z = cells[4 * j + 2], off = LINE_CORNERS[cells[4 * j + 3]];
    const r = rgb[3 * j] * 255 + 0.5, g = rgb[3 * j + 1] * 255 + 0.5, b = rgb[3 * j + 2] * 255 + 0.5;
    for (let p = 0; p < 24; p += 3, k += 3) {
      pos[k] = x + off[p]; pos[k + 1] = y + off[p + 1]; pos[k + 2] = z + off[p + 2];
      col[k] = r; col[k + 1] = g; col[k + 2] = b;
    }
  }
}

/** Writes the skin's corners of faces `from`… into `pos` and `col`, shaded by the face's direction. */
function fillSkin({ n, cells, rgb }: FaceList, from: number, pos: Float32Array, col: Uint8Array): void {
  for (let j = from; j < n; j++) {
    const x = cells[4 * j], y = cells[4 * j + 1], z = cells[4 * j + 2], f = cells[4 * j + 3];
    const off = SKIN_CORNERS[f], shade = SKIN_SHADE[f] * 255;
    const r = rgb[3 * j] * shade + 0.5, g = rgb[3 * j + 1] * shade + 0.5, b = rgb[3 * j + 2] * shade + 0.5;
    for (let s = 0; s < 4; s++) {
      const k = (j * 4 + s) * 3;
      pos[k] = x + off[3 * s]; pos[k + 1] = y + off[3 * s + 1]; pos[k + 2] = z + off[3 * s + 2];
      col[k] = r; col[k + 1] = g; col[k + 2] = b;
    }
  }
}

/**
 * The 3D view. World units are lattice cells (1 = one pitch), +z up, the table top at z = -0.5.
 * It renders only when asked (requestRender) or while an animation callback is registered.
 */
export class Viewer {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera: THREE.PerspectiveCamera;
  readonly controls: OrbitControls;
  /** Number of frames drawn; tests use it to see that idle means no rendering. */
  frames = 0;
  lastFrameMs = 0;
  private pending = false;
  private animators = new Set<(now: number) => void>();
  private strutGeometry = faceStrutGeometry();
  private material = new THREE.MeshLambertMaterial({ color: 0xffffff });
  private lineMaterial = new THREE.LineBasicMaterial({ vertexColors: true });
  private shellMaterial = new THREE.MeshBasicMaterial({ vertexColors: true, side: THREE.DoubleSide });
  private meshes = new THREE.Group();
  /** The line mode's meshes while they are drawn (kept so an edit uploads only what changed). */
  private lineMode: LineMode | null = null;
  private table: THREE.Mesh;
  private grid: THREE.GridHelper;
  private cursor: THREE.LineSegments;
  private boxPreview: THREE.LineSegments;
  private marks: THREE.LineSegments;
  private ghost: THREE.LineSegments;
  readonly overlay = new THREE.Group();
  private lo: Vec3 = [0, 0, 0];
  private hi: Vec3 = [0, 0, 0];
  /** The solid test used by picking; set with the structure. */
  private pickSolid: (x: number, y: number, z: number) => boolean = () => false;
  drawnFaces = 0;

  constructor(readonly canvas: HTMLCanvasElement) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setClearColor(0x1d2026);
    this.camera = new THREE.PerspectiveCamera(45, 1, 0.05, 5000);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(8, -10, 8);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = false;
    this.controls.addEventListener('change', () => this.requestRender());

    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x445566, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, -5, 8);
    this.scene.add(sun);

    this.table = new THREE.Mesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshLambertMaterial({ color: 0x5a6270 }));
    this.scene.add(this.table);
    this.grid = new THREE.GridHelper(1, 1);
    this.scene.add(this.grid);
    const axes = new THREE.AxesHelper(1.5);
    axes.position.set(-0.5, -0.5, -0.49);
    this.scene.add(axes);
    this.scene.add(this.meshes, this.overlay);

    const box = new THREE.EdgesGeometry(new THREE.BoxGeometry(1.02, 1.02, 1.02));
    this.cursor = new THREE.LineSegments(box, new THREE.LineBasicMaterial({ color: 0xffffff }));
    this.cursor.visible = false;
    this.boxPreview = new THREE.LineSegments(box, new THREE.LineBasicMaterial({ color: 0xffd166 }));
    this.boxPreview.visible = false;
    // Drawn over everything, so a marked cell inside the structure shows through it.
    this.marks = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xff3b3b, depthTest: false }));
    this.marks.renderOrder = 1;
    this.marks.visible = false;
    // Faint and behind the struts: what a replay has still to place.
    this.ghost = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x4cc9f0, transparent: true, opacity: 0.55, depthWrite: false }));
    this.ghost.visible = false;
    this.scene.add(this.cursor, this.boxPreview, this.marks, this.ghost);

    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  private resize(): void {
    const w = this.canvas.clientWidth || 1, h = this.canvas.clientHeight || 1;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  /** Schedules one frame; many calls before it runs cost one frame. */
  requestRender(): void {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame((now) => this.frame(now));
  }

  /** Runs fn before every frame until the returned function is called (playback). */
  animate(fn: (now: number) => void): () => void {
    this.animators.add(fn);
    this.requestRender();
    return () => { this.animators.delete(fn); };
  }

  private frame(now: number): void {
    this.pending = false;
    for (const fn of this.animators) fn(now);
    const t = performance.now();
    this.renderer.render(this.scene, this.camera);
    this.lastFrameMs = performance.now() - t;
    this.frames++;
    if (this.animators.size) this.requestRender();
  }

  /**
   * Rebuilds the struts. Small structures draw every face of every voxel (a complete cuboct) as
   * instanced prisms; past EXPOSED_ONLY_ABOVE voxels only faces whose neighbour is empty, so a 50³
   * cube draws 15k faces instead of 750k; past LINES_ABOVE_FACES faces, as lines.
   */
  setStructure(view: StructureView, pickSolid: (x: number, y: number, z: number) => boolean, extent: { lo: Vec3; hi: Vec3 }): void {
    const faces = this.faceList(view);
    this.drawnFaces = faces.n;
    this.pickSolid = pickSolid;
    this.lo = extent.lo; this.hi = extent.hi;
    this.fitTable();
    if (faces.n > LINES_ABOVE_FACES) this.drawLines(faces);
    else this.drawPrisms(faces);
    this.requestRender();
  }

  /** The faces to draw, in one pass over the grid's bits; each cell's colour is asked for once. */
  private faceList(view: StructureView): FaceList {
    const g = view.grid;
    const exposedOnly = g.count > EXPOSED_ONLY_ABOVE;
    const n = exposedOnly ? g.exposedFaceCount() : 6 * g.count;
    const cells = new Int32Array(4 * n), rgb = new Float32Array(3 * n), c3 = new THREE.Color();
    let j = 0;
    const add = (x: number, y: number, z: number, mask: number): void => {
      view.colour(x, y, z, c3);
      for (let f = 0; f < 6; f++) {
        if ((mask & (1 << f)) === 0) continue;
        cells[4 * j] = x; cells[4 * j + 1] = y; cells[4 * j + 2] = z; cells[4 * j + 3] = f;
        rgb[3 * j] = c3.r; rgb[3 * j + 1] = c3.g; rgb[3 * j + 2] = c3.b;
        j++;
      }
    };
    if (exposedOnly) g.forEachExposed(add);
    else g.forEach((x, y, z) => add(x, y, z, 63));
    return { n, cells, rgb };
  }

  /**
   * A sphere around the structure's extent, given to the large geometries so that three does not
   * compute one from their vertices (~50 ms over a million points) to sort them.
   */
  private extentSphere(): THREE.Sphere {
    const lo = new THREE.Vector3(...this.lo), hi = new THREE.Vector3(...this.hi);
    return new THREE.Sphere(lo.clone().add(hi).multiplyScalar(0.5), lo.distanceTo(hi) / 2 + 1);
  }

  private clearMeshes(keep: THREE.Object3D | null): void {
    for (const c of [...this.meshes.children]) {
      if (c === keep) continue;
      this.meshes.remove(c);
      if (c instanceof THREE.InstancedMesh) c.dispose();
      else if (c instanceof THREE.LineSegments || c instanceof THREE.Mesh) c.geometry.dispose();
    }
    if (keep === null || keep !== this.lineMode?.lines) this.lineMode = null;
  }

  /**
   * Line mode: the exposed faces as lines over a dark skin. The two geometries are kept between rebuilds,
   * and only the faces from the first one that differs from the previous list are filled again and
   * uploaded (`addUpdateRange`): the list runs layer by layer, so an edit on top of a large structure
   * rewrites only its end. A list that outgrows them, or fills less than a quarter of them, gets new ones:
   * exactly its faces for a new design (the first draw), with room for a quarter more once an edit outgrew them.
   */
  private drawLines(faces: FaceList): void {
    const { n } = faces;
    let lm = this.lineMode, from = 0;
    // Kept while the list fits and fills a quarter of them (a much smaller design does not hold a large one's memory).
    if (lm && lm.capacity >= n && 4 * n >= lm.capacity) from = firstDifference(lm.faces, faces);
    else {
      // Room only for a list that outgrew the one drawn by an edit's few faces: a first draw, or another
      // design, gets exactly its faces (the new buffers are uploaded whole, room included).
      const edited = lm !== null && n <= 2 * lm.faces.n;
      this.clearMeshes(null);
      lm = this.lineMode = lineModeMeshes(edited ? Math.ceil(n * 1.25) : n, this.lineMaterial, this.shellMaterial);
      this.meshes.add(lm.lines, lm.skin);
    }
    lm.faces = faces;
    const lines = lm.lines.geometry, skin = lm.skin.geometry;
    const lp = lines.getAttribute('position') as THREE.BufferAttribute, lc = lines.getAttribute('color') as THREE.BufferAttribute;
    const sp = skin.getAttribute('position') as THREE.BufferAttribute, sc = skin.getAttribute('color') as THREE.BufferAttribute;
    fillLines(faces, from, lp.array as Float32Array, lc.array as Uint8Array);
    fillSkin(faces, from, sp.array as Float32Array, sc.array as Uint8Array);
    for (const [a, perFace] of [[lp, 24], [lc, 24], [sp, 12], [sc, 12]] as const) {
      a.clearUpdateRanges();
      if (n > from) { a.addUpdateRange(from * perFace, (n - from) * perFace); a.needsUpdate = true; }
    }
    lines.setDrawRange(0, n * 8);
    skin.setDrawRange(0, n * 6);
    lines.boundingSphere = this.extentSphere();
    skin.boundingSphere = this.extentSphere();
  }

  private drawPrisms(faces: FaceList): void {
    const { n, cells, rgb } = faces;
    let mesh = this.meshes.children.find((c) => c instanceof THREE.InstancedMesh) as THREE.InstancedMesh | undefined;
    this.clearMeshes(mesh ?? null);
    if (!mesh || mesh.instanceMatrix.count < n) {
      if (mesh) { this.meshes.remove(mesh); mesh.dispose(); }
      mesh = new THREE.InstancedMesh(this.strutGeometry, this.material, Math.max(64, Math.ceil(n * 1.25)));
      mesh.frustumCulled = false;
      mesh.raycast = () => {}; // picking walks the voxel grid instead (see raywalk.ts)
      this.meshes.add(mesh);
    }
    const m = new THREE.Matrix4(), pos = new THREE.Vector3(), one = new THREE.Vector3(1, 1, 1), col = new THREE.Color();
    for (let j = 0; j < n; j++) {
      m.compose(pos.set(cells[4 * j], cells[4 * j + 1], cells[4 * j + 2]), FACE_ROTATIONS[cells[4 * j + 3]], one);
      mesh.setMatrixAt(j, m);
      mesh.setColorAt(j, col.setRGB(rgb[3 * j], rgb[3 * j + 1], rgb[3 * j + 2]));
    }
    mesh.count = n;
    mesh.instanceMatrix.needsUpdate = true;
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  }

  private fitTable(): void {
    const pad = 4;
    const w = Math.max(8, this.hi[0] - this.lo[0] + 1 + 2 * pad), d = Math.max(8, this.hi[1] - this.lo[1] + 1 + 2 * pad);
    const size = Math.ceil(Math.max(w, d) / 2) * 2;
    const cx = Math.round((this.lo[0] + this.hi[0]) / 2), cy = Math.round((this.lo[1] + this.hi[1]) / 2);
    this.table.scale.set(size, size, 1);
    this.table.position.set(cx, cy, -0.505);
    this.scene.remove(this.grid);
    this.grid.geometry.dispose();
    this.grid = new THREE.GridHelper(size, size, 0x8892a0, 0x6c7480);
    this.grid.rotation.x = Math.PI / 2;
    // Grid lines on cell boundaries: offset by half a cell from the centres.
    this.grid.position.set(cx + (size % 2 ? 0 : 0.5), cy + (size % 2 ? 0 : 0.5), -0.5);
    this.scene.add(this.grid);
  }

  /** Points the camera at the structure's bounds from a three-quarter view. */
  frameAll(): void {
    const c = new THREE.Vector3((this.lo[0] + this.hi[0]) / 2, (this.lo[1] + this.hi[1]) / 2, (this.lo[2] + this.hi[2]) / 2);
    const r = Math.max(3, Math.hypot(this.hi[0] - this.lo[0], this.hi[1] - this.lo[1], this.hi[2] - this.lo[2]) / 2 + 1);
    const dist = r / Math.sin((this.camera.fov * Math.PI) / 360) * 1.1;
    this.controls.target.copy(c);
    this.camera.position.copy(c).add(new THREE.Vector3(0.55, -0.75, 0.5).normalize().multiplyScalar(dist));
    this.camera.near = Math.max(0.05, dist / 500); this.camera.far = dist * 20;
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.requestRender();
  }

  /** The first voxel or table cell under a canvas pixel (CSS pixels from the canvas's top left). */
  pick(px: number, py: number, table = true): RayHit | null {
    const ndc = new THREE.Vector2((px / this.canvas.clientWidth) * 2 - 1, -(py / this.canvas.clientHeight) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const o = ray.ray.origin, d = ray.ray.direction;
    return walkRay([o.x, o.y, o.z], [d.x, d.y, d.z], this.pickSolid, this.lo, this.hi, table);
  }

  /** Screen position (CSS pixels) of a lattice point; tests click on cells with it. */
  project(p: Vec3): { x: number; y: number } {
    const v = new THREE.Vector3(...p).project(this.camera);
    return { x: (v.x + 1) / 2 * this.canvas.clientWidth, y: (1 - v.y) / 2 * this.canvas.clientHeight };
  }

  /** Shows the hover cursor on a cell, or hides it with null; draws only when that changes something. */
  setCursor(cell: Vec3 | null, colour = 0xffffff): void {
    const mat = this.cursor.material as THREE.LineBasicMaterial;
    const key = (): string => (this.cursor.visible ? `${this.cursor.position.toArray().join()}/${mat.color.getHex()}` : '');
    const was = key();
    this.cursor.visible = cell !== null;
    if (cell) { this.cursor.position.set(...cell); mat.color.setHex(colour); }
    if (key() !== was) this.requestRender();
  }

  /**
   * Outlines cells in red over everything (the cells a failed plan names), at most MAX_MARKS of them,
   * or none with null. Returns how many are outlined.
   */
  setMarks(cells: readonly Vec3[] | null): number { return this.outline(this.marks, cells); }

  /**
   * Outlines a replay's target cells faintly, behind the struts, so the part still to be built shows;
   * none with null, or when there are more than MAX_MARKS. Returns how many are outlined.
   */
  setGhost(cells: readonly Vec3[] | null): number { return this.outline(this.ghost, cells && cells.length <= MAX_MARKS ? cells : null); }

  private outline(lines: THREE.LineSegments, cells: readonly Vec3[] | null): number {
    const n = Math.min(cells?.length ?? 0, MAX_MARKS);
    const edges = (this.cursor.geometry.getAttribute('position') as THREE.BufferAttribute).array;
    const pos = new Float32Array(n * edges.length);
    for (let i = 0; i < n; i++) {
      const c = cells![i];
      for (let j = 0; j < edges.length; j += 3) {
        pos[i * edges.length + j] = edges[j] + c[0]; pos[i * edges.length + j + 1] = edges[j + 1] + c[1]; pos[i * edges.length + j + 2] = edges[j + 2] + c[2];
      }
    }
    lines.geometry.dispose();
    lines.geometry = new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(pos, 3));
    lines.visible = n > 0;
    this.requestRender();
    return n;
  }

  /** Outlines the box between two corners (box tool), or hides it. */
  setBoxPreview(a: Vec3 | null, b: Vec3 | null): void {
    this.boxPreview.visible = a !== null && b !== null;
    if (a && b) {
      this.boxPreview.position.set((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2);
      this.boxPreview.scale.set(Math.abs(a[0] - b[0]) + 1, Math.abs(a[1] - b[1]) + 1, Math.abs(a[2] - b[2]) + 1);
    }
    this.requestRender();
  }
}
