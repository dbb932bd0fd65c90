/**
 * The plan file (`latticework/plan`, version 1, contracts/plan.md): TypeScript types, a zod schema,
 * a parser whose errors are one line naming the JSON path, and writers.
 *
 * Small plans are plain objects (`PlanDoc`). Large ones (a 50³ cube has tens of millions of motions)
 * are kept packed in a `MotionLog` and streamed out as JSON text in chunks, never as one object per
 * motion or one giant string.
 */
import { describe, firstIssue, jsonDepthProblem, jsonErrorWhere } from '../schema-issue.ts';
import { z } from 'zod';
import { FACES, FACE_DIR, type Face, type Vec3 } from '../lattice/faces.ts';

export const PLAN_FORMAT = 'latticework/plan';
export const PLAN_VERSION = 1;
export const DEFAULT_PITCH_MM = 101.6;
/** Largest |coordinate| accepted in a file, in cells; keeps packed keys exact in a double. */
export const MAX_COORD = 32767;

export type Cell = Vec3;
/** One foot: the voxel it grips and the face of that voxel it grips. */
export interface Foot { cell: Cell; face: Face }
/** A robot pose: its two feet. */
export interface Pose { back: Foot; front: Foot }
/** A part source: a supply cell where a new voxel is always available. */
export interface Station { id: string; supply: Cell }
export interface RobotStart { id: string; start: Pose }
/**
 * One timed motion (seconds from the start of the build). A motion that moves the robot carries
 * `pose`, the pose at its end; `pick` carries `station`; `place` carries `cell`.
 */
export interface Motion {
  robot: string; t0: number; t1: number; type: string;
  pose?: Pose; station?: string; cell?: Cell;
}
export interface PlanStats { makespan_s: number; motions: number; [k: string]: unknown }
/** The fields of a plan file that come before its motions (`stats` is written after them). */
export interface PlanHead {
  format: typeof PLAN_FORMAT; version: typeof PLAN_VERSION; pitch_mm: number; gravity: boolean;
  seed: Cell[]; target: Cell[]; stations: Station[]; robots: RobotStart[];
  [k: string]: unknown;
}
/** Everything of a plan file except its motions (a packed plan keeps those in a `MotionLog`). */
export interface PlanHeader extends PlanHead { stats: PlanStats }
export interface PlanDoc extends PlanHeader { motions: Motion[] }

const coord = z.number().int().min(-MAX_COORD).max(MAX_COORD);
export const cellSchema = z.tuple([coord, coord, coord]);
const faceSchema = z.enum(FACES as [Face, ...Face[]]);
const footSchema = z.looseObject({ cell: cellSchema, face: faceSchema });
const poseSchema = z.looseObject({ back: footSchema, front: footSchema });
const time = z.number().finite().min(0);
/** zod schema of one motion (streamed readers validate motions one at a time: `parseMotion`). */
export const motionSchema = z.looseObject({
  robot: z.string(), t0: time, t1: time, type: z.string().min(1),
  pose: poseSchema.optional(), station: z.string().optional(), cell: cellSchema.optional(),
});

/** zod schema of the plan file; unknown extra fields are kept (the contract allows them). */
export const planSchema = z.looseObject({
  format: z.literal(PLAN_FORMAT),
  version: z.literal(PLAN_VERSION),
  pitch_mm: z.number().positive().finite().default(DEFAULT_PITCH_MM),
  gravity: z.boolean(),
  seed: z.array(cellSchema),
  target: z.array(cellSchema),
  stations: z.array(z.looseObject({ id: z.string().min(1), supply: cellSchema })),
  robots: z.array(z.looseObject({ id: z.string().min(1), start: poseSchema })),
  motions: z.array(motionSchema),
  stats: z.looseObject({ makespan_s: z.number().finite().min(0), motions: z.number().int().min(0) }),
});

/** A file that is not a valid plan; `message` is one line naming where. */
export class PlanFileError extends Error {}

/**
 * Throws the `PlanFileError` for a value whose `format` or `version` says it is no plan file of this
 * version (checked before the schema so that the line names the real cause).
 */
export function checkPlanFormat(value: unknown): void {
  if (value && typeof value === 'object' && 'format' in value && (value as { format: unknown }).format !== PLAN_FORMAT) {
    throw new PlanFileError(`plan file: format is ${describe((value as { format: unknown }).format)}, expected "${PLAN_FORMAT}"`);
  }
  if (value && typeof value === 'object' && 'version' in value && (value as { version: unknown }).version !== PLAN_VERSION) {
    throw new PlanFileError(`plan file: version ${describe((value as { version: unknown }).version)} is not supported (expected ${PLAN_VERSION})`);
  }
}

/**
 * Parses a plan file from JSON text or an already parsed value.
 * Throws `PlanFileError` with one line (`plan file: motions[3].t0: …`) on bad JSON or a bad field.
 */
