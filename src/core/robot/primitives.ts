import { FACE_DIR, FACES, faceOfVec, type Vec3 } from '../lattice/faces.ts';
import { EMPTY, VOXEL, type Occupancy } from './occupancy.ts';
import { HEADING, ORIENTS, localToWorld, makePose, orientOf, poseOrient, type Pose } from './pose.ts';

/**
 * The primitive motions of the robot (the paper's Table I) as data: one table drives the planner, the
 * simulator, the kinematics and the motion strings.
 *
 * Every row is written in the local frame of the starting pose: origin at the back foot's voxel,
 * a = heading (back → front), b = left (normal × heading), c = the gripped face's normal. A row lists the
 * cells that must hold voxels, the cells that must be empty (the new body cells, and the cells the legs
 * sweep through), and the pose after the motion. Standing poses are always flat (both feet on the same
 * face of two adjacent voxels), so every move goes from a flat pose to a flat pose. No foot moves more
 * than √5 ≈ 2.236 pitches (face centre to face centre); the plan contract allows 2.25.
 *
 * Assumptions the paper leaves open, chosen here:
 * - Stepping up or down one level moves both feet by 2a ± c (front foot first); a one-cell rise (a + c) is
 *   impossible from a flat pose because the voxel would sit in the front foot's body cell.
 * - turn_180 swings the front foot through the robot's left side; with the left blocked, two right turns do it.
 * - The corner transitions leave the robot flat on the new face: concave climbs a wall at least two voxels
 *   high rising one cell ahead of the front foot; convex wraps over the edge just past the front foot.
 * - Pick and place reach the cells beside the front voxel and one level above them (see REACH).
 * - Grip/ungrip turn one foot's key; the planner never emits them (they are inside each move), manual
 *   driving does.
 */
export const MOTION_TYPES = [
  'step_forward', 'step_back', 'turn_90', 'turn_180', 'turn_270', 'turn_front_90', 'turn_front_270',
  'step_up', 'step_down', 'corner_concave', 'corner_convex', 'pick', 'place', 'grip', 'ungrip',
] as const;
export type MotionType = (typeof MOTION_TYPES)[number];

/** The motion types that move the robot, in MoveTable order (their index is the move code). */
export const MOVE_TYPES = MOTION_TYPES.slice(0, 11) as readonly MotionType[];
export const MOVE_COUNT = MOVE_TYPES.length;

export type LocalCell = readonly [number, number, number];
/** A foot in the local frame: its voxel and the normal of the face it grips (a local unit vector). */
export interface LocalFoot { readonly cell: LocalCell; readonly normal: LocalCell }

export interface PrimitiveSpec {
  readonly type: MotionType;
  readonly kind: 'move' | 'pick' | 'place' | 'grip';
  readonly summary: string;
  /** Local cells that must hold voxels. */
  readonly voxels: readonly LocalCell[];
  /** Local cells that must be empty: new body cells and the cells the legs sweep through. */
  readonly empty: readonly LocalCell[];
  /** The feet after a move (absent for non-moving primitives). */
  readonly back?: LocalFoot;
  readonly front?: LocalFoot;
  /** Which feet move, in order. */
  readonly moveOrder: readonly ('back' | 'front')[];
}

const UP: LocalCell = [0, 0, 1];
const foot = (cell: LocalCell, normal: LocalCell = UP): LocalFoot => ({ cell, normal });

