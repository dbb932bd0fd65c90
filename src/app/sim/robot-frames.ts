import type { Vec3 } from '../../core/lattice/faces.ts';
import { FACE_DIR, faceId } from '../../core/lattice/faces.ts';
import type { RobotDescription } from '../../core/robot/description.ts';
import { poseOrient } from '../../core/robot/pose.ts';
import { isMotionType, reachCells } from '../../core/robot/primitives.ts';
import { compileMotion, orientedPoints, POINT_COUNT, Sampler, standingState, type Program } from '../../core/robot/trajectory.ts';
import type { ReplayFoot, ReplayPlan, RobotMoment } from './replay.ts';

export type P3 = [number, number, number];

/** One robot at one moment in world lattice units, from the core trajectories (src/core/robot). */
export interface RobotFrame {
  /** back sole, back ankle, back knee, hip, front knee, front ankle, front sole, carried voxel centre. */
  points: P3[];
  /** The nine servo angles (degrees, paper convention), description.servos order. */
  angles: Float64Array;
  /** Whether the carried voxel is on the mount at this moment. */
  carrying: boolean;
  /** Set when the trajectory cannot be sampled (the robot is then drawn standing at the start pose). */
  failure: string;
}

const faceVec = (f: number): number[] => [FACE_DIR[3 * f], FACE_DIR[3 * f + 1], FACE_DIR[3 * f + 2]];
const sameCell = (a: Vec3, b: Vec3) => a[0] === b[0] && a[1] === b[1] && a[2] === b[2];

/** Face centre of a foot (lattice units), for drawing paths. */
export function footCentre(f: ReplayFoot): P3 {
  const n = faceVec(faceId(f.face));
  return [f.cell[0] + n[0] / 2, f.cell[1] + n[1] / 2, f.cell[2] + n[2] / 2];
}

/**
 * Turns replay moments into joint positions by sampling the core's compiled primitives (the same
 * trajectories that become motion strings) and placing them with the core's `orientedPoints` in the
 * start pose's frame, in lattice units. Programs are compiled once per (type, reach, carrying) and reused.
 */
export class RobotFrames {
  private sampler: Sampler;
  private programs = new Map<string, Program>();
  private angles = new Float64Array(9);
  private points = new Float64Array(POINT_COUNT * 3);

  constructor(readonly d: RobotDescription, private readonly plan: ReplayPlan) {
    this.sampler = new Sampler(d);
  }

  private program(type: string, reach: number | undefined, carrying: boolean): Program | string {
    if (!isMotionType(type)) return `unknown motion type ${type}`;
    const key = `${type}/${reach ?? ''}/${carrying}`;
    let p = this.programs.get(key);
    if (!p) {
      try { p = compileMotion(this.d, type, { ...(reach !== undefined ? { reach } : {}), carrying }); } catch (e) { return (e as Error).message; }
      this.programs.set(key, p);
    }
    return p;
  }

  /**
   * Index into REACH of the cell a pick or place acts on from the moment's start pose: a place's cell, a
   * pick's station's supply (or its own cell: a pick sent by hand names no station of the plan).
   */
  private reachOf(m: RobotMoment): number | undefined {
    const mo = m.motion!;
    const cell = mo.type === 'place' ? mo.cell : this.plan.stations.find((s) => s.id === mo.station)?.supply ?? mo.cell;
    if (!cell) return undefined;
    try {
      const k = reachCells(m.from).findIndex((c) => sameCell(c, cell));
      return k >= 0 ? k : undefined;
    } catch { return undefined; }
  }

  frame(m: RobotMoment): RobotFrame {
    const st = this.sampler.state;
    let failure = '';
    let pivot: 0 | 1 = 0;
    let carrying = m.carrying;
    const mo = m.motion;
    let prog: Program | string | null = null;
    if (mo && mo.type !== 'grip' && mo.type !== 'ungrip') {
      const reach = mo.type === 'pick' || mo.type === 'place' ? this.reachOf(m) : undefined;
      prog = this.program(mo.type, reach, mo.type === 'place' || (mo.type !== 'pick' && m.carrying));
    }
    if (typeof prog === 'string') failure = prog;
    if (prog && typeof prog !== 'string') {
      const ph = this.sampler.evaluate(prog, m.u * prog.duration_s);
      pivot = prog.pivot;
      carrying = prog.phases[ph].carried;
    } else {
      st.set(standingState(this.d, carrying));
    }
    if (!this.sampler.servoAngles(this.angles, 0)) {
      failure ||= this.sampler.failure;
      st.set(standingState(this.d, carrying));
      this.sampler.servoAngles(this.angles, 0);
    }
    const o = poseOrient(m.from);
    if (typeof o === 'string') failure ||= o;
    const orient = typeof o === 'string' ? 16 : o; // +z heading +x when the pose is not flat
    const flat = orientedPoints(this.sampler, pivot, orient, m.from.back.cell, this.d.pitch_mm, this.points);
    const points: P3[] = [];
    for (let i = 0; i < POINT_COUNT; i++) points.push([flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]]);
    return { points, angles: this.angles.slice(), carrying, failure };
  }
}