export function parsePlan(input: string | unknown): PlanDoc {
  let value: unknown = input;
  if (typeof input === 'string') {
    const deep = jsonDepthProblem(input);
    if (deep) throw new PlanFileError(`plan file: ${deep}`);
    try { value = JSON.parse(input); } catch (e) {
      throw new PlanFileError(`plan file is not JSON: ${jsonErrorWhere(input, e)}`);
    }
  }
  checkPlanFormat(value);
  const r = planSchema.safeParse(value);
  if (!r.success) throw new PlanFileError(`plan file: ${firstIssue(r.error)}`);
  return r.data as PlanDoc;
}

const headerSchema = planSchema.omit({ motions: true });
const headerSchemaWithoutStats = headerSchema.omit({ stats: true });

/**
 * Parses the fields of a plan file other than `motions` (a streamed reader gets them apart from the
 * motions); without `stats` when `withStats` is false (files write it after the motions).
 * Throws `PlanFileError` with one line naming the field.
 */
export function parsePlanHeader(value: unknown): PlanHeader;
export function parsePlanHeader(value: unknown, withStats: false): PlanHead;
export function parsePlanHeader(value: unknown, withStats = true): PlanHead {
  checkPlanFormat(value);
  const r = (withStats ? headerSchema : headerSchemaWithoutStats).safeParse(value);
  if (!r.success) throw new PlanFileError(`plan file: ${firstIssue(r.error)}`);
  return r.data as PlanHead;
}

/** Parses motion `index` of a plan file; throws `PlanFileError` (`plan file: motions[index].t1: …`). */
export function parseMotion(value: unknown, index: number): Motion {
  const r = motionSchema.safeParse(value);
  if (!r.success) throw new PlanFileError(`plan file: ${firstIssue(r.error, ['motions', index])}`);
  return r.data as Motion;
}

/** The plan as JSON text (small plans; large ones go through `writePlanStream`). */
export function writePlan(doc: PlanDoc): string {
  return JSON.stringify(doc);
}

// ---------------------------------------------------------------------------------------------
// Packed motions

/** Heading/normal pairs of a flat pose are packed as normalFace * 6 + headingFace (36 codes). */
const ORIENTS = 36;

/**
 * A box of cells used to pack cells into integers: index = (x-ox) + nx*((y-oy) + ny*(z-oz)),
 * the same formula as `VoxelGrid`.
 */
export interface CellBox { ox: number; oy: number; oz: number; nx: number; ny: number; nz: number }

/** Kinds of motion argument stored in a `MotionLog`. */
export const ArgKind = { None: 0, Pose: 1, Cell: 2, Station: 3 } as const;
export type ArgKind = (typeof ArgKind)[keyof typeof ArgKind];

/**
 * Motions packed into growable typed arrays: robot index, motion type (interned string), start time
 * (s, float64), duration (s, float32) and one int32 argument: a packed flat pose
 * (backCellIndex * 36 + normalFace * 6 + headingFace) for moves, a cell index for `place`, a station
 * index for `pick`. About 19 bytes a motion, so 20 M motions take under 400 MB.
 *
 * Only *flat* poses can be packed (both feet on the same face normal, front = back + heading), which
 * is every standing pose of the primitive model.
 */
export class MotionLog {
  readonly box: CellBox;
  readonly types: string[] = [];
  private typeIds = new Map<string, number>();
  length = 0;
  robot: Uint16Array; type: Uint8Array; kind: Uint8Array; t0: Float64Array; dur: Float32Array; arg: Int32Array;

  constructor(box: CellBox, capacity = 1024) {
    this.box = box;
    this.robot = new Uint16Array(capacity); this.type = new Uint8Array(capacity); this.kind = new Uint8Array(capacity);
    this.t0 = new Float64Array(capacity); this.dur = new Float32Array(capacity); this.arg = new Int32Array(capacity);
  }

  typeId(name: string): number {
    let id = this.typeIds.get(name);
    if (id === undefined) {
      if (this.types.length >= 255) throw new RangeError('more than 255 motion types');
      id = this.types.length; this.types.push(name); this.typeIds.set(name, id);
    }
    return id;
  }

  private grow(): void {
    const cap = this.robot.length * 2;
    const g = <T extends Uint16Array | Uint8Array | Float64Array | Float32Array | Int32Array>(a: T, C: new (n: number) => T): T => {
      const b = new C(cap); b.set(a); return b;
    };
    this.robot = g(this.robot, Uint16Array); this.type = g(this.type, Uint8Array); this.kind = g(this.kind, Uint8Array);
    this.t0 = g(this.t0, Float64Array); this.dur = g(this.dur, Float32Array); this.arg = g(this.arg, Int32Array);
  }