export const PRIMITIVES: Readonly<Record<MotionType, PrimitiveSpec>> = {
  step_forward: {
    type: 'step_forward', kind: 'move', summary: 'both feet one cell forward (front foot first)',
    voxels: [[2, 0, 0]], empty: [[2, 0, 1]], back: foot([1, 0, 0]), front: foot([2, 0, 0]), moveOrder: ['front', 'back'],
  },
  step_back: {
    type: 'step_back', kind: 'move', summary: 'both feet one cell back (back foot first)',
    voxels: [[-1, 0, 0]], empty: [[-1, 0, 1]], back: foot([-1, 0, 0]), front: foot([0, 0, 0]), moveOrder: ['back', 'front'],
  },
  turn_90: {
    type: 'turn_90', kind: 'move', summary: 'pivot on the back foot, front foot 90° to the left',
    voxels: [[0, 1, 0]], empty: [[0, 1, 1], [1, 1, 1]], back: foot([0, 0, 0]), front: foot([0, 1, 0]), moveOrder: ['front'],
  },
  turn_180: {
    type: 'turn_180', kind: 'move', summary: 'pivot on the back foot, front foot 180° through the left side',
    voxels: [[-1, 0, 0]], empty: [[-1, 0, 1], [0, 1, 1], [1, 1, 1], [-1, 1, 1]], back: foot([0, 0, 0]), front: foot([-1, 0, 0]), moveOrder: ['front'],
  },
  turn_270: {
    type: 'turn_270', kind: 'move', summary: 'pivot on the back foot, front foot 90° to the right (270° left)',
    voxels: [[0, -1, 0]], empty: [[0, -1, 1], [1, -1, 1]], back: foot([0, 0, 0]), front: foot([0, -1, 0]), moveOrder: ['front'],
  },
  turn_front_90: {
    type: 'turn_front_90', kind: 'move', summary: 'pivot on the front foot, heading turns 90° left (back foot swings right)',
    voxels: [[1, -1, 0]], empty: [[1, -1, 1], [0, -1, 1]], back: foot([1, -1, 0]), front: foot([1, 0, 0]), moveOrder: ['back'],
  },
  turn_front_270: {
    type: 'turn_front_270', kind: 'move', summary: 'pivot on the front foot, heading turns 90° right (back foot swings left)',
    voxels: [[1, 1, 0]], empty: [[1, 1, 1], [0, 1, 1]], back: foot([1, 1, 0]), front: foot([1, 0, 0]), moveOrder: ['back'],
  },
  step_up: {
    type: 'step_up', kind: 'move', summary: 'both feet up one level onto the two voxels ahead (2a + c, front first)',
    voxels: [[2, 0, 1], [3, 0, 1]], empty: [[2, 0, 2], [3, 0, 2], [1, 0, 2]], back: foot([2, 0, 1]), front: foot([3, 0, 1]), moveOrder: ['front', 'back'],
  },
  step_down: {
    type: 'step_down', kind: 'move', summary: 'both feet down one level onto the two voxels ahead (2a − c, front first)',
    voxels: [[2, 0, -1], [3, 0, -1]], empty: [[2, 0, 0], [3, 0, 0], [2, 0, 1]], back: foot([2, 0, -1]), front: foot([3, 0, -1]), moveOrder: ['front', 'back'],
  },
  corner_concave: {
    type: 'corner_concave', kind: 'move', summary: 'onto a wall rising ahead, then walking up it',
    voxels: [[2, 0, 1], [2, 0, 2]], empty: [[1, 0, 1], [1, 0, 2]], back: foot([2, 0, 1], [-1, 0, 0]), front: foot([2, 0, 2], [-1, 0, 0]), moveOrder: ['front', 'back'],
  },
  corner_convex: {
    type: 'corner_convex', kind: 'move', summary: 'over the edge just ahead, then walking down the far side',
    voxels: [[1, 0, -1]], empty: [[2, 0, 0], [2, 0, -1], [2, 0, 1]], back: foot([1, 0, 0], [1, 0, 0]), front: foot([1, 0, -1], [1, 0, 0]), moveOrder: ['front', 'back'],
  },
  pick: { type: 'pick', kind: 'pick', summary: 'take a voxel from a station supply cell within reach (see REACH)', voxels: [], empty: [], moveOrder: [] },
  place: { type: 'place', kind: 'place', summary: 'place the carried voxel into a reach cell, on plane or above plane', voxels: [], empty: [], moveOrder: [] },
  grip: { type: 'grip', kind: 'grip', summary: "turn one foot's key 45° to lock it in its face", voxels: [], empty: [], moveOrder: [] },
  ungrip: { type: 'ungrip', kind: 'grip', summary: "turn one foot's key back to release its face", voxels: [], empty: [], moveOrder: [] },
};

export function isMotionType(value: unknown): value is MotionType {
  return typeof value === 'string' && (MOTION_TYPES as readonly string[]).includes(value);
}

/** The orientation and back-cell offset (world) after move `spec` from orientation `orient`. */
function moveResult(spec: PrimitiveSpec, orient: number): { backDelta: Vec3; orient: number } {
  const b = spec.back!, f = spec.front!;
  const n = localToWorld(orient, b.normal[0], b.normal[1], b.normal[2]);
  const h = localToWorld(orient, f.cell[0] - b.cell[0], f.cell[1] - b.cell[1], f.cell[2] - b.cell[2]);
  const o = orientOf(faceOfVec(n[0], n[1], n[2]), faceOfVec(h[0], h[1], h[2]));
  if (o < 0) throw new Error(`primitive table: ${spec.type} does not end in a flat pose`);
  return { backDelta: localToWorld(orient, b.cell[0], b.cell[1], b.cell[2]), orient: o };
}

/**
 * The pose after moving primitive `type` from a flat pose, by the table alone (no world is checked: what a
 * robot told to make the move ends in). A string says why there is none: the pose is not flat, or `type`
 * does not move the robot (pick, place, grip, ungrip leave the pose as it is: the caller keeps it).
 */
export function poseAfter(pose: Pose, type: MotionType): Pose | string {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') return `not a standing pose: ${orient}`;
  const spec = PRIMITIVES[type];
  if (spec.kind !== 'move') return `${type} does not move the robot`;
  return movedPose(spec, pose.back.cell, orient);
}

/** The flat pose after move `spec` from the pose with back cell `back` and orientation `orient`. */
function movedPose(spec: PrimitiveSpec, back: Vec3, orient: number): Pose {
  const r = moveResult(spec, orient);
  return makePose([back[0] + r.backDelta[0], back[1] + r.backDelta[1], back[2] + r.backDelta[2]], r.orient);
}

export interface LegalMove { type: MotionType; pose: Pose }

/**
 * The moves the robot can make from a flat pose in a world: every moving primitive whose voxel cells hold
 * voxels and whose empty cells are EMPTY. Throws when the pose is not flat. Order: MOVE_TYPES order.
 */
export function legalMoves(world: Occupancy, pose: Pose): LegalMove[] {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') throw new Error(`not a standing pose: ${orient}`);
  const out: LegalMove[] = [];
  const [x, y, z] = pose.back.cell;
  const d: Vec3 = [0, 0, 0];
  for (const type of MOVE_TYPES) {
    const spec = PRIMITIVES[type];
    const ok = spec.voxels.every((c) => { localToWorld(orient, c[0], c[1], c[2], d); return world.get(x + d[0], y + d[1], z + d[2]) === VOXEL; }) &&
      spec.empty.every((c) => { localToWorld(orient, c[0], c[1], c[2], d); return world.get(x + d[0], y + d[1], z + d[2]) === EMPTY; });
    if (!ok) continue;
    out.push({ type, pose: movedPose(spec, pose.back.cell, orient) });
  }
  return out;
}

/**
 * Why a pose cannot stand in a world (a foot's voxel missing, a body cell not empty), or null when it can.
 */
export function poseProblem(world: Occupancy, pose: Pose): string | null {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') return orient;
  for (const [name, f] of [['back', pose.back], ['front', pose.front]] as const) {
    const [x, y, z] = f.cell;
    if (world.get(x, y, z) !== VOXEL) return `${name} foot's cell [${x},${y},${z}] holds no voxel`;
    const n = localToWorld(orient, 0, 0, 1);
    if (world.get(x + n[0], y + n[1], z + n[2]) !== EMPTY) return `${name} foot's face ${f.face} of [${x},${y},${z}] is not exposed`;
  }
  return null;
}

/**
 * The cells a pick or place can reach (local frame): the three cells beside the front voxel in its plane
 * (ahead, left, right: "on plane") and the three one level up ("above plane"). The placement mount
 * sticks out ahead of the front foot and swings to either side (that is why the front foot turns only
 * ±90°); every reach cell is within one cell of the front voxel or its body cell, as the plan contract's
 * rules 4 and 5 require. Without side reach a plate could never start its second row.
 */