  /** Appends one motion; `typeId` from `typeId(name)`. Returns its index. */
  push(robot: number, typeId: number, t0: number, dur: number, kind: ArgKind, arg: number): number {
    if (this.length === this.robot.length) this.grow();
    const i = this.length++;
    this.robot[i] = robot; this.type[i] = typeId; this.kind[i] = kind;
    this.t0[i] = t0; this.dur[i] = dur; this.arg[i] = arg;
    return i;
  }

  t1(i: number): number { return this.t0[i] + this.dur[i]; }

  cellIndex(c: Cell): number {
    const b = this.box;
    const x = c[0] - b.ox, y = c[1] - b.oy, z = c[2] - b.oz;
    if (x < 0 || y < 0 || z < 0 || x >= b.nx || y >= b.ny || z >= b.nz) throw new RangeError(`cell [${c.join(',')}] outside the motion log's box`);
    return x + b.nx * (y + b.ny * z);
  }

  cellAt(i: number): Cell {
    const b = this.box, nxy = b.nx * b.ny;
    const z = Math.floor(i / nxy), r = i - z * nxy, y = Math.floor(r / b.nx);
    return [r - y * b.nx + b.ox, y + b.oy, z + b.oz];
  }

  /** Packs a flat pose; throws for a pose that is not flat. */
  packPose(p: Pose): number {
    const n = FACES.indexOf(p.back.face);
    const d: Vec3 = [p.front.cell[0] - p.back.cell[0], p.front.cell[1] - p.back.cell[1], p.front.cell[2] - p.back.cell[2]];
    let h = -1;
    for (let f = 0; f < 6; f++) if (FACE_DIR[3 * f] === d[0] && FACE_DIR[3 * f + 1] === d[1] && FACE_DIR[3 * f + 2] === d[2]) h = f;
    if (p.front.face !== p.back.face || h < 0 || (h >> 1) === (n >> 1)) throw new RangeError('only flat poses can be packed');
    return this.cellIndex(p.back.cell) * ORIENTS + n * 6 + h;
  }

  unpackPose(code: number): Pose {
    const cellIdx = Math.floor(code / ORIENTS), o = code - cellIdx * ORIENTS;
    const n = Math.floor(o / 6), h = o - n * 6;
    const back = this.cellAt(cellIdx);
    const front: Cell = [back[0] + FACE_DIR[3 * h], back[1] + FACE_DIR[3 * h + 1], back[2] + FACE_DIR[3 * h + 2]];
    return { back: { cell: back, face: FACES[n] }, front: { cell: front, face: FACES[n] } };
  }

  /** Motion i as a contract object; `robotIds` and `stationIds` name the indices. */
  motion(i: number, robotIds: readonly string[], stationIds: readonly string[]): Motion {
    const m: Motion = { robot: robotIds[this.robot[i]], t0: this.t0[i], t1: this.t1(i), type: this.types[this.type[i]] };
    const k = this.kind[i];
    if (k === ArgKind.Pose) m.pose = this.unpackPose(this.arg[i]);
    else if (k === ArgKind.Cell) m.cell = this.cellAt(this.arg[i]);
    else if (k === ArgKind.Station) m.station = stationIds[this.arg[i]];
    return m;
  }
}

/** Materializes a packed plan as plain objects (small plans: tests, the verifier, the viewer). */
export function planDocOf(header: PlanHeader, log: MotionLog): PlanDoc {
  const robotIds = header.robots.map((r) => r.id), stationIds = header.stations.map((s) => s.id);
  const motions: Motion[] = new Array(log.length);
  for (let i = 0; i < log.length; i++) motions[i] = log.motion(i, robotIds, stationIds);
  return { ...header, motions } as PlanDoc;
}

/**
 * Streams a packed plan as JSON text to `write`, in chunks of about `chunkChars` characters, so no
 * string or array the size of the whole plan exists. The text parses to the same `PlanDoc` as
 * `planDocOf(header, log)`. `write` may return a promise (for back-pressure); it is awaited.
 */
export async function writePlanStream(header: PlanHeader, log: MotionLog, write: (chunk: string) => void | Promise<void>, chunkChars = 1 << 20): Promise<void> {
  const { stats, ...rest } = header;
  const head = JSON.stringify(rest);
  await write(`${head.slice(0, -1)},"motions":[`);
  const robotIds = header.robots.map((r) => r.id), stationIds = header.stations.map((s) => s.id);
  let buf = '';
  for (let i = 0; i < log.length; i++) {
    buf += (i > 0 ? ',' : '') + JSON.stringify(log.motion(i, robotIds, stationIds));
    if (buf.length >= chunkChars) { await write(buf); buf = ''; }
  }
  await write(`${buf}],"stats":${JSON.stringify(stats)}}`);
}