export const REACH: readonly {
  readonly cell: LocalCell; readonly plane: 'on' | 'above'; readonly side: 'ahead' | 'left' | 'right';
  /**
   * Cells besides the body cells that the legs and the carried voxel pass through, which must be empty
   * for the pick/place (proven by tests/robot/collision.test.ts): an on-plane cell is reached from the cell
   * above it; a side cell by a 45° swing about the back foot that crosses the corner of the cell beside the
   * back body cell. The planners and the plan verifier require them empty (sweptCells).
   */
  readonly clear: readonly LocalCell[];
}[] = [
  { cell: [2, 0, 0], plane: 'on', side: 'ahead', clear: [[2, 0, 1]] },
  { cell: [1, 1, 0], plane: 'on', side: 'left', clear: [[1, 1, 1], [0, 1, 1]] },
  { cell: [1, -1, 0], plane: 'on', side: 'right', clear: [[1, -1, 1], [0, -1, 1]] },
  { cell: [2, 0, 1], plane: 'above', side: 'ahead', clear: [] },
  { cell: [1, 1, 1], plane: 'above', side: 'left', clear: [[0, 1, 1]] },
  { cell: [1, -1, 1], plane: 'above', side: 'right', clear: [[0, -1, 1]] },
];

/** The world cells a pick or place can reach from a pose, in REACH order. Throws when the pose is not flat. */
export function reachCells(pose: Pose): Vec3[] {
  const orient = poseOrient(pose);
  if (typeof orient === 'string') throw new Error(`not a standing pose: ${orient}`);
  const [x, y, z] = pose.back.cell;
  return REACH.map(({ cell }) => {
    const d = localToWorld(orient, cell[0], cell[1], cell[2]);
    return [x + d[0], y + d[1], z + d[2]] as Vec3;
  });
}

/**
 * The world cells a pick from or place into `cell` sweeps from a pose (REACH[k].clear of the reach cell
 * `cell` is): they must be empty while it lasts. Null when the pose is not flat or `cell` is none of its
 * reach cells (never throws: the plan verifier asks it of any pose a file gives).
 */
export function sweptCells(pose: Pose, cell: readonly number[]): Vec3[] | null {
  if (!FACES.includes(pose.back.face) || !FACES.includes(pose.front.face)) return null;
  const orient = poseOrient(pose);
  if (typeof orient === 'string') return null;
  const [x, y, z] = pose.back.cell;
  const d: Vec3 = [0, 0, 0];
  for (const r of REACH) {
    localToWorld(orient, r.cell[0], r.cell[1], r.cell[2], d);
    if (x + d[0] !== cell[0] || y + d[1] !== cell[1] || z + d[2] !== cell[2]) continue;
    return r.clear.map((c) => {
      localToWorld(orient, c[0], c[1], c[2], d);
      return [x + d[0], y + d[1], z + d[2]] as Vec3;
    });
  }
  return null;
}

/** Packs a flat pose into `backIndex * 24 + orient` for an occupancy box, or -1 when it is not flat or outside. */
export function poseToId(box: Occupancy, pose: Pose): number {
  const o = poseOrient(pose);
  const [x, y, z] = pose.back.cell;
  if (typeof o === 'string' || !box.inBounds(x, y, z)) return -1;
  return box.index(x, y, z) * ORIENTS + o;
}

export function idToPose(box: Occupancy, id: number): Pose {
  const o = id % ORIENTS;
  return makePose(box.cellOf((id - o) / ORIENTS), o);
}

/**
 * Cell bits of a "may" world, the union of every world a build passes through (plan/bounds.ts):
 * MAY_VOXEL when the cell holds a voxel at some moment, MAY_EMPTY when it is empty at some moment. A
 * seed cell is MAY_VOXEL, a target cell both, a free cell MAY_EMPTY, a blocked cell (table, supply) neither.
 */
export const MAY_VOXEL = 1, MAY_EMPTY = 2;

// Imported constants as module locals for expand(): under tsx each read of an import is a getter call,
// which made the planner's searches three times slower (profiled in the single-robot planner).
const VOX = VOXEL, EMP = EMPTY, NO = ORIENTS, NM = MOVE_COUNT, MAY_V = MAY_VOXEL, MAY_E = MAY_EMPTY;

const REC = 10; // per (orient, move): nVox, vox×2, nEmpty, empty×4, backDelta, newOrient

/**
 * The planner's move generator: the primitive table compiled to index deltas for one occupancy box size,
 * so expanding a pose is a few array reads and no allocation. Valid for any Occupancy of the same size
 * whose voxels keep OCCUPANCY_PAD cells from its sides (Occupancy enforces that).
 */
export class MoveTable {
  private readonly rec: Int32Array;
  /** The orientation each record of `into` starts from, and that pose's front-voxel and normal index deltas (for `expandInto`). */
  private readonly intoOrient: Int32Array;
  private readonly intoFront: Int32Array;
  private readonly intoNormal: Int32Array;
  readonly nx: number; readonly ny: number; readonly nz: number;
  /** Record offsets of the (orientation, move) pairs that end in each orientation: `into[intoStart[o] .. intoStart[o + 1])`. */
  private readonly into: Int32Array; private readonly intoStart: Int32Array;
  /**
   * Every (orientation, index delta from the back voxel) of a cell that a move or the starting pose's
   * standing reads, once: the moves that read it (bit j: MOVE_TYPES index j) and whether standing does.
   * See `touching`.
   */
  private readonly touchOrient: Uint8Array; private readonly touchDelta: Int32Array;
  private readonly touchMoves: Uint16Array; private readonly touchStands: Uint8Array;
  /** Of those, the first `moveTouches` are read by some move; the rest only by standing. */
  private readonly moveTouches: number;
  /** How many poses `touching` can return: the room its outputs need. */
  readonly touchCount: number;
  private readonly reach: ReachTable;
  /** Most moves that can end in one pose: the room `expandInto`'s outputs need. */
  readonly intoMax: number;

  constructor(box: { nx: number; ny: number; nz: number }) {
    this.nx = box.nx; this.ny = box.ny; this.nz = box.nz;
    const nx = box.nx, nxy = box.nx * box.ny;
    const delta = (v: Vec3) => v[0] + nx * v[1] + nxy * v[2];
    this.rec = new Int32Array(ORIENTS * MOVE_COUNT * REC);
    for (let o = 0; o < ORIENTS; o++) {
      MOVE_TYPES.forEach((type, j) => {
        const spec = PRIMITIVES[type];
        const r = (o * MOVE_COUNT + j) * REC;
        if (spec.voxels.length > 2 || spec.empty.length > 4) throw new Error(`primitive table: ${type} has too many cells for MoveTable`);
        this.rec[r] = spec.voxels.length;
        spec.voxels.forEach((c, i) => { this.rec[r + 1 + i] = delta(localToWorld(o, c[0], c[1], c[2])); });
        this.rec[r + 3] = spec.empty.length;
        spec.empty.forEach((c, i) => { this.rec[r + 4 + i] = delta(localToWorld(o, c[0], c[1], c[2])); });
        const res = moveResult(spec, o);
        this.rec[r + 8] = delta(res.backDelta);
        this.rec[r + 9] = res.orient;
      });
    }
    const into: number[][] = Array.from({ length: ORIENTS }, () => []);
    // Keyed by orientation and delta, in order of first appearance: moves' cells first, then standing's.
    const touch = new Map<string, { o: number; delta: number; moves: number; stands: number }>();
    const touchAt = (o: number, delta: number) => {
      const key = `${o} ${delta}`;
      let t = touch.get(key);
      if (!t) touch.set(key, t = { o, delta, moves: 0, stands: 0 });
      return t;
    };
    for (let o = 0; o < ORIENTS; o++) for (let j = 0; j < MOVE_COUNT; j++) {
      const r = (o * MOVE_COUNT + j) * REC;
      into[this.rec[r + 9]].push(r);
      for (let k = 0; k < this.rec[r]; k++) touchAt(o, this.rec[r + 1 + k]).moves |= 1 << j;
      for (let k = 0; k < this.rec[r + 3]; k++) touchAt(o, this.rec[r + 4 + k]).moves |= 1 << j;
    }
    this.moveTouches = touch.size;
    const geo = this.reach = new ReachTable(box);
    for (let o = 0; o < ORIENTS; o++) {
      const f = geo.front[o], n = geo.normal[o];
      for (const d of [0, f, n, f + n]) touchAt(o, d).stands = 1;
    }
    this.intoStart = new Int32Array(ORIENTS + 1);
    for (let o = 0; o < ORIENTS; o++) this.intoStart[o + 1] = this.intoStart[o] + into[o].length;
    this.into = Int32Array.from(into.flat());
    this.intoMax = Math.max(...into.map((l) => l.length));
    this.intoOrient = Int32Array.from(this.into, (r) => Math.floor(r / REC / MOVE_COUNT));
    const faceDelta = (f: number) => FACE_DIR[3 * f] + nx * FACE_DIR[3 * f + 1] + nxy * FACE_DIR[3 * f + 2];
    this.intoFront = Int32Array.from(this.intoOrient, (o) => faceDelta(HEADING[o]));
    this.intoNormal = Int32Array.from(this.intoOrient, (o) => faceDelta(o >> 2));
    const touches = [...touch.values()];
    this.touchCount = touches.length;
    this.touchOrient = Uint8Array.from(touches, (t) => t.o); this.touchDelta = Int32Array.from(touches, (t) => t.delta);
    this.touchMoves = Uint16Array.from(touches, (t) => t.moves); this.touchStands = Uint8Array.from(touches, (t) => t.stands);
  }

  /** True when record r's voxel cells hold voxels and its empty cells are EMPTY, for a pose with back voxel `back`. */
  private legal(cells: Uint8Array, back: number, r: number): boolean {
    const rec = this.rec;
    if (cells[back + rec[r + 1]] !== VOX || (rec[r] > 1 && cells[back + rec[r + 2]] !== VOX)) return false;
    for (let k = 0, ne = rec[r + 3]; k < ne; k++) if (cells[back + rec[r + 4 + k]] !== EMP) return false;
    return true;
  }

  /** The pose after move j (MOVE_TYPES index) from pose id when that move is legal on `cells`, else −1. */
  moveTo(cells: Uint8Array, id: number, j: number): number {
    const o = id % NO, back = (id - o) / NO, r = (o * NM + j) * REC;
    return this.legal(cells, back, r) ? (back + this.rec[r + 8]) * NO + this.rec[r + 9] : -1;
  }

  /**
   * True when some move legal on `cells` leads from pose `from` to pose `to`: as expand's list holding
   * `to`, but the legality of only the moves whose result is `to` is checked.
   */
  leadsTo(cells: Uint8Array, from: number, to: number): boolean {
    const o = from % NO, back = (from - o) / NO, rec = this.rec;
    for (let r = o * NM * REC, end = r + NM * REC; r < end; r += REC) {
      if ((back + rec[r + 8]) * NO + rec[r + 9] === to && this.legal(cells, back, r)) return true;
    }
    return false;
  }

  /** True when pose id stands on `cells` (ReachTable.stands). */
  stands(cells: Uint8Array, id: number): boolean {
    const o = id % NO;
    return this.reach.stands(cells, (id - o) / NO, o);
  }

  /**
   * The reverse of `expand`: writes the legal moves that end in pose id (the move's index into
   * `outTypes` unless it is null, and the pose it starts from into `outPoses`) and returns how many, at
   * most `intoMax` (the room the outputs need). Starting poses whose back voxel would lie outside the
   * box are skipped, and with `standing` those that do not stand (expand does not ask whether its pose
   * stands; from a standing pose every move ends standing). For searches backwards from goals.
   */
  expandInto(cells: Uint8Array, id: number, outTypes: Uint8Array | null, outPoses: Int32Array, standing = false): number {
    const o = id % NO, back = (id - o) / NO;
    const rec = this.rec, into = this.into;
    let n = 0;
    for (let k = this.intoStart[o], end = this.intoStart[o + 1]; k < end; k++) {
      const r = into[k], from = back - rec[r + 8];
      if (from < 0 || from >= cells.length) continue;
      if (standing) { // first: most candidate back cells hold no voxel
        const f = from + this.intoFront[k], nz = this.intoNormal[k];
        if (cells[from] !== VOX || cells[f] !== VOX || cells[from + nz] !== EMP || cells[f + nz] !== EMP) continue;
      }
      if (!this.legal(cells, from, r)) continue;
      if (outTypes) outTypes[n] = (r / REC) % NM;
      outPoses[n++] = from * NO + this.intoOrient[k];
    }
    return n;
  }

  /**
   * The poses with a move whose legality reads cell index c (c is one of the move's voxel or empty
   * cells): the only moves that can appear or vanish when c changes. With `standing`, also the poses
   * whose standing reads c (for a graph of standing poses only: c may change every move of theirs).
   * Writes up to `touchCount` entries, each pose once: the pose id, the moves that read c (bit j for
   * MOVE_TYPES index j) and, with `standing`, 1 when the pose's standing reads c (else 0); returns how
   * many. Poses outside the box are skipped.
   */
  touching(c: number, cellCount: number, outFrom: Int32Array, outMoves: Uint16Array, outStands: Uint8Array, standing = false): number {
    let n = 0;
    for (let i = 0, end = standing ? this.touchCount : this.moveTouches; i < end; i++) {
      const back = c - this.touchDelta[i];
      if (back < 0 || back >= cellCount) continue;
      outFrom[n] = back * NO + this.touchOrient[i]; outMoves[n] = this.touchMoves[i]; outStands[n] = standing ? this.touchStands[i] : 0; n++;
    }
    return n;
  }

  /**
   * Writes the legal moves from pose `id` (see poseToId) on occupancy `cells` into outTypes (index into
   * MOVE_TYPES) and outPoses (new pose ids); returns how many. Both outputs need room for MOVE_COUNT.
   */
  expand(cells: Uint8Array, id: number, outTypes: Uint8Array, outPoses: Int32Array): number {
    const o = id % NO, back = (id - o) / NO;
    const rec = this.rec;
    let n = 0;
    for (let j = 0, r = o * NM * REC; j < NM; j++, r += REC) {
      if (!this.legal(cells, back, r)) continue;
      outTypes[n] = j;
      outPoses[n] = (back + rec[r + 8]) * NO + rec[r + 9];
      n++;
    }
    return n;
  }

  /**
   * The moves from pose `id` that are legal in SOME world of the kind `may` describes (MAY_VOXEL /
   * MAY_EMPTY bits per cell): every cell the move needs filled may hold a voxel and every cell it needs
   * empty may be empty. Writes the new pose ids to `outPoses` (room for MOVE_COUNT); returns how many.
   * The pose itself is not checked (see ReachTable.mayStand).
   */
  expandMay(may: Uint8Array, id: number, outPoses: Int32Array): number {
    const o = id % NO, back = (id - o) / NO;
    let n = 0;
    for (let r = o * NM * REC, end = r + NM * REC; r < end; r += REC) {
      if (this.mayMove(may, back, r)) outPoses[n++] = (back + this.rec[r + 8]) * NO + this.rec[r + 9];
    }
    return n;
  }

  /**
   * The poses from which one move, legal in some world of the kind `may` describes (as expandMay), ends
   * in pose `id`: the reverse edges of expandMay's graph. Writes them to `outPoses` (room for
   * ORIENTS × MOVE_COUNT); returns how many. The predecessors themselves are not checked to stand, and
   * a predecessor's back cell may lie outside the box (its index is then < 0 or ≥ may.length and it is
   * left out) when `id` is not a pose on cells that may hold voxels.
   */
  predecessorsMay(may: Uint8Array, id: number, outPoses: Int32Array): number {
    const o2 = id % NO, back2 = (id - o2) / NO;
    let n = 0;
    for (let k = this.intoStart[o2], end = this.intoStart[o2 + 1]; k < end; k++) {
      const r = this.into[k];
      const back = back2 - this.rec[r + 8];
      if (back < 0 || back >= may.length || !this.mayMove(may, back, r)) continue;
      outPoses[n++] = back * NO + this.intoOrient[k];
    }
    return n;
  }

  /** Record r's voxel cells may hold voxels and its empty cells may be empty, from back cell `back`. */
  private mayMove(may: Uint8Array, back: number, r: number): boolean {
    const rec = this.rec;
    if ((may[back + rec[r + 1]] & MAY_V) === 0 || (rec[r] > 1 && (may[back + rec[r + 2]] & MAY_V) === 0)) return false;
    for (let k = 0, ne = rec[r + 3]; k < ne; k++) if ((may[back + rec[r + 4 + k]] & MAY_E) === 0) return false;
    return true;
  }
}

/**
 * Where a pose can stand and act, compiled for one occupancy box: for each orientation the index
 * deltas of the front voxel and both body cells, and for each (orientation, reach cell) the delta from
 * the reach cell back to the back voxel and the cells a pick/place sweeps (REACH[k].clear). Shared by
 * the single-robot simulation and the multi-robot world, so both place from the same poses.
 */
export class ReachTable {
  readonly front = new Int32Array(ORIENTS);
  readonly normal = new Int32Array(ORIENTS);
  readonly reachToBack = new Int32Array(NO * REACH.length);
  /** Per (orientation, reach cell): up to two cells (deltas from the back voxel) a pick/place sweeps; 0 = none. */
  readonly clear = new Int32Array(NO * REACH.length * 2);
  readonly clearCount = new Uint8Array(NO * REACH.length);
  private readonly scratch = new Int32Array(NO * REACH.length);
  constructor(occ: { nx: number; ny: number }) {
    const nx = occ.nx, nxy = occ.nx * occ.ny;
    const d = (v: readonly number[]) => v[0] + nx * v[1] + nxy * v[2];
    for (let o = 0; o < NO; o++) {
      const h = HEADING[o], n = o >> 2;
      this.front[o] = d([FACE_DIR[3 * h], FACE_DIR[3 * h + 1], FACE_DIR[3 * h + 2]]);
      this.normal[o] = d([FACE_DIR[3 * n], FACE_DIR[3 * n + 1], FACE_DIR[3 * n + 2]]);
      REACH.forEach((r, k) => {
        const i = o * REACH.length + k;
        this.reachToBack[i] = -d(localToWorld(o, r.cell[0], r.cell[1], r.cell[2]));
        if (r.clear.length > 2) throw new Error('primitive table: a reach cell sweeps more than two cells');
        this.clearCount[i] = r.clear.length;
        r.clear.forEach((c, j) => { this.clear[2 * i + j] = d(localToWorld(o, c[0], c[1], c[2])); });
      });
    }
  }

  /** True when pose (back cell index, orient) stands on `cells`: both voxels there, both faces exposed. */
  stands(cells: Uint8Array, back: number, o: number): boolean {
    const f = back + this.front[o], n = this.normal[o];
    return cells[back] === VOX && cells[f] === VOX && cells[back + n] === EMP && cells[f + n] === EMP;
  }

  /** True when pose (back cell index, orient) stands in some world of the kind `may` describes (MAY_VOXEL / MAY_EMPTY bits). */
  mayStand(may: Uint8Array, back: number, o: number): boolean {
    const f = back + this.front[o], n = this.normal[o];
    return (may[back] & MAY_V) !== 0 && (may[f] & MAY_V) !== 0 && (may[back + n] & MAY_E) !== 0 && (may[f + n] & MAY_E) !== 0;
  }

  /**
   * As posesReachingInto without the sweep check, in some world of the kind `may` describes: the poses that
   * may stand and have cell index `c` in reach, into `out` (room for 24 × 6 ids); returns the count (a
   * relaxation, for the lower bound).
   */
  posesMayReachInto(may: Uint8Array, c: number, out: Int32Array): number {
    let count = 0;
    for (let i = 0; i < ORIENTS * REACH.length; i++) {
      const o = (i / REACH.length) | 0, back = c + this.reachToBack[i];
      if (back >= 0 && back < may.length && this.mayStand(may, back, o)) out[count++] = back * ORIENTS + o;
    }
    return count;
  }

  /**
   * Pose ids standing on `cells` that can pick from or place into cell index `c` (c a reach cell, and
   * the cells the pick/place sweeps empty: REACH[k].clear), written to `out`; returns the count.
   */
  posesReaching(cells: Uint8Array, c: number, out: number[]): number {
    out.length = 0;
    const n = this.posesReachingInto(cells, c, this.scratch);
    for (let i = 0; i < n; i++) out.push(this.scratch[i]);
    return n;
  }

  /** As posesReaching, into a typed array with room for 24 × 6 ids; returns the count. */
  posesReachingInto(cells: Uint8Array, c: number, out: Int32Array): number {
    return this.reaching(cells, c, out, null);
  }

  /** Whether some pose of posesReaching(cells, c) passes `accept`; stops at the first that does. */
  someReaching(cells: Uint8Array, c: number, accept: (id: number) => boolean): boolean {
    return this.reaching(cells, c, null, accept) > 0;
  }

  private reaching(cells: Uint8Array, c: number, out: Int32Array | null, accept: ((id: number) => boolean) | null): number {
    let count = 0;
    for (let o = 0; o < NO; o++) for (let k = 0; k < REACH.length; k++) {
      const i = o * REACH.length + k;
      const back = c + this.reachToBack[i];
      if (back < 0 || back >= cells.length || !this.stands(cells, back, o)) continue;
      const nc = this.clearCount[i];
      if (nc > 0 && cells[back + this.clear[2 * i]] !== EMP) continue;
      if (nc > 1 && cells[back + this.clear[2 * i + 1]] !== EMP) continue;
      const id = back * NO + o;
      if (accept) { if (accept(id)) return 1; } else out![count++] = id;
    }
    return count;
  }

}
